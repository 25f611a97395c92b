"""Tests of the periodic gait reference: fit, closure ramp, derivative consistency, periodicity, phase."""

from __future__ import annotations

import numpy as np
import pytest

from kneecosim.gait import (
    SIGNALS,
    GaitReference,
    WbdsTrial,
    central_diff2_4,
    central_diff_4,
    load_shipped_trial,
    remove_closure_ramp,
)


def _raw(trial: WbdsTrial) -> dict[str, np.ndarray]:
    return {
        "thigh_phi": trial.thigh_rad,
        "knee_phi": trial.knee_rad,
        "hip_phi": trial.hip_rad,
        "knee_tau": trial.knee_moment_Nm,
    }


@pytest.fixture(scope="module")
def reference() -> GaitReference:
    return GaitReference(load_shipped_trial("WBDS03", "T05"))


def test_attributes(reference: GaitReference) -> None:
    assert reference.stride_s == 1.195
    assert reference.toe_off_fraction == reference.trial.toe_off_fraction
    assert reference.start_phase == 0.0
    assert set(reference.closure_mismatch) == set(SIGNALS)
    assert reference.spline("knee_phi").k == 5


def test_spline_reproduces_the_ramp_corrected_samples(shipped_sides: list[WbdsTrial]) -> None:
    for trial in shipped_sides:
        ref = GaitReference(trial)
        out = ref.sample(ref.sample_times_s)
        for key in SIGNALS:
            corrected = _raw(trial)[key] - ref.closure_mismatch[key] * trial.phase
            assert np.max(np.abs(ref.cycle_samples[key] - corrected)) < 1e-12
            assert np.max(np.abs(out[key] - ref.cycle_samples[key])) < 1e-9, (trial.name, key)


def test_closure_mismatch(shipped_sides: list[WbdsTrial]) -> None:
    """The ramp removed is the file's end-to-start mismatch: below 0.01 rad for angles and 1 N·m for the knee
    moment on every trial side (`pytest -s` prints the largest)."""
    for key in SIGNALS:
        worst = max(abs(GaitReference(trial).closure_mismatch[key]) for trial in shipped_sides)
        print(f"\nlargest closure mismatch of {key}: {worst:.4f}", end="")
    for trial in shipped_sides:
        ref = GaitReference(trial)
        for key in SIGNALS:
            raw = _raw(trial)[key]
            assert ref.closure_mismatch[key] == pytest.approx(raw[-1] - raw[0], abs=1e-15)
            assert ref.cycle_samples[key][-1] == ref.cycle_samples[key][0]
            assert ref.cycle_samples[key][0] == raw[0]
            bound = 1.0 if key == "knee_tau" else 0.01
            assert abs(ref.closure_mismatch[key]) < bound, (trial.name, key)


def test_remove_closure_ramp_on_a_drifting_signal() -> None:
    phase = np.linspace(0.0, 1.0, 101)
    periodic = np.sin(2 * np.pi * phase)
    corrected, mismatch = remove_closure_ramp(phase, periodic + 0.2 * phase)
    assert mismatch == pytest.approx(0.2)
    assert np.allclose(corrected, periodic, atol=1e-15)


def test_velocity_and_acceleration_agree_with_central_differences(shipped_sides: list[WbdsTrial]) -> None:
    """Spline derivatives vs 4th-order differences of the same (ramp-corrected) 101 samples.

    Bounds (per trial side): max |velocity difference| 0.02 rad/s (thigh), 0.08 rad/s (knee), rms 0.012 rad/s,
    acceleration 3.5 rad/s^2, small against the peaks of walking; the largest differences sit early in the
    cycle of slow trials, where heel strike leaves a kink in the mean knee angle. `pytest -s` prints the
    largest of each.
    """
    worst: dict[str, float] = {}
    for trial in shipped_sides:
        ref = GaitReference(trial)
        out = ref.sample(ref.sample_times_s)
        h = trial.stride_s / 100.0
        for key, bound_w in (("thigh_phi", 0.02), ("knee_phi", 0.08)):
            prefix = key.split("_")[0]
            diff_w = out[prefix + "_w"] - central_diff_4(ref.cycle_samples[key], h)
            diff_a = out[prefix + "_a"] - central_diff2_4(ref.cycle_samples[key], h)
            for name, value in (
                (f"{key} velocity", np.max(np.abs(diff_w))),
                (f"{key} acceleration", np.max(np.abs(diff_a))),
            ):
                worst[name] = max(worst.get(name, 0.0), float(value))
            assert np.max(np.abs(diff_w)) < bound_w, (trial.name, trial.side, key)
            assert np.sqrt(np.mean(diff_w**2)) < 0.012, (trial.name, trial.side, key)
            assert np.max(np.abs(diff_a)) < 3.5, (trial.name, trial.side, key)
    print("\nlargest |spline - central difference|: " + ", ".join(f"{k} {v:.4f}" for k, v in worst.items()))


def test_velocity_and_acceleration_are_derivatives_of_the_angle(reference: GaitReference) -> None:
    t = np.linspace(-0.3, 3.0, 777)
    dt = 1e-5
    at = reference.sample(t)
    plus = reference.sample(t + dt)
    minus = reference.sample(t - dt)
    for prefix in ("thigh", "knee"):
        numeric_w = (plus[prefix + "_phi"] - minus[prefix + "_phi"]) / (2 * dt)
        numeric_a = (plus[prefix + "_w"] - minus[prefix + "_w"]) / (2 * dt)
        assert np.max(np.abs(numeric_w - at[prefix + "_w"])) < 1e-5
        assert np.max(np.abs(numeric_a - at[prefix + "_a"])) < 1e-3


def test_periodic_across_stride_boundaries(reference: GaitReference) -> None:
    period = reference.stride_s
    eps = 1e-9
    for k in range(1, 6):
        before = reference.sample(np.array([k * period - eps]))
        after = reference.sample(np.array([k * period + eps]))
        assert before["stride_index"][0] == k - 1 and after["stride_index"][0] == k
        for key in ("thigh_phi", "knee_phi", "hip_phi", "knee_tau", "thigh_w", "knee_w"):
            assert after[key][0] == pytest.approx(before[key][0], abs=1e-6), (k, key)
        for key in ("thigh_a", "knee_a"):
            assert after[key][0] == pytest.approx(before[key][0], abs=1e-4), (k, key)
    # Jerk is continuous too (quintic periodic spline), also at the seam.
    jerk = reference.spline("knee_phi", 3)
    assert float(jerk(period - eps)) == pytest.approx(float(jerk(eps)), rel=1e-5, abs=1e-3)
    t = np.linspace(0.0, period, 50)
    first, seventh = reference.sample(t), reference.sample(t + 7 * period)
    for key in ("knee_phi", "knee_w", "knee_a", "thigh_phi", "knee_tau"):
        assert np.allclose(first[key], seventh[key], atol=1e-9)


def test_phase_stride_index_and_stance(reference: GaitReference) -> None:
    period = reference.stride_s
    out = reference.sample(np.array([0.0, 0.5 * period, 2.5 * period, -0.25 * period]))
    assert np.allclose(out["phase"], [0.0, 0.5, 0.5, 0.75])
    assert out["stride_index"].tolist() == [0, 0, 2, -1]
    assert out["stride_index"].dtype.kind == "i"
    assert out["stance"].tolist() == [True, True, True, False]
    to = reference.toe_off_fraction
    edge = reference.sample(np.array([(to - 1e-6) * period, (to + 1e-6) * period]))
    assert edge["stance"].tolist() == [True, False]


def test_start_phase_shifts_the_cycle() -> None:
    trial = load_shipped_trial("WBDS03", "T05")
    base = GaitReference(trial)
    shifted = GaitReference(trial, start_phase=0.25)
    t = np.linspace(0.0, 2.0, 101)
    a, b = shifted.sample(t), base.sample(t + 0.25 * trial.stride_s)
    for key in ("knee_phi", "knee_w", "thigh_a", "knee_tau", "phase", "stance"):
        assert np.allclose(a[key], b[key], atol=1e-12), key
    assert shifted.sample(np.array(0.0))["phase"] == pytest.approx(0.25)
    for bad in (1.0, -0.1, float("nan")):
        with pytest.raises(ValueError, match="start_phase"):
            GaitReference(trial, start_phase=bad)


def test_output_shapes(reference: GaitReference) -> None:
    scalar = reference.sample(0.3)
    assert all(np.shape(v) == () for v in scalar.values())
    grid = reference.sample(np.zeros((3, 4)))
    assert set(grid) == {
        "thigh_phi",
        "thigh_w",
        "thigh_a",
        "thigh_j",
        "knee_phi",
        "knee_w",
        "knee_a",
        "knee_j",
        "knee_tau",
        "hip_phi",
        "phase",
        "stride_index",
        "stance",
    }
    assert all(v.shape == (3, 4) for v in grid.values())
    with pytest.raises(ValueError, match="finite"):
        reference.sample(np.array([0.0, np.nan]))


def test_reference_keeps_project_signs(reference: GaitReference) -> None:
    """Knee flexion + (peak in swing), knee moment flexion + (positive, i.e. flexor, in late swing)."""
    t = np.linspace(0.0, reference.stride_s, 2001, endpoint=False)
    out = reference.sample(t)
    swing = ~out["stance"]
    assert np.degrees(out["knee_phi"][swing].max()) > 55.0
    assert out["knee_tau"][out["phase"] > 0.85].max() > 0.0
    assert out["knee_phi"].argmax() == np.flatnonzero(swing)[0] + out["knee_phi"][swing].argmax()


def test_jerk_is_the_derivative_of_acceleration(reference: GaitReference) -> None:
    """thigh_j/knee_j (used by the FMUs for 3rd-order input extrapolation) match d(acceleration)/dt."""
    t = np.linspace(0.0, 3.0 * reference.stride_s, 2001)
    h = 1e-6
    ahead, behind, now = reference.sample(t + h), reference.sample(t - h), reference.sample(t)
    for prefix in ("thigh", "knee"):
        numeric = (ahead[prefix + "_a"] - behind[prefix + "_a"]) / (2 * h)
        scale = float(np.max(np.abs(now[prefix + "_j"])))
        assert scale > 10.0  # walking has jerk of order 1e2-1e3 rad/s^3: the signal is not trivially zero
        assert np.max(np.abs(numeric - now[prefix + "_j"])) < 1e-4 * scale
