"""The dependency rules of DEVELOPERS.md, checked on the source: plants and controllers never import
the orchestrator or each other, controllers never read the wall clock, and the engine (orchestrator/) never
names a domain package: analyses/ reaches it only as a plug-in, and only tests and benchmarks import it."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from orchestrator import paths

FORBIDDEN = {
    "plants": {"orchestrator", "controllers", "analyses"},
    "controllers": {"orchestrator", "plants", "analyses"},
    "kneecosim": {"orchestrator", "plants", "controllers", "analyses"},
    "orchestrator": {"analyses"},  # catalog imports controllers to list them; FMUs come through plants.fmu
}
#: Who may import the analyses package besides itself (it may import every other package).
ANALYSES_USERS = {"tests", "benchmarks"}
#: Folders of the repository that hold no project source.
NOT_SOURCE = {".venv", "build", "results", ".git"}
WALL_CLOCK = {"time", "datetime", "timeit"}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module.split(".")[0])
    return found


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_dependencies_run_one_way(package: str) -> None:
    files = sorted((paths.ROOT / package).rglob("*.py"))
    assert files
    for path in files:
        bad = _imports(path) & FORBIDDEN[package]
        assert not bad, f"{path.relative_to(paths.ROOT)} imports {sorted(bad)}"


def test_controllers_never_read_the_wall_clock() -> None:
    for path in sorted((paths.ROOT / "controllers").rglob("*.py")):
        bad = _imports(path) & WALL_CLOCK
        assert not bad, f"{path.relative_to(paths.ROOT)} imports {sorted(bad)}: controllers get simulation time"


def test_only_tests_and_benchmarks_import_analyses() -> None:
    """Every Python file outside analyses/, tests/ and benchmarks/ (fmus/tools too) leaves analyses alone."""
    folders = [
        p
        for p in sorted(paths.ROOT.iterdir())
        if p.is_dir() and p.name not in NOT_SOURCE | ANALYSES_USERS | {"analyses"} and not p.name.startswith(".")
    ]
    files = [f for folder in folders for f in sorted(folder.rglob("*.py"))]
    assert any(f.is_relative_to(paths.ROOT / "orchestrator") for f in files)
    for path in files:
        assert "analyses" not in _imports(path), f"{path.relative_to(paths.ROOT)} imports analyses"
