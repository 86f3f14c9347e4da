"""The exams command rejects bad arguments fast, with exit status 2 and one line."""

import subprocess
import sys


def _exams(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "atlas_drake.exams", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_unknown_exam_exits_2_with_one_line():
    result = _exams("--only", "nosuch")
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error:") and "nosuch" in lines[0]
    assert result.stdout == ""


def test_missing_scenario_exits_2_with_one_line():
    result = _exams("--scenario", "/nonexistent.yaml")
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error:") and "/nonexistent.yaml" in lines[0]
    assert result.stdout == ""
