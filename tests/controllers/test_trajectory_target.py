"""Trajectory knee target: Eq. 1 on the template's swing, the timeout, the phase lead, and on every shipped
Fukuchi trial against the recorded knee and against seed 001's step target (pure signals, no actuator; the PWM
full scale passed on is the Actuator's, conftest.py)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from controllers.prosthesis.knee_target import CA_KNEE
from controllers.prosthesis.knee_template import KneeTemplate
from controllers.prosthesis.state_machine import ProsthesisStateMachine
from controllers.prosthesis.trajectory_target import TrajectoryKneeTarget
from kneecosim.gait import GaitReference, load_shipped_trial, shipped_trials

TICK = 1e-3  # 1 kHz, the controller's intended rate
FSM_TICK = 0.01  # 100 Hz, seed 001 section 2.2.2
TARGET, TARGET_W, PHASE, LIMIT, LOCKED, STRIDE = range(6)
A, C, PERIOD = 0.25, 0.05, 1.1
CA = float(CA_KNEE.default or math.nan)  # Eq. 1's gain, the target's default
Traj = Callable[..., TrajectoryKneeTarget]


@pytest.fixture
def traj(pwm_full_scale: float) -> Traj:
    """TrajectoryKneeTarget("traj", **values) with the Actuator's PWM full scale."""
    return lambda **values: TrajectoryKneeTarget("traj", pwm_max=pwm_full_scale, **values)


def run(ctrl: TrajectoryKneeTarget, t: np.ndarray, phi: np.ndarray, w: np.ndarray) -> np.ndarray:
    return np.array([ctrl.step(float(a), np.array([b, c])) for a, b, c in zip(t, phi, w, strict=True)])


def cosine(t: np.ndarray, a: float = A, period: float = PERIOD) -> tuple[np.ndarray, np.ndarray]:
    k = 2 * math.pi / period
    return C + a * np.cos(k * t), -a * k * np.sin(k * t)


def test_every_parameter_is_documented() -> None:
    for key, spec in TrajectoryKneeTarget.parameters.items():
        assert spec.unit and spec.description and spec.source, key
        assert spec.default is None or spec.min <= spec.default <= spec.max, key  # None: required
    assert [p.name for p in TrajectoryKneeTarget.inputs] == ["thigh.phi", "thigh.w"]
    assert [p.unit for p in TrajectoryKneeTarget.outputs] == ["rad", "rad/s", "1", "1", "1", "s"]


def test_template_swing_gain_sets_the_peak_and_keeps_stance_and_continuity() -> None:
    tpl = KneeTemplate.from_winter()
    assert math.degrees(tpl.peak) == pytest.approx(64.9, abs=0.1)
    assert tpl.swing_start == pytest.approx(0.40, abs=0.01) and math.degrees(tpl.floor) == pytest.approx(7.7, abs=0.1)
    gain = tpl.gain_for_peak(0.9)
    assert tpl.value(tpl.peak_phase, gain) == pytest.approx(0.9, abs=1e-9)
    grid = np.linspace(0.0, 1.0, 4001)[:-1]
    base = np.array([tpl.value(p) for p in grid])
    scaled = np.array([tpl.value(p, gain) for p in grid])
    stance = grid < tpl.swing_start
    np.testing.assert_array_equal(scaled[stance], base[stance])
    assert np.max(np.abs(np.diff(np.r_[scaled, scaled[0]]))) < 0.01  # continuous, also across 1 -> 0
    h = 1e-4
    for p in (0.1, 0.6, 0.72, 0.85):
        slope = (tpl.value(p + h, gain) - tpl.value(p - h, gain)) / (2 * h)
        assert tpl.slope(p, gain) == pytest.approx(slope, rel=2e-3, abs=2e-3)


@pytest.mark.parametrize(("amplitude", "peak"), [(0.25, CA * 0.5), (0.4, None)])
def test_swing_peak_follows_eq1_within_the_gain_clip(
    amplitude: float, peak: float | None, traj: Traj, pwm_full_scale: float
) -> None:
    """Thigh peak-to-peak 0.5 rad: A_knee = 1.8 × 0.5 = 0.9 rad. 0.8 rad would ask for 1.44 rad, more
    than the template's 1.132 rad, and gain_max = 1 keeps the template's peak."""
    t = np.arange(0.0, 5 * PERIOD, TICK)
    out = run(traj(), t, *cosine(t, a=amplitude))
    late = out[t >= 3 * PERIOD]
    expected = peak if peak is not None else KneeTemplate.from_winter().peak
    assert late[:, TARGET].max() == pytest.approx(expected, abs=2e-3)
    assert np.all(late[:, LIMIT] == pwm_full_scale) and np.all(late[:, LOCKED] == 1.0)
    assert late[-1, STRIDE] == pytest.approx(PERIOD, abs=1e-6)


def test_a_new_gain_never_makes_the_target_jump(traj: Traj) -> None:
    t = np.arange(0.0, 8 * PERIOD, TICK)
    phi, w = cosine(t)
    small = t >= 4 * PERIOD  # from a thigh maximum on, ±0.2 rad: A_knee = 1.8 × 0.4 rad
    phi2, w2 = cosine(t, a=0.2)
    phi[small], w[small] = phi2[small], w2[small]
    out = run(traj(), t, phi, w)
    steps = np.abs(np.diff(out[t >= PERIOD, TARGET]))
    assert steps.max() < 0.015  # rad per 1 ms tick: the template's own rate, no step
    assert out[t >= 6 * PERIOD, TARGET].max() == pytest.approx(CA * 0.4, abs=2e-3)


def test_stopped_thigh_straightens_the_knee_after_the_timeout_and_resumes_smoothly(traj: Traj) -> None:
    t = np.arange(0.0, 7.0, TICK)
    phi, w = cosine(t)
    t_stop, t_go = 2.7 * PERIOD, 2.7 * PERIOD + 2.0  # stop in swing flexion (phase ~0.7), walk on 2 s later
    still = (t >= t_stop) & (t < t_go)
    phi[still], w[still] = phi[t < t_stop][-1], 0.0
    go = t >= t_go
    phi[go], w[go] = cosine(t[go] - 2.0)
    ctrl = traj(timeout=0.5)
    out = run(ctrl, t, phi, w)
    before = out[t < t_stop][-1]
    assert before[TARGET] > 0.5  # flexed in swing when the thigh stops
    held = still & (t < t_stop + 0.5 - TICK)
    assert np.all(out[held, TARGET] > 0.3)  # held (the observer's clock runs on for hold_s = 0.1 s at most)
    straight = t[still & (out[:, TARGET] == 0.0)][0]
    assert straight == pytest.approx(t_stop + 0.5, abs=1.5 * TICK)
    assert np.all(out[still & (t >= straight), TARGET] == 0.0)
    assert np.all(out[still & (t >= straight), TARGET_W] == 0.0)
    assert np.ptp(out[still & (t >= t_stop + 0.2), PHASE]) == 0.0  # the phase holds
    after = out[go & (t < t_go + 0.5)]
    assert np.max(np.abs(np.diff(after[:, TARGET]))) < 0.02  # ramps back, no jump
    assert np.all(out[go & (t > t_go + 0.2), TARGET] > 0.0)


def test_a_thigh_at_rest_from_the_start_keeps_the_knee_straight(traj: Traj) -> None:
    t = np.arange(0.0, 3.0, TICK)
    out = run(traj(), t, np.full(t.size, 0.02), np.zeros(t.size))
    assert np.all(out[:, TARGET] == 0.0) and np.all(out[:, LOCKED] == 0.0)
    assert np.all(out[:, PHASE] == out[0, PHASE])


def test_phase_lead_advances_the_target_in_time(traj: Traj) -> None:
    """Anchors half a cycle apart and the portrait scaled for this sine: the phase is linear in time,
    so a lead of L seconds is the same target L seconds earlier."""
    exact = {
        "phase_at_max": 0.25, "phase_at_min": 0.75, "thigh_mid_initial": C, "thigh_half_initial": A,
        "w_forward_initial": A * 2 * math.pi / PERIOD, "w_backward_initial": A * 2 * math.pi / PERIOD,
        "stride_s_initial": PERIOD,
    }  # fmt: skip
    t = np.arange(0.0, 4 * PERIOD, TICK)
    phi, w = cosine(t)
    lag = run(traj(**exact), t, phi, w)
    lead = run(traj(phase_lead=0.05, **exact), t, phi, w)
    late = t >= 2 * PERIOD
    shift = round(0.05 / TICK)
    np.testing.assert_allclose(lead[late, TARGET][:-shift], lag[late, TARGET][shift:], atol=1e-6)
    np.testing.assert_allclose(lead[:, PHASE], lag[:, PHASE], atol=1e-12)  # the phase output has no lead


# --- real walking: every shipped Fukuchi trial -----------------------------------------------------

STRIDES, SKIP = 6, 2
#: Measured RMSE (deg) of the trajectory target and of seed 001's step target (FSM defaults, 100 Hz,
#: held) against the recorded knee, strides 3..6, right side, both driven by the same thigh angle and rate.
KNEE_RMSE_DEG = {  # trial: (trajectory, step)
    ("WBDS01", "T01"): (7.0, 27.9), ("WBDS01", "T03"): (5.0, 34.2), ("WBDS01", "T05"): (6.1, 37.9),
    ("WBDS01", "T07"): (5.7, 41.9), ("WBDS02", "T01"): (17.8, 40.7), ("WBDS02", "T03"): (14.0, 42.5),
    ("WBDS02", "T05"): (13.9, 40.9), ("WBDS02", "T07"): (9.9, 38.3), ("WBDS03", "T01"): (12.3, 27.5),
    ("WBDS03", "T03"): (12.6, 34.1), ("WBDS03", "T05"): (4.6, 37.0), ("WBDS03", "T07"): (5.0, 39.4),
    ("WBDS04", "T01"): (5.8, 27.9), ("WBDS04", "T03"): (9.6, 36.7), ("WBDS04", "T05"): (8.5, 37.8),
    ("WBDS04", "T07"): (7.2, 38.9),
}  # fmt: skip


def _trial_rmse(subject: str, trial: str, pwm_max: float) -> tuple[float, float, float]:
    """(trajectory target RMSE, step target RMSE, feedforward rate consistency RMS) for one trial."""
    ref = GaitReference(load_shipped_trial(subject, trial))
    t = np.arange(0.0, STRIDES * ref.stride_s, TICK)
    s = ref.sample(t)
    out = run(TrajectoryKneeTarget("traj", pwm_max=pwm_max), t, s["thigh_phi"], s["thigh_w"])
    keep = t >= SKIP * ref.stride_s
    traj = float(np.sqrt(np.mean((out[keep, TARGET] - s["knee_phi"][keep]) ** 2)))
    derivative = np.gradient(out[:, TARGET], t)
    consistency = float(np.sqrt(np.mean((out[keep, TARGET_W] - derivative[keep]) ** 2)))
    fsm = ProsthesisStateMachine("fsm", pwm_max=pwm_max)
    t_fsm = np.arange(0.0, STRIDES * ref.stride_s, FSM_TICK)
    s_fsm = ref.sample(t_fsm)
    fsm_in = zip(t_fsm, s_fsm["thigh_phi"], s_fsm["thigh_w"], strict=True)
    step = np.array([fsm.step(float(a), np.array([b, c]))[2] for a, b, c in fsm_in])
    held = step[np.minimum(np.floor(t / FSM_TICK + 1e-9).astype(int), step.size - 1)]
    step_rmse = float(np.sqrt(np.mean((held[keep] - s["knee_phi"][keep]) ** 2)))
    return math.degrees(traj), math.degrees(step_rmse), consistency


@pytest.fixture(scope="module")
def fukuchi(pwm_full_scale: float) -> dict[tuple[str, str], tuple[float, float, float]]:
    return {key: _trial_rmse(*key, pwm_full_scale) for key in shipped_trials()}


def test_the_table_covers_every_shipped_trial() -> None:
    assert sorted(KNEE_RMSE_DEG) == shipped_trials()


@pytest.mark.parametrize(("subject", "trial"), shipped_trials())
def test_knee_target_on_every_shipped_trial(
    subject: str, trial: str, fukuchi: dict[tuple[str, str], tuple[float, float, float]]
) -> None:
    traj, step, consistency = fukuchi[(subject, trial)]
    measured_traj, measured_step = KNEE_RMSE_DEG[(subject, trial)]
    assert traj <= 1.15 * measured_traj + 0.5, f"{subject} {trial}: trajectory target RMSE {traj:.2f}°"
    assert traj <= 0.5 * step, f"{subject} {trial}: {traj:.2f}° vs the step target's {step:.2f}°"
    assert step == pytest.approx(measured_step, rel=0.15)  # the comparison still measures the same FSM
    assert consistency < 0.05  # rad/s: knee_target_w is the target's own rate (measured <= 0.009)


def test_trajectory_target_against_the_step_target_on_average(
    fukuchi: dict[tuple[str, str], tuple[float, float, float]],
) -> None:
    """Measured: 9.1° mean RMSE (4.6-17.8°) against 36.5° (27.5-42.5°) for the step target."""
    traj = np.mean([v[0] for v in fukuchi.values()])
    step = np.mean([v[1] for v in fukuchi.values()])
    assert traj < 10.0 and step > 30.0
    assert traj < 0.3 * step
