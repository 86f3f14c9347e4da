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


def test_help():
    r = _run("--help")
    assert r.returncode == 0 and "--action-map" in r.stdout and "Exit status" in r.stdout
