"""Runs side by side: a table of their summaries and overlay figures (no pydrake).

A run is a run folder (``summary.json``, ``traces.npz``); a sweep's folder (with a
``results.json`` of rows) contributes one column a row.
"""

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from atlas_drake.analysis.plots import new_figure, tracking_errors
from atlas_drake.analysis.traces import Trace, TraceError

#: The table's rows: (label, how to read it from a summary, format).
TABLE_ROWS = (
    ("steps", lambda s: f"{s['steps_completed']}/{s['steps_requested']}", "{}"),
    ("fell", lambda s: "yes" if s.get("fell") else "no", "{}"),
    ("distance [m] (feet midpoint)", lambda s: s.get("distance_m"), "{:.3f}"),
    ("speed [cm/s]", lambda s: _speed(s), "{:.2f}"),
    ("least support margin [mm]", lambda s: _scaled(s.get("min_support_margin_m"), 1e3), "{:.1f}"),
    ("max tracking error [deg]", lambda s: s.get("max_joint_tracking_error_deg"), "{:.2f}"),
    ("rms tracking error [deg]", lambda s: s.get("rms_joint_tracking_error_deg"), "{:.3f}"),
    ("vetoed actions", lambda s: s.get("vetoed_actions"), "{}"),
    ("controller tick median [us]", lambda s: s.get("controller_tick_us_median"), "{:.0f}"),
    ("sim time [s]", lambda s: s.get("sim_time_s"), "{:.1f}"),
    ("wall time [s]", lambda s: s.get("wall_time_s"), "{:.1f}"),
    ("real-time factor", lambda s: s.get("realtime_factor"), "{:.2f}"),
    ("controller", lambda s: s.get("controller"), "{}"),
    ("seed", lambda s: s.get("seed"), "{}"),
    ("end", lambda s: s.get("end_reason"), "{}"),
)


class CompareError(ValueError):
    """A folder that holds no run or sweep; the message is one line."""


@dataclass
class Run:
    """One column of the comparison: a name, its summary and (for a run) its trace."""

    name: str
    summary: dict
    trace: Trace | None = None
    notes: list = field(default_factory=list)


def _speed(s: dict):
    d, t = s.get("distance_m"), s.get("sim_time_s")
    return None if d is None or not t else 100.0 * d / t


def _scaled(v, k):
    return None if v is None else v * k


def load_runs(folders) -> list[Run]:
    """The runs of run folders and sweep folders, in order; CompareError for a folder
    that is neither."""
    runs = []
    for folder in map(Path, folders):
        summary_path, results_path = folder / "summary.json", folder / "results.json"
        if summary_path.is_file():
            try:
                summary = json.loads(summary_path.read_text())
            except (OSError, json.JSONDecodeError) as e:
                raise CompareError(f"{summary_path}: not readable ({e})") from None
            trace, notes = None, []
            try:
                trace = Trace.load(folder / "traces.npz")
            except TraceError as e:
                notes.append(str(e))
            runs.append(Run(folder.name or str(folder), summary, trace, notes))
        elif results_path.is_file():
            try:
                rows = json.loads(results_path.read_text())
            except (OSError, json.JSONDecodeError) as e:
                raise CompareError(f"{results_path}: not readable ({e})") from None
            rows = rows.get("rows", []) if isinstance(rows, dict) else rows
            for i, row in enumerate(rows):
                runs.append(Run(f"{folder.name}[{row.get('case', i)}]", row))
        else:
            raise CompareError(f"{folder}: no summary.json (a run) or results.json (a sweep)")
    return runs


def table(runs: list[Run]) -> str:
    """The summaries side by side, as aligned plain text."""
    cells = [["", *[r.name for r in runs]]]
    for label, read, fmt in TABLE_ROWS:
        row = [label]
        for r in runs:
            try:
                value = read(r.summary)
            except (KeyError, TypeError, ZeroDivisionError):
                value = None
            row.append("-" if value is None else fmt.format(value))
        cells.append(row)
    widths = [max(len(row[i]) for row in cells) for i in range(len(cells[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)) for row in cells]
    return "\n".join(line.rstrip() for line in lines)


def _finish(ax, xlabel: str, ylabel: str, title: str) -> None:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(fontsize="small")


def overlay_figures(runs: list[Run]) -> dict:
    """file stem -> Figure: CoM paths (top view), support margin and tracking error over
    time, one line a run that has a trace."""
    traced = [r for r in runs if r.trace is not None]
    figures = {}
    fig = new_figure(figsize=(9, 5), layout="constrained")
    ax = fig.add_subplot()
    for r in traced:
        _, x = r.trace.column("safety_status", "com_x")
        _, y = r.trace.column("safety_status", "com_y")
        ax.plot(x, y, lw=1.2, label=r.name)
    ax.set_aspect("equal", adjustable="datalim")
    _finish(ax, "x [m]", "y [m]", "Measured CoM ground projection")
    figures["com_paths"] = fig

    fig = new_figure(figsize=(11, 4.5), layout="constrained")
    ax = fig.add_subplot()
    for r in traced:
        t, margin = r.trace.column("safety_status", "margin")
        ax.plot(t, 100.0 * margin, lw=1.0, label=r.name)
    ax.axhline(0.0, color="k", lw=0.8)
    _finish(
        ax,
        "time [s]",
        "support margin [cm]",
        "Signed distance of the CoM to the support polygon's edge",
    )
    figures["support_margins"] = fig

    fig = new_figure(figsize=(11, 4.5), layout="constrained")
    ax = fig.add_subplot()
    for r in traced:
        t, _, err = tracking_errors(r.trace)
        ax.plot(t, np.degrees(np.abs(err)).max(axis=1), lw=1.0, label=r.name)
    ax.set_yscale("log")
    _finish(ax, "time [s]", "max |q_d - q| over the joints [deg]", "Joint tracking error")
    figures["tracking"] = fig
    return figures
