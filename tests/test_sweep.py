"""The sweep: spec parsing and cases (no simulation), and one 1-step case that gives the
same summary inside the sweep (on a Dask LocalCluster) as run alone."""

import csv
import json
import subprocess
import sys

import pytest

from atlas_drake.sim.campaign import (
    SweepError,
    case_id,
    case_scenario,
    load_spec,
    outcomes,
    push_yaml,
    result_row,
    run_case,
    write_results,
)
from atlas_drake.sim.dask_runner import run_cases
from atlas_drake.sim.scenario import load_scenario
from atlas_drake.sim.walk import walk

TIMES = ("wall_time_s", "realtime_factor", "pretrain_wall_s", "controller_tick_us_median")


def _spec(tmp_path, text):
    path = tmp_path / "spec.yaml"
    path.write_text(text)
    return path


def test_the_product_of_the_axes(tmp_path):
    text = "base: {gait: {steps: 1}}\naxes: {random_seed: [0, 1], gait.step_length: [0.1, 0.12]}"
    spec = load_spec(_spec(tmp_path, text))
    cases = spec.expand()
    assert len(cases) == 4 and cases[1] == {"random_seed": 0, "gait.step_length": 0.12}
    s = case_scenario(spec, cases[3])
    assert (s.random_seed, s.gait.step_length, s.gait.steps) == (1, 0.12, 1)
    assert case_id(3, cases[3]) == "003_random_seed-1_step_length-0.12"


def test_listed_cases_replace_the_product(tmp_path):
    spec = load_spec(_spec(tmp_path, "axes: {random_seed: [0, 1]}\ncases: [{random_seed: 5}]\n"))
    assert spec.expand() == [{"random_seed": 5}]


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("axes: {gait.step_lenght: [0.1]}", "did you mean gait.step_length"),
        ("axes: {random_seed: []}", "non-empty list"),
        ("axis: {random_seed: [1]}", "unknown keys"),
        ("base: {}", "nothing to run"),
        ("axes: {push.strength: [1]}", "unknown push axis"),
        ("axes: {random_seed: [-1]}", "random_seed must be in"),
        ("axes: {push.impulse: [5], push.body: [nose]}", "the plant has no body named 'nose'"),
        ("axes: {push.phase: [single]}", "a factor of atlas-drake fragility"),
        ("axes: [random_seed]", "axes must be a mapping"),
    ],
)
def test_bad_specs_are_one_line_errors(tmp_path, text, fragment):
    with pytest.raises(SweepError) as e:
        load_spec(_spec(tmp_path, text))
    assert fragment in str(e.value) and "\n" not in str(e.value)


def test_a_push_axis_makes_a_disturbance():
    text = push_yaml({"impulse": 5.0, "direction": 90.0, "time": 2.0})
    assert "disturbances" in text and "utorso" in text
    assert push_yaml({"impulse": 0.0}) == "disturbances: []"


def test_results_csv_and_json(tmp_path):
    rows = [{"case": "000_a-1", "a": 1, "success": True, "end_reason": "x, y"}]
    write_results(rows, tmp_path)
    assert json.loads((tmp_path / "results.json").read_text())["rows"] == rows
    lines = (tmp_path / "results.csv").read_text().splitlines()
    assert lines[0] == "case,a,success,end_reason" and lines[1].endswith('"x, y"')
    quoted = [{"case": "000", "error": 'error: "gait.steps" must be, at least, 1'}]
    write_results(quoted, tmp_path)
    with open(tmp_path / "results.csv", newline="") as f:
        assert list(csv.DictReader(f)) == quoted  # commas and quotes survive


@pytest.mark.slow
def test_a_case_gives_the_same_summary_alone_and_in_the_sweep(tmp_path):
    spec = load_spec(
        _spec(tmp_path, "base: {gait: {steps: 1, pretrain: false}}\ncases: [{random_seed: 3}]\n")
    )
    out = tmp_path / "sweep"
    (row,) = run_cases(spec, out, workers=1, scheduler=None, quiet=True)
    folder = out / "cases" / row["case"]
    in_sweep = json.loads((folder / "summary.json").read_text())
    scenario = load_scenario(folder / "scenario.yaml")
    alone = walk(scenario, tmp_path / "alone", replay=False, plots=False, progress=False)
    for key in in_sweep:
        if key not in TIMES:
            assert alone.summary[key] == in_sweep[key], key
    assert (out / "cases" / row["case"] / "traces.npz").is_file()
    # Resumable: the finished case is not run again.
    (again,) = run_cases(spec, out, workers=1, scheduler=None, quiet=True)
    assert again == row


def test_the_example_specs_load_and_their_rows_draw():
    from pathlib import Path

    from atlas_drake.analysis.sweep_plots import sweep_figures

    specs = sorted((Path(__file__).resolve().parents[1] / "examples" / "sweeps").glob("*.yaml"))
    assert len(specs) >= 3
    for path in specs:
        cases = load_spec(path).expand()
        # Made-up outcomes: the figures of every spec's axes (a goal pose is a mapping).
        rows = [{**case, "success": i % 2 == 0} for i, case in enumerate(cases)]
        figures = sweep_figures(rows, list(cases[0]))
        assert "success_by_axis" in figures, path


def test_an_interrupted_case_is_not_finished(tmp_path):
    from atlas_drake.sim.campaign import finished_summary

    (tmp_path / "summary.json").write_text(json.dumps({"exit_status": 0, "interrupted": False}))
    assert finished_summary(tmp_path)["exit_status"] == 0
    (tmp_path / "summary.json").write_text(json.dumps({"exit_status": 130, "interrupted": True}))
    assert finished_summary(tmp_path) is None


def test_a_case_that_writes_no_summary_is_a_failed_row_not_the_sweeps_end(tmp_path):
    folder = tmp_path / "cases" / "000_bad"
    folder.mkdir(parents=True)
    (folder / "scenario.yaml").write_text("gait: {steps: -3}\n")  # the run refuses it
    summary = run_case(str(folder), "gait: {steps: -3}\n")
    assert summary["exit_status"] == 2 and "gait.steps" in summary["error"]
    row = result_row(0, {"random_seed": 0}, summary)
    assert row["success"] is False and row["error"] == summary["error"]
    assert not (folder / "summary.json").exists()  # a rerun runs it again


def test_a_case_whose_task_raised_is_a_failed_row():
    """A task that raised (its worker died: Dask's KilledWorker) is that case's failure,
    not the sweep's end."""
    from atlas_drake.sim.dask_runner import _case_summary

    class Lost:
        def result(self):
            raise RuntimeError("worker tcp://127.0.0.1:1 died")

    class Done:
        def result(self):
            return {"exit_status": 0, "steps_completed": 1, "steps_requested": 1}

    summary = _case_summary(Lost())
    row = result_row(0, {"random_seed": 0}, summary)
    assert row["success"] is False and "RuntimeError: worker" in row["error"]
    assert _case_summary(Done())["exit_status"] == 0


def test_the_local_cluster_runs_with_dasks_background_work_turned_down():
    """Every QUIET_CLUSTER setting is a real Dask key (a misspelt one would be ignored),
    reaches the worker processes and the scheduler, stays in the nannies' configuration
    for the workers they restart, and is not left in the global configuration."""
    import dask
    from distributed import Client

    from atlas_drake.sim.dask_runner import QUIET_CLUSTER, local_cluster

    def settings(**config):  # QUIET_CLUSTER's keys as read here (or on a worker)
        return {key: dask.config.get(key, **config) for key in QUIET_CLUSTER}

    before = settings()  # KeyError for a key Dask does not have
    with local_cluster(1) as cluster, Client(cluster) as client:
        assert settings() == before
        assert list(client.run(settings).values()) == [QUIET_CLUSTER]
        for nanny in cluster.workers.values():  # what a restarted worker is given
            assert settings(config=nanny.config) == QUIET_CLUSTER
        assert "stealing" not in cluster.scheduler.extensions
        assert cluster.scheduler.periodic_callbacks["tick"].callback_time == 1000  # [ms]


def _sweep(*args) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "atlas_drake.sweep", *args],
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_a_sweep_whose_case_fell_or_stopped_exits_1_and_says_how_many(tmp_path):
    """The cases' summaries are written here first: finished cases are not run again (no
    cluster, no simulation)."""
    spec_path = _spec(tmp_path, "cases: [{random_seed: 0}, {random_seed: 1}, {random_seed: 2}]\n")
    spec, out = load_spec(spec_path), tmp_path / "out"
    walked = {"fell": False, "steps_completed": 6, "steps_requested": 6, "exit_status": 0}
    outcomes = [walked, {**walked, "fell": True, "exit_status": 3}, walked]
    for i, (case, summary) in enumerate(zip(spec.expand(), outcomes, strict=True)):
        (out / "cases" / case_id(i, case)).mkdir(parents=True)
        (out / "cases" / case_id(i, case) / "summary.json").write_text(json.dumps(summary))
    result = _sweep(str(spec_path), "--out", str(out), "--quiet")
    assert result.returncode == 1, result.stderr
    assert result.stderr.strip().splitlines() == [
        "1 of 3 cases did not walk all their steps: 1 fell, 0 stopped early, 0 failed to run"
    ]
    stopped = {**walked, "steps_completed": 2, "exit_status": 1}
    (out / "cases" / case_id(2, {"random_seed": 2}) / "summary.json").write_text(
        json.dumps(stopped)
    )
    result = _sweep(str(spec_path), "--out", str(out), "--quiet")
    assert result.returncode == 1 and "1 fell, 1 stopped early" in result.stderr
    for i, case in enumerate(spec.expand()):
        (out / "cases" / case_id(i, case) / "summary.json").write_text(json.dumps(walked))
    result = _sweep(str(spec_path), "--out", str(out), "--quiet")
    assert result.returncode == 0 and result.stderr == "", result.stderr


def test_outcomes_count_each_case_once():
    rows = [
        result_row(0, {}, {"fell": False, "steps_completed": 1, "steps_requested": 1}),
        result_row(1, {}, {"fell": True, "steps_completed": 0, "steps_requested": 1}),
        result_row(2, {}, {"fell": False, "steps_completed": 0, "steps_requested": 1}),
        result_row(3, {}, {"exit_status": 2, "error": "error: no footstep plan"}),
    ]
    assert outcomes(rows) == {"walked": 1, "fell": 1, "stopped": 1, "failed": 1}


@pytest.mark.slow
def test_a_sweep_whose_case_fails_to_run_exits_1(tmp_path):
    """A case the run refuses after the spec loaded (a goal no footstep plan reaches:
    found once the station is built, before any simulation) is a failed case."""
    text = (
        "base: {gait: {steps: 1, pretrain: false}}\n"
        "cases: [{gait.goal: {x: 15.0, y: 0.0, yaw: 0.0}}]\n"
    )
    result = _sweep(str(_spec(tmp_path, text)), "--out", str(tmp_path / "out"), "--workers", "1")
    assert result.returncode == 1, result.stderr
    assert (
        "1 of 1 cases did not walk all their steps: 0 fell, 0 stopped early, 1 failed to run"
        in (result.stderr)
    )
