"""Gait-phase RMSE (seed 001 Table 3), offset compensation and saturation fractions on hand-built signals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from orchestrator.metrics import gait_phase_rmse, gait_phases, metric_names, saturation
from orchestrator.scenario_schema import GaitPhaseRmseMetric, SaturationMetric

STRIDE = 1.0
DT = 0.001


def gait_signals(n_strides: int = 3, toe_off: float = 0.6, peak: float = 0.72) -> dict[str, np.ndarray]:
    """A reference whose knee peaks at `peak` of each stride, stance before `toe_off`."""
    t = np.arange(0.0, n_strides * STRIDE, DT)
    phase = (t / STRIDE) % 1.0
    knee = 0.1 + 0.9 * np.exp(-(((phase - peak) / 0.08) ** 2))
    return {
        "t": t,
        "gait.phase": phase,
        "gait.stride": np.floor(t / STRIDE + 1e-12),
        "gait.stance": (phase < toe_off).astype(float),
        "gait.knee_phi": knee,
    }


def test_phases_follow_toe_off_and_the_recorded_knee_peak() -> None:
    sig = gait_signals()
    masks = gait_phases(sig, "gait")
    phase = sig["gait.phase"]
    np.testing.assert_array_equal(masks["stance"], phase < 0.6)
    np.testing.assert_array_equal(masks["swing_flexion"], (phase >= 0.6) & (phase <= 0.72 + 1e-9))
    np.testing.assert_array_equal(masks["swing_extension"], phase > 0.72 + 1e-9)
    total = masks["stance"].astype(int) + masks["swing_flexion"] + masks["swing_extension"]
    assert np.all(total == 1)  # the three phases tile the run


def test_phase_rmse_raw_and_compensated_against_hand_values() -> None:
    sig = gait_signals()
    phase = sig["gait.phase"]
    # error: +2° everywhere, plus 6° more in swing extension
    error = np.radians(2.0) + np.where(phase > 0.72 + 1e-9, np.radians(6.0), 0.0)
    sig["leg.knee.phi"] = sig["gait.knee_phi"] + error
    metric = GaitPhaseRmseMetric(
        kind="gait_phase_rmse", name="knee", signal="leg.knee.phi", reference="gait.knee_phi", gait="gait", unit="deg"
    )
    out = gait_phase_rmse(metric, sig["t"], sig, STRIDE)
    assert set(out) == set(metric_names(metric))
    assert out["knee_stance"] == pytest.approx(2.0, rel=1e-9)
    assert out["knee_swing_flexion"] == pytest.approx(2.0, rel=1e-9)
    assert out["knee_swing_extension"] == pytest.approx(8.0, rel=1e-9)
    frac_ext = np.mean(phase > 0.72 + 1e-9)
    offset = 2.0 + 6.0 * frac_ext
    assert out["knee_offset"] == pytest.approx(offset, rel=1e-9)  # the mean error: least-squares constant
    assert out["knee_stance_compensated"] == pytest.approx(abs(2.0 - offset), rel=1e-9)
    assert out["knee_swing_extension_compensated"] == pytest.approx(8.0 - offset, rel=1e-9)
    overall = math.sqrt(np.mean(np.degrees(error) ** 2))
    assert out["knee_overall"] == pytest.approx(overall, rel=1e-9)
    assert out["knee_overall_compensated"] < out["knee_overall"]


def test_stride_window_excludes_the_first_stride() -> None:
    sig = gait_signals()
    t = sig["t"]
    sig["leg.knee.phi"] = sig["gait.knee_phi"] + np.where(t < STRIDE, 1.0, 0.0)  # wrong only in stride 0
    metric = GaitPhaseRmseMetric(
        kind="gait_phase_rmse",
        name="k",
        signal="leg.knee.phi",
        reference="gait.knee_phi",
        gait="gait",
        strides=(1, 3),
    )
    out = gait_phase_rmse(metric, t, sig, STRIDE)
    assert out["k_overall"] == pytest.approx(0.0, abs=1e-3)  # one boundary sample of stride 0 at t = 1 s


def test_saturation_fraction_overall_and_per_phase() -> None:
    sig = gait_signals()
    phase = sig["gait.phase"]
    sig["pid.pwm"] = np.where(phase > 0.72 + 1e-9, -255.0, 100.0)  # saturated in swing extension only
    sig["fsm.limit"] = np.full(phase.size, 100.0)
    metric = SaturationMetric(kind="saturation", name="sat", signal="pid.pwm", limit=255.0, gait="gait")
    out = saturation(metric, sig["t"], sig, STRIDE)
    assert out["sat"] == pytest.approx(np.mean(phase > 0.72 + 1e-9))
    assert out["sat_swing_extension"] == 1.0
    assert out["sat_stance"] == 0.0 and out["sat_swing_flexion"] == 0.0
    at_signal = SaturationMetric(kind="saturation", name="s", signal="pid.pwm", limit="fsm.limit")
    assert saturation(at_signal, sig["t"], sig, STRIDE)["s"] == 1.0  # |pwm| >= its limit everywhere
