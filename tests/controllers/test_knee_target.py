"""Eqs. 1 and 3 of seed 001 on hand-worked numbers, the PWM clip of section 2.2.1 at the Actuator's full scale,
and the parameters the knee-target controllers share (declared once)."""

from __future__ import annotations

import math

import pytest

from controllers.prosthesis.knee_target import CA_KNEE, PWM_MAX, STILL_TIMEOUT, STILL_W, knee_amplitude, speed_limit
from controllers.prosthesis.pid import KneePid, KneePidFeedforward
from controllers.prosthesis.state_machine import ProsthesisStateMachine
from controllers.prosthesis.trajectory_target import TrajectoryKneeTarget


def test_knee_amplitude_is_ca_times_peak_to_peak() -> None:
    assert CA_KNEE.default == 1.8  # seed 001 section 3.1
    assert knee_amplitude(0.5, 1.8) == pytest.approx(0.9)
    assert knee_amplitude(0.0, 1.8) == 0.0


def test_shared_parameters_are_one_declaration() -> None:
    """CA_knee, the still timer and the PWM full scale are the same objects in every class's table."""
    for cls in (ProsthesisStateMachine, TrajectoryKneeTarget):
        assert cls.parameters["CA_knee"] is CA_KNEE
        assert cls.parameters["timeout"] is STILL_TIMEOUT and cls.parameters["still_w"] is STILL_W
    for cls in (ProsthesisStateMachine, TrajectoryKneeTarget, KneePid, KneePidFeedforward):
        assert cls.parameters["pwm_max"] is PWM_MAX
    assert PWM_MAX.default is None  # only the actuator knows it: {from: act.pwm_full_scale}


def test_speed_limit_reproduces_the_papers_worked_example(pwm_full_scale: float) -> None:
    hip_w_mean = math.radians(4.4) / 0.1  # 4.4° per 0.1 s = 0.768 rad/s
    assert speed_limit(hip_w_mean, 135.0 / hip_w_mean, pwm_full_scale) == pytest.approx(135.0)
    assert speed_limit(1.0, 175.8, pwm_full_scale) == pytest.approx(175.8)


def test_speed_limit_is_clipped_to_the_pwm_range(pwm_full_scale: float) -> None:
    assert pwm_full_scale < 2.0 * 175.8
    assert speed_limit(2.0, 175.8, pwm_full_scale) == pwm_full_scale
    assert speed_limit(-1.0, 175.8, pwm_full_scale) == 0.0
