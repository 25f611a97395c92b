"""The gait studies' metric kinds (analyses/metrics): gait-phase RMSE (seed 001 Table 3), offset compensation,
saturation fractions and per-stride RMSE on hand-built signals."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from analyses.metrics.gait_phase_rmse import GaitPhaseRmseMetric
from analyses.metrics.rmse import RmseMetric
from analyses.metrics.saturation import SaturationMetric
from kneecosim.extension import Metric, MetricValues
from kneecosim.gait.phases import gait_phases
from orchestrator.metrics import RunData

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
        "gait.knee.phi": knee,
    }


def run_of(sig: dict[str, np.ndarray], stride_s: float | None = STRIDE) -> RunData:
    """The signals as a run whose strides last `stride_s` (None: a scenario without a gait reference)."""
    return RunData(sig["t"], sig, {"strides": stride_s})


def evaluate(metric: Metric, sig: dict[str, np.ndarray]) -> MetricValues:
    return metric.evaluate(run_of(sig))


def metric_names(metric: Metric) -> list[str]:
    return [*metric.entries(), *metric.list_entries()]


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
    sig["leg.knee.phi"] = sig["gait.knee.phi"] + error
    metric = GaitPhaseRmseMetric(
        kind="gait_phase_rmse", name="knee", signal="leg.knee.phi", reference="gait.knee.phi", gait="gait", unit="deg"
    )
    out = evaluate(metric, sig).values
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
    sig["leg.knee.phi"] = sig["gait.knee.phi"] + np.where(t < STRIDE, 1.0, 0.0)  # wrong only in stride 0
    metric = GaitPhaseRmseMetric(
        kind="gait_phase_rmse",
        name="k",
        signal="leg.knee.phi",
        reference="gait.knee.phi",
        gait="gait",
        strides=(1, 3),
    )
    out = evaluate(metric, sig).values
    assert out["k_overall"] == pytest.approx(0.0, abs=1e-3)  # one boundary sample of stride 0 at t = 1 s


def test_saturation_fraction_overall_and_per_phase() -> None:
    sig = gait_signals()
    phase = sig["gait.phase"]
    full = 200.0  # a PWM full scale (scenarios give the Actuator's: limit: {from: act.pwm_full_scale})
    sig["pid.pwm"] = np.where(phase > 0.72 + 1e-9, -full, 100.0)  # saturated in swing extension only
    sig["fsm.limit"] = np.full(phase.size, 100.0)
    metric = SaturationMetric(kind="saturation", name="sat", signal="pid.pwm", limit=full, gait="gait")
    out = evaluate(metric, sig).values
    assert out["sat"] == pytest.approx(np.mean(phase > 0.72 + 1e-9))
    assert out["sat_swing_extension"] == 1.0
    assert out["sat_stance"] == 0.0 and out["sat_swing_flexion"] == 0.0
    at_signal = SaturationMetric(kind="saturation", name="s", signal="pid.pwm", limit="fsm.limit")
    assert evaluate(at_signal, sig).values["s"] == 1.0  # |pwm| >= its limit everywhere


def _phase_metric(strides: tuple[float, float] | None) -> GaitPhaseRmseMetric:
    return GaitPhaseRmseMetric(
        kind="gait_phase_rmse",
        name="k",
        signal="leg.knee.phi",
        reference="gait.knee.phi",
        gait="gait",
        unit="deg",
        strides=strides,
    )


def test_a_phase_without_samples_is_none_with_a_reason(tmp_path: Path) -> None:
    """A window inside stance (strides 1.1-1.4, toe-off at 0.6): the swing phases are None, not 0 or NaN,
    each with why; stance and overall stay numbers; the phase table leaves those cells empty."""
    sig = gait_signals()
    sig["leg.knee.phi"] = sig["gait.knee.phi"] + 0.01
    metric = _phase_metric((1.1, 1.4))
    out = evaluate(metric, sig)
    assert set(out.values) == set(metric_names(metric))
    assert out.values["k_stance"] == pytest.approx(math.degrees(0.01))
    assert out.values["k_overall"] == pytest.approx(math.degrees(0.01))
    for name in ("k_swing_flexion", "k_swing_flexion_compensated", "k_swing_extension"):
        assert out.values[name] is None
        assert "no swing" in out.undefined[name] and "[1.1, 1.4] strides" in out.undefined[name]
    assert set(out.undefined) == {n for n, v in out.values.items() if v is None}
    sat = SaturationMetric(
        kind="saturation", name="s", signal="leg.knee.phi", limit=1.0, gait="gait", strides=(1.1, 1.4)
    )
    sat_out = evaluate(sat, sig)
    assert sat_out.values["s_swing_extension"] is None
    assert "no swing_extension" in sat_out.undefined["s_swing_extension"]
    assert sat_out.values["s_stance"] == 0.0
    table = tmp_path / "k.csv"
    metric.write(out.values, tmp_path)
    rows = dict(line.split(",", 1) for line in table.read_text().splitlines())
    assert rows["swing_flexion"] == "," and rows["stance"].count(",") == 1 and "nan" not in table.read_text()


def test_an_empty_window_is_none_everywhere_and_the_summary_is_strict_json() -> None:
    """A window after the end of the run, and a run shorter than a stride: every entry is None with a
    reason, and json.dumps(allow_nan=False) of all of them succeeds (no NaN anywhere)."""
    sig = gait_signals(n_strides=1)  # 0 .. 0.999 s: no complete stride either
    sig["leg.knee.phi"] = sig["gait.knee.phi"] + 0.01
    metrics = [
        _phase_metric((2, 10)),
        SaturationMetric(kind="saturation", name="s", signal="leg.knee.phi", limit=1.0, gait="gait", strides=(2, 10)),
        RmseMetric(kind="rmse", name="r", signal="leg.knee.phi", reference="gait.knee.phi", strides=(2, 10)),
        RmseMetric(kind="rmse", name="p", signal="leg.knee.phi", reference="gait.knee.phi", per_stride=True),
    ]
    values: dict[str, object] = {}
    undefined: dict[str, str] = {}
    for metric in metrics:
        out = evaluate(metric, sig)
        values |= out.values
        undefined |= out.undefined
    json.dumps({"metrics": values, "metrics_undefined": undefined}, allow_nan=False)
    assert values["p"] == pytest.approx(0.01)
    assert values["p_per_stride"] is None and "no complete stride" in undefined["p_per_stride"]
    for name in [*metric_names(metrics[0]), *metric_names(metrics[1]), "r"]:
        assert values[name] is None, name
        assert "no samples in window [2, 10] strides" in undefined[name]


def test_non_finite_signals_give_none_not_nan() -> None:
    """Hand-made signals holding NaN: the RMSE is None with 'not finite', never a float NaN."""
    sig = gait_signals()
    sig["leg.knee.phi"] = sig["gait.knee.phi"].copy()
    sig["leg.knee.phi"][1500] = math.nan  # in stride 1
    metric = RmseMetric(kind="rmse", name="r", signal="leg.knee.phi", reference="gait.knee.phi", per_stride=True)
    out = evaluate(metric, sig)
    assert out.values["r"] is None and "not finite" in out.undefined["r"]
    assert out.values["r_per_stride"] == [pytest.approx(0.0), None]  # stride 2 is not complete (ends at 2.999 s)
    assert "stride 1: not finite" in out.undefined["r_per_stride"]
    json.dumps(out.values, allow_nan=False)


def test_a_stride_window_without_a_gait_reference_is_none_with_a_reason() -> None:
    """A scenario whose strides the engine cannot define (no gait reference): None, and why, not a crash."""
    sig = gait_signals()
    sig["leg.knee.phi"] = sig["gait.knee.phi"] + 0.01
    metric = RmseMetric(kind="rmse", name="r", signal="leg.knee.phi", reference="gait.knee.phi", strides=(1, 2))
    out = metric.evaluate(run_of(sig, stride_s=None))
    assert out.values["r"] is None and "needs a gait reference" in out.undefined["r"]
