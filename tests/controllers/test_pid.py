"""The knee PID on hand-worked cases: P at t=0, integral sum, derivative on measurement, clip, anti-windup. The
PWM full scale is the Actuator's (conftest.py), as a scenario gives it."""

from __future__ import annotations

import numpy as np
import pytest

from controllers.prosthesis.pid import KneePid, KneePidFeedforward

DT = 1e-3


def pwm(pid: KneePid, t: float, target: float, phi: float, limit: float | None = None) -> float:
    """One PID tick; the speed limit defaults to the PID's pwm_max (no speed limit of its own)."""
    m_lim = pid.values["pwm_max"] if limit is None else limit
    return float(pid.step(t, np.array([target, phi, m_lim]))[0])


def test_pwm_max_has_no_default() -> None:
    """Only the actuator knows its PWM full scale: a PID without it is refused, naming where it comes from."""
    with pytest.raises(ValueError, match=r"pwm_max has no default.*pwm_full_scale"):
        KneePid("pid")


def test_proportional_step_at_t0(pwm_full_scale: float) -> None:
    pid = KneePid("pid", Kp=800.0, Ki=200.0, Kd=10.0, pwm_max=pwm_full_scale)
    assert pwm(pid, 0.0, 0.1, 0.0) == pytest.approx(80.0)  # no dt yet: no integral, no derivative


def test_integral_accumulates_error_times_time(pwm_full_scale: float) -> None:
    pid = KneePid("pid", Kp=0.0, Ki=100.0, Kd=0.0, pwm_max=pwm_full_scale)
    out = [pwm(pid, k * DT, 0.1, 0.0) for k in range(1001)]
    assert out[0] == 0.0
    assert out[-1] == pytest.approx(100.0 * 0.1 * 1.0)  # Ki · e · 1 s


def test_derivative_acts_on_measurement_only(pwm_full_scale: float) -> None:
    pid = KneePid("pid", Kp=0.0, Ki=0.0, Kd=10.0, pwm_max=pwm_full_scale)
    pwm(pid, 0.0, 0.0, 0.0)
    assert pwm(pid, DT, 1.0, 0.0) == 0.0  # target jump: no kick
    assert pwm(pid, 2 * DT, 1.0, 0.001) == pytest.approx(-10.0)  # 1 rad/s of knee motion


def test_output_is_clipped_to_the_speed_limit_and_pwm_range(pwm_full_scale: float) -> None:
    pid = KneePid("pid", pwm_max=pwm_full_scale)
    assert pwm(pid, 0.0, 1.0, 0.0, limit=40.0) == 40.0
    pid.reset()
    assert pwm(pid, 0.0, -1.0, 0.0, limit=40.0) == -40.0
    pid.reset()
    assert pwm(pid, 0.0, 1.0, 0.0, limit=pwm_full_scale + 45.0) == pwm_full_scale
    pid.reset()
    assert pwm(pid, 0.0, -1.0, 0.0, limit=pwm_full_scale + 45.0) == -pwm_full_scale
    pid.reset()
    assert KneePid("pid", pwm_max=100.0).step(0.0, np.array([1.0, 0.0, 150.0]))[0] == 100.0  # any full scale
    pid.reset()
    assert pwm(pid, 0.0, 1.0, 0.0, limit=-5.0) == 0.0


def test_integral_is_frozen_while_saturated(pwm_full_scale: float) -> None:
    for anti_windup, expected in ((1.0, 0.0), (0.0, 200.0 * 1.0 * 1.0)):
        pid = KneePid("pid", Kp=800.0, Ki=200.0, Kd=0.0, anti_windup=anti_windup, pwm_max=pwm_full_scale)
        for k in range(1001):
            assert pwm(pid, k * DT, 1.0, 0.0, limit=100.0) == 100.0  # P alone is 800: saturated throughout
        assert pid.integral == pytest.approx(expected)


def overshoot(anti_windup: float, pwm_max: float) -> float:
    """Peak overshoot of a 1 rad step on an integrating knee (0.01 rad/s per PWM), limit 100 PWM."""
    pid = KneePid("pid", Kp=300.0, Ki=600.0, Kd=0.0, anti_windup=anti_windup, pwm_max=pwm_max)
    phi, peak = 0.0, 0.0
    for k in range(4000):
        phi += 0.01 * pwm(pid, k * DT, 1.0, phi, limit=100.0) * DT
        peak = max(peak, phi)
    return peak - 1.0


def test_anti_windup_limits_overshoot_after_saturation(pwm_full_scale: float) -> None:
    with_aw, without = overshoot(1.0, pwm_full_scale), overshoot(0.0, pwm_full_scale)
    assert without > 0.2
    assert with_aw < 0.5 * without


def test_velocity_feedforward_adds_kv_times_target_rate_and_is_clipped(pwm_full_scale: float) -> None:
    pid = KneePidFeedforward("pid", Kp=800.0, Ki=0.0, Kd=0.0, Kv=40.0, pwm_max=pwm_full_scale)
    assert pwm_full_scale > 800.0 * 0.1 + 120.0  # the cases below stay unclipped
    out = float(pid.step(0.0, np.array([0.2, 0.2, pwm_full_scale, 3.0]))[0])
    assert out == pytest.approx(120.0)  # zero error: the feedforward alone, 40 PWM·s/rad × 3 rad/s
    out = float(pid.step(DT, np.array([0.2, 0.1, pwm_full_scale, 3.0]))[0])
    assert out == pytest.approx(800.0 * 0.1 + 120.0)
    assert float(pid.step(2 * DT, np.array([0.2, 0.2, 100.0, 10.0]))[0]) == 100.0  # clipped to the limit


def test_feedforward_saturation_freezes_the_integral(pwm_full_scale: float) -> None:
    pid = KneePidFeedforward("pid", Kp=0.0, Ki=1000.0, Kd=0.0, Kv=100.0, pwm_max=pwm_full_scale)
    assert pwm_full_scale < 100.0 * 3.0  # the feedforward alone saturates
    for k in range(100):
        pid.step(k * DT, np.array([0.1, 0.0, pwm_full_scale, 3.0]))
    assert pid.integral == 0.0  # conditional integration counts the feedforward in the saturation
