"""The curriculum experiment's figures (``learning.experiment``'s summary): Fig. 33's box
plots, the path score (Fig. 34's measure) and the ablation. Matplotlib without pyplot
(no backend is switched, so they also work in a notebook); no Drake."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from atlas_drake.learning.experiment import (
    APPROACHES,
    RATIO_THRESHOLD,
    TEST_SIDE,
    RepetitionResult,
)


def _figure(figsize):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig


TITLES = {"direct": "direct learning (side 10)", "curriculum": "curriculum (3, 6, 9)"}


def figure33(summary: dict):
    """Two panels like the thesis' Fig. 33: box plots of the ratio per iteration.

    Returns a matplotlib Figure built without pyplot (no backend is switched, so it
    also works in a notebook).
    """
    from matplotlib.ticker import FixedLocator, FormatStrFormatter, NullFormatter

    fig = _figure((10, 7))
    axes = fig.subplots(2, 1, sharex=True, sharey=True)
    for ax, approach in zip(axes, APPROACHES, strict=True):
        data = summary["approaches"][approach]
        ratios = np.array(data["ratios"], dtype=float)
        ax.boxplot(list(ratios.T), whis=1.5, showfliers=False, medianprops={"color": "red"})
        ax.axhline(1.0, color="tab:green", lw=0.8, ls="--", label="optimal")
        ax.axhline(RATIO_THRESHOLD, color="gray", lw=0.8, ls=":", label="ratio 1.2")
        ax.set_yscale("log")
        ax.yaxis.set_major_locator(FixedLocator([1, 2, 5, 10, 20, 50, 100, 200]))
        ax.yaxis.set_major_formatter(FormatStrFormatter("%g"))
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_ylabel("steps / optimal steps")
        ax.set_title(
            f"{TITLES[approach]}: {summary['repetitions_completed']} repetitions, "
            f"{data['failure_count']} failed episodes (kept in the data)"
        )
        ax.legend(loc="upper right", fontsize="small")
    axes[-1].set_xlabel("iteration (episode in the side-10 test world)")
    fig.suptitle("Fig. 33 replica: median, quartiles, whiskers without outliers")
    fig.tight_layout()
    return fig


def figure_path_score(summary: dict, example: RepetitionResult | None = None):
    """The path score per iteration (box plots, both approaches) and, given a repetition,
    its first and last test paths against the straight segments (like Fig. 34)."""
    fig = _figure((11, 8 if example is not None else 4.5))
    rows = 2 if example is not None else 1
    for i, approach in enumerate(APPROACHES):
        ax = fig.add_subplot(rows, 2, i + 1)
        areas = np.array(summary["approaches"][approach]["path_areas"], dtype=float)
        ax.boxplot(list(areas.T), whis=1.5, showfliers=False, medianprops={"color": "red"})
        ax.set_title(TITLES[approach], fontsize="medium")
        ax.set_xlabel("iteration")
        ax.set_ylabel("area between path and segment [units$^2$]")
        ax.tick_params(axis="x", labelsize="x-small")
        if example is not None:
            ax2 = fig.add_subplot(2, 2, i + 3)
            runs = example.paths[approach]
            for (start, goal, path), color, name in zip(
                (runs[0], runs[-1]), ("tab:red", "tab:purple"), ("first", "last"), strict=True
            ):
                p = np.array(path, dtype=float)
                ax2.plot(p[:, 1], p[:, 0], ".-", color=color, label=f"{name} iteration")
                ax2.plot([start[1], goal[1]], [start[0], goal[0]], "--", color="tab:blue")
                ax2.plot(goal[1], goal[0], "*", color="tab:green", ms=12)
            ax2.plot([], [], "--", color="tab:blue", label="straight (optimal) segment")
            ax2.set_xlim(TEST_SIDE, 0)  # north up, west left
            ax2.set_ylim(0, TEST_SIDE)
            ax2.set_aspect("equal")
            ax2.set_xlabel("y (west) [units]")
            ax2.set_ylabel("x (north) [units]")
            ax2.set_title(f"repetition {example.index}: CoM paths", fontsize="medium")
            ax2.legend(fontsize="x-small", loc="upper left")
    fig.suptitle("Path score (the thesis' Fig. 34 measure): median, quartiles, whiskers")
    fig.tight_layout()
    return fig


def figure_ablation(rows: Sequence[dict]):
    """The ablation: median ratios (first iteration, iterations 2-N) and failures against
    the exploration bonus k, per approach and slip."""
    fig = _figure((12, 4))
    axes = fig.subplots(1, 3)
    panels = (
        ("first_iteration_median_ratio", "first-iteration median ratio"),
        ("later_iterations_median_ratio", "iterations 2-N: median ratio"),
        ("later_iterations_failures", "iterations 2-N: failed episodes"),
    )
    ks = sorted({row["exploration_bonus"] for row in rows})
    for ax, (key, label) in zip(axes, panels, strict=True):
        for approach, marker in zip(APPROACHES, ("o", "s"), strict=True):
            for slip, ls in zip(sorted({row["slip"] for row in rows}), ("--", "-"), strict=False):
                mine = {
                    r["exploration_bonus"]: r[key]
                    for r in rows
                    if r["approach"] == approach and r["slip"] == slip
                }
                ys = [mine.get(k, math.nan) for k in ks]
                ax.plot(range(len(ks)), ys, ls, marker=marker, label=f"{approach}, slip {slip:g}")
        ax.set_xticks(range(len(ks)), [f"{k:g}" for k in ks])
        ax.set_xlabel("exploration bonus k")
        ax.set_title(label, fontsize="medium")
    axes[0].legend(fontsize="x-small")
    fig.suptitle("Ablation: exploration bonus and slip")
    fig.tight_layout()
    return fig
