"""python -m atlas_drake.run: bad input is a one-line error with exit status 2."""

import subprocess
import sys

import pytest


def _run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "atlas_drake.run", *args],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=cwd,
    )


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["--steps", "0"], "--steps"),
        (["--steps", "two"], "invalid int"),
        (["--action-map", "walkies"], "invalid choice"),
        (["--scenario", "/nonexistent/s.yaml"], "not found"),
        (["--weights", "/nonexistent/w.json"], "weights file not found"),
        (["--out", "/proc/atlas_drake_cannot_write_here"], "cannot write"),
        (["--goal", "1", "0", "500"], "gait.goal.yaw"),
        (["--goal", "1", "0"], "expected 3 arguments"),
        (["--goal", "1", "0", "0", "--steps", "3"], "exclude each other"),
    ],
)
def test_bad_input(args, fragment, tmp_path):
    r = _run(*args, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:") and fragment in lines[0], r.stderr
    assert not (tmp_path / "runs").exists()


def test_bad_scenario_value(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("gait: {action_map: hop}\n")
    r = _run("--scenario", str(bad), cwd=tmp_path)
    assert r.returncode == 2 and "gait.action_map" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("random_seed: -5", "random_seed"),
        ("model_url: /nonexistent.urdf", "model_url"),
        ("gait: {planner_period: 1e-9}", "gait.planner_period"),
        ("controller: {gains: {legs: {kp: .inf, kd: 1}}}", "controller.gains.legs.kp"),
        ("gait: {footsteps: {max_turn: 2.0}}", "gait.footsteps.max_turn"),
        ("gait: {goal: {x: 1, z: 2}}", "gait.goal.z"),
    ],
)
def test_bad_scenario_text_is_one_line_exit_2(text, fragment, tmp_path):
    result = _run("--scenario-text", text, "--out", str(tmp_path / "r"))
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], result.stderr


def test_a_push_on_a_body_the_plant_lacks_is_one_line_exit_2(tmp_path):
    text = "disturbances: [{time: 1.0, duration: 0.1, body: nose, force: [50, 0, 0]}]"
    result = _run("--scenario-text", text, "--out", str(tmp_path / "r"), "--quiet")
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip().splitlines() == [
        "error: disturbances[0].body: the plant has no body named 'nose'"
    ]
    assert not (tmp_path / "r" / "summary.json").exists()


def test_help():
    r = _run("--help")
    assert r.returncode == 0 and "--action-map" in r.stdout and "Exit status" in r.stdout


def test_ctrl_c_still_writes_the_run_folder(tmp_path):
    """SIGINT during the simulation: exit status 130 and everything logged is saved."""
    import json
    import signal

    scenario = tmp_path / "quick.yaml"
    scenario.write_text("gait: {pretrain: false, steps: 6}\n")
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "atlas_drake.run",
            "--scenario",
            str(scenario),
            "--out",
            str(out),
            "--no-replay",
            "--no-plots",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
        # As from a terminal: SIGINT at its default, whatever this process inherited (a
        # shell's background job, e.g. `nohup bash .ci/run &`, starts with it ignored,
        # and Python then installs no KeyboardInterrupt handler).
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    # The progress bar (one line per step and 5 s simulated when not on a terminal)
    # says the simulation runs; then interrupt it.
    for line in proc.stderr:
        if "steps 0/6" in line:
            break
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] and summary["end_reason"] == "interrupted"
    assert (out / "traces.npz").is_file() and (out / "weights.json").is_file()
