"""The knee-speed limit of the seed-001 drivetrain (seed 001 section 4.2): at full PWM the unloaded knee can
turn no faster than the motor's no-load speed through N(theta), w_knee_max = (V/k_e)/N(theta); compared with
the swing-phase knee velocities of the shipped walking trials (Fukuchi 2018 WBDS)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from fmu_support import built_fmu, readme_quotes, spec_start

from kneecosim.gait.reference import GaitReference
from kneecosim.gait.shipped import load_shipped_trial
from kneecosim.gait.strides import lookup_trial, shipped_trials
from plants.fmu import FmuHandle

STEP = 1e-5  # s, dynamometer step (the knee is re-set to its pose every step)
SETTLE = 4e-3  # s, 23 electrical time constants
FULL = spec_start("Actuator", "pwm_full_scale")  # the driver's full-scale PWM (seed 001 section 2.2.1)


@pytest.fixture(scope="module")
def actuator_fmu() -> Path:
    """Path of the built Actuator.fmu (skipped with a hint when it is not built)."""
    return built_fmu("Actuator")


def no_load_knee_speed(h: FmuHandle, start: object, theta: float, pwm: float) -> tuple[float, float]:
    """Knee velocity at which the motor, at pose theta, carries no load (k_t i = friction), and N(theta).

    The knee is held at theta with a velocity input (a dynamometer), the current settles, and a secant
    iteration on the velocity zeroes the net motor torque tau_motor - tau_friction."""
    u = h.buffer(("knee.phi", "knee.w", "knee.a", "pwm"))

    def net(w: float) -> float:
        h.set_state(start)
        u.values[:] = [theta - 0.5 * w * STEP, w, 0.0, pwm]
        for k in range(round(SETTLE / STEP)):
            h.push(u)
            h.do_step(k * STEP, STEP)
        u.values[0] = theta
        h.push(u)
        return h.get_value("tau_motor") - h.get_value("tau_friction")

    h.set_values({"knee.phi": theta})
    N = h.get_value("ratio")
    guess = pwm / h.get_value("pwm_full_scale") * h.get_value("V_supply") / h.get_value("k_t") / N
    w0, w1 = 0.95 * guess, guess
    f0, f1 = net(w0), net(w1)
    for _ in range(20):
        w0, f0, w1 = w1, f1, w1 - f1 * (w1 - w0) / (f1 - f0)
        f1 = net(w1)
        if abs(w1 - w0) < 1e-12 * abs(w1):
            break
    return w1, N


@pytest.fixture(scope="module")
def speed_table(actuator_fmu: Path) -> dict[str, np.ndarray]:
    """Measured no-load knee speed at full PWM every 5 deg over 0-90 deg, with N(theta) and V/k_e."""
    angles = np.arange(0.0, 90.1, 5.0)
    with FmuHandle(actuator_fmu, "speed_limit") as h:
        h.initialize(0.0)
        start = h.get_state()
        V, kt, R = h.get_value("V_supply"), h.get_value("k_t"), h.get_value("R")
        tc, b, eps = h.get_value("tau_coulomb"), h.get_value("b_viscous"), h.get_value("w_eps")
        rows = [no_load_knee_speed(h, start, math.radians(a), FULL) for a in angles]
    w, N = np.array(rows).T
    # Independent of the FMU's dynamics: the motor speed where k_t (V - k_e w)/R = tc tanh(w/eps) + b w
    # (README eqs. 3, 5, k_e = k_t), by bisection; the knee turns at that speed over N(theta).
    lo, hi = 0.5 * V / kt, V / kt
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if kt * (V - kt * mid) / R > tc * math.tanh(mid / eps) + b * mid else (lo, mid)
    return {"deg": angles, "w": w, "N": N, "V_over_ke": np.full_like(w, V / kt), "w_motor_no_load": np.full_like(w, lo)}


def test_max_knee_velocity_at_full_pwm(speed_table: dict[str, np.ndarray]) -> None:
    """Measured no-load knee speed at full PWM equals (V/k_e)/N(theta) within 1 % over 0-90 deg (friction makes
    it a little lower, as the motor's no-load balance with friction says); slowest where the moment arm is longest
    (about 40 deg). `pytest -s` prints the table."""
    deg, w, N = speed_table["deg"], speed_table["w"], speed_table["N"]
    analytic = speed_table["V_over_ke"] / N
    print("\nknee angle [deg]  N [rad/rad]  w_knee_max [rad/s]  (V/k_e)/N [rad/s]  motor [rpm]")
    for a, n_, wm, wa in zip(deg, N, w, analytic, strict=True):
        print(f"{a:14.0f}  {n_:11.1f}  {wm:18.3f}  {wa:17.3f}  {wm * n_ * 30 / math.pi:11.0f}")
    np.testing.assert_allclose(w, analytic, rtol=1e-2)
    assert np.all(w < analytic)  # friction takes a little of the voltage
    np.testing.assert_allclose(w, speed_table["w_motor_no_load"] / N, rtol=1e-6)  # the balance solved in the test
    assert 35.0 <= deg[np.argmin(w)] <= 45.0
    # fmus/Actuator/README.md "Derived figures" quotes this table every 10 deg
    every_10 = {round(a): f"{v:.2f}" for a, v in zip(deg, w, strict=True) if round(a) % 10 == 0}
    quoted = f"{every_10[0]} rad/s at 0°, " + ", ".join(f"{every_10[a]} at {a}°" for a in range(10, 91, 10))
    assert readme_quotes("Actuator", quoted.replace("at 40°", "at 40° (the minimum)"))
    assert min(every_10.values(), key=float) == every_10[40]


def test_swing_velocities_of_walking_exceed_the_actuator(speed_table: dict[str, np.ndarray]) -> None:
    """Every shipped trial at 0.98 m/s or faster has a swing-phase knee velocity peak (flexion or extension) above
    the no-load limit at the angle where it occurs: the actuator cannot follow normal walking (seed 001 4.2)."""
    deg, w = speed_table["deg"], speed_table["w"]
    print("\ntrial          speed  swing flexion peak        swing extension peak      follows?")
    fast_trials = 0
    for subject, trial in shipped_trials():
        info = lookup_trial(subject, trial)
        ref = GaitReference(load_shipped_trial(subject, trial))
        x = ref.sample(np.linspace(0.0, ref.stride_s, 4001))
        swing = ~x["stance"]
        knee_w, knee_deg = x["knee_w"][swing], np.degrees(x["knee_phi"][swing])
        peaks = []
        for k in (int(np.argmax(knee_w)), int(np.argmin(knee_w))):
            limit = float(np.interp(knee_deg[k], deg, w))
            peaks.append((abs(float(knee_w[k])), float(knee_deg[k]), limit))
        follows = all(p < lim for p, _, lim in peaks)
        text = "  ".join(f"{p:4.2f} rad/s @{a:4.1f} deg (lim {lim:4.2f})" for p, a, lim in peaks)
        print(f"{subject} {trial}  {info.speed_m_s:4.2f}  {text}  {'yes' if follows else 'no'}")
        if info.speed_m_s >= 0.98:
            fast_trials += 1
            assert not follows, (subject, trial, peaks)
    assert fast_trials >= 6
