"""Scenario metrics computed from recorded signals: RMSE (whole run, window, per stride), RMSE per gait
phase with offset compensation (seed 001 Table 3), and the fraction of time a command is saturated."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from orchestrator.scenario_schema import GaitPhaseRmseMetric, RmseMetric, SaturationMetric

PHASES = ("stance", "swing_flexion", "swing_extension")


def rmse(signal: np.ndarray, reference: np.ndarray) -> float:
    """Root-mean-square difference of two equally sampled signals."""
    diff = np.asarray(signal, dtype=float) - np.asarray(reference, dtype=float)
    return float(np.sqrt(np.mean(diff * diff)))


def _window(name: str, strides: tuple[float, float] | None, times_s: np.ndarray, stride_s: float | None) -> np.ndarray:
    """Samples inside a [lo, hi] stride window (all samples without one)."""
    if strides is None:
        return np.ones(times_s.size, dtype=bool)
    if stride_s is None:
        raise ValueError(f"metric {name}: a stride window needs a gait reference")
    lo, hi = strides
    return (times_s >= lo * stride_s - 1e-12) & (times_s <= hi * stride_s + 1e-12)


def rmse_metric(
    metric: RmseMetric, times_s: np.ndarray, signals: dict[str, np.ndarray], stride_s: float | None
) -> float:
    """The RMSE a metric asks for, over its stride window (in the metric's unit)."""
    mask = _window(metric.name, metric.strides, times_s, stride_s)
    value = rmse(signals[metric.signal][mask], signals[metric.reference][mask])
    return math.degrees(value) if metric.unit == "deg" else value


def rmse_per_stride(
    metric: RmseMetric, times_s: np.ndarray, signals: dict[str, np.ndarray], stride_s: float
) -> list[float]:
    """The metric's RMSE in every complete stride of the run."""
    n_strides = math.floor(times_s[-1] / stride_s + 1e-9)
    out = []
    for k in range(n_strides):
        mask = (times_s >= k * stride_s - 1e-12) & (times_s < (k + 1) * stride_s - 1e-12)
        value = rmse(signals[metric.signal][mask], signals[metric.reference][mask])
        out.append(math.degrees(value) if metric.unit == "deg" else value)
    return out


def gait_phases(signals: dict[str, np.ndarray], gait: str) -> dict[str, np.ndarray]:
    """Masks of the reference trial's phases: stance = heel strike to toe-off (the trial's force-plate
    event), swing flexion = toe-off to the recorded knee's largest flexion in that swing, swing extension
    = from there to the next heel strike (seed 001 Fig. 3b's three knee-pattern periods)."""
    stance = signals[f"{gait}.stance"] > 0.5
    stride = np.round(signals[f"{gait}.stride"]).astype(np.int64)
    knee = signals[f"{gait}.knee_phi"]
    flexion = np.zeros(stance.size, dtype=bool)
    swing = ~stance
    for k in np.unique(stride[swing]):
        idx = np.flatnonzero(swing & (stride == k))
        peak = idx[np.argmax(knee[idx])]
        flexion[idx[idx <= peak]] = True
    return {"stance": stance, "swing_flexion": flexion, "swing_extension": swing & ~flexion}


def gait_phase_rmse(
    metric: GaitPhaseRmseMetric, times_s: np.ndarray, signals: dict[str, np.ndarray], stride_s: float | None
) -> dict[str, float]:
    """`<name>_overall` and `<name>_<phase>`, raw and `_compensated`, and `<name>_offset`: one constant
    removed from every phase, the mean error over the window (the constant that minimizes the overall RMSE).
    Seed 001 section 4.2 subtracts its measured 6.6° initial-posture offset from every phase's RMSE; a
    simulated prosthesis has no shock-damper offset, so the compensation here removes whatever constant
    bias the run has, and reports it."""
    window = _window(metric.name, metric.strides, times_s, stride_s)
    error = np.asarray(signals[metric.signal], dtype=float) - np.asarray(signals[metric.reference], dtype=float)
    phases = gait_phases(signals, metric.gait)
    scale = math.degrees(1.0) if metric.unit == "deg" else 1.0
    offset = float(np.mean(error[window]))
    out: dict[str, float] = {f"{metric.name}_offset": offset * scale}
    masks = {"overall": window, **{p: window & phases[p] for p in PHASES}}
    for label, mask in masks.items():
        if not mask.any():
            raise ValueError(f"metric {metric.name}: no samples in phase {label} within the window")
        e = error[mask]
        out[f"{metric.name}_{label}"] = float(np.sqrt(np.mean(e * e))) * scale
        out[f"{metric.name}_{label}_compensated"] = float(np.sqrt(np.mean((e - offset) ** 2))) * scale
    return out


def saturation(
    metric: SaturationMetric, times_s: np.ndarray, signals: dict[str, np.ndarray], stride_s: float | None
) -> dict[str, float]:
    """`<name>` (fraction of the window's samples at the limit) and, with a gait, `<name>_<phase>`."""
    window = _window(metric.name, metric.strides, times_s, stride_s)
    value = np.abs(np.asarray(signals[metric.signal], dtype=float))
    limit = signals[metric.limit] if isinstance(metric.limit, str) else np.full(value.size, metric.limit)
    at_limit = value >= np.abs(limit) * (1.0 - 1e-9)
    out = {metric.name: float(np.mean(at_limit[window]))}
    if metric.gait is not None:
        for label, mask in gait_phases(signals, metric.gait).items():
            sel = window & mask
            out[f"{metric.name}_{label}"] = float(np.mean(at_limit[sel])) if sel.any() else 0.0
    return out


def metric_names(metric: RmseMetric | GaitPhaseRmseMetric | SaturationMetric) -> list[str]:
    """The float entries a metric adds to summary.json's `metrics`."""
    if isinstance(metric, RmseMetric):
        return [metric.name]
    if isinstance(metric, GaitPhaseRmseMetric):
        labels = ("overall", *PHASES)
        return [f"{metric.name}_offset"] + [f"{metric.name}_{p}{c}" for p in labels for c in ("", "_compensated")]
    return [metric.name] + ([f"{metric.name}_{p}" for p in PHASES] if metric.gait is not None else [])


def evaluate(
    metric: RmseMetric | GaitPhaseRmseMetric | SaturationMetric,
    times_s: np.ndarray,
    signals: dict[str, np.ndarray],
    stride_s: float | None,
) -> dict[str, float | list[float]]:
    """Every summary entry of one metric."""
    if isinstance(metric, GaitPhaseRmseMetric):
        return dict(gait_phase_rmse(metric, times_s, signals, stride_s))
    if isinstance(metric, SaturationMetric):
        return dict(saturation(metric, times_s, signals, stride_s))
    out: dict[str, float | list[float]] = {metric.name: rmse_metric(metric, times_s, signals, stride_s)}
    if metric.per_stride and stride_s is not None:
        out[f"{metric.name}_per_stride"] = rmse_per_stride(metric, times_s, signals, stride_s)
    return out


def write_phase_table(metric: GaitPhaseRmseMetric, values: dict[str, object], path: Path) -> None:
    """The Table 3-style CSV of a gait_phase_rmse metric: one row per phase, raw and compensated."""
    unit = metric.unit
    lines = [f"phase,rmse_{unit},rmse_compensated_{unit}"]
    for label in ("overall", *PHASES):
        raw, comp = values[f"{metric.name}_{label}"], values[f"{metric.name}_{label}_compensated"]
        lines.append(f"{label},{raw:.4f},{comp:.4f}")
    lines.append(f"offset,{values[f'{metric.name}_offset']:.4f},")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
