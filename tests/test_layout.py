"""The package's layers: imports point one way, and the Drake-free parts stay Drake-free."""

import ast
import subprocess
import sys
from pathlib import Path

import atlas_drake

PACKAGE = Path(atlas_drake.__file__).parent
#: Rank of each layer: a module may import the package's modules of its own rank or lower.
RANKS = {
    "validation": 0,
    "learning": 0,
    "robot": 1,
    "kinematics": 2,
    "control": 3,
    "safety": 3,
    "sensing": 3,
    "planning": 4,
    "analysis": 5,
    "sim": 6,
    "cli": 7,  # the command-line tools (app layer)
    "__main__": 7,  # python -m atlas_drake: the atlas-drake command
    # python -m atlas_drake.<command>: the same as atlas-drake <command>
    "run": 7,
    "train": 7,
    "exams": 7,
    "sweep": 7,
    "fragility": 7,
}
#: The top-level modules that only start a command of atlas_drake.cli.
COMMAND_SHIMS = ("__main__", "run", "train", "exams", "sweep", "fragility")


def _layer(module: str) -> str:
    """'atlas_drake.safety.system' -> 'safety'."""
    return module.split(".")[1]


def _imports(path: Path) -> set:
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
        elif isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
    return {m for m in out if m.startswith("atlas_drake.")}


def test_every_module_has_a_layer():
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE)
        if rel.name == "__init__.py" and len(rel.parts) == 1:
            continue
        assert rel.parts[0].removesuffix(".py") in RANKS, rel


def test_imports_point_down_the_layers():
    wrong = []
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE)
        if rel.name == "__init__.py" and len(rel.parts) == 1:
            continue
        own = RANKS[rel.parts[0].removesuffix(".py")]
        for module in _imports(path):
            if RANKS[_layer(module)] > own:
                wrong.append(f"{rel} imports {module}")
    assert not wrong, wrong


def test_layers_of_equal_rank_do_not_import_each_other():
    for a, b in (("control", "safety"), ("safety", "control")):
        for path in (PACKAGE / a).rglob("*.py"):
            assert not any(_layer(m) == b for m in _imports(path)), f"{path} imports {b}"


def _modules_after_import(module: str) -> list:
    code = f"import sys, {module}; print(sorted(m for m in sys.modules if m.startswith('pydrake')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return eval(out.stdout)  # a printed list of names


def test_plotting_imports_no_pydrake():
    assert _modules_after_import("atlas_drake.analysis.plots") == []
    assert _modules_after_import("atlas_drake.cli.plots_command") == []


def test_drake_free_vocabulary():
    for module in (
        "atlas_drake.robot.contact",
        "atlas_drake.planning.plan",
        "atlas_drake.planning.footsteps",
        "atlas_drake.safety.polygon",
        "atlas_drake.safety.status",
        "atlas_drake.learning",
    ):
        assert _modules_after_import(module) == [], module


def test_no_module_name_means_two_things():
    """Every module's file name is unique in the package, so no command module is the
    name twin of a library module; ``config`` is the same role (a layer's configuration
    dataclasses) in each layer that has one."""
    seen = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.stem not in ("__init__", "config"):
            seen.setdefault(path.stem, []).append(str(path.relative_to(PACKAGE)))
    assert {k: v for k, v in seen.items() if len(v) > 1} == {}


def test_command_modules_live_in_cli():
    """Top-level modules are the package's command shims (and ``validation``, the range
    checks every layer shares): each shim imports its command from atlas_drake.cli and
    holds no logic of its own (no function or class)."""
    for path in PACKAGE.glob("*.py"):
        if path.stem in ("__init__", "validation"):
            continue
        assert path.stem in COMMAND_SHIMS, path.name
        tree = ast.parse(path.read_text())
        assert not [n for n in tree.body if isinstance(n, ast.FunctionDef | ast.ClassDef)]
        assert all(m.startswith("atlas_drake.cli.") for m in _imports(path)), path.name
