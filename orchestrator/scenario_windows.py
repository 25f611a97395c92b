"""What metric kinds and plot decorations may ask when a scenario loads (kneecosim.extension.LoadChecks), and
the windows of metrics and plots checked against the run: a window, a field named after its duration unit,
lies inside the run and holds samples, so that no metric is computed over an empty or shorter window than
its label says after the whole simulation. Each metric kind's own checks run here too."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel

from kneecosim.component import TimeSource
from kneecosim.extension import DurationUnit, window_mask
from orchestrator.errors import Checker, did_you_mean
from orchestrator.scenario_schema import Duration, ScenarioFile


@dataclass
class LoadContext:
    """The scenario's run as metric kinds and decorations see it at load (kneecosim.extension.LoadChecks)."""

    chk: Checker
    step_s: float
    n_steps: int
    duration: Duration
    sources: Mapping[str, TimeSource]
    kinds: Mapping[str, str]  # source name -> its component kind
    units: Mapping[str, DurationUnit]
    unit_s: Mapping[str, float | None]  # seconds per unit in this scenario

    def fail(self, path: tuple[object, ...], problem: str) -> Exception:
        return self.chk.fail(path, problem)

    def sources_of_kind(self, kind: str) -> list[str]:
        return [name for name in self.sources if self.kinds.get(name) == kind]

    def unit_seconds(self, unit: str) -> float | None:
        return 1.0 if unit == "seconds" else self.unit_s.get(unit)

    def suggest(self, name: str, allowed: list[str]) -> str:
        return did_you_mean(name, allowed)

    def _amount(self, amount: float, unit: str) -> str:
        singular = self.units[unit].singular if unit in self.units else unit
        return f"{amount:g} {singular if amount == 1 else unit}"

    def run_text(self, unit: str) -> str:
        end_s = self.n_steps * self.step_s
        given = self.duration.unit
        if given == unit:
            return f"{self._amount(self.duration.amount, unit)} = {end_s:.4g} s"
        per = self.unit_seconds(unit) or 1.0
        head = f"{end_s:.4g} s"
        if given != "seconds":
            head = f"{self._amount(self.duration.amount, given)} = {head}"
        return f"{head} = {end_s / per:.3g} {unit}"

    def lengthen(self, amount: float, unit: str) -> str:
        given = self.duration.unit
        if given == unit:
            return f"set duration.{unit} to {amount:g} or more"
        seconds = amount * (self.unit_seconds(unit) or 1.0)
        in_given = seconds / (self.unit_seconds(given) or 1.0)
        return f"set duration.{given} to {math.ceil(in_given * 1000.0) / 1000.0:g} or more"


def windows_of(item: BaseModel, units: Mapping[str, DurationUnit]) -> list[tuple[str, tuple[float, float]]]:
    """The windows a metric or plot sets: (unit, [first, last]) of each field named after a duration unit."""
    return [(u, w) for u in units if isinstance(w := getattr(item, u, None), tuple)]


def check_unit_defined(load: LoadContext, where: tuple[object, ...], item: BaseModel) -> None:
    """A window in a unit this scenario cannot define (no source for it) is refused where it is written."""
    for unit, _ in windows_of(item, load.units):
        if load.unit_seconds(unit) is None:
            raise load.fail((*where, unit), f"a {unit} window needs {load.units[unit].needs}")


def _check_window(load: LoadContext, where: tuple[object, ...], unit: str, window: tuple[float, float]) -> None:
    """The window ends inside the run and holds at least one of its steps."""
    h, n_steps = load.step_s, load.n_steps
    per = load.unit_seconds(unit)
    assert per is not None  # check_unit_defined ran first
    lo, hi = window
    shown = f"window [{lo:g}, {hi:g}] {unit}"
    if hi * per / h > n_steps + 1e-9:  # the tolerance of n_steps: a run of `hi` units is enough
        problem = f"{shown} ends after the run ({load.run_text(unit)}); {load.lengthen(hi, unit)}"
        raise load.fail((*where, unit), problem)
    if (hi - lo) * per < 2.0 * h:
        first, last = max(0, math.floor(lo * per / h) - 1), min(n_steps, math.ceil(hi * per / h) + 1)
        if not window_mask(window, np.arange(first, last + 1) * h, per).any():
            raise load.fail((*where, unit), f"{shown} holds no sample of the run's {h:g} s steps; widen it")


def check_windows(load: LoadContext, spec: ScenarioFile) -> None:
    """Every metric's and plot's window against the run, and each metric kind's own checks (a per-phase
    metric's window holding every phase, ...), in the scenario's order."""
    for k, metric in enumerate(spec.metrics):
        for unit, window in windows_of(metric, load.units):
            _check_window(load, ("metrics", k), unit, window)
        metric.check(load, ("metrics", k))
    for k, plot in enumerate(spec.plots):
        for unit, window in windows_of(plot, load.units):
            _check_window(load, ("plots", k), unit, window)
