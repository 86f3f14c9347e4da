"""The atlas-drake command: its subcommands, python -m atlas_drake, bad input."""

import subprocess
import sys

import pytest

from atlas_drake.cli import exams_command, main


def _python_m(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", *args], capture_output=True, text=True, timeout=120
    )


def test_help_lists_every_command_with_one_line():
    result = _python_m("atlas_drake", "--help")
    assert result.returncode == 0
    listed = {}
    for line in result.stdout.split("commands:\n")[1].splitlines():
        if line.startswith("  ") and line.split():
            name, text = line.split(maxsplit=1)
            listed[name] = text
    assert list(listed) == list(main.COMMANDS)
    assert all(listed.values())


@pytest.mark.parametrize("command", list(main.COMMANDS))
def test_each_command_has_its_help_under_its_name(command, capsys):
    with pytest.raises(SystemExit) as exit_:
        main.main([command, "--help"])
    assert exit_.value.code == 0
    assert f"usage: atlas-drake {command}" in capsys.readouterr().out


def test_python_m_atlas_drake_is_the_dispatcher():
    result = _python_m("atlas_drake", "run", "--steps", "0", "--out", "/nonexistent/x")
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == ["error: --steps must be at least 1"]


@pytest.mark.parametrize("argv", [[], ["nosuch"], ["--steps", "1"]])
def test_a_missing_or_unknown_command_is_one_line_and_exit_2(argv):
    result = _python_m("atlas_drake", *argv)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert result.stderr.startswith("error:") and "Traceback" not in result.stderr


def test_the_shims_keep_their_prog_names():
    result = _python_m("atlas_drake.run", "--help")
    assert result.returncode == 0 and result.stdout.startswith("usage: python -m atlas_drake.run")


def test_the_exams_command_spells_the_librarys_names():
    from atlas_drake.sim import controller_exams

    assert exams_command.EXAMS == controller_exams.EXAMS
    assert exams_command.PUSH_MOMENTS == controller_exams.PUSH_MOMENTS
