"""The `rmse` metric kind: root-mean-square difference of two signals over the run or a stride window,
optionally per complete stride."""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import Field

from analyses.metrics.windows import STRIDES, check_complete_stride, window
from kneecosim.extension import NAME, LoadChecks, Metric, MetricValues, RunSignals, Window


def rmse(signal: np.ndarray, reference: np.ndarray) -> float:
    """Root-mean-square difference of two equally sampled signals (NaN when they hold no sample)."""
    diff = np.asarray(signal, dtype=float) - np.asarray(reference, dtype=float)
    return float(np.sqrt(np.mean(diff * diff))) if diff.size else math.nan


def unit_scale(unit: str) -> float:
    """Factor from rad to the metric's unit."""
    return math.degrees(1.0) if unit == "deg" else 1.0


class RmseMetric(Metric):
    """Root-mean-square difference of two signals, optionally over a window of strides."""

    kind: Literal["rmse"]
    name: str = Field(pattern=NAME)
    signal: str
    reference: str
    unit: Literal["rad", "deg"] = "rad"
    strides: Window | None = None
    per_stride: bool = False

    def signals(self) -> dict[str, str]:
        return {"signal": self.signal, "reference": self.reference}

    def check(self, load: LoadChecks, at: tuple[object, ...]) -> None:
        if self.per_stride:
            check_complete_stride(load, at)

    def entries(self) -> list[str]:
        return [self.name]

    def list_entries(self) -> list[str]:
        return [f"{self.name}_per_stride"] if self.per_stride else []

    def evaluate(self, run: RunSignals) -> MetricValues:
        """The RMSE over the stride window (in the metric's unit), and its per-stride list."""
        out = MetricValues()
        mask, why = window(self.strides, run)
        signals = run.signals
        value = None if why else rmse(signals[self.signal][mask], signals[self.reference][mask]) * unit_scale(self.unit)
        out.put(self.name, value, why or "")
        if self.per_stride:
            name = f"{self.name}_per_stride"
            stride_s = run.unit_seconds(STRIDES)
            if stride_s is None:
                out.values[name], out.undefined[name] = None, "per_stride needs a gait reference"
            else:
                per, reason = self.per_stride_values(run, stride_s)
                out.values[name] = per
                if reason:
                    out.undefined[name] = reason
        return out

    def per_stride_values(self, run: RunSignals, stride_s: float) -> tuple[list[float | None] | None, str | None]:
        """The RMSE in every complete stride of the run (None for a stride without a finite value), and why
        entries, or the whole list (no complete stride), are missing."""
        times_s = run.times_s
        n_strides = math.floor(times_s[-1] / stride_s + 1e-9) if times_s.size else 0
        if n_strides < 1:
            length = times_s[-1] / stride_s if times_s.size else 0.0
            return None, f"the run holds no complete stride ({length:.3g} strides)"
        out: list[float | None] = []
        missing: list[str] = []
        for k in range(n_strides):
            mask = (times_s >= k * stride_s - 1e-12) & (times_s < (k + 1) * stride_s - 1e-12)
            value = rmse(run.signals[self.signal][mask], run.signals[self.reference][mask]) * unit_scale(self.unit)
            out.append(value if math.isfinite(value) else None)
            if not math.isfinite(value):
                missing.append(f"stride {k}: " + ("no samples" if not mask.any() else "not finite"))
        return out, "; ".join(missing) or None
