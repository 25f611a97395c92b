"""Seed 001's gait-phase finite-state machine (Fig. 5, Eqs. 4–6): it sets the knee target and speed limit.

STANCE -> SWING_FLEXION when the thigh swings backward, decelerates and is behind the threshold T
(heel-off, section 2.1.1): target CA_knee × Hip_pp, speed limit ω̄_hip × CM_lim (Eqs. 1, 3, 5, 6).
SWING_FLEXION -> SWING_EXTENSION when it swings forward, decelerates and is at or in front of T:
target 0, speed limit kept (Eqs. 5, 6). SWING_EXTENSION -> STANCE when the thigh turns backward after
its maximum (assumption: the paper's Fig. 5 is not in the text; heel strike is near the hip maximum).
A timeout returns SWING_FLEXION to STANCE, knee straight, when the thigh has been still that long
(section 2.2.2). T starts below 0 and after every stride becomes hip_min + threshold_ratio × Hip_pp of
that stride (section 3.1: updated every step cycle; read as a position within the swing, since the
threshold divides front from rear). Section 3.1's "around half of Hip_p-p" (ratio 0.5) puts the
swing-flexion command in mid-stance on thigh-from-vertical angles — at 0.17–0.28 of the cycle on the
shipped Fukuchi trials, before the heel leaves the ground — and the knee then flexes under a loaded leg;
section 2.1.1 wants it at heel-off. The default 0.1 was chosen on one training subject (WBDS01, four
speeds, ratios 0–0.5 in the closed loop) and is evaluated on the others (table in scenarios/README.md).
"""

from __future__ import annotations

import numpy as np

from controllers.prosthesis.hip_features import HipFeatureTracker
from controllers.prosthesis.knee_target import CA_KNEE, PWM_MAX, STILL_TIMEOUT, STILL_W, knee_amplitude, speed_limit
from kneecosim.component import Controller, Parameter, Port

STANCE = 0
SWING_FLEXION = 1
SWING_EXTENSION = 2

SEED = "seed 001"


class ProsthesisStateMachine(Controller):
    """Thigh angle and velocity in; gait state, threshold T, knee target (rad) and speed limit (PWM) out.

    Meant to run at 100 Hz (seed 001 section 2.2.2); deceleration (Eq. 4) is read from the change of
    thigh.w between consecutive ticks: |ω| decreasing, i.e. ω·Δω < 0.
    """

    inputs = (
        Port("thigh.phi", "rad", "thigh IMU angle from vertical (seed 001's hip angle), + forward"),
        Port("thigh.w", "rad/s", "thigh IMU rate (seed 001's hip velocity), + forward swing"),
    )
    outputs = (
        Port("state", "1", "0 stance, 1 swing flexion, 2 swing extension"),
        Port("threshold", "rad", "front/rear threshold T"),
        Port("knee_target", "rad", "knee target angle, + flexion"),
        Port("speed_limit", "1", "actuator PWM magnitude limit M_lim"),
    )
    parameters = {  # noqa: RUF012
        "CA_knee": CA_KNEE,
        "CM_lim": Parameter(
            "s/rad",
            175.8,
            0.0,
            1e4,
            "PWM per rad/s of mean forward hip velocity",
            f"{SEED} Eq. 2 worked example: 135 PWM / (4.4° per 0.1 s = 0.768 rad/s)",
        ),
        "threshold_initial": Parameter(
            "rad", -0.035, -1.0, 1.0, "T before the first stride", f"{SEED} section 2.1.1: below 0; -2° assumption"
        ),
        "threshold_ratio": Parameter(
            "1",
            0.1,
            0.0,
            1.0,
            "T above hip_min, per Hip_pp",
            f"{SEED} section 3.1 (adaptive T); 0.1 chosen on WBDS01 in the closed loop (0.5 fires in mid-stance)",
        ),
        "hip_pp_initial": Parameter(
            "rad", 0.6, 0.0, 2.0, "Hip_pp before the first stride", "assumption: ~35°, WBDS walking hip range"
        ),
        "hip_w_mean_initial": Parameter(
            "rad/s", 0.77, 0.0, 20.0, "ω̄_hip before the first stride", f"{SEED} Eq. 2 example (4.4° per 0.1 s)"
        ),
        "timeout": STILL_TIMEOUT,
        "still_w": STILL_W,
        "hysteresis": Parameter("rad", 0.035, 1e-4, 1.0, "extremum confirmation for stride detection", "assumption"),
        "hysteresis_ratio": Parameter(
            "1",
            0.25,
            0.0,
            0.9,
            "extremum confirmation per last Hip_pp (the larger of the two applies)",
            "assumption: terminal-swing thigh dips reach 3-5° of a 40° swing in fast walking (Fukuchi T07)",
        ),
        "pwm_max": PWM_MAX,
    }

    def reset(self) -> None:
        self.features = HipFeatureTracker(self.values["hysteresis"], self.values["hysteresis_ratio"])
        self.state = STANCE
        self.threshold = self.values["threshold_initial"]
        self.target = 0.0
        self.limit = speed_limit(self.values["hip_w_mean_initial"], self.values["CM_lim"], self.values["pwm_max"])
        self._w_prev: float | None = None
        self._still_since: float | None = None

    def step(self, t: float, inputs: np.ndarray) -> np.ndarray:
        phi, w = float(inputs[0]), float(inputs[1])
        if self.features.update(t, phi):
            last = self.features.last
            assert last is not None
            self.threshold = last.hip_min + self.values["threshold_ratio"] * last.hip_pp
        decel = self._w_prev is not None and w * (w - self._w_prev) < 0.0
        self._w_prev = w
        self._transition(t, phi, w, decel)
        return np.array([float(self.state), self.threshold, self.target, self.limit])

    def _transition(self, t: float, phi: float, w: float, decel: bool) -> None:
        if self.state == STANCE and decel and w < 0.0 and phi < self.threshold:
            last = self.features.last
            hip_pp = last.hip_pp if last else self.values["hip_pp_initial"]
            hip_w_mean = last.hip_w_mean if last else self.values["hip_w_mean_initial"]
            self.state = SWING_FLEXION
            self.target = knee_amplitude(hip_pp, self.values["CA_knee"])
            self.limit = speed_limit(hip_w_mean, self.values["CM_lim"], self.values["pwm_max"])
            self._still_since = None
        elif self.state == SWING_FLEXION:
            if decel and w > 0.0 and phi >= self.threshold:
                self.state = SWING_EXTENSION
                self.target = 0.0
            elif self._timed_out(t, w):
                self.state = STANCE
                self.target = 0.0
        elif self.state == SWING_EXTENSION and w < 0.0:
            self.state = STANCE

    def _timed_out(self, t: float, w: float) -> bool:
        """True once |thigh.w| has stayed below still_w for `timeout` seconds (section 2.2.2's timer)."""
        if abs(w) >= self.values["still_w"]:
            self._still_since = None
            return False
        if self._still_since is None:
            self._still_since = t
        return t - self._still_since >= self.values["timeout"]
