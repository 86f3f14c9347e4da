"""Fragility curves: the Wilson interval, the spec and its seeds, bad specs, the rows,
the exit status and the figures (no simulation), and one small push.phase run (slow)."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from atlas_drake.analysis.fragility_plots import (
    fragility_figures,
    largest_survived,
    survival_counts,
    wilson_interval,
)
from atlas_drake.sim.campaign import SweepError, case_id, case_scenario
from atlas_drake.sim.fragility_sweep import (
    _with_time,
    failed_runs,
    fragility_row,
    load_fragility_spec,
    push_times,
    reference_case,
    run_problem,
)

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "fragility"


def _spec(tmp_path, text):
    path = tmp_path / "spec.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "k, n, low, high",
    [
        (0, 10, 0.0, 0.2775),  # the textbook values (Wilson 1927; Agresti & Coull 1998)
        (5, 10, 0.2366, 0.7634),
        (10, 10, 0.7225, 1.0),
        (1, 2, 0.0945, 0.9055),
        (0, 0, 0.0, 1.0),  # nothing known
    ],
)
def test_the_wilson_interval_gives_the_known_values(k, n, low, high):
    lo, hi = wilson_interval(k, n)
    assert lo == pytest.approx(low, abs=1e-4) and hi == pytest.approx(high, abs=1e-4)


def test_the_wilson_interval_refuses_impossible_counts():
    with pytest.raises(ValueError):
        wilson_interval(3, 2)


def test_each_grid_point_runs_with_seeds_0_to_n_minus_1(tmp_path):
    spec = load_fragility_spec(
        _spec(tmp_path, "base: {gait: {steps: 2}}\naxes: {friction: [0.5, 1.0]}\nseeds: 3\n")
    )
    runs = spec.expand()
    assert [r["random_seed"] for r in runs] == [0, 1, 2, 0, 1, 2]
    assert [r["friction"] for r in runs] == [0.5] * 3 + [1.0] * 3
    s = case_scenario(spec.sweep_spec(), runs[4])
    assert (s.random_seed, s.gait.steps) == (1, 2)
    assert s.ground_static_friction == s.ground_dynamic_friction == 1.0
    assert case_id(4, runs[4]) == "004_friction-1.0_random_seed-1"


def test_the_derived_factors_set_their_fields_together():
    from atlas_drake.sim.campaign import Spec

    s = case_scenario(Spec(), {"control_period": 0.005, "mass_scale": 1.2, "payload_height": 0.4})
    assert s.controller.whole_body_qp.solve_period == s.sensors.period == 0.005
    assert set(s.model_error.mass_scale.values()) == {1.2}
    assert s.model_error.payload_offset == [0.0, 0.0, 0.4]


def test_a_push_phase_takes_its_time_from_the_reference_walk(tmp_path):
    text = (
        "axes: {push.impulse: [0, 30], push.direction: [0, 90], "
        "push.phase: [standing, single]}\nseeds: 2\n"
    )
    spec = load_fragility_spec(_spec(tmp_path, text))
    runs = spec.expand()
    assert len(runs) == 16 and len(spec.grid()) == 8
    assert reference_case(runs[3]) == {"random_seed": 1}
    phases = [
        {"t": 0.0095, "phase": "SETTLE"},
        {"t": 1.0095, "phase": "SHIFT"},
        {"t": 2.0, "phase": "CONVERGE"},
        {"t": 2.2, "phase": "SWING"},
        {"t": 4.2, "phase": "REANCHOR"},
    ]
    times = push_times({"phases": phases})
    assert times == pytest.approx({"standing": 0.5095, "shift": 1.50475, "single": 3.2})
    assert push_times({"phases": phases[:4]})["single"] is None  # a swing never finished
    case = {"push.impulse": 30, "push.direction": 90, "push.phase": "single", "random_seed": 0}
    s = case_scenario(spec.sweep_spec(), _with_time(case, times["single"]))
    (push,) = s.disturbances
    assert push.time == 3.2 and push.force[1] == pytest.approx(300.0)


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("axes: {friction: [0.5]}\nseeds: 0", "seeds must be a whole number of at least 1"),
        ("axes: {friction: [0.5]}\nseeds: 2.5", "seeds must be a whole number"),
        ("axes: {friction: [0.5]}", "seeds: N is missing"),
        ("seeds: 2", "no axes"),
        ("axes: {friction: [0.5]}\nseeds: 1\ncases: []", "unknown keys ['cases']"),
        ("axes: {random_seed: [1]}\nseeds: 1", "random_seed is set by seeds"),
        ("axes: {push.phase: [swing], push.impulse: [5]}\nseeds: 1", "push.phase 'swing'"),
        ("axes: {push.strength: [5]}\nseeds: 1", "unknown factor 'push.strength'"),
        ("axes: {gait.step_lenght: [0.1]}\nseeds: 1", "did you mean gait.step_length"),
        ("axes: {friction: [-1]}\nseeds: 1", "ground_static_friction must be in"),
        ("axes: {control_period: [0.004]}\nseeds: 1", "gait.planner_period"),
        ("axes: {push.impulse: [five]}\nseeds: 1", "push.impulse must be a number"),
        ("axes: [friction]\nseeds: 1", "axes must be a mapping"),
        (
            "axes: {friction: [1], sensors.noise_scale: [1], gait.steps: [1]}\nseeds: 1",
            "3 factors",
        ),
        (
            "axes: {push.impulse: [5], push.time: [1], push.phase: [single]}\nseeds: 1",
            "3 factors",
        ),
        ("axes: {push.time: [1], push.phase: [single]}\nseeds: 1", "exclude each other"),
    ],
)
def test_bad_specs_are_one_line_errors(tmp_path, text, fragment):
    with pytest.raises(SweepError) as e:
        load_fragility_spec(_spec(tmp_path, text))
    assert fragment in str(e.value) and "\n" not in str(e.value), str(e.value)


def _fragility(*args) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "atlas_drake.fragility", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("axes: {fricton: [0.5]}\nseeds: 2", "unknown factor 'fricton'"),
        ("axes: {friction: [0.5]}\nseeds: 2\nsteps: 3", "unknown keys ['steps']"),
        ("axes: {friction: []}\nseeds: 2", "non-empty list"),
        ("axes: {friction: [0.5]}\nseeds: -1", "got -1"),
        ("axes: {push.impulse: [5], push.body: [nose]}\nseeds: 1", "no body named 'nose'"),
    ],
)
def test_bad_specs_end_the_command_with_one_line_and_exit_2(tmp_path, text, fragment):
    result = _fragility(str(_spec(tmp_path, text)), "--out", str(tmp_path / "out"))
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and fragment in lines[0], lines


def test_a_fall_is_a_result_a_crash_is_not():
    case = {"friction": 0.3, "random_seed": 1}
    fell = fragility_row(0, case, {"fell": True, "steps_completed": 0, "steps_requested": 2})
    assert fell["survived"] is False and fell["error"] is None and fell["seed"] == 1
    assert "random_seed" not in fell and fell["friction"] == 0.3
    walked = {"fell": False, "steps_completed": 2, "steps_requested": 2, "max_com_error_m": 0.01}
    row = fragility_row(1, case, {**walked, "min_support_margin_m": 0.05, "end_reason": "ok"})
    assert row["survived"] is True and (row["steps"], row["min_margin_m"]) == (2, 0.05)
    assert row["peak_com_error_m"] == 0.01
    assert run_problem({"exit_status": 1, "error": "Killed"}) == "Killed"  # no summary
    assert run_problem({"steps_completed": 0, "end_reason": "simulation error: X"})
    crashed = fragility_row(2, case, {"exit_status": None, "error": "KilledWorker: x"})
    assert crashed["survived"] is None
    assert failed_runs([fell, row, crashed]) == [crashed]


def _finished(out, index, case, summary):
    folder = out / "cases" / case_id(index, case)
    folder.mkdir(parents=True)
    (folder / "summary.json").write_text(json.dumps(summary))


def test_the_exit_status_counts_only_runs_without_a_result(tmp_path):
    """Finished runs (their summaries written here) are not run again: no cluster, no
    simulation. A fall gives exit 0 (a measured point); an error inside a run's
    simulation, exit 1 with the count on stderr."""
    spec = _spec(tmp_path, "axes: {friction: [0.5, 1.0]}\nseeds: 1\n")
    out = tmp_path / "out"
    walked = {"fell": False, "steps_completed": 2, "steps_requested": 2, "exit_status": 0}
    _finished(out, 0, {"friction": 0.5, "random_seed": 0}, {**walked, "fell": True})
    _finished(out, 1, {"friction": 1.0, "random_seed": 0}, walked)
    result = _fragility(str(spec), "--out", str(out), "--quiet")
    assert result.returncode == 0, result.stderr
    assert "2 runs: 1 survived, 1 fell" in result.stdout
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [(r["friction"], r["seed"], r["survived"]) for r in rows] == [
        ("0.5", "0", "False"),
        ("1.0", "0", "True"),
    ]
    assert (out / "survival_friction.png").is_file()

    broken = {**walked, "end_reason": "simulation error: RuntimeError: solver"}
    (out / "cases" / case_id(1, {"friction": 1.0, "random_seed": 0}) / "summary.json").write_text(
        json.dumps(broken)
    )
    result = _fragility(str(spec), "--out", str(out), "--quiet")
    assert result.returncode == 1
    assert "1 of 2 runs gave no result" in result.stderr and "simulation error" in result.stderr


def _rows(cases, survived):
    return [
        {
            **{k: v for k, v in c.items() if k != "random_seed"},
            "seed": c["random_seed"],
            "survived": s,
        }
        for c, s in zip(cases, survived, strict=True)
    ]


def test_the_largest_push_survived_is_the_one_every_seed_survived():
    cases = [
        {"push.impulse": j, "push.direction": d, "push.phase": p, "random_seed": s}
        for p in ("standing", "single")
        for d in (0, 90)
        for j in (20, 40)
        for s in (0, 1)
    ]

    # single at 90 deg: one seed of two falls at 40 N s; standing at 0: a run without
    # a result at 40 (left out), the other survived.
    def outcome(c):
        point = (c["push.phase"], c["push.direction"], c["push.impulse"], c["random_seed"])
        if point[:3] == ("single", 90, 40):
            return point[3] == 0
        return None if point == ("standing", 0, 40, 1) else True

    rows = _rows(cases, [outcome(c) for c in cases])
    best = largest_survived(rows)
    assert list(best) == ["standing", "single"]
    assert best["standing"] == ([0.0, 90.0], [40.0, 40.0])
    assert best["single"] == ([0.0, 90.0], [40.0, 20.0])
    assert survival_counts(rows, "push.impulse") == [(20, 8, 8), (40, 6, 7)]


def test_each_shipped_spec_loads_expands_and_draws():
    specs = sorted(EXAMPLES.glob("*.yaml"))
    names = {p.stem for p in specs}
    assert {"push", "noise", "friction", "payload", "mass_scale", "control_period"} <= names
    for path in specs:
        spec = load_fragility_spec(path)
        runs = spec.expand()
        assert len(runs) == len(spec.grid()) * spec.seeds and spec.seeds >= 2, path
        assert len(runs) <= 48, path  # minutes on 2 cores
        rows = _rows(runs, [i % 3 != 0 for i in range(len(runs))])  # made-up outcomes
        figures = fragility_figures(rows, spec.factors)
        assert figures, path
        if path.stem == "push":
            assert set(figures) == {"survival_push-impulse", "push_polar"}


@pytest.mark.slow
def test_a_push_phase_run_is_pushed_at_its_reference_walks_time(tmp_path):
    """One reference walk (1 step, no pre-training) and two pushed runs: each is pushed
    at the middle of its phase in the reference, and walks the reference's phases
    until then."""
    from atlas_drake.sim.fragility_sweep import run_fragility

    text = (
        "base: {gait: {steps: 1, pretrain: false}}\n"
        "axes: {push.impulse: [5], push.direction: [90], push.phase: [standing, single]}\n"
        "seeds: 1\n"
    )
    spec = load_fragility_spec(_spec(tmp_path, text))
    out = tmp_path / "out"
    rows, results, figures = run_fragility(spec, out, workers=2, quiet=True)
    (ref,) = (out / "reference").iterdir()
    reference = json.loads((ref / "summary.json").read_text())
    times = push_times(reference)
    for row in rows:
        assert row["error"] is None and row["survived"] is True, row
        assert row["push_time_s"] == times[row["push.phase"]]
        summary = json.loads((out / "cases" / row["case"] / "summary.json").read_text())
        (push,) = summary["scenario"]["disturbances"]
        assert push["time"] == row["push_time_s"]
        before = [e for e in reference["phases"] if e["t"] < push["time"]]
        assert summary["phases"][: len(before)] == before
        assert row["peak_com_error_m"] > 0.0
    assert results.is_file() and {p.name for p in figures} >= {"push_polar.png"}
