"""The built wheel holds every package of the tree (issue 28: a hand-typed package list
missed ``atlas_drake.sensing``, so a regular ``pip install .`` could not walk).

The wheel is built from a copy of the checkout (no build isolation: the environment's
setuptools, from the dev extras), so the work tree gets no ``build/`` or egg-info and a
stale ``build/`` there cannot hide a missing package.
"""

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Left out of the copy: what .gitignore ignores, and the repository itself.
IGNORED = (
    *(".git", "__pycache__", "*.pyc", "*.egg-info", "build", "dist", ".venv", "venv"),
    *("runs", ".pytest_cache", ".ruff_cache", ".ipynb_checkpoints", "bench_out"),
)


@pytest.fixture(scope="module")
def wheel_names(tmp_path_factory) -> set:
    tmp = tmp_path_factory.mktemp("packaging")
    source = tmp / "source"
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(*IGNORED))
    result = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(source), "--no-deps", "--no-build-isolation"]
        + ["--no-cache-dir", "--quiet", "--wheel-dir", str(tmp / "dist")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    (wheel,) = (tmp / "dist").glob("atlas_drake-*.whl")
    with zipfile.ZipFile(wheel) as archive:
        return set(archive.namelist())


def _files(folder: Path) -> list:
    """The files under ``folder`` (no caches), relative to it."""
    return sorted(
        p.relative_to(folder).as_posix()
        for p in folder.rglob("*")
        if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc"
    )


def test_every_folder_of_modules_is_a_package():
    """A folder of modules without an ``__init__.py`` imports from the tree (a namespace
    package) but find_packages leaves it out of the wheel."""
    folders = {p.parent for p in (ROOT / "atlas_drake").rglob("*.py")}
    folders = {f for f in folders if "__pycache__" not in f.parts}
    assert sorted(str(f) for f in folders if not (f / "__init__.py").is_file()) == []


def test_every_atlas_drake_package_is_in_the_wheel(wheel_names):
    """Every folder under atlas_drake/ with an ``__init__.py``, with all its modules."""
    packages = [p.parent for p in (ROOT / "atlas_drake").rglob("__init__.py")]
    assert ROOT / "atlas_drake" / "sensing" in packages  # the one issue 28 lost
    expected = [
        module.relative_to(ROOT).as_posix()
        for package in packages
        for module in package.glob("*.py")
    ]
    missing = sorted(name for name in expected if name not in wheel_names)
    assert not missing, f"not in the wheel: {missing}"


def test_the_models_package_and_its_data_are_in_the_wheel(wheel_names):
    """models/ installs as atlas_drake_models: its __init__.py and every data file."""
    models = _files(ROOT / "models")
    assert "__init__.py" in models and "atlas/urdf/atlas.urdf" in models
    missing = [f"atlas_drake_models/{name}" for name in models]
    missing = [name for name in missing if name not in wheel_names]
    assert not missing, f"not in the wheel: {missing}"


def test_the_wheel_installs_nothing_but_the_two_packages(wheel_names):
    tops = {name.split("/")[0] for name in wheel_names}
    tops = {name for name in tops if not name.endswith(".dist-info")}
    assert tops == {"atlas_drake", "atlas_drake_models"}, tops
