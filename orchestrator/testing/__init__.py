"""Co-simulation regressions in pytest: the `kneecosim_run` and `assert_matches_golden` fixtures.

The pytest plug-in (`plugin.py`, entry point `pytest11: kneecosim`) is loaded by every pytest run of an
environment where kneecosim is installed, so this package imports nothing heavy until a fixture is used:
the names below are loaded on first access.

    def test_step(kneecosim_run, assert_matches_golden):
        run = kneecosim_run("scenarios/step.yaml", set=["ctl.k=2"], controllers=["my_controllers"])
        assert run.ok, run.error
        assert_matches_golden(run, signals=["body.phi"], metrics=["peak"], rtol=1e-9)

`pytest --kneecosim-update` writes or refreshes the golden files (`golden.py` describes their format).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from orchestrator.testing.golden import MatchGolden, compare_golden, make_golden
    from orchestrator.testing.runs import Event, RunScenario, ScenarioRun, run_for_test

__all__ = ["Event", "MatchGolden", "RunScenario", "ScenarioRun", "compare_golden", "make_golden", "run_for_test"]

_WHERE = {
    "Event": "runs",
    "RunScenario": "runs",
    "ScenarioRun": "runs",
    "run_for_test": "runs",
    "MatchGolden": "golden",
    "compare_golden": "golden",
    "make_golden": "golden",
}


def __getattr__(name: str) -> Any:
    """The public names, imported on first use (numpy and the engine only when a test asks for them)."""
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
