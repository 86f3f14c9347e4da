"""The notebooks: committed without outputs, and each runs top to bottom in a fresh kernel.

Every notebook is executed with nbclient in a new IPython kernel started from this
interpreter (the ``python3`` kernel spec is pinned to ``sys.executable``, so the kernel
sees the package installed here), with ``ATLAS_DRAKE_QUICK=1`` (the notebooks shorten
their simulations and experiments) and a temporary working directory (run folders land
there). Any error in any cell fails the test.
"""

import json
import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

NOTEBOOK_DIR = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))
EXPECTED = (
    "01_atlas_and_computed_torque.ipynb",
    "02_training_the_agents.ipynb",
    "03_walking_and_traces.ipynb",
)
KERNEL_NAME = "python3"
CELL_TIMEOUT_S = 600


def test_the_notebooks_are_there():
    assert [p.name for p in NOTEBOOKS] == list(EXPECTED)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_committed_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    carrying = [
        i
        for i, cell in enumerate(nb.cells)
        if cell.cell_type == "code" and (cell.get("outputs") or cell.get("execution_count"))
    ]
    assert not carrying, (
        f"{path.name}: code cells {carrying} carry outputs or execution counts; "
        "clear them before committing (e.g. jupyter nbconvert --clear-output --inplace)"
    )


@pytest.fixture
def kernel_env(tmp_path, monkeypatch):
    """A ``python3`` kernel spec running this interpreter, first on JUPYTER_PATH."""
    spec_dir = tmp_path / "jupyter" / "kernels" / KERNEL_NAME
    spec_dir.mkdir(parents=True)
    spec = {
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "Python 3 (atlas_drake tests)",
        "language": "python",
    }
    (spec_dir / "kernel.json").write_text(json.dumps(spec))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path / "jupyter"))
    monkeypatch.setenv("ATLAS_DRAKE_QUICK", "1")
    work = tmp_path / "work"
    work.mkdir()
    return work


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_runs_top_to_bottom(path, kernel_env):
    nb = nbformat.read(path, as_version=4)
    # First, in the kernel: it is this interpreter's environment, in quick mode.
    check = nbformat.v4.new_code_cell(
        "import os, sys\n"
        f"assert sys.prefix == {sys.prefix!r}, sys.prefix\n"
        "assert os.environ.get('ATLAS_DRAKE_QUICK') == '1'"
    )
    check.pop("id", None)
    nb.cells.insert(0, check)
    client = NotebookClient(
        nb,
        timeout=CELL_TIMEOUT_S,
        kernel_name=KERNEL_NAME,
        resources={"metadata": {"path": str(kernel_env)}},
    )
    try:
        client.execute()
    except CellExecutionError as e:
        pytest.fail(f"{path.name} failed:\n{e}", pytrace=False)
    errors = [
        (i - 1, out.get("ename"))  # numbered as in the file, without the check cell
        for i, cell in enumerate(nb.cells)
        if cell.cell_type == "code"
        for out in cell.get("outputs", [])
        if out.get("output_type") == "error"
    ]
    assert not errors, f"{path.name}: error outputs in cells {errors}"
