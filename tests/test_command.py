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


def test_the_exams_command_spells_the_librarys_names():
    from atlas_drake.sim import controller_exams

    assert exams_command.EXAMS == controller_exams.EXAMS
    assert exams_command.PUSH_MOMENTS == controller_exams.PUSH_MOMENTS


@pytest.mark.parametrize("command", list(main.COMMANDS))
def test_a_commands_help_imports_no_pydrake(command):
    code = (
        "import sys\nfrom atlas_drake.cli import main\n"
        f"try:\n    main.main([{command!r}, '--help'])\nexcept SystemExit:\n    pass\n"
        "print(sorted(m for m in sys.modules if m.startswith('pydrake')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "[]"


@pytest.mark.parametrize("shim", ["run", "train", "exams", "sweep", "fragility"])
def test_every_shim_keeps_its_prog_name(shim):
    result = _python_m(f"atlas_drake.{shim}", "--help")
    assert result.returncode == 0
    assert result.stdout.startswith(f"usage: python -m atlas_drake.{shim}")


def test_the_run_commands_choices_are_the_librarys():
    from atlas_drake.cli import run_command
    from atlas_drake.control.config import CONTROLLER_MODES
    from atlas_drake.planning.config import ACTION_MAPS

    assert run_command.ACTION_MAPS == ACTION_MAPS
    assert run_command.CONTROLLER_MODES == CONTROLLER_MODES


@pytest.mark.parametrize(
    "argv",
    [
        ["plots", "RUN", "--out", "/proc/atlas_drake_x"],
        ["traces", "export", "RUN", "--csv", "--out", "/proc/atlas_drake_x"],
    ],
)
def test_an_unwritable_out_folder_is_one_line_and_exit_2(argv, tmp_path):
    from atlas_drake.analysis.traces import Trace

    Trace({}, {}).save(tmp_path / "traces.npz")
    argv = [str(tmp_path) if a == "RUN" else a for a in argv]
    result = _python_m("atlas_drake", *argv)
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip().splitlines() == [result.stderr.strip()]
    assert "cannot write /proc/atlas_drake_x" in result.stderr
