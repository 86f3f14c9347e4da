"""The exams command rejects bad arguments fast, with exit status 2 and one line."""

import subprocess
import sys

import pytest


def _exams(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "atlas_drake.exams", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.mark.parametrize(
    "args, fragment",
    [(("--only", "nosuch"), "nosuch"), (("--scenario", "/nonexistent.yaml"), "/nonexistent.yaml")],
)
def test_bad_input_exits_2_with_one_line(args, fragment):
    result = _exams(*args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error:") and fragment in lines[0]
    assert result.stdout == ""
