"""A scenario run for a test: loaded and run as `kneecosim run` does, then read back from what it wrote.

The result holds what the run's folder holds — `summary.json` (status, metrics) and `run.mcap` (the
recorded signals, after `recording.select` and `recording.decimation`) — rather than the master's arrays,
so that a test pins what a user's result folder contains. The log writes every float as its repr, so the
signals read back are the run's float64 values bit for bit.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Protocol

import numpy as np

from orchestrator.errors import did_you_mean

EventKind = Literal["status", "error", "warning"]


@dataclass(frozen=True)
class Event:
    """One line of what a run reported: its status, the error that stopped it, or a warning."""

    kind: EventKind
    message: str


@dataclass(frozen=True)
class ScenarioRun:
    """A finished run: status, metrics and recorded signals ('component.port' -> values at times_s, SI units)."""

    scenario: Path
    name: str  # the scenario's name
    overrides: tuple[str, ...]
    folder: Path  # the result folder (run.mcap, summary.json, plots)
    status: str  # "ok" or "error"
    error: str | None
    metrics: dict[str, Any]
    times_s: np.ndarray
    signals: dict[str, np.ndarray]
    units: dict[str, str]
    events: tuple[Event, ...]
    summary: dict[str, Any]  # summary.json as written

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def warnings(self) -> list[str]:
        return [e.message for e in self.events if e.kind == "warning"]

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self.signals:
            hint = did_you_mean(name, self.signals)
            raise KeyError(f"run '{self.name}' recorded no signal '{name}'{hint}; recorded: {', '.join(self.signals)}")
        return self.signals[name]


class RunScenario(Protocol):
    """What the `kneecosim_run` fixture returns: run a scenario file (paths relative to the test's folder)."""

    def __call__(
        self, scenario: str | Path, set: Sequence[str] = (), controllers: Sequence[str | Path] = ()
    ) -> ScenarioRun: ...


def _events(
    summary: dict[str, Any], caught: list[warnings.WarningMessage], problems: Sequence[str]
) -> tuple[Event, ...]:
    """The run's status line, its error, the metrics it could not compute, and the warnings raised meanwhile."""
    events = [
        Event(
            "status",
            f"{summary['status']}: {summary['steps_done']} of {summary['steps']} steps of {summary['step_s']} s",
        )
    ]
    if summary.get("error"):
        events.append(Event("error", str(summary["error"])))
    for metric, reason in summary.get("metrics_undefined", {}).items():
        events.append(Event("warning", f"metric '{metric}' undefined: {reason}"))
    events += [Event("warning", f"{w.category.__name__}: {w.message}") for w in caught]
    events += [Event("warning", f"plug-in: {p}") for p in problems]
    return tuple(events)


def run_for_test(
    scenario: str | Path, out: Path, overrides: Sequence[str] = (), controller_dirs: Sequence[str | Path] = ()
) -> ScenarioRun:
    """Load (the `--set` language, the controller search path of `--controllers`), run into `out` and read
    the results back. A scenario that does not load raises ScenarioError; a run that stops with an error
    returns with status 'error' (its folder holds the log up to there)."""
    from orchestrator.errors import RunError
    from orchestrator.plugins import registry
    from orchestrator.recording import read_run
    from orchestrator.run import run_scenario
    from orchestrator.scenario import load_scenario

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        loaded = load_scenario(
            scenario, overrides=list(overrides), output_dir=out, controller_dirs=[Path(d) for d in controller_dirs]
        )
        try:
            folder = run_scenario(loaded).output_dir
        except RunError:
            folder = out  # the folder holds the finalized log and a summary with the error
    for w in caught:  # handed on, so that pytest's warning summary and filters still see them
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    log = read_run(folder / "run.mcap")
    times = [t for t in log.times.values()]
    times_s = times[0] if times else np.zeros(0)
    if any(not np.array_equal(t, times_s) for t in times):  # the recorder logs every channel at the same ticks
        raise RuntimeError(f"{folder / 'run.mcap'}: channels recorded at different times")
    signals = {name: log.signals[name] for name in sorted(log.signals)}
    return ScenarioRun(
        scenario=Path(scenario),
        name=str(summary["scenario"]),
        overrides=tuple(overrides),
        folder=folder,
        status=str(summary["status"]),
        error=summary.get("error"),
        metrics=dict(summary.get("metrics", {})),
        times_s=times_s,
        signals=signals,
        units={name: log.units[name] for name in signals},
        events=_events(summary, caught, registry().problems),
        summary=summary,
    )


class Runner:
    """The `kneecosim_run` callable: paths relative to the test's folder, one fresh result folder per run."""

    def __init__(self, base: Path, out_root: Path) -> None:
        self.base = base
        self.out_root = out_root
        self.runs: list[ScenarioRun] = []

    def _out(self, stem: str) -> Path:
        out = self.out_root / stem
        n = 1
        while out.exists():
            n += 1
            out = self.out_root / f"{stem}-{n}"
        return out

    def __call__(
        self, scenario: str | Path, set: Sequence[str] = (), controllers: Sequence[str | Path] = ()
    ) -> ScenarioRun:
        overrides = [set] if isinstance(set, str) else list(set)
        dirs = [controllers] if isinstance(controllers, str | Path) else list(controllers)
        file = self.base / scenario
        run = run_for_test(file, self._out(file.stem), overrides, [self.base / d for d in dirs])
        self.runs.append(run)
        return run
