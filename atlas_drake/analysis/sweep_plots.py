"""Figures of a sweep's results rows (no pydrake): success rate against each axis, a
heatmap for every pair of axes, and the push-survival polar when pushes vary."""

import itertools
import math

import numpy as np
from matplotlib.figure import Figure

from atlas_drake.analysis.plots import new_figure


def _label(value):
    """An axis value as a set member: numbers and text as they are, anything else (a goal
    pose's mapping, a list) by its text."""
    return value if isinstance(value, (int, float, str)) or value is None else str(value)


def _key(value):
    """Sort key of axis values: numbers by value, the rest by text."""
    return (0, float(value), "") if isinstance(value, (int, float)) else (1, 0.0, str(value))


def success_by_axis(rows: list[dict], axes: list[str]) -> Figure:
    """One panel per axis: the fraction of cases that walked all their steps, per value."""
    fig = new_figure(figsize=(4.0 * max(len(axes), 1), 3.8), layout="constrained")
    panels = fig.subplots(1, max(len(axes), 1), squeeze=False)[0]
    for ax, axis in zip(panels, axes, strict=False):
        values = sorted({_label(r[axis]) for r in rows if axis in r}, key=_key)
        rates = [np.mean([r["success"] for r in rows if _label(r.get(axis)) == v]) for v in values]
        counts = [sum(_label(r.get(axis)) == v for r in rows) for v in values]
        ax.bar(range(len(values)), rates, color="tab:green", alpha=0.75)
        for i, (rate, n) in enumerate(zip(rates, counts, strict=True)):
            ax.text(i, rate + 0.02, f"{rate:.0%} of {n}", ha="center", fontsize="small")
        ax.set_xticks(range(len(values)), [str(v) for v in values])
        ax.set_ylim(0.0, 1.15)
        ax.set_xlabel(axis)
        ax.set_ylabel("success rate [-]")
        ax.grid(True, axis="y", lw=0.3, alpha=0.5)
    fig.suptitle("Walks that completed their steps without a fall")
    return fig


def success_heatmap(rows: list[dict], a: str, b: str) -> Figure:
    """The success rate of every (a, b) pair of values."""
    va = sorted({_label(r.get(a)) for r in rows}, key=_key)
    vb = sorted({_label(r.get(b)) for r in rows}, key=_key)
    rate = np.full((len(vb), len(va)), np.nan)
    for i, y in enumerate(vb):
        for j, x in enumerate(va):
            cell = [r["success"] for r in rows if _label(r.get(a)) == x and _label(r.get(b)) == y]
            if cell:
                rate[i, j] = np.mean(cell)
    fig = new_figure(figsize=(1.2 * len(va) + 3.0, 0.9 * len(vb) + 2.2), layout="constrained")
    ax = fig.add_subplot()
    image = ax.imshow(rate, vmin=0.0, vmax=1.0, cmap="RdYlGn", origin="lower", aspect="auto")
    for i in range(len(vb)):
        for j in range(len(va)):
            if not math.isnan(rate[i, j]):
                ax.text(j, i, f"{rate[i, j]:.0%}", ha="center", va="center", fontsize="small")
    ax.set_xticks(range(len(va)), [str(v) for v in va])
    ax.set_yticks(range(len(vb)), [str(v) for v in vb])
    ax.set_xlabel(a)
    ax.set_ylabel(b)
    fig.colorbar(image, ax=ax, label="success rate [-]")
    return fig


def push_polar(rows: list[dict]) -> Figure:
    """The largest push impulse survived in each direction (rows with push.direction
    and push.impulse), one curve per push time if that varies."""
    times = sorted({r.get("push.time", "") for r in rows}, key=_key)
    curves = {}
    for t in times:
        mine = [r for r in rows if r.get("push.time", "") == t]
        directions = sorted({float(r["push.direction"]) for r in mine})
        best = []
        for d in directions:
            survived = [
                float(r["push.impulse"])
                for r in mine
                if float(r["push.direction"]) == d and r["success"]
            ]
            best.append(max(survived, default=0.0))
        curves[f"push at t = {t} s" if t != "" else None] = (directions, best)
    return polar_survival(curves)


def push_exam_polar(results: dict) -> Figure:
    """The push exam's (``exams.push_survival``) largest impulse survived per direction,
    one curve per moment (``results``: moment -> its push_survival dict)."""
    curves = {}
    for moment, result in results.items():
        directions = [float(d) for d in result["directions"]]
        best = [v["survived_n_s"] for v in result["directions"].values()]
        curves[f"{moment} (min {result['min_survived_n_s']:g} N s)"] = (directions, best)
    return polar_survival(curves)


def polar_survival(curves: dict) -> Figure:
    """label -> (directions [deg], largest impulse survived [N s]): closed polar curves."""
    fig = new_figure(figsize=(6, 6), layout="constrained")
    ax = fig.add_subplot(projection="polar")
    for label, (directions, best) in curves.items():
        theta = np.radians(list(directions) + list(directions[:1]))
        ax.plot(theta, list(best) + list(best[:1]), "o-", label=label)
    ax.set_title("Largest push survived [N s] by direction (0 deg forward, 90 deg left)")
    if any(label is not None for label in curves):
        ax.legend(loc="lower left", fontsize="small")
    return fig


def sweep_figures(rows: list[dict], axes: list[str]) -> dict:
    """file stem -> Figure of a sweep's rows (``axes``: the axis names that vary)."""
    varying = [a for a in axes if len({str(r.get(a)) for r in rows}) > 1]
    figures = {"success_by_axis": success_by_axis(rows, varying or axes)}
    for a, b in itertools.combinations(varying, 2):
        stem = f"heatmap_{a}_{b}".replace(".", "-")
        figures[stem] = success_heatmap(rows, a, b)
    if "push.direction" in varying and "push.impulse" in varying:
        figures["push_polar"] = push_polar(rows)
    return figures
