"""The `saturation` metric kind: the fraction of time a command sits at its limit, overall and per gait phase."""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from analyses.metrics.windows import check_gait, check_phases, where, window
from kneecosim.extension import NAME, FromSource, LoadChecks, Metric, MetricValues, RunSignals, Window
from kneecosim.gait.phases import PHASES, gait_phases


class SaturationMetric(Metric):
    """Fraction of time a command sits at its limit (|signal| >= limit·(1 − 1e-9)), overall and, with
    `gait`, per gait phase as in gait_phase_rmse; `limit` a number, another signal (e.g. a speed limit) or a
    component's value taken at load time as for a controller parameter (e.g. {from: act.pwm_full_scale})."""

    kind: Literal["saturation"]
    name: str = Field(pattern=NAME)
    signal: str
    limit: Annotated[float, Field(gt=0)] | str | FromSource
    gait: str | None = Field(default=None, pattern=NAME)
    strides: Window | None = None

    def signals(self) -> dict[str, str]:
        return {"signal": self.signal, **({"limit": self.limit} if isinstance(self.limit, str) else {})}

    def check(self, load: LoadChecks, at: tuple[object, ...]) -> None:
        if isinstance(self.limit, float) and not self.limit > 0.0:  # a {from:} value, resolved at load
            raise load.fail((*at, "limit"), f"the limit is {self.limit:g}; a limit must be > 0")
        if self.gait is not None:
            check_gait(load, (*at, "gait"), self.gait)
            check_phases(load, at, self.gait, self.strides)

    def entries(self) -> list[str]:
        return [self.name] + ([f"{self.name}_{p}" for p in PHASES] if self.gait is not None else [])

    def evaluate(self, run: RunSignals) -> MetricValues:
        """`<name>` (fraction of the window's samples at the limit) and, with a gait, `<name>_<phase>` (None
        for a phase without samples in the window, not 0)."""
        out = MetricValues()
        mask_window, why = window(self.strides, run)
        value = np.abs(np.asarray(run.signals[self.signal], dtype=float))
        if isinstance(self.limit, FromSource):  # load_scenario replaces it by the number it names
            raise ValueError(f"metric {self.name}: limit {{from: {self.limit.from_}}} was not resolved at load")
        limit = run.signals[self.limit] if isinstance(self.limit, str) else np.full(value.size, self.limit)
        at_limit = value >= np.abs(limit) * (1.0 - 1e-9)
        out.put(self.name, None if why else float(np.mean(at_limit[mask_window])), why or "")
        if self.gait is not None:
            for label, mask in gait_phases(run.signals, self.gait).items():
                sel = mask_window & mask
                reason = why or f"no {label} samples of gait '{self.gait}' in {where(self.strides)}"
                out.put(f"{self.name}_{label}", float(np.mean(at_limit[sel])) if sel.any() else None, reason)
        return out
