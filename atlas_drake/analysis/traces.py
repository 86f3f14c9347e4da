"""Trace: the logged signals of a run, saved as ``traces.npz`` and loaded back.

A Trace holds, per signal (``state``, ``actuation``, ``targets``, ``diagnostics``,
``support_mode``, ``planner_status``, ``safety_status``, ...), the sample times
(N,), the data (N, size) and the name of every column, plus ``meta``: a JSON-ready
dict (joint names, sole geometry, scenario YAML, seed, per-step records, agent
episodes). The file has no pickled objects: every entry is a plain array::

    trace = Trace.load("runs/2026-12-13_120000/traces.npz")
    t, margin = trace.column("safety_status", "margin")
"""

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

FORMAT_VERSION = 1


class TraceError(ValueError):
    """A traces file that is missing, corrupt or of another format."""


@dataclass
class Signal:
    """One logged signal: times (N,) [s], data (N, size), column names (size)."""

    times: np.ndarray
    data: np.ndarray
    names: tuple


@dataclass
class Trace:
    """Logged signals of one run and their metadata (module docstring)."""

    signals: dict = field(default_factory=dict)  # name -> Signal
    meta: dict = field(default_factory=dict)

    def column(self, signal: str, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(times, values) of one named column of a signal."""
        s = self.signals[signal]
        try:
            return s.times, s.data[:, list(s.names).index(name)]
        except ValueError:
            raise KeyError(f"signal {signal!r} has no column {name!r}") from None

    def aligned(self, *names: str) -> tuple[np.ndarray, list]:
        """(times, [data of each signal at those times]): the samples the named signals
        share. Signals logged at one period differ at most in their last sample (a run
        interrupted while the loggers publish), which this drops."""
        times = self.signals[names[0]].times
        for name in names[1:]:
            times = np.intersect1d(times, self.signals[name].times)
        rows = []
        for name in names:
            s = self.signals[name]
            rows.append(s.data[np.searchsorted(s.times, times)])
        return times, rows

    def save(self, path: str | Path) -> None:
        arrays = {
            "format_version": np.array(FORMAT_VERSION),
            "meta": np.array(json.dumps(self.meta)),
        }
        for name, s in self.signals.items():
            arrays[f"{name}/times"] = s.times
            arrays[f"{name}/data"] = s.data
            arrays[f"{name}/names"] = np.array(s.names, dtype=str)
        np.savez_compressed(path, **arrays)

    @classmethod
    def load(cls, path: str | Path) -> "Trace":
        path = Path(path)
        if not path.is_file():
            raise TraceError(f"traces file not found: {path}")
        try:
            with np.load(path, allow_pickle=False) as f:
                version = int(f["format_version"])
                if version != FORMAT_VERSION:
                    raise TraceError(f"{path}: format version {version}, expected {FORMAT_VERSION}")
                meta = json.loads(str(f["meta"]))
                names = sorted({k.rsplit("/", 1)[0] for k in f.files if "/" in k})
                signals = {
                    n: Signal(
                        f[f"{n}/times"], f[f"{n}/data"], tuple(str(c) for c in f[f"{n}/names"])
                    )
                    for n in names
                }
        except TraceError:
            raise
        except Exception as e:
            raise TraceError(f"{path}: not a readable traces file ({type(e).__name__})") from None
        return cls(signals, meta)


def state_names(plant) -> list[str]:
    """Names of the plant's state entries (positions, then velocities)."""
    return list(plant.GetStateNames(add_model_instance_prefix=False))


def feet_midpoint_distance(phase_log) -> float:
    """Forward travel [m] of the feet midpoint (the midpoint of the two sole centres),
    from the first to the last record of ``[{"left": [x, y, yaw], "right": ...}]`` (the
    planner's phase changes): the walk's distance, in the summary and on the footprints
    figure alike."""
    if not phase_log:
        return 0.0
    first, last = phase_log[0], phase_log[-1]
    return 0.5 * (last["left"][0] + last["right"][0] - first["left"][0] - first["right"][0])


_SAFETY_METRES = {"margin", "predicted_margin", "pelvis_z", "penalty_dx", "penalty_dy"}


def column_unit(signal: str, name: str) -> str:
    """The unit of a logged column, by the package's naming rules ("-" when none)."""
    if signal == "state":
        if name.startswith("pelvis_q"):
            return "-"  # the base's quaternion
        base = {"pelvis_x", "pelvis_y", "pelvis_z"}
        if name in base:
            return "m"
        if name.startswith("pelvis_w"):
            return "rad/s"
        if name.startswith("pelvis_v"):
            return "m/s"
        return "rad" if name.endswith("_q") else "rad/s"
    if signal == "actuation":
        return "N m"
    if name.endswith("_q_d"):
        return "rad"
    if name.endswith("_v_d"):
        return "rad/s"
    if signal == "diagnostics":
        if "_tau_" in name:
            return "N m"
        if "_f_" in name:
            return "N"
        if "cop_" in name:
            return "m"
        return "N, N m" if name == "residual" else "-"
    if signal == "safety_status":
        return "m" if name.startswith(("com_", "predicted_com_")) or name in _SAFETY_METRES else "-"
    if signal == "planner_status":
        if name.startswith(("commanded_com_", "goal_")):
            return "m"
        return "N" if name == "swing_force" else "-"
    return "-"


def export_csv(trace: Trace, folder: str | Path) -> list[Path]:
    """One CSV a signal in ``folder`` (created): a header ``time [s],<column> [<unit>],...``
    then a row per sample. Returns the files written."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name, signal in trace.signals.items():
        header = ",".join(
            ["time [s]"] + [f"{column} [{column_unit(name, column)}]" for column in signal.names]
        )
        path = folder / f"{name}.csv"
        table = np.column_stack([signal.times, signal.data])
        np.savetxt(path, table, delimiter=",", header=header, comments="", fmt="%.9g")
        written.append(path)
    return written
