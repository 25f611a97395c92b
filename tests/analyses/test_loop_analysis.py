"""analyses/knee_loop/loop_analysis.py: margins and bandwidth of textbook loops against closed forms, the PID systems
against KneePid itself, closed loops against hand-built ones, and the tuner against its targets."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from analyses.knee_loop.loop_analysis import (
    PidGains,
    TuningTargets,
    bandwidth_hz,
    closed_loop,
    frequency_grid,
    frequency_response,
    loop_gain,
    margins,
    pid_feedback,
    pid_reference,
    pid_state_space,
    tune_pid,
)
from controllers.prosthesis.pid import KneePid
from orchestrator.paths import fmu_path
from plants.knee_drive_linear import KneeDrive, discrete_cosim, knee_drive

DT = 1e-3


def test_margins_of_k_over_s_s1_s2() -> None:
    """L = K / (s (s+1) (s+2)): phase crossover at sqrt(2) rad/s with GM = 6/K; gain crossover where
    x (x+1) (x+4) = K², x = w², PM = 90 deg - atan(w) - atan(w/2)."""
    K = 2.0
    L = control.tf([K], [1.0, 3.0, 2.0, 0.0])
    m = margins(L)
    x = max(r.real for r in np.roots([1.0, 5.0, 4.0, -K * K]) if abs(r.imag) < 1e-12 and r.real > 0)
    w_c = math.sqrt(x)
    assert m.gain_margin_db == pytest.approx(20 * math.log10(6.0 / K), abs=1e-9)
    assert m.phase_crossover_hz == pytest.approx(math.sqrt(2.0) / (2 * math.pi), rel=1e-9)
    assert m.crossover_hz == pytest.approx(w_c / (2 * math.pi), rel=1e-9)
    assert m.phase_margin_deg == pytest.approx(90.0 - math.degrees(math.atan(w_c) + math.atan(w_c / 2)), abs=1e-7)
    assert m.stable
    assert not margins(control.tf([8.0], [1.0, 3.0, 2.0, 0.0])).stable  # K = 8 > 6


def test_margins_of_a_discrete_integrator_ignore_its_pole_at_one() -> None:
    """L = K/(z - 1): |L| = 1 at w T = 2 asin(K/2), phase -90 deg - w T/2, and -180 deg only at Nyquist,
    where |L| = K/2. The pole at z = 1 (w = 0) is not a phase crossover."""
    K = 0.2
    m = margins(control.tf([K], [1.0, -1.0], DT))
    w_c = 2.0 * math.asin(K / 2.0) / DT
    assert m.crossover_hz == pytest.approx(w_c / (2 * math.pi), rel=1e-9)
    assert m.phase_margin_deg == pytest.approx(90.0 - math.degrees(w_c * DT / 2), abs=1e-7)
    assert m.gain_margin_db == pytest.approx(20 * math.log10(2.0 / K), abs=1e-6)
    assert m.phase_crossover_hz == pytest.approx(0.5 / DT, rel=1e-9)


def test_bandwidth_of_first_order_lags() -> None:
    """|T|² = l² = 10^(-0.3) (-3 dB, python-control's convention): a/(s+a) at w = a sqrt(1/l² - 1);
    (1-p)/(z-p) where cos(w T) = (1 + p² - (1-p)²/l²) / (2p)."""
    l2 = 10.0 ** (-0.3)
    a = 20.0
    assert bandwidth_hz(control.tf([a], [1.0, a])) == pytest.approx(a * math.sqrt(1 / l2 - 1) / (2 * math.pi), rel=1e-9)
    p = 0.9
    w = math.acos((1.0 + p * p - (1.0 - p) ** 2 / l2) / (2.0 * p)) / DT
    assert bandwidth_hz(control.tf([1.0 - p], [1.0, -p], DT)) == pytest.approx(w / (2 * math.pi), rel=1e-9)


def test_pid_systems_reproduce_kneepid() -> None:
    """u from KneePid on a random target and measurement equals C_r r - C_y y, and the two-input state space."""
    gains = PidGains(800.0, 200.0, 10.0)
    rng = np.random.default_rng(3)
    n = 400
    r = np.r_[0.0, np.cumsum(rng.normal(0, 0.001, n - 1))]
    y = np.r_[0.0, np.cumsum(rng.normal(0, 0.001, n - 1))]  # KneePid's first call sees no dt: start from rest
    pid = KneePid("pid", Kp=gains.Kp, Ki=gains.Ki, Kd=gains.Kd, pwm_max=math.inf)  # unclipped, as the linear forms
    u = np.array([pid.step(k * DT, np.array([r[k], y[k], 1e9]))[0] for k in range(n)])
    t = np.arange(n) * DT
    by_tf = (
        control.forced_response(pid_reference(gains, DT), T=t, U=r).outputs
        - control.forced_response(pid_feedback(gains, DT), T=t, U=y).outputs
    )
    by_ss = control.forced_response(pid_state_space(gains, DT), T=t, U=np.vstack([r, y])).outputs.reshape(-1)
    np.testing.assert_allclose(by_tf, u, rtol=0, atol=1e-9 * np.abs(u).max())
    np.testing.assert_allclose(by_ss, u, rtol=0, atol=1e-9 * np.abs(u).max())


@pytest.mark.parametrize("delay", [0, 1])
def test_closed_loop_on_a_discrete_integrator(delay: int) -> None:
    """P = T/(z-1), PI: r -> theta is C_r P / (1 + C_y z^-n P); loop_gain is C_y z^-n P."""
    P = control.ss(control.tf([DT], [1.0, -1.0], DT))
    P = control.ss(P.A, P.B, P.C, P.D, DT, outputs=["theta"], inputs=["pwm"])
    gains = PidGains(30.0, 50.0, 0.0)
    w = frequency_grid(DT, 0.1, 50)
    z = np.exp(1j * w * DT)
    Pz = DT / (z - 1.0)
    Cr = gains.Kp + gains.Ki * DT * z / (z - 1.0)
    expected_T = Cr * Pz / (1.0 + Cr * z**-delay * Pz)  # Kd = 0: C_y = C_r
    np.testing.assert_allclose(frequency_response(closed_loop(P, gains, delay).theta, w), expected_T, rtol=1e-9)
    np.testing.assert_allclose(frequency_response(loop_gain(P, gains, delay), w), Cr * z**-delay * Pz, rtol=1e-9)


@pytest.fixture(scope="module")
def knee_drive_30() -> KneeDrive:
    act, leg = fmu_path("Actuator"), fmu_path("Leg")
    if not (act.is_file() and leg.is_file()):
        pytest.skip("Actuator.fmu / Leg.fmu not built: run `kneecosim build` first")
    return knee_drive(act, leg, theta0=math.radians(30.0), leg_parameters={"mode": "prosthesis"})


@pytest.fixture(scope="module")
def knee_plant(knee_drive_30: KneeDrive) -> control.StateSpace:
    return discrete_cosim(knee_drive_30, DT)


@pytest.fixture(scope="module")
def full_scale(knee_drive_30: KneeDrive) -> float:
    """The Actuator's pwm_full_scale, the PWM budget the targets default to in `kneecosim analyze`."""
    return knee_drive_30.pwm_full_scale


def test_tuner_meets_its_targets_and_beats_the_default(knee_plant: control.StateSpace, full_scale: float) -> None:
    """Default targets (PM 60 deg, GM 10 dB, a 5 deg step within the full-scale PWM) on the knee loop with the encoder's
    one-sample delay: every target met, with a higher crossover than KneePid's default gains; here the PWM
    budget binds (a PI at 7.1 Hz), not the margins."""
    targets = TuningTargets(pwm_max=full_scale)
    tuned = tune_pid(knee_plant, 1, targets)
    m = margins(loop_gain(knee_plant[0, 0], tuned.gains, 1))
    assert m.stable and m.phase_margin_deg >= 60.0 - 1e-6 and m.gain_margin_db >= 10.0 - 1e-6
    assert tuned.step_pwm <= targets.pwm_max
    default = margins(loop_gain(knee_plant[0, 0], PidGains(800.0, 200.0, 10.0), 1))
    assert m.crossover_hz > 3 * default.crossover_hz


def test_tuner_runs_into_the_margins_when_the_step_is_small(knee_plant: control.StateSpace, full_scale: float) -> None:
    """With a 0.5 deg step the PWM budget no longer binds: the best crossover sits on the margin targets."""
    targets = TuningTargets(step_rad=math.radians(0.5), pwm_max=full_scale)
    tuned = tune_pid(knee_plant, 1, targets)
    m = tuned.margins
    assert m.phase_margin_deg >= 60.0 - 1e-6 and m.gain_margin_db >= 10.0 - 1e-6
    assert min(m.phase_margin_deg - 60.0, m.gain_margin_db - 10.0) < 0.5
    with pytest.raises(ValueError, match="no PID"):
        tune_pid(knee_plant, 1, TuningTargets(gain_margin_db=40.0, phase_margin_deg=89.0, pwm_max=full_scale))
