"""Fragility curves of a fragility run's rows (no pydrake): the survival probability
against a factor with its Wilson score 95% band, a survival heatmap of two factors, and
for pushes the largest impulse survived by direction, one curve per phase.

A row (``sim.fragility_sweep``) holds its factors' values, ``seed`` and ``survived``:
True (not fallen), False (fell) or None (a run that gave no result: left out of every
count here).
"""

import math

import numpy as np
from matplotlib.figure import Figure

from atlas_drake.analysis.plots import new_figure
from atlas_drake.analysis.sweep_plots import _key, _label, polar_survival

#: The standard normal quantile of a two-sided 95% interval.
Z95 = 1.959963984540054


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval (low, high) of a proportion, ``successes`` of ``n``
    trials (95% for the default ``z``): centre (p + z^2 / 2n) / (1 + z^2 / n), half-width
    z sqrt(p (1 - p) / n + z^2 / 4n^2) / (1 + z^2 / n). Unlike p +- z sqrt(p (1 - p) / n) it
    stays inside [0, 1] and is not empty at 0 or n successes (0 of 10: 0 to 0.278).
    (0, 1) for n = 0: nothing is known."""
    if not 0 <= successes <= n:
        raise ValueError(f"need 0 <= successes <= n, got {successes} of {n}")
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    scale = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / scale
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4 * n * n)) / scale
    return max(0.0, centre - half), min(1.0, centre + half)


def _values(rows: list[dict], factor: str) -> list:
    """The factor's distinct values, numbers by value, the rest by text."""
    return sorted({_label(r.get(factor)) for r in rows}, key=_key)


def _in_order(rows: list[dict], factor: str) -> list:
    """The factor's distinct values in the rows' (the grid's) order."""
    return list(dict.fromkeys(_label(r.get(factor)) for r in rows))


def survival_counts(rows: list[dict], factor: str) -> list[tuple]:
    """(value, survived, runs) for each value of ``factor``, over the rows that gave a
    result (pooled over seeds and any other factor)."""
    out = []
    for v in _values(rows, factor):
        mine = [r["survived"] for r in rows if _label(r.get(factor)) == v]
        mine = [s for s in mine if s is not None]
        out.append((v, sum(bool(s) for s in mine), len(mine)))
    return out


def _numeric(values) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _seeds_note(rows: list[dict]) -> str:
    seeds = {r.get("seed") for r in rows}
    return f"{len(seeds)} seed{'s' if len(seeds) != 1 else ''} a point"


def survival_curve(rows: list[dict], factor: str, group: str | None = None) -> Figure:
    """The fraction of runs that did not fall against ``factor``, with the Wilson score
    95% band, one curve per value of ``group`` (pooled over the other factors)."""
    fig = new_figure(figsize=(6.4, 4.2), layout="constrained")
    ax = fig.add_subplot()
    values = _values(rows, factor)
    numeric = _numeric(values)
    groups = _in_order(rows, group) if group else [None]
    for g in groups:
        mine = [r for r in rows if group is None or _label(r.get(group)) == g]
        counts = [c for c in survival_counts(mine, factor) if c[2] > 0]
        if not counts:
            continue
        x = [c[0] if numeric else values.index(c[0]) for c in counts]
        p = [k / n for _, k, n in counts]
        band = [wilson_interval(k, n) for _, k, n in counts]
        label = f"{group} = {g}" if group else "survived"
        (line,) = ax.plot(x, p, "o-", label=label)
        ax.fill_between(
            x, [b[0] for b in band], [b[1] for b in band], color=line.get_color(), alpha=0.15, lw=0
        )
        for xi, pi, (_, k, n) in zip(x, p, counts, strict=True):
            ax.annotate(
                f"{k}/{n}",
                (xi, pi),
                textcoords="offset points",
                xytext=(0, 6),
                ha="center",
                fontsize="x-small",
                color=line.get_color(),
            )
    if not numeric:
        ax.set_xticks(range(len(values)), [str(v) for v in values])
    ax.set_ylim(-0.03, 1.1)
    ax.set_xlabel(factor)
    ax.set_ylabel("survival probability [-]")
    ax.set_title(
        f"Runs that did not fall, Wilson 95% band ({_seeds_note(rows)})", fontsize="medium"
    )
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(loc="best", fontsize="small")
    return fig


def survival_heatmap(rows: list[dict], a: str, b: str) -> Figure:
    """The survival probability of every (a, b) pair of values, each cell with its
    count (survived/runs) and its Wilson 95% interval."""
    va, vb = _values(rows, a), _values(rows, b)
    rate = np.full((len(vb), len(va)), np.nan)
    text = {}
    for i, y in enumerate(vb):
        for j, x in enumerate(va):
            cell = [r["survived"] for r in rows if _label(r.get(a)) == x and _label(r.get(b)) == y]
            cell = [s for s in cell if s is not None]
            if cell:
                k, n = sum(bool(s) for s in cell), len(cell)
                lo, hi = wilson_interval(k, n)
                rate[i, j] = k / n
                text[i, j] = f"{k}/{n}\n[{lo:.2f}, {hi:.2f}]"
    fig = new_figure(figsize=(1.4 * len(va) + 3.0, 0.9 * len(vb) + 2.2), layout="constrained")
    ax = fig.add_subplot()
    image = ax.imshow(rate, vmin=0.0, vmax=1.0, cmap="RdYlGn", origin="lower", aspect="auto")
    for (i, j), label in text.items():
        ax.text(j, i, label, ha="center", va="center", fontsize="x-small")
    ax.set_xticks(range(len(va)), [str(v) for v in va])
    ax.set_yticks(range(len(vb)), [str(v) for v in vb])
    ax.set_xlabel(a)
    ax.set_ylabel(b)
    ax.set_title(f"Survival, survived/runs [Wilson 95%] ({_seeds_note(rows)})", fontsize="medium")
    fig.colorbar(image, ax=ax, label="survival probability [-]")
    return fig


def largest_survived(rows: list[dict]) -> dict:
    """phase (``push.phase``, else ``push.time``, else None) -> (directions [deg],
    the largest impulse [N s] of the grid that every run at it survived, 0.0 if none),
    phases in the grid's order."""
    phase = "push.phase" if any("push.phase" in r for r in rows) else "push.time"
    out = {}
    for p in _in_order(rows, phase):
        mine = [r for r in rows if _label(r.get(phase)) == p and r["survived"] is not None]
        directions = sorted({float(r["push.direction"]) for r in mine})
        best = []
        for d in directions:
            cells = {}
            for r in mine:
                if float(r["push.direction"]) == d:
                    cells.setdefault(float(r["push.impulse"]), []).append(bool(r["survived"]))
            best.append(max((j for j, s in cells.items() if all(s)), default=0.0))
        out[p] = (directions, best)
    return out


def largest_survived_polar(rows: list[dict]) -> Figure:
    """The largest impulse every run survived by direction, a curve per phase (as the
    push exam's ``sweep_plots.push_exam_polar`` draws its bisection)."""
    curves = {}
    for p, (directions, best) in largest_survived(rows).items():
        if directions:
            curves[f"{p} (min {min(best):g} N s)" if p is not None else None] = (directions, best)
    return polar_survival(curves)


def fragility_figures(rows: list[dict], factors: list[str]) -> dict:
    """file stem -> Figure of a fragility run's rows (``factors``: the spec's axes):
    a push spec (push.impulse a factor) gives the survival curve against the impulse,
    a curve per phase (pooled over the directions), and with push.direction the polar
    of the largest impulse survived; one factor gives its survival curve; two give
    their heatmap and the curve of the first, a curve per value of the second."""

    def stem(*names):
        return "_".join(n.replace(".", "-") for n in names)

    if "push.impulse" in factors:
        group = "push.phase" if "push.phase" in factors else None
        if group is None and "push.time" in factors:
            group = "push.time"
        figures = {stem("survival", "push.impulse"): survival_curve(rows, "push.impulse", group)}
        if "push.direction" in factors:
            figures["push_polar"] = largest_survived_polar(rows)
        if len(factors) == 2 and group is None:
            (other,) = [f for f in factors if f != "push.impulse"]
            figures[stem("heatmap", "push.impulse", other)] = survival_heatmap(
                rows, "push.impulse", other
            )
        return figures
    if len(factors) == 1:
        return {stem("survival", factors[0]): survival_curve(rows, factors[0])}
    a, b = factors[:2]
    return {
        stem("survival", a): survival_curve(rows, a, group=b),
        stem("heatmap", a, b): survival_heatmap(rows, a, b),
    }
