"""The kneecosim pytest plug-in (entry point `pytest11: kneecosim`): fixtures for co-simulation regressions.

- `kneecosim_run(scenario, set=[...], controllers=[...])` runs a scenario file into the test's tmp_path and
  returns an `orchestrator.testing.ScenarioRun` (metrics, signals with units, status, events, folder).
- `assert_matches_golden(run, signals=[...], metrics=[...], rtol=..., atol=...)` compares it with
  `<test folder>/goldens/<test module>/<test name>.json` (format in orchestrator/testing/golden.py).
- `pytest --kneecosim-update` writes or refreshes those goldens instead of comparing, and lists them.

pytest loads this module in every run where kneecosim is installed, the project's own suite included, so it
imports only pytest and the standard library; the engine, numpy and matplotlib load when a fixture is used.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:
    from orchestrator.testing.golden import MatchGolden
    from orchestrator.testing.runs import RunScenario

UPDATE_OPTION = "--kneecosim-update"
_WRITTEN = pytest.StashKey[list[tuple[Path, str]]]()


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("kneecosim", "co-simulation regressions (kneecosim)")
    group.addoption(
        UPDATE_OPTION,
        action="store_true",
        default=False,
        help="write or refresh the golden files of assert_matches_golden instead of comparing with them",
    )


def pytest_configure(config: pytest.Config) -> None:
    config.stash[_WRITTEN] = []


@pytest.fixture
def kneecosim_run(request: pytest.FixtureRequest, tmp_path: Path) -> RunScenario:
    """Run a scenario (path relative to the test's folder; `set` as `--set`, `controllers` as `--controllers`
    folders) into tmp_path and return what it recorded."""
    from orchestrator.testing.runs import Runner

    return Runner(base=request.path.parent, out_root=tmp_path)


@pytest.fixture
def assert_matches_golden(request: pytest.FixtureRequest, tmp_path: Path) -> MatchGolden:
    """Compare a run with the golden beside the test; `pytest --kneecosim-update` writes it."""
    from orchestrator.testing.golden import GoldenChecker, update_command

    config = request.config
    node = request.node
    within = node.nodeid.split("::", 1)[1] if "::" in node.nodeid else node.name  # Class::test[param]
    test = re.sub(r"[^\w.-]", "_", within.replace("::", "."))
    invocation = config.invocation_params.dir
    return GoldenChecker(
        folder=request.path.parent / "goldens" / request.path.stem,
        test=test,
        command=update_command(node.nodeid, request.path, invocation),
        out_dir=tmp_path,
        shown_from=invocation,
        update=bool(config.getoption(UPDATE_OPTION)),
        record=lambda path, how: config.stash[_WRITTEN].append((path, how)),
    )


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter, config: pytest.Config) -> None:
    """With --kneecosim-update: which goldens were created, refreshed, or found unchanged."""
    if not config.getoption(UPDATE_OPTION):
        return
    written = config.stash.get(_WRITTEN, [])
    changed = [(path, how) for path, how in written if how != "unchanged"]
    terminalreporter.section("kneecosim goldens")
    for path, how in changed:
        terminalreporter.write_line(f"{how}: {path}")
    unchanged = len(written) - len(changed)
    terminalreporter.write_line(f"{len(changed)} golden file(s) written, {unchanged} unchanged")
