"""A robustness campaign: one walk per case of a grid of scenario variations, on Dask.

A spec (YAML)::

    base:                         # scenario overrides shared by every case
      gait: {steps: 1}
    axes:                         # name -> values; the sweep runs their product
      random_seed: [0, 1]
      sensors.noise_scale: [1, 3]
      push.impulse: [0, 25]       # push.*: a 0.1 s push on the utorso (see push_yaml)
    cases:                        # optional: these cases instead of the product
      - {random_seed: 0, sensors.noise_scale: 3}
    plots: false                  # per-case figures (default off)
    replay: false                 # per-case replay.html (default off)

An axis is a scenario field's dotted path (typed through the scenario schema, like
``--set``), or one of ``push.impulse`` [N s], ``push.direction`` [deg, 0 = forward,
90 = left], ``push.time`` [s], ``push.duration`` [s], ``push.body``, which make a push,
or one of ``DERIVED_AXES``, which set several fields at once: ``friction`` [-] (the
ground's static and dynamic friction), ``control_period`` [s] (the whole-body QP's
solve period and the sensing period together, as validation requires), ``mass_scale``
[-] (every link group's mass factor of the model error), ``payload_height`` [m] (the
payload's offset straight above the upper torso's origin). ``push.phase`` (a walk phase
of ``PUSH_PHASES`` instead of a time) needs the undisturbed walk's phase times: the
fragility curves' factor (``sim.fragility_sweep``), not a sweep's.

Each case is a run folder ``cases/<case id>/`` holding its ``scenario.yaml`` (the whole
scenario: ``python -m atlas_drake.run --scenario`` reruns it alone) and what a walk
writes. A case whose folder has a ``summary.json`` is finished: a rerun skips it.
"""

import csv
import itertools
import json
import math
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from atlas_drake.robot.joints import LINK_GROUPS
from atlas_drake.sim.scenario import (
    Scenario,
    ScenarioError,
    dump_scenario,
    load_scenario,
)

#: The figures of a case's row (from its summary), after its axis values.
RESULT_FIELDS = (
    "steps_requested",
    "steps_completed",
    "fell",
    "distance_m",
    "min_support_margin_m",
    "max_joint_tracking_error_deg",
    "sim_time_s",
    "wall_time_s",
    "end_reason",
    "recoveries",
    "final_position_error_m",  # goal walks: the feet midpoint's final pose error
    "final_yaw_error_deg",
    "estimate_position_error_max_m",  # noisy sensors: the pelvis estimate against the truth
    "estimate_position_error_final_m",
    "estimate_orientation_error_max_deg",
)
PUSH_AXES = ("push.impulse", "push.direction", "push.time", "push.duration", "push.body")
PUSH_DEFAULTS = {"impulse": 0.0, "direction": 0.0, "time": 1.0, "duration": 0.1, "body": "utorso"}
#: A push's phase -> the GaitPhase (name) whose first span's middle, in the undisturbed
#: walk of the same scenario and seed, is the push's time: standing still before the
#: first shift (SETTLE), the double-support weight shift, single support (the swing).
PUSH_PHASES = {"standing": "SETTLE", "shift": "SHIFT", "single": "SWING"}


def _derived(fields: tuple, unit: str):
    def assignments(value) -> list[str]:
        return [f"{name}={_yaml_value(value)}" for name in fields]

    assignments.__doc__ = f"{', '.join(fields)} [{unit}] together"
    return assignments


#: Axes that are no one scenario field: name -> value -> ``--set`` assignments.
DERIVED_AXES = {
    "friction": _derived(("ground_static_friction", "ground_dynamic_friction"), "-"),
    "control_period": _derived(
        ("controller.whole_body_qp.solve_period", "sensors.period"), "s"
    ),  # the QP solves each fresh estimate: its period is a multiple of the sensing's
    "mass_scale": _derived(tuple(f"model_error.mass_scale.{g}" for g in LINK_GROUPS), "-"),
    "payload_height": lambda value: [f"model_error.payload_offset=[0, 0, {_yaml_value(value)}]"],
}


class SweepError(ValueError):
    """A spec that cannot be run; the message is one line."""


@dataclass
class Spec:
    """A parsed sweep spec (see the module docstring)."""

    base: dict = field(default_factory=dict)
    axes: dict = field(default_factory=dict)  # name -> list of values
    cases: list = field(default_factory=list)  # explicit cases (dicts), or empty
    plots: bool = False
    replay: bool = False

    def expand(self) -> list[dict]:
        """The cases: the explicit ones, or the product of the axes, in order."""
        if self.cases:
            return [dict(c) for c in self.cases]
        names = list(self.axes)
        return [
            dict(zip(names, values, strict=True))
            for values in itertools.product(*(self.axes[n] for n in names))
        ]


def read_spec(path: str | Path, keys: tuple, what: str = "sweep") -> dict:
    """A spec file's mapping, its keys among ``keys``; SweepError (one line) for a
    missing file, bad YAML, another shape or an unknown key."""
    path = Path(path)
    if not path.is_file():
        raise SweepError(f"{what} spec not found: {path}")
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as e:
        raise SweepError(f"{path}: bad YAML: {' '.join(str(e).split())}") from None
    if not isinstance(data, dict):
        raise SweepError(f"{path}: a {what} spec is a mapping of {', '.join(keys)}")
    unknown = set(data) - set(keys)
    if unknown:
        raise SweepError(f"{path}: unknown keys {sorted(map(str, unknown))} ({', '.join(keys)})")
    for key in ("base", "axes"):
        if not isinstance(data.get(key) or {}, dict):
            raise SweepError(f"{path}: {key} must be a mapping (see the spec's format)")
    for name, values in (data.get("axes") or {}).items():
        if not isinstance(values, list) or not values:
            raise SweepError(f"{path}: axis {name!r} needs a non-empty list of values")
    return data


def load_spec(path: str | Path) -> Spec:
    """Reads and checks a spec; SweepError (one line) when it cannot run."""
    data = read_spec(path, ("base", "axes", "cases", "plots", "replay"))
    spec = Spec(
        base=data.get("base") or {},
        axes=data.get("axes") or {},
        cases=data.get("cases") or [],
        plots=bool(data.get("plots", False)),
        replay=bool(data.get("replay", False)),
    )
    if not spec.axes and not spec.cases:
        raise SweepError(f"{path}: no axes and no cases: nothing to run")
    for case in spec.expand():  # every case must make a valid scenario before any runs
        checked_scenario(path, spec, case)
    return spec


def checked_scenario(path, spec: Spec, case: dict) -> Scenario:
    """The scenario of a case (``case_scenario``), its pushes' bodies checked against the
    simulated plant's; SweepError (one line, naming the case) when it cannot run."""
    try:
        scenario = case_scenario(spec, case)
        if scenario.disturbances:
            from atlas_drake.sim.station import check_disturbance_bodies  # Drake's plant

            check_disturbance_bodies(scenario)
    except ScenarioError as e:
        raise SweepError(f"{path}: case {case}: {e}") from None
    return scenario


def push_yaml(values: dict) -> str:
    """YAML of the ``disturbances`` of a push case: a horizontal force of magnitude
    impulse / duration [N] on the body, direction [deg] from +x toward +y, at ``time``."""
    push = {**PUSH_DEFAULTS, **values}
    for name in ("impulse", "direction", "time", "duration"):
        if isinstance(push[name], bool) or not isinstance(push[name], (int, float)):
            raise ScenarioError(f"push.{name} must be a number, got {push[name]!r}")
    if float(push["impulse"]) == 0.0:
        return "disturbances: []"
    angle = math.radians(float(push["direction"]))
    force = float(push["impulse"]) / float(push["duration"])
    entry = {
        "time": float(push["time"]),
        "duration": float(push["duration"]),
        "body": str(push["body"]),
        "force": [force * math.cos(angle), force * math.sin(angle), 0.0],
    }
    return yaml.safe_dump({"disturbances": [entry]}, default_flow_style=True)


def case_scenario(spec: Spec, case: dict) -> Scenario:
    """The scenario of a case: defaults, the spec's base, then the case's values."""
    for key in case:
        if key == "push.phase":
            raise ScenarioError(
                "push.phase needs the undisturbed walk's phase times: a factor of "
                "atlas-drake fragility; a sweep sets push.time"
            )
        if key.startswith("push.") and key not in PUSH_AXES:
            raise ScenarioError(f"unknown push axis {key!r} (one of {PUSH_AXES})")
    pushes = {k.split(".", 1)[1]: v for k, v in case.items() if k in PUSH_AXES}
    other = []
    for k, v in case.items():
        if k in DERIVED_AXES:
            other.extend(DERIVED_AXES[k](v))
        elif k not in PUSH_AXES:
            other.append(f"{k}={_yaml_value(v)}")
    texts = [yaml.safe_dump(spec.base, default_flow_style=True)] if spec.base else []
    if pushes:
        texts.append(push_yaml(pushes))
    scenario = None
    for text in texts:
        scenario = load_scenario(data=text, defaults=scenario)
    return load_scenario(defaults=scenario, assignments=other)


def _yaml_value(value) -> str:
    return yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()


def case_id(index: int, case: dict) -> str:
    """A folder name for a case: its index and its values, e.g. ``003_random_seed-1``."""
    parts = [f"{index:03d}"]
    for k, v in case.items():
        parts.append(f"{k.rsplit('.', 1)[-1]}-{v}")
    text = "_".join(parts)
    return "".join(c if c.isalnum() or c in "-_." else "-" for c in text)[:120]


def run_case(folder: str, scenario_yaml: str, plots: bool = False, replay: bool = False) -> dict:
    """One case (the Dask task): ``python -m atlas_drake.run --scenario
    folder/scenario.yaml --out folder`` in a fresh interpreter, which this task waits for
    (the scenario is written there first when the worker's filesystem lacks it: a remote
    worker; the results are then that worker's);
    returns the case's summary (with the walk's exit status). A run that wrote no
    summary (it crashed, or could not start) gives ``{"exit_status": ..., "error": its
    last line of stderr}``: a failed row, run again by a rerun.

    A process per case, not the walk in the worker's task thread: there a minute of
    Python holding the GIL shares it with the worker's own threads, and 8 one-step
    cases on 2 workers ran only 1.3x faster than on 1 (``benchmarks/bench_sweep.py``).
    It is also, by construction, the same run as the command's."""
    folder = Path(folder)
    if not (folder / "scenario.yaml").is_file():
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "scenario.yaml").write_text(scenario_yaml)
    command = [sys.executable, "-m", "atlas_drake.run", "--scenario", str(folder / "scenario.yaml")]
    command += ["--out", str(folder), "--quiet"]
    command += [] if plots else ["--no-plots"]
    command += [] if replay else ["--no-replay"]
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    summary_file = folder / "summary.json"
    if not summary_file.is_file():
        last = (done.stderr.strip().splitlines() or ["(no output)"])[-1]
        return {"exit_status": done.returncode, "error": last}
    return json.loads(summary_file.read_text())


def result_row(case_index: int, case: dict, summary: dict) -> dict:
    """A results row: the case, its axis values and its summary's figures."""
    row = {"case": case_id(case_index, case), **case}
    for name in RESULT_FIELDS:
        row[name] = summary.get(name)
    row["exit_status"] = summary.get("exit_status")
    row["error"] = summary.get("error")  # set when the run wrote no summary
    row["success"] = bool(
        not summary.get("fell")
        and summary.get("steps_completed") is not None
        and summary.get("steps_completed") >= (summary.get("steps_requested") or 0)
    )
    return row


def write_results(rows: list[dict], out: Path) -> tuple[Path, Path]:
    """results.json and results.csv (a row a case) in ``out``."""
    out = Path(out)
    (out / "results.json").write_text(json.dumps({"rows": rows}, indent=1))
    columns = []
    for row in rows:
        columns.extend(k for k in row if k not in columns)
    with open(out / "results.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns, restval="", lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: "" if v is None else v for k, v in row.items()})
    return out / "results.json", out / "results.csv"


def prepare_case(
    cases_dir: Path, index: int, case: dict, scenario: Scenario
) -> tuple[int, dict, Path, str]:
    """(index, case, folder, scenario YAML) of a case, its folder ``cases_dir``/<case id>
    made and its scenario.yaml written."""
    folder = Path(cases_dir) / case_id(index, case)
    folder.mkdir(parents=True, exist_ok=True)
    text = dump_scenario(scenario)
    (folder / "scenario.yaml").write_text(text)
    return index, case, folder, text


def prepare_cases(spec: Spec, out: Path) -> list[tuple[int, dict, Path, str]]:
    """(index, case, folder, scenario YAML) of every case; writes each scenario.yaml."""
    return [
        prepare_case(Path(out) / "cases", i, case, case_scenario(spec, case))
        for i, case in enumerate(spec.expand())
    ]


def outcomes(rows: list[dict]) -> dict:
    """How many cases walked all their steps (``walked``), ``fell``, stopped early
    without a fall (``stopped``: a missed touch-down, a timeout, an error inside the
    simulation), or ``failed`` to run (no summary: a crash, bad input, a lost worker)."""
    counts = dict.fromkeys(("walked", "fell", "stopped", "failed"), 0)
    for row in rows:
        if row.get("error") is not None:
            counts["failed"] += 1
        elif row.get("success"):
            counts["walked"] += 1
        elif row.get("fell"):
            counts["fell"] += 1
        else:
            counts["stopped"] += 1
    return counts


def finished_summary(folder: Path) -> dict | None:
    """The summary of a finished case (its summary.json), or None: also for a case that
    was interrupted (Ctrl-C reaches the case's run too, which saves what it logged)."""
    path = Path(folder) / "summary.json"
    if not path.is_file():
        return None
    try:
        summary = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    if summary.get("interrupted") or summary.get("exit_status") == 130:
        return None
    return summary
