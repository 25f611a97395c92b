"""Loop analysis of the knee position loop: the discrete PID of controllers/prosthesis/pid.py (KneePid) as
python-control systems, stability margins, closed-loop bandwidth and step figures, and a PID tuner that
maximizes the gain crossover under phase- and gain-margin targets and a PWM budget for a typical step.

KneePid at period dt (error e = r - y in rad, output in PWM):
    u_k = Kp e_k + I_k - Kd (y_k - y_{k-1}) / dt,   I_k = I_{k-1} + Ki dt e_k   (backward Euler)
so u = C_r(z) r - C_y(z) y with C_y = Kp + Ki dt z/(z-1) + Kd (z-1)/(dt z) and C_r = Kp + Ki dt z/(z-1):
the loop gain is C_y z^-n P (n samples of measurement delay), and the reference path has no derivative kick.
Saturation, anti-windup and the speed limit are outside these linear figures; the tuner keeps the PWM of a
typical reference step inside the budget so that the figures hold for that step.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import brentq

from plants.knee_drive_linear import KneeDrive

_GRID = 4000  # frequency points, log-spaced from w_min up to Nyquist
Matrices = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


@dataclass(frozen=True)
class PidGains:
    """KneePid's gains: Kp in 1/rad (PWM per rad), Ki in 1/(rad.s), Kd in s/rad."""

    Kp: float
    Ki: float
    Kd: float


# ---------------------------------------------------------------- the PID as systems


def pid_state_space(gains: PidGains, dt: float) -> control.StateSpace:
    """KneePid as one two-input system (r, y) -> u with states (I_{k-1}, y_{k-1}): the reference and the
    feedback path share the integrator, so closed loops built from it carry no cancelled pole at z = 1."""
    kp, ki, kd = gains.Kp, gains.Ki * dt, gains.Kd / dt
    A = np.array([[1.0, 0.0], [0.0, 0.0]])
    B = np.array([[ki, -ki], [0.0, 1.0]])
    C = np.array([[1.0, kd]])
    D = np.array([[kp + ki, -(kp + ki + kd)]])
    return control.ss(A, B, C, D, dt, inputs=["r", "y"], outputs=["u"], states=["integral", "y_prev"])


def pid_feedback(gains: PidGains, dt: float) -> control.TransferFunction:
    """C_y(z), PWM per rad of measured angle: Kp + Ki dt z/(z-1) + Kd (z-1)/(dt z)."""
    kp, ki, kd = gains.Kp, gains.Ki * dt, gains.Kd / dt
    # (kp (z-1) z + ki z² + kd (z-1)²) / ((z-1) z)
    num = [kp + ki + kd, -kp - 2.0 * kd, kd]
    return control.tf(num, [1.0, -1.0, 0.0], dt)


def pid_reference(gains: PidGains, dt: float) -> control.TransferFunction:
    """C_r(z), PWM per rad of target: Kp + Ki dt z/(z-1) (the derivative acts on the measurement only)."""
    kp, ki = gains.Kp, gains.Ki * dt
    return control.tf([kp + ki, -kp], [1.0, -1.0], dt)


def delay(samples: int, dt: float) -> control.TransferFunction:
    """z^-n, n >= 0."""
    return control.tf([1.0], [1.0, *([0.0] * samples)], dt)


def loop_gain(plant: control.LTI, gains: PidGains, delay_samples: int) -> control.StateSpace:
    """L(z) = C_y(z) z^-n P(z) for a SISO discrete plant pwm -> theta."""
    dt = plant.dt
    return control.series(control.ss(plant), control.ss(delay(delay_samples, dt)), control.ss(pid_feedback(gains, dt)))


def velocity_feedforward(drive: KneeDrive) -> float:
    """Kv of KneePidFeedforward, PWM per rad/s of target velocity: the PWM whose voltage matches the back-EMF
    of that knee speed, k_e N(theta0) / (V_supply / pwm_full_scale) (k_e = k_t), so the feedback corrects only
    the rest."""
    return drive.pwm_per_knee_speed


# ---------------------------------------------------------------- frequency responses and margins


def frequency_response(sys: control.LTI, w: np.ndarray) -> np.ndarray:
    """SISO response at w (rad/s): C (zI - A)^-1 B + D with z = e^{jw dt} (discrete) or jw, all points at once."""
    ss = sys if isinstance(sys, control.StateSpace) else control.ss(sys)
    z = np.exp(1j * w * ss.dt) if ss.isdtime(strict=True) else 1j * w
    A, B, C, D = (np.asarray(m, dtype=float) for m in (ss.A, ss.B, ss.C, ss.D))
    if A.size == 0:
        return np.full(np.shape(w), D[0, 0], dtype=complex)
    M = z[:, None, None] * np.eye(A.shape[0]) - A
    X = np.linalg.solve(M, np.broadcast_to(B[:, :1], (z.size, A.shape[0], 1)))
    return (C[:1] @ X)[:, 0, 0] + D[0, 0]


def frequency_grid(dt: float | None, w_min: float = 1e-3, points: int = _GRID) -> np.ndarray:
    """Log-spaced rad/s from w_min to Nyquist (to 1e4 rad/s for a continuous system)."""
    w_max = math.pi / dt if dt else 1e4
    return np.geomspace(w_min, w_max, points)


@dataclass(frozen=True)
class Margins:
    """Stability margins of a loop gain L under negative feedback: the gain margin of the phase crossover
    closest to 0 dB, the phase margin at the highest gain crossover."""

    gain_margin_db: float  # inf when the phase never crosses -180 deg
    phase_margin_deg: float  # nan when |L| never crosses 1
    crossover_hz: float  # gain crossover |L| = 1 (the highest)
    phase_crossover_hz: float  # where the gain margin is read; nan when none
    stable: bool  # 1 + L has all closed-loop poles inside the unit circle (left half plane)


def _margins(w: np.ndarray, resp: np.ndarray, at: Callable[[float], complex], nyquist: bool) -> tuple[float, ...]:
    """(gm_db, pm_deg, w_gc, w_pc) from a response on a grid; crossings refined with brentq on `at`."""
    gain_cross = [
        brentq(lambda x: abs(at(x)) - 1.0, w[k], w[k + 1])
        for k in np.flatnonzero(np.diff(np.sign(np.abs(resp) - 1.0)) != 0)
    ]
    phase_cross = [
        brentq(lambda x: at(x).imag, w[k], w[k + 1])
        for k in np.flatnonzero(np.diff(np.sign(resp.imag)) != 0)
        if resp.real[k] < 0.0 and resp.real[k + 1] < 0.0
    ]
    if nyquist and resp[-1].real < 0.0 and abs(resp[-1].imag) < 1e-9 * abs(resp[-1]):
        phase_cross.append(float(w[-1]))  # a discrete response is real at Nyquist
    gm_db, w_pc = math.inf, math.nan
    for x in phase_cross:
        value = -20.0 * math.log10(abs(at(x)))
        if abs(value) < abs(gm_db):
            gm_db, w_pc = value, x
    pm, w_gc = math.nan, math.nan
    if gain_cross:
        w_gc = max(gain_cross)
        pm = (math.degrees(math.pi + float(np.angle(at(w_gc)))) + 180.0) % 360.0 - 180.0
    return gm_db, pm, w_gc, w_pc


def _stable(mats: Matrices, discrete: bool) -> bool:
    A, B, C, D = mats
    poles = np.linalg.eigvals(A - B @ C / (1.0 + D[0, 0])) if A.size else np.zeros(0)
    return bool(np.all(np.abs(poles) < 1.0)) if discrete else bool(np.all(poles.real < 0.0))


def _matrices(sys: control.LTI) -> Matrices:
    ss = control.ss(sys)
    return tuple(np.asarray(m, dtype=float) for m in (ss.A, ss.B, ss.C, ss.D))  # type: ignore[return-value]


def margins(L: control.LTI, w_min: float = 1e-3) -> Margins:
    """Margins from the frequency response on a dense grid. Unlike control.stability_margins, the pole of an
    integrator at z = 1 (w = 0) is never counted as a phase crossover."""
    L = control.ss(L)
    discrete = L.isdtime(strict=True)
    w = frequency_grid(L.dt if discrete else None, w_min)
    gm, pm, w_gc, w_pc = _margins(
        w, frequency_response(L, w), lambda x: complex(frequency_response(L, np.array([x]))[0]), discrete
    )
    return Margins(gm, pm, w_gc / (2 * math.pi), w_pc / (2 * math.pi), _stable(_matrices(L), discrete))


def bandwidth_hz(T: control.LTI, db_drop: float = -3.0, w_min: float = 1e-3) -> float:
    """First frequency where |T| falls |db_drop| dB below its value at w_min/1000 (nan if not below Nyquist)."""
    dt = T.dt if T.isdtime(strict=True) else None
    w = frequency_grid(dt, w_min)
    level = abs(frequency_response(T, np.array([w_min * 1e-3]))[0]) * 10.0 ** (db_drop / 20.0)
    below = np.flatnonzero(np.abs(frequency_response(T, w)) < level)
    if below.size == 0:
        return math.nan
    k = int(below[0])
    if k == 0:
        return float(w[0] / (2 * math.pi))
    x = brentq(lambda v: abs(frequency_response(T, np.array([v]))[0]) - level, w[k - 1], w[k])
    return x / (2 * math.pi)


# ---------------------------------------------------------------- closed loop and its report


@dataclass(frozen=True)
class ClosedLoop:
    """Reference r (rad) to knee angle theta (rad), PWM u and, when the plant has it, motor current i (A)."""

    theta: control.StateSpace
    pwm: control.StateSpace
    current: control.StateSpace | None


def closed_loop(plant: control.StateSpace, gains: PidGains, delay_samples: int) -> ClosedLoop:
    """The loop as KneePid closes it, u = C_r r - C_y z^-n theta. `plant` has input pwm and outputs
    (theta, ...), the motor current being the output labelled 'i' when present."""
    dt = plant.dt
    labels = list(plant.output_labels)
    P = control.ss(plant.A, plant.B, plant.C, plant.D, dt, inputs=["u"], outputs=["theta", *labels[1:]])
    if delay_samples:
        D = control.ss(delay(delay_samples, dt), inputs=["theta"], outputs=["y"])
    else:
        D = control.ss([], [], [], [[1.0]], dt, inputs=["theta"], outputs=["y"])
    wanted = ["theta", "u"] + (["i"] if "i" in labels else [])
    cl = control.interconnect([pid_state_space(gains, dt), P, D], inplist=["r"], outlist=wanted, check_unused=False)
    return ClosedLoop(cl[0, 0], cl[1, 0], cl[2, 0] if "i" in labels else None)


@dataclass(frozen=True)
class LoopReport:
    """The loop analysis of one set of gains; step figures for a reference step of step_rad."""

    gains: PidGains
    margins: Margins
    bandwidth_hz: float  # -3 dB of r -> theta
    rise_time_s: float  # 10-90 %
    overshoot_pct: float
    settling_time_s: float  # 2 %
    step_rad: float
    peak_pwm: float  # largest |u - u0| during the step (the holding PWM comes on top)
    peak_current_a: float  # largest |i - i0| during the step (nan without a current output)


def step_times(dt: float, t_end: float) -> np.ndarray:
    return np.arange(round(t_end / dt) + 1) * dt


def analyze_loop(
    plant: control.StateSpace, gains: PidGains, delay_samples: int, step_rad: float, t_end: float = 2.0
) -> LoopReport:
    """Margins, bandwidth, and the step's rise time, overshoot and settling (control.step_info), PWM, current."""
    L = loop_gain(plant[0, 0], gains, delay_samples)
    m = margins(L)
    if not m.stable:
        nan = math.nan
        return LoopReport(gains, m, nan, nan, nan, nan, step_rad, nan, nan)
    loop = closed_loop(plant, gains, delay_samples)
    t = step_times(plant.dt, t_end)
    info = control.step_info(loop.theta, T=t)
    u = control.step_response(loop.pwm, T=t).outputs
    peak_i = math.nan
    if loop.current is not None:
        peak_i = float(np.abs(control.step_response(loop.current, T=t).outputs).max() * step_rad)
    return LoopReport(
        gains=gains,
        margins=m,
        bandwidth_hz=bandwidth_hz(loop.theta),
        rise_time_s=float(info["RiseTime"]),
        overshoot_pct=float(info["Overshoot"]),
        settling_time_s=float(info["SettlingTime"]),
        step_rad=step_rad,
        peak_pwm=float(np.abs(u).max() * step_rad),
        peak_current_a=peak_i,
    )


# ---------------------------------------------------------------- tuning


@dataclass(frozen=True, kw_only=True)
class TuningTargets:
    """What the tuner must meet: margins, and the PWM a reference step of step_rad may ask for (pwm_max: the
    budget, at most the Actuator's pwm_full_scale, which only the plant knows)."""

    pwm_max: float
    phase_margin_deg: float = 60.0
    gain_margin_db: float = 10.0
    step_rad: float = math.radians(5.0)
    integral_ratio: float = 10.0  # integral corner Ki/Kp = crossover / integral_ratio


def _series(*systems: Matrices) -> Matrices:
    """Series connection of SISO state-space matrices, first system first."""
    A, B, C, D = systems[0]
    for A2, B2, C2, D2 in systems[1:]:
        n1, n2 = A.shape[0], A2.shape[0]
        A = np.block([[A, np.zeros((n1, n2))], [B2 @ C, A2]])
        B = np.vstack([B, B2 @ D])
        C = np.hstack([D2 @ C, C2])
        D = D2 @ D
    return A, B, C, D


class _TuningLoop:
    """L = C_y z^-n P with P's response cached on the grid, so that a candidate costs a few array operations."""

    def __init__(self, plant: control.LTI, delay_samples: int) -> None:
        self.P = control.ss(plant)
        self.dt = float(self.P.dt)
        self.n = delay_samples
        self.w = frequency_grid(self.dt)
        self.P_grid = frequency_response(self.P, self.w)
        self.plant_mats = _matrices(self.P)
        self.delay_mats = _matrices(delay(delay_samples, self.dt))

    def _cy(self, gains: PidGains, z: np.ndarray) -> np.ndarray:
        return gains.Kp + gains.Ki * self.dt * z / (z - 1.0) + gains.Kd * (z - 1.0) / (self.dt * z)

    def response(self, gains: PidGains, w: np.ndarray, P: np.ndarray | None = None) -> np.ndarray:
        z = np.exp(1j * w * self.dt)
        P = frequency_response(self.P, w) if P is None else P
        return self._cy(gains, z) * z**-self.n * P

    def margins(self, gains: PidGains) -> Margins:
        resp = self.response(gains, self.w, self.P_grid)
        gm, pm, w_gc, w_pc = _margins(
            self.w, resp, lambda x: complex(self.response(gains, np.array([x]))[0]), nyquist=True
        )
        mats = _series(self.plant_mats, self.delay_mats, _matrices(pid_feedback(gains, self.dt)))
        return Margins(gm, pm, w_gc / (2 * math.pi), w_pc / (2 * math.pi), _stable(mats, discrete=True))

    def step_pwm(self, gains: PidGains, t_end: float = 0.5) -> float:
        """Largest |u| per rad of reference step (closed loop simulated with numpy)."""
        pid = pid_state_space(gains, self.dt)
        Ac, Bc, Cc, Dc = (np.asarray(m, dtype=float) for m in (pid.A, pid.B, pid.C, pid.D))
        Ap, Bp, Cp, _ = self.plant_mats
        Ad, Bd, Cd, Dd = self.delay_mats
        xp, xd, xc = np.zeros(Ap.shape[0]), np.zeros(Ad.shape[0]), np.zeros(2)
        peak = 0.0
        for _ in range(round(t_end / self.dt)):
            theta = float(Cp[0] @ xp)
            y = float(Cd[0] @ xd + Dd[0, 0] * theta) if Ad.size else theta
            u = float(Cc[0] @ xc + Dc[0, 0] * 1.0 + Dc[0, 1] * y)
            peak = max(peak, abs(u))
            xc = Ac @ xc + Bc[:, 0] + Bc[:, 1] * y
            if Ad.size:
                xd = Ad @ xd + Bd[:, 0] * theta
            xp = Ap @ xp + Bp[:, 0] * u
        return peak


def _pid_at_crossover(loop: _TuningLoop, w_c: float, pm_deg: float, ratio: float) -> PidGains:
    """Kp, Kd (Ki = Kp w_c / ratio) that put |L| = 1 with phase margin pm_deg at w_c (C is linear in (Kp, Kd):
    a 2 x 2 real solve); a PI with |L(w_c)| = 1 where that solve would need Kd < 0 or Kp <= 0."""
    z = np.exp(1j * w_c * loop.dt)
    G = complex(frequency_response(loop.P, np.array([w_c]))[0]) * z**-loop.n
    target = np.exp(1j * (math.radians(pm_deg) - math.pi)) / G
    a = 1.0 + (w_c / ratio) * loop.dt * z / (z - 1.0)
    b = (z - 1.0) / (loop.dt * z)
    Kp, Kd = np.linalg.solve(np.array([[a.real, b.real], [a.imag, b.imag]]), np.array([target.real, target.imag]))
    if Kp > 0.0 and Kd >= 0.0:
        return PidGains(float(Kp), float(Kp * w_c / ratio), float(Kd))
    Kp = 1.0 / abs(a * G)
    return PidGains(float(Kp), float(Kp * w_c / ratio), 0.0)


@dataclass(frozen=True)
class Tuning:
    gains: PidGains
    margins: Margins
    step_pwm: float  # largest |u| of the target step


def tune_pid(
    plant: control.StateSpace,
    delay_samples: int,
    targets: TuningTargets,
    n_grid: int = 80,
    extra_phase_deg: tuple[float, ...] = (0.0, 5.0, 10.0, 15.0, 20.0, 30.0),
) -> Tuning:
    """The PID with the highest gain crossover that meets the targets. Candidates: for each crossover w_c on a
    log grid up to half Nyquist and each design phase margin (target + extra), the PID with |L(w_c)| = 1 at that
    phase (a larger design margin trades Kp for Kd, which a step does not see: the derivative is on the
    measurement); every candidate's actual margins (all crossings of the full loop) and step PWM are checked.
    Raises ValueError when none passes."""
    loop = _TuningLoop(plant[0, 0], delay_samples)
    best: Tuning | None = None
    for w_c in np.geomspace(2 * math.pi * 0.05, 0.5 * math.pi / loop.dt, n_grid):
        for extra in extra_phase_deg:
            gains = _pid_at_crossover(loop, float(w_c), targets.phase_margin_deg + extra, targets.integral_ratio)
            m = loop.margins(gains)
            ok = (
                m.stable
                and m.phase_margin_deg >= targets.phase_margin_deg - 1e-6
                and m.gain_margin_db >= targets.gain_margin_db - 1e-6
            )
            if not ok or (best is not None and m.crossover_hz <= best.margins.crossover_hz):
                continue
            pwm = loop.step_pwm(gains) * targets.step_rad
            if pwm <= targets.pwm_max:
                best = Tuning(gains, m, pwm)
    if best is None:
        raise ValueError("no PID on the crossover grid meets the margin targets within the PWM budget")
    return best
