"""A full knee trajectory as the knee target: Winter's knee at the thigh-portrait phase (issue 5, past seed 001).

Seed 001 steps the target between 0 and A_knee = CA_knee × Hip_pp (Eq. 1) and relies on the speed
limit to shape the motion. This controller instead follows a whole gait cycle: the phase comes from the
thigh IMU alone (`PhaseEstimator`), the knee from Winter's normal-cadence template, and Eq. 1 with the
last stride's thigh peak-to-peak sets the swing peak. Its rate output lets a PID add velocity
feedforward. A still thigh straightens the knee after `timeout`, as the FSM's timer does.

Intended rate 1 kHz, the PID's rate. Seed 001 generates its target at 100 Hz (section 2.2.2), which
suits a step that changes twice a stride; this target moves all the time (6 rad/s in swing at Winter's
stride, 10 rad/s at 0.7 s strides), and held at 100 Hz it differs from the 1 kHz target by 1.0° RMS on
the shipped Fukuchi trials (up to 1.9°), steps the PID would see. One tick costs about 7 µs.
"""

from __future__ import annotations

import numpy as np

from controllers.prosthesis.knee_target import CA_KNEE, PWM_MAX, STILL_TIMEOUT, STILL_W, knee_amplitude
from controllers.prosthesis.knee_template import KneeTemplate
from controllers.prosthesis.phase_estimator import PhaseEstimator, PortraitScale
from kneecosim.component import Controller, Parameter, Port

SEED = "seed 001"
WINTER = "Winter normal ensemble (data/gait/winter_normal), hip_flexion_r at its 1.1396 s stride"


class TrajectoryKneeTarget(Controller):
    """Thigh angle and rate in; knee target (rad), its rate (rad/s), gait phase and PWM limit out."""

    inputs = (
        Port("thigh.phi", "rad", "thigh IMU angle from vertical, + forward"),
        Port("thigh.w", "rad/s", "thigh IMU rate, + forward"),
    )
    outputs = (
        Port("knee_target", "rad", "knee target angle, + flexion"),
        Port("knee_target_w", "rad/s", "time derivative of the target along the template (feedforward)"),
        Port("phase", "1", "estimated gait phase, 0 = heel strike"),
        Port("speed_limit", "1", "actuator PWM magnitude limit: pwm_max, constant"),
        Port("locked", "1", "1 once the phase portrait is scaled by a measured stride"),
        Port("stride_s", "s", "duration of the last complete stride"),
    )
    parameters = {  # noqa: RUF012
        "CA_knee": CA_KNEE,
        "gain_min": Parameter(
            "1", 0.5, 0.0, 1.0, "smallest swing gain (swing excursion / template's)", "assumption: safety clip"
        ),
        "gain_max": Parameter(
            "1",
            1.0,
            1.0,
            3.0,
            "largest swing gain: Eq. 1 may only shrink the template's 65° swing peak",
            "assumption: Winter's 65° is near the top of walking swing peaks (59-69° at Fukuchi T05/T07)",
        ),
        "hip_pp_initial": Parameter(
            "rad", 0.5742, 0.0, 2.0, "thigh peak-to-peak before the first stride", f"{WINTER}: 32.9°"
        ),
        "phase_lead": Parameter(
            "s", 0.0, -0.1, 0.3, "time the target runs ahead of the estimated phase (actuator lag)", "user choice"
        ),
        "phase_at_max": Parameter("1", 0.8714, 0.0, 0.9999, "gait phase of the thigh maximum", WINTER),
        "phase_at_min": Parameter("1", 0.5286, 0.0, 0.9999, "gait phase of the thigh minimum", WINTER),
        "thigh_mid_initial": Parameter("rad", 0.0953, -1.0, 1.0, "thigh mid-range before the first stride", WINTER),
        "thigh_half_initial": Parameter("rad", 0.2871, 0.01, 1.0, "thigh half range before the first stride", WINTER),
        "w_forward_initial": Parameter(
            "rad/s", 2.707, 0.1, 20.0, "peak forward thigh rate before the first stride", WINTER
        ),
        "w_backward_initial": Parameter(
            "rad/s", 1.396, 0.1, 20.0, "peak backward thigh rate (magnitude) before the first stride", WINTER
        ),
        "stride_s_initial": Parameter("s", 1.1396, 0.2, 3.0, "stride time before the first stride", WINTER),
        "timeout": STILL_TIMEOUT,
        "still_w": STILL_W,
        "resume_s": Parameter(
            "s", 0.2, 1e-3, 5.0, "ramp from straight back to the template once the thigh moves", "assumption"
        ),
        "time_constant_s": Parameter(
            "s",
            0.2,
            0.0,
            5.0,
            "phase observer: pull toward the portrait phase (0 = portrait phase as is)",
            "assumption: an error decays to 1 % within one normal stride (Winter's 1.14 s)",
        ),
        "hold_s": Parameter(
            "s",
            0.1,
            0.0,
            5.0,
            "thigh still this long: the stride clock stops",
            "assumption: walking's |thigh.w| < 0.1 rad/s dips last 14 ms (Winter), at most 81 ms (Fukuchi)",
        ),
        "pwm_max": PWM_MAX,
    }

    def reset(self) -> None:
        v = self.values
        self.template = KneeTemplate.from_winter()
        self.estimator = PhaseEstimator(
            phase_at_max=v["phase_at_max"],
            phase_at_min=v["phase_at_min"],
            initial=PortraitScale(
                v["thigh_mid_initial"], v["thigh_half_initial"], v["w_forward_initial"], v["w_backward_initial"]
            ),
            initial_stride_s=v["stride_s_initial"],
            time_constant_s=v["time_constant_s"],
            still_w=v["still_w"],
            hold_s=v["hold_s"],
        )
        self.gain = self._gain(v["hip_pp_initial"])
        self._pending_gain: float | None = None
        self.engaged = 0.0  # 0 straight .. 1 template; a thigh that has not moved yet counts as still
        self._still_since: float | None = None
        self._t: float | None = None

    def _gain(self, hip_pp: float) -> float:
        """Swing gain from Eq. 1: A_knee = CA_knee × Hip_pp, clipped to [gain_min, gain_max]."""
        peak = knee_amplitude(hip_pp, self.values["CA_knee"])
        return min(max(self.template.gain_for_peak(peak), self.values["gain_min"]), self.values["gain_max"])

    def step(self, t: float, inputs: np.ndarray) -> np.ndarray:
        phi, w = float(inputs[0]), float(inputs[1])
        est = self.estimator
        phase = est.update(t, phi, w)
        if est.stride_closed and est.last_extremes is not None:
            lo, hi, _, _ = est.last_extremes
            self._pending_gain = self._gain(hi - lo)
        target_phase = (phase + self.values["phase_lead"] / est.stride_s) % 1.0
        # a new gain takes effect in stance, where it changes nothing, so the target never jumps
        if self._pending_gain is not None and not self.template.in_swing(target_phase):
            self.gain, self._pending_gain = self._pending_gain, None
        dt = 0.0 if self._t is None else t - self._t
        self._t = t
        ramp = self._engagement(t, w, dt)
        knee = self.template.value(target_phase, self.gain)
        knee_w = self.engaged * self.template.slope(target_phase, self.gain) * est.rate + ramp * knee
        return np.array([self.engaged * knee, knee_w, phase, self.values["pwm_max"], float(est.locked), est.stride_s])

    def _engagement(self, t: float, w: float, dt: float) -> float:
        """Update `engaged` (the FSM's timeout, then a ramp back); return its rate in 1/s."""
        if abs(w) >= self.values["still_w"]:
            self._still_since = None
            if self.engaged < 1.0 and dt > 0.0:
                before = self.engaged
                self.engaged = min(1.0, self.engaged + dt / self.values["resume_s"])
                return (self.engaged - before) / dt
            return 0.0
        if self._still_since is None:
            self._still_since = t
        if t - self._still_since >= self.values["timeout"]:
            self.engaged = 0.0
        return 0.0
