"""The folders are the architecture: imports follow the data's way, text -> Scene -> solver -> files."""
import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ORCHESTRATION = {"plan", "families", "compute", "run", "sweep", "cluster"}
# a stage and the parts of simulate it must not import
FORBIDDEN = {
    "scene": {"solvers", "output"} | ORCHESTRATION,
    "solvers": {"output"} | ORCHESTRATION,
    "output": {"scene", "solvers"} | ORCHESTRATION,
}


def imported_modules(path):
    """Absolute dotted names of every module a file imports (relative imports resolved)."""
    package = list(path.relative_to(ROOT).with_suffix("").parts[:-1])
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            module = ".".join(base + ([node.module] if node.module else []))
            names.add(module)
            names.update(f"{module}.{alias.name}" for alias in node.names)
    return names


def simulate_files(stage=None):
    folder = ROOT / "simulate" / stage if stage else ROOT / "simulate"
    return sorted(folder.rglob("*.py"))


@pytest.mark.parametrize("stage", sorted(FORBIDDEN))
def test_a_stage_imports_nothing_from_a_later_one(stage):
    offending = {}
    for path in simulate_files(stage):
        later = {name for name in imported_modules(path)
                 if name.startswith("simulate.") and name.split(".")[1] in FORBIDDEN[stage]}
        if later:
            offending[path.name] = sorted(later)
    assert offending == {}


def test_the_layout_helper_sees_relative_imports():
    """The judge above must be able to fail: a solver's own import of the scene stage is seen."""
    names = imported_modules(ROOT / "simulate" / "solvers" / "centerline.py")
    assert "simulate.scene.errors" in names and "simulate.solvers.spectral" in names


def test_simulate_never_imports_the_derivation_or_the_judges():
    offending = {path.relative_to(ROOT).as_posix(): sorted(name for name in imported_modules(path)
                                                          if name.split(".")[0] in {"derive", "checks", "rods", "bench"})
                 for path in simulate_files()}
    assert {path: names for path, names in offending.items() if names} == {}


def test_the_command_line_finds_the_bench_without_depending_on_it():
    for path in sorted((ROOT / "rods").glob("*.py")):  # no import of bench anywhere in rods/, in a function or not
        assert not any(name.split(".")[0] == "bench" for name in imported_modules(path)), path
    loaded = subprocess.run([sys.executable, "-c", "import sys, rods, rods.cli; print(sorted(m for m in sys.modules if m.split('.')[0] == 'bench'))"],
                            capture_output=True, text=True, check=True, cwd=ROOT).stdout.strip()
    assert loaded == "[]"


def test_each_sub_package_says_what_it_holds():
    for stage in FORBIDDEN:
        doc = ast.get_docstring(ast.parse((ROOT / "simulate" / stage / "__init__.py").read_text()))
        assert doc and len(doc.splitlines()) <= 2
