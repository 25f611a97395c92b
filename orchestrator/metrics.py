"""Scenario metrics computed from recorded signals: RMSE (whole run, window, per stride), RMSE per gait
phase with offset compensation (seed 001 Table 3), and the fraction of time a command is saturated.

Every entry is a finite number or None, never NaN: a metric that is undefined (a window or phase with no
samples, a run without a complete stride) is None, and `MetricValues.undefined` says why, so that
summary.json stays strict JSON and a reader sees why a number is missing."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from orchestrator.scenario_schema import FromSource, GaitPhaseRmseMetric, RmseMetric, SaturationMetric

PHASES = ("stance", "swing_flexion", "swing_extension")

AnyMetric = RmseMetric | GaitPhaseRmseMetric | SaturationMetric
Value = float | list[float | None] | None


@dataclass
class MetricValues:
    """The summary entries of one metric: `values` (name -> a finite float, a per-stride list, or None
    where undefined) and `undefined` (name -> why that entry is None)."""

    values: dict[str, Value] = field(default_factory=dict)
    undefined: dict[str, str] = field(default_factory=dict)

    def put(self, name: str, value: float | None, reason: str) -> None:
        """Store a value, or None with `reason` when it is missing (or 'not finite' when it is NaN/Inf)."""
        if value is not None and math.isfinite(value):
            self.values[name] = float(value)
            return
        self.values[name] = None
        self.undefined[name] = reason if value is None else f"not finite ({value}): the signals hold NaN or Inf"


def rmse(signal: np.ndarray, reference: np.ndarray) -> float:
    """Root-mean-square difference of two equally sampled signals (NaN when they hold no sample)."""
    diff = np.asarray(signal, dtype=float) - np.asarray(reference, dtype=float)
    return float(np.sqrt(np.mean(diff * diff))) if diff.size else math.nan


def window_mask(strides: tuple[float, float] | None, times_s: np.ndarray, stride_s: float) -> np.ndarray:
    """Samples inside a [lo, hi] stride window, ends included (all samples without one); the one
    definition used by metrics, plots and the load-time check that a window is not empty."""
    if strides is None:
        return np.ones(times_s.size, dtype=bool)
    lo, hi = strides
    return (times_s >= lo * stride_s - 1e-12) & (times_s <= hi * stride_s + 1e-12)


def _where(strides: tuple[float, float] | None) -> str:
    """The window as the reasons name it."""
    return "the run" if strides is None else f"window [{strides[0]:g}, {strides[1]:g}] strides"


def _window(metric: AnyMetric, times_s: np.ndarray, stride_s: float | None) -> tuple[np.ndarray, str | None]:
    """The metric's window mask, and why its values are undefined (no gait for a stride window, no
    sample in the window) or None."""
    if metric.strides is not None and stride_s is None:
        return np.zeros(times_s.size, dtype=bool), "a stride window needs a gait reference"
    mask = window_mask(metric.strides, times_s, stride_s or 1.0)
    if not mask.any():
        end = f"{times_s[-1]:g} s" if times_s.size else "0 s"
        return mask, f"no samples in {_where(metric.strides)} (the run ends at {end})"
    return mask, None


def _scale(metric: RmseMetric | GaitPhaseRmseMetric) -> float:
    return math.degrees(1.0) if metric.unit == "deg" else 1.0


def rmse_metric(
    metric: RmseMetric, times_s: np.ndarray, signals: dict[str, np.ndarray], stride_s: float | None
) -> MetricValues:
    """The RMSE a metric asks for over its stride window (in the metric's unit), and its per-stride list."""
    out = MetricValues()
    mask, why = _window(metric, times_s, stride_s)
    value = None if why else rmse(signals[metric.signal][mask], signals[metric.reference][mask]) * _scale(metric)
    out.put(metric.name, value, why or "")
    if metric.per_stride:
        name = f"{metric.name}_per_stride"
        if stride_s is None:
            out.values[name], out.undefined[name] = None, "per_stride needs a gait reference"
        else:
            per, reason = rmse_per_stride(metric, times_s, signals, stride_s)
            out.values[name] = per
            if reason:
                out.undefined[name] = reason
    return out


def rmse_per_stride(
    metric: RmseMetric, times_s: np.ndarray, signals: dict[str, np.ndarray], stride_s: float
) -> tuple[list[float | None] | None, str | None]:
    """The metric's RMSE in every complete stride of the run (None for a stride without a finite value),
    and why entries, or the whole list (no complete stride), are missing."""
    n_strides = math.floor(times_s[-1] / stride_s + 1e-9) if times_s.size else 0
    if n_strides < 1:
        run = times_s[-1] / stride_s if times_s.size else 0.0
        return None, f"the run holds no complete stride ({run:.3g} strides)"
    out: list[float | None] = []
    missing: list[str] = []
    for k in range(n_strides):
        mask = (times_s >= k * stride_s - 1e-12) & (times_s < (k + 1) * stride_s - 1e-12)
        value = rmse(signals[metric.signal][mask], signals[metric.reference][mask]) * _scale(metric)
        out.append(value if math.isfinite(value) else None)
        if not math.isfinite(value):
            missing.append(f"stride {k}: " + ("no samples" if not mask.any() else "not finite"))
    return out, "; ".join(missing) or None


def gait_phases(signals: dict[str, np.ndarray], gait: str) -> dict[str, np.ndarray]:
    """Masks of the reference trial's phases: stance = heel strike to toe-off (the trial's force-plate
    event), swing flexion = toe-off to the recorded knee's largest flexion in that swing, swing extension
    = from there to the next heel strike (seed 001 Fig. 3b's three knee-pattern periods)."""
    stance = signals[f"{gait}.stance"] > 0.5
    stride = np.round(signals[f"{gait}.stride"]).astype(np.int64)
    knee = signals[f"{gait}.knee.phi"]
    flexion = np.zeros(stance.size, dtype=bool)
    swing = ~stance
    for k in np.unique(stride[swing]):
        idx = np.flatnonzero(swing & (stride == k))
        peak = idx[np.argmax(knee[idx])]
        flexion[idx[idx <= peak]] = True
    return {"stance": stance, "swing_flexion": flexion, "swing_extension": swing & ~flexion}


def gait_phase_rmse(
    metric: GaitPhaseRmseMetric, times_s: np.ndarray, signals: dict[str, np.ndarray], stride_s: float | None
) -> MetricValues:
    """`<name>_overall` and `<name>_<phase>`, raw and `_compensated`, and `<name>_offset`: one constant
    removed from every phase, the mean error over the window (the constant that minimizes the overall RMSE).
    Seed 001 section 4.2 subtracts its measured 6.6° initial-posture offset from every phase's RMSE; a
    simulated prosthesis has no shock-damper offset, so the compensation here removes whatever constant
    bias the run has, and reports it. A phase without samples in the window is None, with the reason."""
    out = MetricValues()
    window, why = _window(metric, times_s, stride_s)
    if why:
        for name in metric_names(metric):
            out.put(name, None, why)
        return out
    error = np.asarray(signals[metric.signal], dtype=float) - np.asarray(signals[metric.reference], dtype=float)
    phases = gait_phases(signals, metric.gait)
    scale = _scale(metric)
    offset = float(np.mean(error[window]))
    out.put(f"{metric.name}_offset", offset * scale, "")
    masks = {"overall": window, **{p: window & phases[p] for p in PHASES}}
    for label, mask in masks.items():
        reason = f"no {label} samples of gait '{metric.gait}' in {_where(metric.strides)}"
        e = error[mask]
        raw = float(np.sqrt(np.mean(e * e))) * scale if e.size else None
        comp = float(np.sqrt(np.mean((e - offset) ** 2))) * scale if e.size else None
        out.put(f"{metric.name}_{label}", raw, reason)
        out.put(f"{metric.name}_{label}_compensated", comp, reason)
    return out


def saturation(
    metric: SaturationMetric, times_s: np.ndarray, signals: dict[str, np.ndarray], stride_s: float | None
) -> MetricValues:
    """`<name>` (fraction of the window's samples at the limit) and, with a gait, `<name>_<phase>`
    (None for a phase without samples in the window, not 0)."""
    out = MetricValues()
    window, why = _window(metric, times_s, stride_s)
    value = np.abs(np.asarray(signals[metric.signal], dtype=float))
    if isinstance(metric.limit, FromSource):  # load_scenario replaces it by the number it names
        raise ValueError(f"metric {metric.name}: limit {{from: {metric.limit.from_}}} was not resolved at load")
    limit = signals[metric.limit] if isinstance(metric.limit, str) else np.full(value.size, metric.limit)
    at_limit = value >= np.abs(limit) * (1.0 - 1e-9)
    out.put(metric.name, None if why else float(np.mean(at_limit[window])), why or "")
    if metric.gait is not None:
        for label, mask in gait_phases(signals, metric.gait).items():
            sel = window & mask
            reason = why or f"no {label} samples of gait '{metric.gait}' in {_where(metric.strides)}"
            out.put(f"{metric.name}_{label}", float(np.mean(at_limit[sel])) if sel.any() else None, reason)
    return out


def metric_names(metric: AnyMetric) -> list[str]:
    """The float entries a metric adds to summary.json's `metrics`."""
    if isinstance(metric, RmseMetric):
        return [metric.name]
    if isinstance(metric, GaitPhaseRmseMetric):
        labels = ("overall", *PHASES)
        return [f"{metric.name}_offset"] + [f"{metric.name}_{p}{c}" for p in labels for c in ("", "_compensated")]
    return [metric.name] + ([f"{metric.name}_{p}" for p in PHASES] if metric.gait is not None else [])


def evaluate(
    metric: AnyMetric, times_s: np.ndarray, signals: dict[str, np.ndarray], stride_s: float | None
) -> MetricValues:
    """Every summary entry of one metric (finite or None) and, for each None, why."""
    if isinstance(metric, GaitPhaseRmseMetric):
        return gait_phase_rmse(metric, times_s, signals, stride_s)
    if isinstance(metric, SaturationMetric):
        return saturation(metric, times_s, signals, stride_s)
    return rmse_metric(metric, times_s, signals, stride_s)


def write_phase_table(metric: GaitPhaseRmseMetric, values: dict[str, object], path: Path) -> None:
    """The Table 3-style CSV of a gait_phase_rmse metric: one row per phase, raw and compensated; an
    undefined value (None) is an empty cell."""

    def cell(value: object) -> str:
        return "" if value is None else f"{value:.4f}"

    unit = metric.unit
    lines = [f"phase,rmse_{unit},rmse_compensated_{unit}"]
    for label in ("overall", *PHASES):
        raw, comp = values[f"{metric.name}_{label}"], values[f"{metric.name}_{label}_compensated"]
        lines.append(f"{label},{cell(raw)},{cell(comp)}")
    lines.append(f"offset,{cell(values[f'{metric.name}_offset'])},")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
