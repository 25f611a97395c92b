"""The knee PID on hand-worked cases: P at t=0, integral sum, derivative on measurement, clip, anti-windup."""

from __future__ import annotations

import numpy as np
import pytest

from controllers.prosthesis.pid import KneePid, KneePidFeedforward

DT = 1e-3


def pwm(pid: KneePid, t: float, target: float, phi: float, limit: float = 255.0) -> float:
    return float(pid.step(t, np.array([target, phi, limit]))[0])


def test_proportional_step_at_t0() -> None:
    pid = KneePid("pid", Kp=800.0, Ki=200.0, Kd=10.0)
    assert pwm(pid, 0.0, 0.1, 0.0) == pytest.approx(80.0)  # no dt yet: no integral, no derivative


def test_integral_accumulates_error_times_time() -> None:
    pid = KneePid("pid", Kp=0.0, Ki=100.0, Kd=0.0)
    out = [pwm(pid, k * DT, 0.1, 0.0) for k in range(1001)]
    assert out[0] == 0.0
    assert out[-1] == pytest.approx(100.0 * 0.1 * 1.0)  # Ki · e · 1 s


def test_derivative_acts_on_measurement_only() -> None:
    pid = KneePid("pid", Kp=0.0, Ki=0.0, Kd=10.0)
    pwm(pid, 0.0, 0.0, 0.0)
    assert pwm(pid, DT, 1.0, 0.0) == 0.0  # target jump: no kick
    assert pwm(pid, 2 * DT, 1.0, 0.001) == pytest.approx(-10.0)  # 1 rad/s of knee motion


def test_output_is_clipped_to_the_speed_limit_and_pwm_range() -> None:
    pid = KneePid("pid")
    assert pwm(pid, 0.0, 1.0, 0.0, limit=40.0) == 40.0
    pid.reset()
    assert pwm(pid, 0.0, -1.0, 0.0, limit=40.0) == -40.0
    pid.reset()
    assert pwm(pid, 0.0, 1.0, 0.0, limit=300.0) == 255.0
    pid.reset()
    assert pwm(pid, 0.0, 1.0, 0.0, limit=-5.0) == 0.0


def test_integral_is_frozen_while_saturated() -> None:
    for anti_windup, expected in ((1.0, 0.0), (0.0, 200.0 * 1.0 * 1.0)):
        pid = KneePid("pid", Kp=800.0, Ki=200.0, Kd=0.0, anti_windup=anti_windup)
        for k in range(1001):
            assert pwm(pid, k * DT, 1.0, 0.0, limit=100.0) == 100.0  # P alone is 800: saturated throughout
        assert pid.integral == pytest.approx(expected)


def overshoot(anti_windup: float) -> float:
    """Peak overshoot of a 1 rad step on an integrating knee (0.01 rad/s per PWM), limit 100 PWM."""
    pid = KneePid("pid", Kp=300.0, Ki=600.0, Kd=0.0, anti_windup=anti_windup)
    phi, peak = 0.0, 0.0
    for k in range(4000):
        phi += 0.01 * pwm(pid, k * DT, 1.0, phi, limit=100.0) * DT
        peak = max(peak, phi)
    return peak - 1.0


def test_anti_windup_limits_overshoot_after_saturation() -> None:
    with_aw, without = overshoot(1.0), overshoot(0.0)
    assert without > 0.2
    assert with_aw < 0.5 * without


def test_velocity_feedforward_adds_kv_times_target_rate_and_is_clipped() -> None:
    pid = KneePidFeedforward("pid", Kp=800.0, Ki=0.0, Kd=0.0, Kv=40.0)
    out = float(pid.step(0.0, np.array([0.2, 0.2, 255.0, 3.0]))[0])
    assert out == pytest.approx(120.0)  # zero error: the feedforward alone, 40 PWM·s/rad × 3 rad/s
    out = float(pid.step(DT, np.array([0.2, 0.1, 255.0, 3.0]))[0])
    assert out == pytest.approx(800.0 * 0.1 + 120.0)
    assert float(pid.step(2 * DT, np.array([0.2, 0.2, 100.0, 10.0]))[0]) == 100.0  # clipped to the limit


def test_feedforward_saturation_freezes_the_integral() -> None:
    pid = KneePidFeedforward("pid", Kp=0.0, Ki=1000.0, Kd=0.0, Kv=100.0)
    for k in range(100):
        pid.step(k * DT, np.array([0.1, 0.0, 255.0, 3.0]))  # feedforward 300 > 255: saturated
    assert pid.integral == 0.0  # conditional integration counts the feedforward in the saturation
