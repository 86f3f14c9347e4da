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
