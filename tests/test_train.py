"""atlas-drake train (learning.experiment): outputs, determinism, bad arguments, Ctrl-C."""

import csv
import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from atlas_drake.cli import train_command
from atlas_drake.learning import ApproximateQAgent, SupportSquareEnv
from atlas_drake.learning import experiment as train

ROOT = Path(__file__).resolve().parents[1]
APPROACH_KEYS = {
    "median_ratio_per_iteration",
    "iqr_per_iteration",
    "first_iteration_median_ratio",
    "iterations_to_median_ratio_1_2",
    "failure_count",
    "pretrain_wall_s_median",
    "pretrain_moves_median",
    "pretrain_episodes_median",
    "later_iterations_median_ratio",
    "path_area_median_per_iteration",
}
WALL_KEYS = {
    "wall_time_s",
    "ablation_wall_time_s",
    "total_wall_time_s",
    "pretrain_wall_s_median",
    "pretrain_wall_s_max",
}
FAST = ["--max-sweeps", "8", "--sweep-exploration", "0,1"]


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
    if isinstance(value, list):
        return [without_wall_times(v) for v in value]
    return value


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    dirs = [tmp_path_factory.mktemp(name) for name in ("run_a", "run_b")]
    for d in dirs:
        assert (
            train_command.main(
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
                    *FAST,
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
    direct, curriculum = (summary["approaches"][a] for a in ("direct", "curriculum"))
    assert direct["pretrain_moves_median"] == direct["pretrain_episodes_median"] == 0
    assert curriculum["pretrain_moves_median"] > curriculum["pretrain_episodes_median"] > 0
    assert direct["test_moves_median"] > 0
    assert np.array(curriculum["path_areas"]).shape == (2, 4)
    assert summary["curriculum"]["slip"] == train.DEFAULT_SLIP
    assert summary["curriculum"]["max_sweeps"] == 8
    for name in ("path_score.png", "ablation.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = summary["ablation"]["rows"]
    assert [(r["exploration_bonus"], r["slip"]) for r in rows[::2]] == [
        (0.0, 0.0),
        (0.0, 0.2),
        (1.0, 0.0),
        (1.0, 0.2),
    ]
    # the default cell is the main experiment itself
    main = rows[-2:]
    assert main[1]["first_iteration_median_ratio"] == curriculum["first_iteration_median_ratio"]
    assert main[0]["later_iterations_median_ratio"] == direct["later_iterations_median_ratio"]
    with open(out / "ablation.csv") as f:
        table = list(csv.DictReader(f))
    assert len(table) == 8 and list(table[0]) == list(train.ABLATION_COLUMNS)
    # every curriculum pre-training stopped at 8 sweeps is a warning
    unconverged = summary["approaches"]["curriculum"]["pretraining"]["unconverged_repetitions"]
    assert len([w for w in summary["warnings"] if "repetition" in w]) >= len(unconverged)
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
    curriculum = replace(train.EXPERIMENT_CURRICULUM, max_sweeps=8)
    one = list(train.iterate_repetitions(1, 4, 5, curriculum=curriculum))[0]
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
        (["--slip", "1.5"], "not in [0, 1]"),
        (["--position-noise", "-0.1"], "not in [0, inf]"),
        (["--sweep-exploration", "1,x"], "not a number"),
        (["--sweep-exploration", "1,1"], "repeats"),
        (["--max-sweeps", "0"], "less than 1"),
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
    status = train_command.main(
        ["--repetitions", "3", "--iterations", "2", "--out", str(tmp_path), "--quiet", *FAST]
    )
    assert status == 130
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["interrupted"] and summary["repetitions_completed"] == 1
    assert (tmp_path / "figure33.png").exists()
    assert len(list((tmp_path / "weights").iterdir())) == 2


class ScriptedAgent(ApproximateQAgent):
    """An agent that plays a fixed list of actions (and learns as usual)."""

    def __init__(self, actions):
        super().__init__(rng=np.random.default_rng(0))
        self.script = list(actions)

    def act(self, state, rng=None):
        return self.script.pop(0)


def test_the_ratio_counts_displacements_and_a_punished_move_twice():
    env = SupportSquareEnv(10)
    # From (1, 5), S enters the band (punished, back out: 2 displacements), then N, N.
    record = train.test_iteration(env, ScriptedAgent([4, 0, 0]), (1, 5), (3, 5))
    assert (record["steps"], record["penalty_hits"]) == (3, 1)
    assert record["ratio"] == 4 / 2  # not 3 / 2: a punished move counts two
    assert record["path_area"] == 0.0  # in and out of the band along the segment's line
    detour = train.test_iteration(env, ScriptedAgent([1, 7, 0]), (1, 5), (4, 5))
    assert detour["ratio"] == 1.0 and detour["path_area"] == pytest.approx(1.0)


def test_unconverged_pretraining_is_a_warning(tmp_path, capsys):
    args = ["--repetitions", "2", "--iterations", "1", "--out", str(tmp_path), "--quiet"]
    assert train_command.main([*args, "--max-sweeps", "1", "--sweep-exploration", "none"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["approaches"]["curriculum"]["pretraining"]["unconverged_repetitions"] == [0, 1]
    assert (
        len(summary["warnings"]) == 2 and "did not converge in 1 sweeps" in summary["warnings"][0]
    )
    err = capsys.readouterr().err
    assert err.count("warning: repetition") == 2
    assert "ablation" not in summary and not (tmp_path / "ablation.csv").exists()
