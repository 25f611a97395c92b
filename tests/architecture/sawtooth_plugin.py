"""A domain package written outside the project, as a user's would be: a `sawtooth` source kind, the duration
unit `teeth` (one period of the scenario's first sawtooth) and a metric kind `peak` with a window in teeth.
test_outside_kinds.py declares it through a temporary dist-info; nothing in orchestrator/ names any of it."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from kneecosim.component import Port, TimeSource
from kneecosim.extension import (
    NAME,
    DurationUnit,
    LoadChecks,
    Metric,
    MetricValues,
    Registrar,
    RunSignals,
    SourceConfig,
    SourceContext,
    Window,
    window_mask,
)


class SawtoothConfig(SourceConfig):
    """A sawtooth from 0 to `amplitude` every `period_s`."""

    kind: Literal["sawtooth"]
    amplitude: float
    period_s: Annotated[float, Field(gt=0)]


class Sawtooth(TimeSource):
    def __init__(self, name: str, config: SawtoothConfig) -> None:
        self.name, self.config = name, config
        self.outputs = (Port("y", "1", "amplitude * frac(t / period_s)"),)

    def sample(self, t: np.ndarray) -> np.ndarray:
        return (self.config.amplitude * np.mod(t / self.config.period_s, 1.0))[np.newaxis, :]

    def values(self) -> dict[str, float | None]:
        return {"amplitude": self.config.amplitude}

    def summary(self) -> dict[str, object]:
        return {"period_s": self.config.period_s}


def _build(name: str, config: SawtoothConfig, context: SourceContext) -> Sawtooth:
    if config.amplitude <= 0:
        raise context.fail(("amplitude",), "must be > 0")
    return Sawtooth(name, config)


def _tooth_s(sources: Mapping[str, TimeSource]) -> float | None:
    return next((s.config.period_s for s in sources.values() if isinstance(s, Sawtooth)), None)


class PeakMetric(Metric):
    """The largest sample of a signal over the run or a window of teeth, and the time it occurs."""

    kind: Literal["peak"]
    name: str = Field(pattern=NAME)
    signal: str
    teeth: Window | None = None
    at_least: float | None = None  # refused at load when the source's amplitude cannot reach it

    def signals(self) -> dict[str, str]:
        return {"signal": self.signal}

    def check(self, load: LoadChecks, at: tuple[object, ...]) -> None:
        source = load.sources.get(self.signal.split(".")[0])
        if self.at_least is not None and isinstance(source, Sawtooth) and source.config.amplitude < self.at_least:
            raise load.fail((*at, "at_least"), f"the sawtooth never reaches {self.at_least:g}")

    def entries(self) -> list[str]:
        return [self.name, f"{self.name}_t"]

    def evaluate(self, run: RunSignals) -> MetricValues:
        out = MetricValues()
        mask = window_mask(self.teeth, run.times_s, run.unit_seconds("teeth") or 1.0)
        values = run.signals[self.signal][mask]
        k = int(np.argmax(values))
        out.put(self.name, float(values[k]), "")
        out.put(f"{self.name}_t", float(run.times_s[mask][k]), "")
        return out


def register(registry: Registrar) -> None:
    registry.add_source_kind(SawtoothConfig, _build, summary_section="sawteeth")
    registry.add_duration_unit("teeth", DurationUnit("tooth", _tooth_s, "a sawtooth component"))
    registry.add_metric_kind(PeakMetric)
