"""Where a walk's time goes: the planner's phase log split into the gait's parts, per step.

Drake-free: it reads the ``phases`` and ``steps`` records a run's trace keeps
(``Trace.meta``). The parts of a step (``STEP_PARTS``):

- ``shift``: the double-support CoM shift onto the next stance sole (SHIFT);
- ``settle``: waiting for the measured CoM to reach the goal region (CONVERGE);
- ``swing``: the swing sole's path, lift-forward-lower (SWING, up to the path's duration);
- ``touchdown``: the probe down after the path until contact force confirms touch-down
  (the rest of SWING);
- ``reanchor``: moving to the re-anchored posture after touch-down (REANCHOR).

The walk's ``speed`` is its distance over the simulated time from the end of the first
settle (the first SHIFT) to its end.
"""

from collections.abc import Sequence

STEP_PARTS = ("shift", "settle", "swing", "touchdown", "reanchor")


def phase_spans(phases: Sequence[dict], end_time: float) -> list[tuple[str, float, float]]:
    """(phase name, start, end) [s] of each record of the phase log, the last one ending
    at ``end_time``."""
    spans = []
    for i, record in enumerate(phases):
        end = phases[i + 1]["t"] if i + 1 < len(phases) else end_time
        spans.append((record["phase"], float(record["t"]), float(end)))
    return spans


def first_phase_middle(phases: Sequence[dict], phase: str) -> float | None:
    """The middle [s] of the first complete span of ``phase`` (a GaitPhase name) in the
    phase log, or None when the log has none (a span still open at the log's end does
    not count: its end is unknown). Where the push exam and the fragility curves push
    "mid shift" or "mid single support"."""
    for i, record in enumerate(phases[:-1]):
        if record["phase"] == phase:
            return 0.5 * (float(record["t"]) + float(phases[i + 1]["t"]))
    return None


def step_time_split(
    phases: Sequence[dict], end_time: float, swing_duration: float
) -> dict[str, float]:
    """Total simulated time [s] in each of ``STEP_PARTS`` (plus ``start_settle``,
    ``final_shift`` and ``final_settle``, outside the steps) over a walk whose phase log
    is ``phases``; ``swing_duration``: the swing path's duration [s]."""
    out = dict.fromkeys(("start_settle", *STEP_PARTS, "final_shift", "final_settle"), 0.0)
    final = False
    for name, start, end in phase_spans(phases, end_time):
        length = end - start
        if name == "SETTLE":
            out["start_settle"] += length
        elif name == "SHIFT":
            out["shift"] += length
        elif name == "CONVERGE":
            out["final_settle" if final else "settle"] += length
        elif name == "SWING":
            out["swing"] += min(length, swing_duration)
            out["touchdown"] += max(length - swing_duration, 0.0)
        elif name == "REANCHOR":
            out["reanchor"] += length
        elif name == "FINAL_SHIFT":
            final = True
            out["final_shift"] += length
    return out


def walk_timing(
    phases: Sequence[dict],
    steps: Sequence[dict],
    distance: float,
    end_time: float,
    swing_duration: float,
) -> dict:
    """The gait's figures of one walk: ``steps``, ``mean_step_length_m``,
    ``speed_m_s`` (distance over the time after the first settle), ``time_per_step_s``
    (the mean time from one touch-down to the next, the first step from the first
    shift) and ``time_per_step_by_part_s`` (``STEP_PARTS`` averaged over the steps)."""
    n = len(steps)
    first_shift = next((float(p["t"]) for p in phases if p["phase"] == "SHIFT"), end_time)
    split = step_time_split(phases, end_time, swing_duration)
    walking = end_time - first_shift
    last_touchdown = float(steps[-1]["touchdown_time"]) if n else first_shift
    return {
        "steps": n,
        "mean_step_length_m": sum(s["step_length_m"] for s in steps) / n if n else 0.0,
        "distance_m": distance,
        "walking_time_s": walking,
        "speed_m_s": distance / walking if walking > 0 else 0.0,
        "time_per_step_s": (last_touchdown - first_shift) / n if n else None,
        "time_per_step_by_part_s": {k: split[k] / n if n else None for k in STEP_PARTS},
        "outside_steps_s": {k: split[k] for k in ("start_settle", "final_shift", "final_settle")},
    }
