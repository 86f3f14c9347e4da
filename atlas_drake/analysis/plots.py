"""Figures of a walk from its Trace (``traces.npz``); ``save_all`` writes them as PNGs.

    atlas-drake plots runs/<run> [--out DIR]

One function per figure, each taking a Trace and returning a matplotlib Figure (drawn
with the Agg canvas, no pyplot state):

- ``plot_footprints`` (footprints.png): top view of every footprint, each phase's
  support polygon, the measured and the commanded CoM path.
- ``plot_footsteps`` (footsteps.png): the planned footholds against the soles reached,
  each with its heading; the goal against the final feet midpoint.
- ``plot_shift_paths`` (com_shift_paths.png): the thesis' Fig. 34: the CoM path of the
  first and of the last SHIFT on the feet, with the straight path to the goal.
- ``plot_margin`` (support_margin.png): the support margin over time, phases shaded.
- ``plot_tracking`` (tracking_errors.png): joint tracking error by joint group.
- ``plot_torques`` (torques.png): peak |torque| / effort limit per joint and the leg
  torques over time.
- ``plot_returns`` (agent_returns.png): each agent's return and length per episode.

What the plots read. Signals: ``state`` (columns ``<joint>_q``), ``actuation``,
``targets`` (``<joint>_q_d``), ``planner_status`` (PLANNER_STATUS_NAMES),
``safety_status`` (SAFETY_STATUS_NAMES), ``support_mode``. ``trace.meta`` keys:

- ``joint_names`` (actuator order; default: the ``actuation`` column names),
  ``effort_limits`` [N m] (torques.png needs it);
- ``sole``: SoleGeometry fields (default: ``robot.SOLE``);
- ``sole_poses``: ``[{"t", "left": [x, y, yaw], "right": [x, y, yaw]}]``, the sole
  frames (origin So, the rectangle's centre [m]; yaw [rad]) on the ground at every
  phase change (footprints.png and com_shift_paths.png need it; poses within
  FOOTPRINT_TOLERANCE of the previous one are one footprint);
- ``phases``: ``[{"t", "phase" (GaitPhase name), "goal_kind", "goal_xy"}]`` at every
  phase change (com_shift_paths.png needs it: SHIFT records and their goal_xy). The
  phase spans (support polygons, shading) come from planner_status ``phase``, else
  from these records; the stance foot of a SWING from the ``support_mode`` signal;
- ``steps``: ``[{"index", "swing", "stance", "touchdown_time", "step_length_m",
  "landing_xy", "landing_yaw", "planned", ...}]`` (optional: the step count in titles;
  footsteps.png needs it);
- ``footsteps``: ``{"start": [[side, x, y, yaw]] * 2, "steps": [[side, x, y, yaw]],
  "goal": [x, y, yaw] or None, "strategy"}``, the footstep plan (footsteps.png needs it);
- ``episodes``: ``[{"agent", "start_time", "end_time", "steps", "episode_return",
  "reached_goal"}]`` (agent_returns.png needs it);
- ``penalty_band_width`` [m] (optional, default ``SafetyConfig.penalty_band_width``).

A plot whose data is missing raises ``MissingTraceData``; ``save_all`` skips that
figure with a warning and writes the others.
"""

import warnings
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon

from atlas_drake.analysis.traces import Trace, feet_midpoint_distance
from atlas_drake.planning.plan import AGENT_NAMES, GaitPhase
from atlas_drake.robot.contact import (
    SIDE_PREFIX,
    SIDES,
    SOLE,
    STANCE_SIDES,
    SoleGeometry,
    SupportMode,
)
from atlas_drake.robot.joints import gain_group_indices
from atlas_drake.safety.config import SafetyConfig
from atlas_drake.safety.polygon import convex_hull

DEFAULT_PENALTY_BAND = SafetyConfig.penalty_band_width  # [m]

PHASE_COLORS = {
    GaitPhase.SETTLE: "#bbbbbb",
    GaitPhase.SHIFT: "#4c72b0",
    GaitPhase.CONVERGE: "#8fb3e0",
    GaitPhase.SWING: "#dd8452",
    GaitPhase.REANCHOR: "#55a868",
    GaitPhase.FINAL_SHIFT: "#8172b2",
    GaitPhase.STAND: "#e5e5e5",
    GaitPhase.STOPPED: "#c44e52",
}
SIDE_COLORS = {"left": "#2a7ab9", "right": "#d1495b"}
#: Support polygon fill by support mode.
SUPPORT_COLORS = {
    SupportMode.DOUBLE: "#8172b2",
    SupportMode.LEFT: SIDE_COLORS["left"],
    SupportMode.RIGHT: SIDE_COLORS["right"],
}
SUPPORT_LABELS = {
    SupportMode.DOUBLE: "double support polygon",
    SupportMode.LEFT: "single support (left)",
    SupportMode.RIGHT: "single support (right)",
}
GROUP_COLORS = ("tab:blue", "tab:green", "tab:orange", "tab:purple")  # GAIN_GROUP_MEMBERS order
AGENT_COLORS = dict(zip(AGENT_NAMES, ("#4c72b0", "#55a868", "#c44e52"), strict=True))
#: Phases in which the stance foot alone supports the robot.
SINGLE_SUPPORT_PHASES = (GaitPhase.SWING,)
#: Sole poses closer than this (x, y [m], yaw [rad]) are drawn as one footprint.
FOOTPRINT_TOLERANCE = 0.01
LEG_JOINTS = ("hpz", "hpx", "hpy", "kny", "aky", "akx")  # hip to ankle


class MissingTraceData(LookupError):
    """A signal, column or meta key a figure needs is not in the trace."""


# ------------------------------------------------------------------ data access
def _signal(trace: Trace, name: str):
    """The named signal; MissingTraceData when absent or without samples."""
    s = trace.signals.get(name)
    if s is None or len(s.times) == 0:
        raise MissingTraceData(f"no signal {name!r}" if s is None else f"signal {name!r} is empty")
    return s


def _end_time(trace: Trace) -> float:
    """The last sample time of any signal (0 without samples)."""
    return max((float(s.times[-1]) for s in trace.signals.values() if len(s.times)), default=0.0)


def _col(trace: Trace, signal: str, name: str) -> tuple[np.ndarray, np.ndarray]:
    _signal(trace, signal)
    try:
        return trace.column(signal, name)
    except KeyError as e:
        raise MissingTraceData(str(e)) from None


def _meta(trace: Trace, key: str):
    value = trace.meta.get(key)
    if value is None or (hasattr(value, "__len__") and len(value) == 0):
        raise MissingTraceData(f"no meta {key!r}")
    return value


def _sole(trace: Trace) -> SoleGeometry:
    """meta "sole" as a SoleGeometry (unknown keys ignored), else ``robot.SOLE``."""
    sole = trace.meta.get("sole") or {}
    return SoleGeometry(
        **{k: float(v) for k, v in sole.items() if k in SoleGeometry.__dataclass_fields__}
    )


def _joint_names(trace: Trace) -> list[str]:
    names = trace.meta.get("joint_names")
    return list(names) if names else list(_signal(trace, "actuation").names)


def _phase_spans(trace: Trace) -> list[tuple[float, float, GaitPhase]]:
    """(start, end, phase) of every run of one phase, from planner_status (else meta)."""
    try:
        t, p = _col(trace, "planner_status", "phase")
    except MissingTraceData:
        phases = _meta(trace, "phases")
        ts = [float(ph["t"]) for ph in phases] + [max(_end_time(trace), float(phases[-1]["t"]))]
        return [(ts[i], ts[i + 1], GaitPhase[ph["phase"]]) for i, ph in enumerate(phases)]
    starts = np.flatnonzero(np.r_[True, p[1:] != p[:-1]])
    ends = np.r_[t[starts[1:]], t[-1]]
    return [
        (float(t[i]), float(e), GaitPhase(int(p[i]))) for i, e in zip(starts, ends, strict=True)
    ]


def _phase_spans_or_none(trace: Trace, figure: str) -> list:
    """``_phase_spans``, or [] with a warning when the trace has no phases."""
    try:
        return _phase_spans(trace)
    except MissingTraceData as e:
        warnings.warn(f"{figure}: drawn without phases ({e})", stacklevel=3)
        return []


def _poses_at(trace: Trace, t: float) -> dict:
    """side -> (x, y, yaw) of the latest sole pose sample at or before time t."""
    samples = _meta(trace, "sole_poses")
    best = samples[0]
    for s in samples:
        if s["t"] <= t + 1e-6:
            best = s
    return {side: tuple(best[side]) for side in SIDES}


def _stance_mode(trace: Trace, t0: float, t1: float) -> SupportMode:
    """The support mode in the middle of [t0, t1]: the ``support_mode`` signal, else
    planner_status ``support_mode``, else DOUBLE."""
    try:
        s = _signal(trace, "support_mode")
        t, mode = s.times, s.data[:, 0]
    except MissingTraceData:
        try:
            t, mode = _col(trace, "planner_status", "support_mode")
        except MissingTraceData:
            return SupportMode.DOUBLE
    return SupportMode(int(round(mode[min(np.searchsorted(t, 0.5 * (t0 + t1)), len(t) - 1)])))


def _xy(
    trace: Trace,
    signal: str,
    prefix: str,
    t0: float = -np.inf,
    t1: float = np.inf,
    optional: bool = False,
) -> np.ndarray:
    """(n, 2) columns ``<prefix>x``, ``<prefix>y`` of a signal for t0 <= t <= t1
    ((0, 2) when ``optional`` and the signal or columns are missing)."""
    try:
        t, x = _col(trace, signal, prefix + "x")
        _, y = _col(trace, signal, prefix + "y")
    except MissingTraceData:
        if optional:
            return np.zeros((0, 2))
        raise
    keep = (t >= t0) & (t <= t1)
    return np.column_stack([x[keep], y[keep]])


def _step_count(trace: Trace) -> int:
    """Steps walked: meta steps, else planner_status steps_completed, else 0."""
    if trace.meta.get("steps"):
        return len(trace.meta["steps"])
    try:
        return int(np.max(_col(trace, "planner_status", "steps_completed")[1]))
    except MissingTraceData:
        return 0


def _path_length(xy: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1))) if len(xy) > 1 else 0.0


# ---------------------------------------------------------------- shared drawing
def new_figure(**kwargs) -> Figure:
    """A matplotlib Figure on the Agg canvas (no pyplot state)."""
    fig = Figure(**kwargs)
    FigureCanvasAgg(fig)
    return fig


def sole_rectangle(pose, sole: SoleGeometry = SOLE) -> np.ndarray:
    """(4, 2) ground corners of a sole at pose (x, y, yaw) of its frame (So at centre)."""
    x, y, yaw = pose
    c, s = np.cos(yaw), np.sin(yaw)
    corners = sole.corners_S()[:, :2]
    return corners @ np.array([[c, s], [-s, c]]) + [x, y]


def _draw_feet(ax, poses: dict, sole: SoleGeometry, label: bool = False) -> None:
    """Outlines the soles of ``poses`` (side -> (x, y, yaw)) and marks their centres."""
    for side, pose in poses.items():
        ax.add_patch(_sole_outline(pose, sole, side, f"{side} sole" if label else None, 1.2))
        ax.plot(pose[0], pose[1], "+", color=SIDE_COLORS[side], ms=5)


def _sole_outline(pose, sole: SoleGeometry, side: str, label, lw: float, ls: str = "-"):
    """The outline of a sole at pose (x, y, yaw), in its side's colour."""
    return Polygon(
        sole_rectangle(pose, sole),
        closed=True,
        fill=False,
        lw=lw,
        ls=ls,
        ec=SIDE_COLORS[side],
        label=label,
    )


def _draw_support(ax, poses: dict, mode: SupportMode, sole: SoleGeometry, label=None):
    """Fills the support polygon of ``mode`` for the soles at ``poses``."""
    hull = convex_hull(np.vstack([sole_rectangle(poses[s], sole) for s in STANCE_SIDES[mode]]))
    ax.add_patch(
        Polygon(hull, closed=True, fc=SUPPORT_COLORS[mode], ec="none", alpha=0.12, label=label)
    )


def _shade_phases(ax, spans) -> None:
    """Shades each (start, end, phase) span in the phase's colour; a legend of phases."""
    for t0, t1, phase in spans:
        ax.axvspan(t0, t1, color=PHASE_COLORS[phase], alpha=0.25, lw=0)
    if spans:
        seen = sorted({p for _, _, p in spans})
        handles = [Patch(color=PHASE_COLORS[p], alpha=0.4, label=p.name) for p in seen]
        ax.add_artist(
            ax.legend(
                handles=handles,
                loc="upper left",
                bbox_to_anchor=(1.01, 1.0),
                fontsize="small",
                title="phase",
            )
        )


def _mark_events(ax, trace: Trace) -> None:
    """Marks the pushes (hatched spans labelled with their impulse) and the recoveries
    (swing given up, the foot put down: dotted lines) of the trace's meta."""
    pushes = trace.meta.get("disturbances") or []
    for i, d in enumerate(pushes):
        t0, dt = float(d["time"]), float(d["duration"])
        impulse = float(np.linalg.norm(d["force"])) * dt
        ax.axvspan(
            t0,
            t0 + dt,
            facecolor="none",
            edgecolor="tab:red",
            hatch="////",
            lw=0.8,
            label="push" if i == 0 else None,
        )
        ax.annotate(
            f"{impulse:.0f} N s on {d['body']}",
            (t0 + dt, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(2, -10),
            textcoords="offset points",
            color="tab:red",
            fontsize="x-small",
        )
    for i, r in enumerate(trace.meta.get("recoveries") or []):
        label = "recovery: foot put down" if i == 0 else None
        ax.axvline(float(r["t"]), color="tab:purple", ls=":", lw=1.2, label=label)


def _time_axis(ax, t: np.ndarray) -> None:
    ax.set_xlabel("time [s]")
    if len(t) > 1:
        ax.set_xlim(t[0], t[-1])


def _top_view(ax, title: str) -> None:
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (forward) [m]")
    ax.set_ylabel("y (left) [m]")
    ax.set_title(title)
    ax.grid(True, lw=0.3, alpha=0.5)


def _distinct(samples: list, side: str, tol: float = FOOTPRINT_TOLERANCE) -> list:
    """The poses one sole takes, in order: a sample within ``tol`` of the previous pose
    is the same footprint (a sole slips slightly between phase changes)."""
    out = []
    for sample in samples:
        pose = tuple(float(v) for v in sample[side])
        if not out or not _same_poses({side: pose}, {side: out[-1]}, tol):
            out.append(pose)
    return out


def _support_configurations(trace: Trace) -> list[tuple[SupportMode, dict]]:
    """The distinct (support mode, sole poses) of the phases, in order (none without
    phases; STOPPED is left out)."""
    out = []
    for t0, t1, phase in _phase_spans_or_none(trace, "footprints.png"):
        if phase == GaitPhase.STOPPED:
            continue
        mode = _stance_mode(trace, t0, t1) if phase in SINGLE_SUPPORT_PHASES else SupportMode.DOUBLE
        poses = _poses_at(trace, t0)
        if not any(m == mode and _same_poses(p, poses) for m, p in out):
            out.append((mode, poses))
    return out


def _same_poses(a: dict, b: dict, tol: float = FOOTPRINT_TOLERANCE) -> bool:
    """True when every sole of a is within tol (m, rad) of its pose in b."""
    return all(np.max(np.abs(np.subtract(a[s], b[s]))) <= tol for s in a)


# ----------------------------------------------------------------------- figures
def plot_footprints(trace: Trace) -> Figure:
    """Top view: footprints, support polygons, measured and commanded CoM paths."""
    sole = _sole(trace)
    samples = _meta(trace, "sole_poses")
    com = _xy(trace, "safety_status", "com_")
    fig = new_figure(figsize=(12, 5.5), layout="constrained")
    ax = fig.add_subplot()

    labelled = set()
    for mode, poses in _support_configurations(trace):
        _draw_support(
            ax, poses, mode, sole, label=None if mode in labelled else SUPPORT_LABELS[mode]
        )
        labelled.add(mode)
    for side in SIDES:
        for i, pose in enumerate(_distinct(samples, side)):
            _draw_feet(ax, {side: pose}, sole, label=i == 0)
            ax.annotate(
                f"{side[0].upper()}{i}",
                pose[:2],
                xytext=(-4, 4),
                textcoords="offset points",
                ha="right",
                fontsize="x-small",
                color=SIDE_COLORS[side],
            )
    commanded = _xy(trace, "planner_status", "commanded_com_", optional=True)
    if len(commanded):
        ax.plot(*commanded.T, color="0.4", lw=0.8, alpha=0.5, label="commanded CoM")
    ax.plot(*com.T, color="k", lw=1.3, label="measured CoM")
    ax.plot(*com[0], "o", color="tab:green", ms=6, label="start")
    ax.plot(*com[-1], "s", color="tab:red", ms=6, label="end")

    distance = feet_midpoint_distance(samples)
    steps_n = _step_count(trace)
    _top_view(
        ax, f"Footprints and CoM path: {steps_n} steps, {distance:.3f} m forward (feet midpoint)"
    )
    ax.autoscale_view()
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    return fig


def _shift_windows(trace: Trace) -> list[dict]:
    """The SHIFT phases of meta phases (with a goal): start, end, end of CONVERGE, goal."""
    phases = _meta(trace, "phases")
    starts = [float(ph["t"]) for ph in phases] + [_end_time(trace)] * 2
    out = []
    for i, ph in enumerate(phases):
        if ph["phase"] != GaitPhase.SHIFT.name or ph.get("goal_xy") is None:
            continue
        # The measured CoM finishes the move in CONVERGE: include it.
        converge = i + 1 < len(phases) and phases[i + 1]["phase"] == GaitPhase.CONVERGE.name
        out.append(
            {
                "index": len(out),
                "start": starts[i],
                "end": starts[i + 1],
                "converged": starts[i + 2] if converge else starts[i + 1],
                "goal": np.asarray(ph["goal_xy"], dtype=float),
            }
        )
    if not out:
        raise MissingTraceData("no SHIFT phase in meta 'phases'")
    return out


def path_straightness(path: np.ndarray) -> float:
    """Length of ``path`` over the straight distance between its ends (>= 1; 1 for a
    straight path): how much longer than the straight line the path went."""
    return _path_length(path) / max(float(np.linalg.norm(path[-1] - path[0])), 1e-9)


def plot_shift_paths(trace: Trace) -> Figure:
    """Fig. 34: CoM path of the first and the last SHIFT on the feet vs the straight path.

    The commanded CoM is the agent's path (one compass move per action); the measured
    CoM lags it and is drawn until CONVERGE ends. Each path's ratio is its length over
    the straight line between its own ends (``path_straightness``: 1 for a straight
    path, larger for a detour), the measure of the thesis' Fig. 34.
    """
    sole = _sole(trace)
    windows = _shift_windows(trace)
    chosen = [windows[0]] if len(windows) == 1 else [windows[0], windows[-1]]
    fig = new_figure(figsize=(6 * len(chosen) + 1.5, 5.8), layout="constrained")
    axes = fig.subplots(1, len(chosen), squeeze=False)[0]
    for ax, w in zip(axes, chosen, strict=True):
        poses, goal = _poses_at(trace, w["start"]), w["goal"]
        _draw_support(ax, poses, SupportMode.DOUBLE, sole, label="support polygon")
        _draw_feet(ax, poses, sole, label=True)
        measured = _xy(trace, "safety_status", "com_", w["start"], w["converged"])
        shift = _xy(trace, "safety_status", "com_", w["start"], w["end"])
        commanded = _xy(
            trace, "planner_status", "commanded_com_", w["start"], w["end"], optional=True
        )
        ratios = []
        if len(measured):
            start = measured[0]
            ax.plot(
                *np.column_stack([start, goal]),
                "--",
                color="tab:green",
                lw=1.5,
                label="straight path to the goal",
            )
            ax.plot(*measured.T, color="k", lw=1.3, label="measured CoM (shift + converge)")
            ax.plot(*shift[-1], "x", color="k", ms=7, mew=1.5, label="measured at shift end")
            ax.plot(*start, "o", color="tab:green", ms=6, label="shift start")
            ratios.append(f"measured {path_straightness(measured):.2f}")
        if len(commanded):
            ax.plot(*commanded.T, color="tab:orange", lw=1.2, label="commanded CoM (agent)")
            ratios.append(f"commanded {path_straightness(commanded):.2f}")
        ax.plot(*goal, "*", color="tab:red", ms=12, label="goal")
        straight = np.linalg.norm(goal - measured[0]) * 100 if len(measured) else np.nan
        which = "first" if w["index"] == 0 else "last"
        _top_view(
            ax,
            f"{which} shift ({w['index'] + 1} of {len(windows)}), "
            f"t = {w['start']:.2f}-{w['end']:.2f} s, straight {straight:.1f} cm\n"
            f"path length / straight line between its ends: {', '.join(ratios) or 'n/a'}",
        )
        ax.autoscale_view()
    axes[-1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    fig.suptitle("CoM path during double-support shifts vs the straight optimal path (Fig. 34)")
    return fig


def plot_margin(trace: Trace) -> Figure:
    """Support margin of the measured CoM over time, phases shaded, penalty band."""
    t, margin = _col(trace, "safety_status", "margin")
    band = float(trace.meta.get("penalty_band_width", DEFAULT_PENALTY_BAND))
    fig = new_figure(figsize=(12, 4.5), layout="constrained")
    ax = fig.add_subplot()
    _shade_phases(ax, _phase_spans_or_none(trace, "support_margin.png"))
    ax.plot(t, margin * 100, color="k", lw=1.0, label="margin (measured CoM)")
    columns = _signal(trace, "safety_status").names
    if "predicted_margin" in columns:
        _, predicted = _col(trace, "safety_status", "predicted_margin")
        ax.plot(
            t,
            predicted * 100,
            color="tab:brown",
            lw=0.7,
            alpha=0.7,
            label="predicted margin (proposed targets)",
        )
    if "vetoed" in columns:
        vetoed = _col(trace, "safety_status", "vetoed")[1] > 0.5
        if vetoed.any():
            ax.plot(t[vetoed], margin[vetoed] * 100, "v", color="tab:red", ms=4, label="veto")
    ax.axhline(
        band * 100, color="tab:orange", ls="--", lw=1.0, label=f"penalty band ({band * 100:.1f} cm)"
    )
    ax.axhline(0.0, color="tab:red", lw=1.0, label="polygon edge")
    ax.set_ylabel("signed distance to the support polygon's edge [cm]")
    ax.set_title("Support margin (positive inside)")
    _mark_events(ax, trace)
    _time_axis(ax, t)
    ax.legend(loc="lower left", bbox_to_anchor=(1.01, 0.0), fontsize="small")
    return fig


def _interp_columns(t_new: np.ndarray, t: np.ndarray, data: np.ndarray) -> np.ndarray:
    if len(t) == len(t_new) and np.array_equal(t, t_new):
        return data
    return np.column_stack([np.interp(t_new, t, data[:, j]) for j in range(data.shape[1])])


def tracking_errors(trace: Trace) -> tuple[np.ndarray, list[str], np.ndarray]:
    """(times, joint names, q_d - q [rad] (N, n joints)) on the ``targets`` times."""
    targets, state = _signal(trace, "targets"), _signal(trace, "state")
    names = _joint_names(trace)
    t_idx = {n: i for i, n in enumerate(targets.names)}
    s_idx = {n: i for i, n in enumerate(state.names)}
    missing = [j for j in names if f"{j}_q_d" not in t_idx or f"{j}_q" not in s_idx]
    if missing:
        raise MissingTraceData(f"no target or state column for joints {missing[:3]}...")
    q_d = targets.data[:, [t_idx[f"{j}_q_d"] for j in names]]
    q = _interp_columns(targets.times, state.times, state.data[:, [s_idx[f"{j}_q"] for j in names]])
    return targets.times, names, q_d - q


def plot_tracking(trace: Trace) -> Figure:
    """Joint tracking error |q_d - q| [deg] over time: max over all joints and by group."""
    t, names, err = tracking_errors(trace)
    err = np.degrees(np.abs(err))
    fig = new_figure(figsize=(12, 4.5), layout="constrained")
    ax = fig.add_subplot()
    _shade_phases(ax, _phase_spans_or_none(trace, "tracking_errors.png"))
    worst = np.argmax(err.max(axis=0))
    styles = ("-", "--", "-.", ":", (0, (5, 1)))
    for (group, idx), color, style in zip(
        gain_group_indices(names).items(), GROUP_COLORS, styles * 3, strict=False
    ):
        ax.plot(
            t,
            err[:, idx].max(axis=1),
            color=color,
            lw=1.1,
            ls=style,
            label=f"{group} (peak {err[:, idx].max():.2f} deg)",
        )
    ax.set_ylabel("|q_d - q| [deg]")
    ax.set_title(
        "Joint tracking error (target minus measured position), max over each group; "
        f"peak {err.max():.2f} deg at {names[worst]}"
    )
    ax.set_yscale("log")
    ax.set_ylim(bottom=max(1e-3, float(np.min(err.max(axis=1), initial=1.0)) * 0.5))
    _mark_events(ax, trace)
    _time_axis(ax, t)
    ax.legend(loc="lower left", bbox_to_anchor=(1.01, 0.0), fontsize="small")
    return fig


def plot_torques(trace: Trace) -> Figure:
    """Peak |torque| / effort limit per joint (bars), leg torques / limit over time."""
    act = _signal(trace, "actuation")
    names = _joint_names(trace)
    limits = np.asarray(_meta(trace, "effort_limits"), dtype=float)
    if len(limits) != len(names) or act.data.shape[1] != len(names):
        raise MissingTraceData("effort_limits, joint_names and actuation differ in size")
    ratio = act.data / np.where(limits > 0, limits, np.inf)  # no limit: drawn as 0
    peak = np.abs(ratio).max(axis=0)
    fig = new_figure(figsize=(14, 8), layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=[1.0, 1.3])
    ax = top.subplots()
    colors = ["0.5"] * len(names)
    handles = []
    for (group, idx), color in zip(gain_group_indices(names).items(), GROUP_COLORS, strict=False):
        for i in idx:
            colors[i] = color
        handles.append(Patch(color=color, label=group))
    bars = ax.bar(range(len(names)), peak * 100, color=colors)
    ax.bar_label(bars, fmt="%.0f", fontsize="x-small", padding=1)
    handles.append(ax.axhline(100.0, color="tab:red", lw=1.0, label="effort limit"))
    ax.set_xticks(range(len(names)), names, rotation=60, ha="right", fontsize="small")
    ax.set_xlim(-0.6, len(names) - 0.4)
    ax.set_ylabel("peak |torque| / limit [%]")
    ax.set_title("Peak joint torque over the run as a share of the effort limit (actuator order)")
    ax.legend(handles=handles, fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))

    legs = bottom.subplots(2, len(LEG_JOINTS), sharex=True, sharey=True)
    for row, side in zip(legs, SIDES, strict=True):
        for ax, j in zip(row, LEG_JOINTS, strict=True):
            name = f"{SIDE_PREFIX[side]}_leg_{j}"
            if name in names:
                i = names.index(name)
                ax.plot(act.times, ratio[:, i], color=colors[i], lw=0.8)
                ax.set_title(f"{name} (limit {limits[i]:.0f} N m)", fontsize="small")
            for level in (-1.0, 1.0):
                ax.axhline(level, color="tab:red", lw=0.8, ls="--")
            ax.grid(True, lw=0.3, alpha=0.5)
        row[0].set_ylabel("torque / limit [-]")
    for ax in legs[-1]:
        ax.set_xlabel("time [s]")
    legs[0][0].set_ylim(-max(1.1, 1.05 * peak.max()), max(1.1, 1.05 * peak.max()))
    bottom.suptitle(
        "Leg joint torques normalised by their effort limits (dashed: +-limit)", fontsize="medium"
    )
    return fig


def plot_returns(trace: Trace) -> Figure:
    """One panel per agent: the actions of each episode (bars), whether it reached its
    goal (green) or not (red), the punished actions in it (vetoes and penalty-band
    entries, from the ``planner_status`` penalty count; black tops), and the return."""
    episodes = _meta(trace, "episodes")
    agents = list(AGENT_NAMES) + sorted({e["agent"] for e in episodes} - set(AGENT_NAMES))
    agents = [a for a in agents if any(e["agent"] == a for e in episodes)]
    try:
        t_pen, penalties = _col(trace, "planner_status", "penalties")
    except MissingTraceData:
        t_pen, penalties = None, None
    fig = new_figure(figsize=(4.2 * max(len(agents), 1) + 1.0, 5.5), layout="constrained")
    axes = fig.subplots(1, max(len(agents), 1), squeeze=False)[0]
    for ax, agent in zip(axes, agents, strict=False):
        mine = [e for e in episodes if e["agent"] == agent]
        k = np.arange(1, len(mine) + 1)
        actions = np.array([float(e.get("steps", 0)) for e in mine])
        reached = np.array([bool(e.get("reached_goal")) for e in mine])
        punished = np.zeros(len(mine))
        if t_pen is not None:
            before = np.interp([e["start_time"] for e in mine], t_pen, penalties)
            after = np.interp([e["end_time"] for e in mine], t_pen, penalties)
            punished = np.maximum(after - before, 0.0)
        colors = np.where(reached, "tab:green", "tab:red")
        ax.bar(k, actions, color=colors, alpha=0.7, width=0.8)
        ax.bar(k, np.minimum(punished, actions), color="k", width=0.8, label="punished")
        ax.set_xlabel("episode [-]")
        ax.set_ylabel("actions in the episode [-]")
        ax.xaxis.get_major_locator().set_params(integer=True)
        ax.grid(True, axis="y", lw=0.3, alpha=0.5)
        ret = ax.twinx()
        returns = np.array([float(e.get("episode_return", np.nan)) for e in mine])
        ret.plot(k, returns, "o-", color="0.2", ms=4, lw=0.8)
        ret.set_ylabel("episode return [-] (+20 goal, -10 per punishment)")
        # The whole reward scale, so a return of 19.99 reads as "reached, no punishment".
        ret.set_ylim(min(-1.0, float(np.nanmin(returns, initial=0.0)) - 1.0), 21.0)
        ret.ticklabel_format(axis="y", useOffset=False, style="plain")
        ax.set_title(
            f"{agent}: {len(mine)} episodes, {int(reached.sum())} reached the goal, "
            f"{int(punished.sum())} punished",
            fontsize="medium",
        )
    handles = [
        Patch(color="tab:green", alpha=0.7, label="reached its goal"),
        Patch(color="tab:red", alpha=0.7, label="did not"),
        Patch(color="k", label="punished actions"),
        Line2D([], [], color="0.2", marker="o", ms=4, lw=0.8, label="return (right axis)"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncols=4, fontsize="small")
    fig.suptitle(f"The agents' episodes during the walk ({len(episodes)} in all)")
    return fig


def _quaternion_angle_deg(qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
    """Angle [deg] of the rotation between unit quaternions (rows, w x y z)."""
    qa = qa / np.linalg.norm(qa, axis=1, keepdims=True)
    qb = qb / np.linalg.norm(qb, axis=1, keepdims=True)
    dot = np.clip(np.abs(np.sum(qa * qb, axis=1)), 0.0, 1.0)
    return np.degrees(2.0 * np.arccos(dot))


def estimate_errors(trace: Trace) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(times, pelvis position error (N, 3) [m], orientation error (N,) [deg]) of the
    ``estimated_state`` against the true ``state``."""
    _signal(trace, "estimated_state")
    t, (x, xe) = trace.aligned("state", "estimated_state")
    names = list(trace.signals["state"].names)
    i = names.index("pelvis_x")
    q = names.index("pelvis_qw")
    return (
        t,
        xe[:, i : i + 3] - x[:, i : i + 3],
        _quaternion_angle_deg(x[:, q : q + 4], xe[:, q : q + 4]),
    )


def plot_estimate(trace: Trace) -> Figure:
    """The state estimator against the truth: pelvis position error per axis and its
    orientation error over time (needs ``estimated_state``: noisy sensors)."""
    t, dp, angle = estimate_errors(trace)
    fig = new_figure(figsize=(11, 6), layout="constrained")
    ax_p, ax_r = fig.subplots(2, 1, sharex=True)
    spans = _phase_spans_or_none(trace, "state_estimate.png")
    for ax in (ax_p, ax_r):
        _shade_phases(ax, spans)
    for k, axis in enumerate("xyz"):
        ax_p.plot(t, 100.0 * dp[:, k], lw=1.0, label=f"{axis} (final {100 * dp[-1, k]:+.2f} cm)")
    ax_p.set_ylabel("estimate - truth [cm]")
    ax_p.set_title(
        f"Pelvis position: largest error {100 * np.linalg.norm(dp, axis=1).max():.2f} cm"
    )
    ax_p.legend(loc="upper left", fontsize="small")
    ax_r.plot(t, angle, color="k", lw=1.0)
    ax_r.set_ylabel("orientation error [deg]")
    ax_r.set_title(f"Pelvis orientation: largest error {angle.max():.3f} deg")
    _time_axis(ax_r, t)
    return fig


#: File name -> figure function, in the order ``save_all`` writes them.
def plot_footsteps(trace: Trace) -> Figure:
    """Top view: the planned footholds (dashed) against the soles reached at each
    touch-down (solid), each with its heading, and the goal against the final feet
    midpoint (the last sole poses)."""
    sole = _sole(trace)
    plan = _meta(trace, "footsteps")
    steps = _meta(trace, "steps")
    if not plan or not plan.get("steps"):
        raise MissingTraceData("trace.meta has no footstep plan")
    fig = new_figure(figsize=(8.0, 6.5))
    ax = fig.add_subplot(1, 1, 1)
    arrow = 0.6 * sole.length
    start = {side: (x, y, yaw) for side, x, y, yaw in plan["start"]}
    for i, (side, x, y, yaw) in enumerate(plan["steps"]):
        label = f"planned {side}" if i < 2 else None
        _draw_sole(ax, (x, y, yaw), sole, side, arrow, "--", label)
        ax.annotate(str(i + 1), (x, y), fontsize=7, color=SIDE_COLORS[side], ha="center")
    for side, pose in start.items():
        _draw_sole(ax, pose, sole, side, arrow, ":", f"start {side}")
    for i, s in enumerate(steps):
        pose = (s["landing_xy"][0], s["landing_xy"][1], s["landing_yaw"])
        _draw_sole(
            ax, pose, sole, s["swing"], arrow, "-", f"reached {s['swing']}" if i < 2 else None
        )
    title = f"footsteps: {len(steps)}/{len(plan['steps'])} steps ({plan.get('strategy', '')})"
    poses = trace.meta.get("sole_poses")
    if plan.get("goal") is not None:
        gx, gy, gyaw = plan["goal"]
        ax.plot(gx, gy, "*", color="k", ms=12, label="goal")
        ax.arrow(gx, gy, arrow * np.cos(gyaw), arrow * np.sin(gyaw), color="k", width=0.003)
        if poses:
            left, right = poses[-1]["left"], poses[-1]["right"]
            x, y = 0.5 * (left[0] + right[0]), 0.5 * (left[1] + right[1])
            yaw = np.arctan2(np.sin(left[2]) + np.sin(right[2]), np.cos(left[2]) + np.cos(right[2]))
            ax.plot(x, y, "o", color="k", mfc="none", ms=9, label="final feet midpoint")
            err = np.hypot(x - gx, y - gy)
            dyaw = np.degrees(np.remainder(yaw - gyaw + np.pi, 2 * np.pi) - np.pi)
            title += f"\nfinal pose error {err * 1000:.1f} mm, {abs(dyaw):.1f} deg"
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    _top_view(ax, title)
    fig.tight_layout()
    return fig


def _draw_sole(ax, pose, sole, side, arrow, style, label):
    """One sole's outline (line style ``style``) and an arrow along its heading."""
    ax.add_patch(_sole_outline(pose, sole, side, label, 1.0, style))
    x, y, yaw = pose
    ax.plot(
        [x, x + arrow * np.cos(yaw)],
        [y, y + arrow * np.sin(yaw)],
        ls=style,
        color=SIDE_COLORS[side],
        lw=0.8,
    )


FIGURES = {
    "footprints.png": plot_footprints,
    "footsteps.png": plot_footsteps,
    "com_shift_paths.png": plot_shift_paths,
    "support_margin.png": plot_margin,
    "tracking_errors.png": plot_tracking,
    "torques.png": plot_torques,
    "agent_returns.png": plot_returns,
    "state_estimate.png": plot_estimate,
}


def save_all(trace: Trace, folder: str | Path, dpi: int = 110, fmt: str = "png") -> list[Path]:
    """Writes every figure of FIGURES into folder (created) as ``fmt`` (png, pdf or
    svg) at ``dpi``; returns the files written.

    A figure whose data the trace lacks (MissingTraceData) or holds malformed (a meta
    record without a field, ...) is skipped with a warning.
    """
    if fmt not in ("png", "pdf", "svg"):
        raise ValueError(f"figure format must be png, pdf or svg, got {fmt!r}")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for file_name, plot in FIGURES.items():
        try:
            fig = plot(trace)
        except MissingTraceData as e:
            if not (plot is plot_estimate and "estimated_state" not in trace.signals):
                warnings.warn(f"{file_name} skipped: {e}", stacklevel=2)  # (perfect sensing)
            continue
        except (KeyError, IndexError, TypeError, ValueError) as e:
            warnings.warn(
                f"{file_name} skipped: malformed trace data ({type(e).__name__}: {e})", stacklevel=2
            )
            continue
        path = folder / Path(file_name).with_suffix(f".{fmt}")
        fig.savefig(path, dpi=dpi)
        written.append(path)
    return written
