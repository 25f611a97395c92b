"""Knee-angle PID of seed 001 (sections 2.2.2, 2.3): encoder angle to motor PWM, within the speed limit.

Derivative on the measurement (no kick when the target jumps), integral by backward Euler, and
anti-windup by conditional integration: the integral is frozen while the output is saturated and the
error would push it further into saturation. The output is clipped to ±min(pwm_max, speed_limit), pwm_max
being the actuator's PWM full scale (a scenario gives {from: act.pwm_full_scale}).
Meant to run at 1 kHz; the step is the difference of the simulation times it is called with.
`KneePidFeedforward` adds a velocity feedforward for targets that are trajectories, not steps.
"""

from __future__ import annotations

import numpy as np

from controllers.prosthesis.knee_target import PWM_MAX
from kneecosim.component import Controller, Parameter, Port


class KneePid(Controller):
    """PWM = Kp·e + Ki·∫e dt - Kd·dφ/dt, e = target - φ, clipped to the speed limit."""

    inputs: tuple[Port, ...] = (
        Port("knee_target", "rad", "knee target angle, + flexion"),
        Port("knee.phi", "rad", "encoder knee angle, + flexion"),
        Port("speed_limit", "1", "PWM magnitude limit M_lim"),
    )
    outputs = (Port("pwm", "1", "motor command in [-pwm_max, pwm_max], + flexes"),)
    parameters = {  # noqa: RUF012
        "Kp": Parameter("1/rad", 800.0, 0.0, 1e6, "proportional gain", "assumption: seed 001 gives no gains"),
        "Ki": Parameter("1/(rad.s)", 200.0, 0.0, 1e6, "integral gain", "assumption: seed 001 gives no gains"),
        "Kd": Parameter(
            "s/rad",
            1.0,
            0.0,
            1e6,
            "derivative gain, on the measurement",
            "assumption; at 10 one 12-bit encoder count moves the output 16.6 PWM and the loop limit-cycles at rest",
        ),
        "anti_windup": Parameter("1", 1.0, 0.0, 1.0, "1 conditional integration, 0 none (for comparison)", "design"),
        "pwm_max": PWM_MAX,
    }

    def reset(self) -> None:
        self.integral = 0.0  # PWM
        self._last: tuple[float, float] | None = None  # (t, knee.phi) of the previous call

    def feedforward(self, inputs: np.ndarray) -> float:
        """PWM added to the feedback terms before clipping (none for the plain PID)."""
        return 0.0

    def step(self, t: float, inputs: np.ndarray) -> np.ndarray:
        target, phi, m_lim = (float(v) for v in inputs[:3])
        limit = min(max(m_lim, 0.0), self.values["pwm_max"])
        error = target - phi
        dt = 0.0 if self._last is None else t - self._last[0]
        rate = (phi - self._last[1]) / dt if self._last is not None and dt > 0.0 else 0.0
        self._last = (t, phi)
        p = self.values["Kp"] * error
        d = -self.values["Kd"] * rate
        ff = self.feedforward(inputs)
        candidate = self.integral + self.values["Ki"] * error * dt
        unclipped = p + candidate + d + ff
        saturated = abs(unclipped) > limit and unclipped * error > 0.0
        if not (self.values["anti_windup"] and saturated):
            self.integral = candidate
        u = p + self.integral + d + ff
        return np.array([min(max(u, -limit), limit)])


class KneePidFeedforward(KneePid):
    """KneePid plus Kv × the target's velocity: the PWM whose back-EMF matches that knee speed, so the
    feedback only corrects the residual instead of lagging a moving target by Kv·ω/Kp."""

    inputs = (*KneePid.inputs, Port("knee_target_w", "rad/s", "target velocity, + flexion"))
    parameters = {  # noqa: RUF012
        **KneePid.parameters,
        "Kv": Parameter(
            "s/rad",
            0.0,
            0.0,
            1e4,
            "velocity feedforward, PWM per rad/s of target velocity",
            "the Actuator's pwm_per_knee_speed, k_e N(phi_nominal) / (V_supply / pwm_full_scale): a scenario "
            "writes {from: <actuator>.pwm_per_knee_speed}",
        ),
    }

    def feedforward(self, inputs: np.ndarray) -> float:
        return self.values["Kv"] * float(inputs[3])
