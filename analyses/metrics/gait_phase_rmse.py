"""The `gait_phase_rmse` metric kind: RMSE overall and per gait phase, raw and offset-compensated, and its
Table 3-style CSV (seed 001 section 4.2, Table 3)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field

from analyses.metrics.rmse import unit_scale
from analyses.metrics.windows import check_gait, check_phases, where, window
from kneecosim.extension import NAME, LoadChecks, Metric, MetricValues, RunSignals, Window
from kneecosim.gait.phases import PHASES, gait_phases

_LABELS = ("overall", *PHASES)


class GaitPhaseRmseMetric(Metric):
    """RMSE overall and per gait phase of the reference trial (seed 001 Table 3): stance (heel strike to
    toe-off), swing flexion (toe-off to the recorded knee's swing peak), swing extension (peak to heel
    strike); raw, and with one constant offset removed (the mean error over the window; seed 001 section
    4.2 removes its 6.6° initial-posture offset)."""

    kind: Literal["gait_phase_rmse"]
    name: str = Field(pattern=NAME)
    signal: str
    reference: str
    gait: str = Field(pattern=NAME)
    unit: Literal["rad", "deg"] = "rad"
    strides: Window | None = None

    def signals(self) -> dict[str, str]:
        return {"signal": self.signal, "reference": self.reference}

    def check(self, load: LoadChecks, at: tuple[object, ...]) -> None:
        check_gait(load, (*at, "gait"), self.gait)
        check_phases(load, at, self.gait, self.strides)

    def entries(self) -> list[str]:
        return [f"{self.name}_offset"] + [f"{self.name}_{p}{c}" for p in _LABELS for c in ("", "_compensated")]

    def evaluate(self, run: RunSignals) -> MetricValues:
        """`<name>_overall` and `<name>_<phase>`, raw and `_compensated`, and `<name>_offset`: one constant
        removed from every phase, the mean error over the window (the constant that minimizes the overall
        RMSE). Seed 001 section 4.2 subtracts its measured 6.6° initial-posture offset from every phase's RMSE;
        a simulated prosthesis has no shock-damper offset, so the compensation here removes whatever constant
        bias the run has, and reports it. A phase without samples in the window is None, with the reason."""
        out = MetricValues()
        mask_window, why = window(self.strides, run)
        if why:
            for name in self.entries():
                out.put(name, None, why)
            return out
        signals = run.signals
        error = np.asarray(signals[self.signal], dtype=float) - np.asarray(signals[self.reference], dtype=float)
        phases = gait_phases(signals, self.gait)
        scale = unit_scale(self.unit)
        offset = float(np.mean(error[mask_window]))
        out.put(f"{self.name}_offset", offset * scale, "")
        masks = {"overall": mask_window, **{p: mask_window & phases[p] for p in PHASES}}
        for label, mask in masks.items():
            reason = f"no {label} samples of gait '{self.gait}' in {where(self.strides)}"
            e = error[mask]
            raw = float(np.sqrt(np.mean(e * e))) * scale if e.size else None
            comp = float(np.sqrt(np.mean((e - offset) ** 2))) * scale if e.size else None
            out.put(f"{self.name}_{label}", raw, reason)
            out.put(f"{self.name}_{label}_compensated", comp, reason)
        return out

    def write(self, values: Mapping[str, object], folder: Path) -> None:
        """`<name>.csv`: one row per phase, raw and compensated; an undefined value (None) is an empty cell."""

        def cell(value: object) -> str:
            return "" if value is None else f"{value:.4f}"

        lines = [f"phase,rmse_{self.unit},rmse_compensated_{self.unit}"]
        for label in _LABELS:
            raw, comp = values[f"{self.name}_{label}"], values[f"{self.name}_{label}_compensated"]
            lines.append(f"{label},{cell(raw)},{cell(comp)}")
        lines.append(f"offset,{cell(values[f'{self.name}_offset'])},")
        (folder / f"{self.name}.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
