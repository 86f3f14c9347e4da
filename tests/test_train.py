"""python -m atlas_drake.train: outputs, determinism, bad arguments, Ctrl-C."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from atlas_drake import train
from atlas_drake.learning import ApproximateQAgent

ROOT = Path(__file__).resolve().parents[1]
APPROACH_KEYS = {
    "median_ratio_per_iteration",
    "iqr_per_iteration",
    "first_iteration_median_ratio",
    "iterations_to_median_ratio_1_2",
    "failure_count",
    "pretrain_wall_s_median",
}
WALL_KEYS = {"wall_time_s", "pretrain_wall_s_median", "pretrain_wall_s_max"}


def run_cli(*args):
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    return subprocess.run(
        [sys.executable, "-m", "atlas_drake.train", *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=120,
    )


def without_wall_times(value):
    if isinstance(value, dict):
        return {k: without_wall_times(v) for k, v in value.items() if k not in WALL_KEYS}
    return value


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    dirs = [tmp_path_factory.mktemp(name) for name in ("run_a", "run_b")]
    for d in dirs:
        assert (
            train.main(
                [
                    "--repetitions",
                    "2",
                    "--iterations",
                    "4",
                    "--seed",
                    "5",
                    "--out",
                    str(d),
                    "--quiet",
                ]
            )
            == 0
        )
    return dirs


def test_outputs_and_summary_keys(two_runs):
    out = two_runs[0]
    assert (out / "figure33.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["seed"] == 5 and summary["repetitions_completed"] == 2
    assert not summary["interrupted"] and summary["wall_time_s"] > 0
    assert {"numpy", "python", "matplotlib"} <= set(summary["versions"])
    for approach in ("curriculum", "direct"):
        data = summary["approaches"][approach]
        assert APPROACH_KEYS <= set(data)
        assert len(data["median_ratio_per_iteration"]) == len(data["iqr_per_iteration"]) == 4
        assert np.array(data["ratios"]).shape == (2, 4)
        assert min(min(row) for row in data["ratios"]) >= 1.0  # never better than optimal
        first = data["iterations_to_median_ratio_1_2"]
        assert first is None or 1 <= first <= 4
    assert summary["approaches"]["direct"]["pretrain_wall_s_median"] == 0.0
    assert summary["approaches"]["curriculum"]["pretrain_wall_s_median"] > 0.0
    weights = sorted(p.name for p in (out / "weights").iterdir())
    assert weights == [
        "curriculum_rep00.json",
        "curriculum_rep01.json",
        "direct_rep00.json",
        "direct_rep01.json",
    ]
    for name in weights:
        ApproximateQAgent.load(out / "weights" / name, rng=np.random.default_rng(0))


def test_same_seed_same_summary_and_weights(two_runs):
    a, b = (json.loads((d / "summary.json").read_text()) for d in two_runs)
    assert without_wall_times(a) == without_wall_times(b)
    for name in ("curriculum_rep01.json", "direct_rep00.json"):
        assert (two_runs[0] / "weights" / name).read_text() == (
            two_runs[1] / "weights" / name
        ).read_text()


def test_repetitions_do_not_depend_on_how_many_run(two_runs):
    one = list(train.iterate_repetitions(1, 4, 5))[0]
    summary = json.loads((two_runs[0] / "summary.json").read_text())
    for approach in ("curriculum", "direct"):
        assert summary["approaches"][approach]["ratios"][0] == one.ratios[approach]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--repetitions", "-1"], "less than 1"),
        (["--iterations", "0"], "less than 1"),
        (["--iterations", "many"], "not an integer"),
        (["--seed", "-3"], "less than 0"),
        (["--bogus"], "unrecognized"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(args, message, tmp_path):
    run = run_cli(*args, "--out", str(tmp_path))
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and message in run.stderr
    assert "Traceback" not in run.stderr


def test_unwritable_output_directory_exits_2(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    run = run_cli("--repetitions", "1", "--iterations", "1", "--out", str(blocker / "out"))
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and "cannot write" in run.stderr
    assert "Traceback" not in run.stderr


def test_help_describes_the_experiment():
    run = run_cli("--help")
    assert run.returncode == 0 and "Fig. 33" in run.stdout and "--repetitions" in run.stdout


def test_ctrl_c_writes_what_is_finished(tmp_path, monkeypatch):
    real = train.iterate_repetitions

    def interrupted_after_one(*args, **kwargs):
        generator = real(*args, **kwargs)
        yield next(generator)
        raise KeyboardInterrupt

    monkeypatch.setattr(train, "iterate_repetitions", interrupted_after_one)
    status = train.main(
        ["--repetitions", "3", "--iterations", "2", "--out", str(tmp_path), "--quiet"]
    )
    assert status == 130
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["interrupted"] and summary["repetitions_completed"] == 1
    assert (tmp_path / "figure33.png").exists()
    assert len(list((tmp_path / "weights").iterdir())) == 2
