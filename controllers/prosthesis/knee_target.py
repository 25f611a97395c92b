"""Knee target amplitude and actuator speed limit from the hip features (seed 001, section 2.2.1), and the
parameters the knee-target controllers share (each is declared here once and used by every class's table).

Pure functions, used by the state machine at the start of swing flexion.
"""

from __future__ import annotations

from kneecosim.component import Parameter

SEED = "seed 001"

#: CA_knee of seed 001 Eq. 1 (section 3.1: 1.8), used by the state machine and the trajectory target.
CA_KNEE = Parameter(
    "1", 1.8, 0.0, 5.0, "knee amplitude A_knee (swing peak) per hip peak-to-peak Hip_pp", f"{SEED} Eq. 1, section 3.1"
)

#: Largest PWM magnitude a controller may command. Only the actuator knows it, so it has no default: a
#: scenario gives the Actuator FMU's parameter, {from: act.pwm_full_scale} (seed 001 section 2.2.1).
PWM_MAX = Parameter(
    "1",
    None,
    1.0,
    float("inf"),
    "largest PWM magnitude: the Actuator's pwm_full_scale",
    "the Actuator FMU; a scenario writes {from: <actuator>.pwm_full_scale}",
)

#: Section 2.2.2's timer: a thigh still this long straightens the knee (state machine and trajectory target).
STILL_TIMEOUT = Parameter("s", 0.5, 0.0, 10.0, "still time before the knee straightens", "assumption")
STILL_W = Parameter("rad/s", 0.1, 0.0, 10.0, "|thigh.w| below which the thigh counts as still", "assumption")


def knee_amplitude(hip_pp: float, ca_knee: float) -> float:
    """A_knee = CA_knee × Hip_pp (seed 001 Eq. 1), in rad: the swing-flexion knee target."""
    return ca_knee * hip_pp


def speed_limit(hip_w_mean: float, cm_lim: float, pwm_max: float) -> float:
    """M_lim = ω̄_hip × CM_lim (seed 001 Eq. 3) clipped to [0, pwm_max] PWM: ω̄_hip in rad/s, CM_lim in s/rad,
    pwm_max the actuator's PWM full scale (seed 001 section 2.2.1: M_lim never exceeds it)."""
    return min(max(hip_w_mean * cm_lim, 0.0), pwm_max)
