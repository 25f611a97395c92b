"""Seed 001's FSM on synthetic hips with closed-form events, and on every shipped WBDS trial. Its PWM full scale is
the Actuator's (conftest.py), as a scenario gives it; CA_knee is the one declared in knee_target.py."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from controllers.prosthesis.knee_target import CA_KNEE
from controllers.prosthesis.state_machine import STANCE, SWING_EXTENSION, SWING_FLEXION, ProsthesisStateMachine
from kneecosim.gait import GaitReference, load_shipped_trial, shipped_trials

TICK = 0.01  # 100 Hz, seed 001 section 2.2.2
A, PERIOD, OFFSET = 0.3, 1.2, 0.1
CA = float(CA_KNEE.default or math.nan)  # Eq. 1's gain, the FSM's default
Fsm = Callable[..., ProsthesisStateMachine]


@pytest.fixture
def fsm(pwm_full_scale: float) -> Fsm:
    """ProsthesisStateMachine("fsm", **values) with the Actuator's PWM full scale."""
    return lambda **values: ProsthesisStateMachine("fsm", pwm_max=pwm_full_scale, **values)


def run(fsm: ProsthesisStateMachine, t: np.ndarray, phi: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Rows of (state, threshold, knee_target, speed_limit), one per tick."""
    return np.array([fsm.step(float(a), np.array([b, c])) for a, b, c in zip(t, phi, w, strict=True)])


def state_changes(states: np.ndarray) -> str:
    s = states.astype(int)
    return "".join(str(v) for v in s[np.r_[True, np.diff(s) != 0]])


def sine(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    k = 2 * math.pi / PERIOD
    return OFFSET + A * np.sin(k * t), A * k * np.cos(k * t)


def test_phase_sequence_and_event_times_on_a_sinusoid(fsm: Fsm) -> None:
    t = np.arange(0.0, 6 * PERIOD, TICK)
    out = run(fsm(threshold_ratio=0.5), t, *sine(t))
    states = out[:, 0]
    assert state_changes(states) == "0" + "120" * 5 + "1"  # the run ends in the sixth swing flexion
    onsets = t[1:][(states[1:] == SWING_FLEXION) & (states[:-1] == STANCE)]
    ext = t[1:][(states[1:] == SWING_EXTENSION) & (states[:-1] == SWING_FLEXION)]
    # after the first stride T = hip_min + pp/2 = OFFSET: flexion right after the downward crossing of
    # the midline (t = T/2 + kT), extension right after the upward one (t = kT)
    np.testing.assert_allclose(onsets[2:], 0.5 * PERIOD + PERIOD * np.arange(2, 6), atol=2 * TICK)
    np.testing.assert_allclose(ext[2:], PERIOD * np.arange(3, 6), atol=2 * TICK)
    assert out[-1, 1] == pytest.approx(OFFSET, abs=1e-3)
    flex = out[t > 2 * PERIOD][out[t > 2 * PERIOD][:, 0] == SWING_FLEXION]
    np.testing.assert_allclose(flex[:, 2], CA * 2 * A, rtol=1e-3)  # Eq. 1
    np.testing.assert_allclose(flex[:, 3], 175.8 * 4 * A / PERIOD, rtol=0.03)  # Eq. 3, ω̄ = 4A/T
    assert np.all(out[states != SWING_FLEXION][:, 2] == 0.0)  # Eq. 6: straight outside swing flexion


def test_threshold_adapts_after_a_speed_change(fsm: Fsm) -> None:
    low, a1, t1, a2, t2 = -0.1, 0.3, 1.2, 0.2, 1.0
    t_switch = 3.75 * t1  # a hip minimum: angle low and velocity 0 on both sides
    t = np.arange(0.0, t_switch + 4 * t2, TICK)
    before, k1, k2 = t < t_switch, 2 * math.pi / t1, 2 * math.pi / t2
    arg = k2 * (t - t_switch) - math.pi / 2
    phi = np.where(before, low + a1 * (1 + np.sin(k1 * t)), low + a2 * (1 + np.sin(arg)))
    w = np.where(before, a1 * k1 * np.cos(k1 * t), a2 * k2 * np.cos(arg))
    out = run(fsm(threshold_ratio=0.5), t, phi, w)
    assert out[t < t_switch][-1, 1] == pytest.approx(low + a1, abs=1e-3)  # hip_min + pp/2
    assert out[-1, 1] == pytest.approx(low + a2, abs=1e-3)
    assert state_changes(out[:, 0]).endswith("120" * 6 + "1")
    late = out[(t > t_switch + 1.5 * t2) & (out[:, 0] == SWING_FLEXION)]
    np.testing.assert_allclose(late[:, 2], CA * 2 * a2, rtol=1e-3)
    np.testing.assert_allclose(late[:, 3], 175.8 * 4 * a2 / t2, rtol=0.03)


def test_timeout_straightens_the_knee_when_the_thigh_stops_in_swing_flexion(fsm: Fsm) -> None:
    t = np.arange(0.0, 6.0, TICK)
    phi, w = sine(t)
    t_hold = 2.5 * PERIOD + 0.1  # 0.1 s into the third swing flexion
    held = t >= t_hold
    phi[held], w[held] = phi[~held][-1], 0.0
    out = run(fsm(timeout=0.5, threshold_ratio=0.5), t, phi, w)
    assert out[~held][-1, 0] == SWING_FLEXION and out[~held][-1, 2] > 0.5
    straight = t[(out[:, 0] == STANCE) & held][0]
    assert straight == pytest.approx(t_hold + 0.5, abs=TICK + 1e-9)
    assert np.all(out[t >= straight][:, 2] == 0.0)
    assert np.all(out[t >= straight][:, 0] == STANCE)


@pytest.mark.parametrize(("subject", "trial"), shipped_trials())
def test_phase_sequence_and_timing_on_every_shipped_trial(subject: str, trial: str, fsm: Fsm) -> None:
    """Driven by the recorded thigh (what the socket IMU senses): every stride runs stance -> swing
    flexion -> swing extension -> stance, flexion is commanded in terminal stance (after mid-stance,
    before toe-off: heel-off, seed 001 section 2.1.1), extension after toe-off, stance before heel strike."""
    ref = GaitReference(load_shipped_trial(subject, trial))
    t = np.arange(0.0, 8 * ref.stride_s, TICK)
    sample = ref.sample(t)
    out = run(fsm(), t, sample["thigh_phi"], sample["thigh_w"])
    states, phase = out[:, 0], sample["phase"]
    changes = state_changes(states)
    assert changes[0] == "0"
    cycles = changes[1:]
    assert cycles == "120" * (len(cycles) // 3) + "120"[: len(cycles) % 3]
    assert cycles.count("1") >= 7  # one stance -> flexion -> extension -> stance per stride

    def onsets(a: int, b: int) -> np.ndarray:
        return phase[1:][(states[1:] == b) & (states[:-1] == a)][1:]  # the first stride learns the features

    toe_off = ref.toe_off_fraction
    flex, ext, stance = onsets(STANCE, SWING_FLEXION), onsets(SWING_FLEXION, SWING_EXTENSION), onsets(2, STANCE)
    print(
        f"\n{subject} {trial} onsets (fraction of the cycle): flexion {flex.min():.2f}-{flex.max():.2f}, "
        f"extension {ext.min():.2f}-{ext.max():.2f}, stance {stance.min():.2f}-{stance.max():.2f}"
    )
    assert np.all((flex > 0.33) & (flex < toe_off - 0.05)), (flex, toe_off)
    assert np.all((ext > toe_off) & (ext < 0.8)), (ext, toe_off)
    assert np.all((stance > 0.8) & (stance < 0.95)), stance
    # Section 3.1's "around half of Hip_pp" read literally (ratio 0.5) commands flexion in mid-stance instead
    half = run(fsm(threshold_ratio=0.5), t, sample["thigh_phi"], sample["thigh_w"])[:, 0]
    flex_half = phase[1:][(half[1:] == SWING_FLEXION) & (half[:-1] == STANCE)][1:]
    print(f"{subject} {trial} flexion onsets at threshold_ratio 0.5: {flex_half.min():.2f}-{flex_half.max():.2f}")
    assert np.all(flex_half < 0.33), flex_half


def test_a_terminal_swing_dip_is_not_a_stride(fsm: Fsm) -> None:
    """Fast walking's thigh dips a few degrees before its final maximum (Fukuchi T07): with the relative
    hysteresis the dip does not split the stride, so Hip_pp and the knee target stay whole."""
    t = np.arange(0.0, 8 * PERIOD, TICK)
    k = 2 * math.pi / PERIOD
    # a dip in the forward swing (0.9 of the cycle) makes a local maximum 4.4° above it before the final one
    dip = 0.15 * np.exp(-((((t % PERIOD) - 0.9 * PERIOD) / (0.03 * PERIOD)) ** 2))
    phi = OFFSET + A * np.cos(k * t) - dip
    w = np.gradient(phi, t)
    out = run(fsm(threshold_ratio=0.5), t, phi, w)
    flex = out[(t > 3 * PERIOD) & (out[:, 0] == SWING_FLEXION)]
    np.testing.assert_allclose(flex[:, 2], CA * 2 * A, rtol=0.02)
    single = run(fsm(threshold_ratio=0.5, hysteresis_ratio=0.0), t, phi, w)
    split = single[(t > 3 * PERIOD) & (single[:, 0] == SWING_FLEXION)]
    assert split[:, 2].min() < 0.5 * CA * 2 * A  # a fixed 2° hysteresis takes the dip for a stride
