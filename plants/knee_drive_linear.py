"""Linear model of the knee position plant: PWM -> amplifier -> motor -> gearbox -> screw -> lever -> prosthetic
shank (Actuator.fmu driving Leg.fmu in prosthesis mode, shank hanging from a fixed thigh).

Every number comes from the built FMUs: parameter start values from their modelDescription.xml with the
scenario's overrides applied, and what depends on the configuration (ratio N(theta0) and its slope, reflected
inertia, mass properties, the gravity torque at theta0) from evaluating the FMUs at the operating point.

Linearized at rest (knee velocity 0) at knee angle theta0 with the thigh fixed at thigh_phi, for deviations
(d theta, d omega, d i, d pwm) from the static holding point (fmus/Actuator/README.md eqs. 2-7,
fmus/Leg/README.md eq. 2):

    J_tot dω/dt = -(K_g - k_N) dθ - (b_p + B_f + B_eta) dω + N k_t di        (shank + declared rotor inertia)
    L di/dt     = (V_supply / pwm_full_scale) dpwm - R di - k_t N dω            (motor, amplifier below its limit)

with J_tot = J_leg + J_m N², K_g = m g c cos(thigh - theta0) (gravity), k_N = N' k_t i0 (the ratio N(θ)
changes the holding torque N k_t i0 with the angle), B_f = N² (tau_c / w_eps + b_viscous) (tanh-smoothed
Coulomb + viscous motor friction), B_eta = |ln eta| (N / w_eps) tanh(k_t i0 / tau_eps) N k_t i0 (the
direction-dependent efficiency eta^sigma, sigma = tanh(w_m / w_eps) tanh(tau_mesh / tau_eps), passes the
holding torque less when the knee moves with it and more when against it: a damping). Both smoothings are
differentiable at rest, so they enter with their slopes.

Neglected (state in reports what this leaves out): the amplifier's current limit and supply clamp, the knee
and nut end stops (inactive away from them), the tanh curvature of friction and efficiency (valid for motor
speeds well below w_eps, i.e. knee speeds well below w_eps / N), the ½ J' ω² term and the change of the
declared inertia (both second order at rest), thigh motion, and encoder quantization.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import control
import numpy as np
from fmpy import read_model_description
from scipy.linalg import expm

from plants.fmu import FmuHandle, describe

Value = float | int | bool | str

#: The states of the continuous model, and what the model leaves out (reported with every analysis).
STATES = ("theta: knee angle, rad", "omega: knee velocity, rad/s", "i: motor current, A")
NEGLECTED = (
    "amplifier current limit (I_max) and supply clamp: at rest about 15 PWM of sudden change reaches 10 A",
    "knee and nut end stops (the operating point must be clear of them)",
    "curvature of the tanh-smoothed Coulomb friction and efficiency direction: valid for |w_motor| << w_eps",
    "1/2 J' omega^2 and the change of the declared inertia with angle and direction (second order at rest)",
    "thigh motion (the thigh is held at thigh_phi)",
    "encoder quantization (its one-sample latency is in the loop model)",
    "RK4 substep error of the FMUs (below 1e-5 relative at their h_max)",
)

_ACTUATOR_PARAMETERS = (
    "V_supply",
    "I_max",
    "R",
    "L",
    "k_t",
    "tau_coulomb",
    "b_viscous",
    "w_eps",
    "tau_eps",
    "average_torque",
    "pwm_full_scale",
)
_LEG_PARAMETERS = ("g", "b_passive", "mode")


def fmu_parameters(fmu: Path, overrides: Mapping[str, Value] | None = None) -> dict[str, Value]:
    """Start values of every parameter in an FMU's modelDescription.xml, typed, with overrides applied
    (enumerations as item names; overrides of other variables, e.g. constant Boolean inputs, are skipped)."""
    variables = describe(read_model_description(str(fmu)))
    out: dict[str, Value] = {}
    for name, info in variables.items():
        if info.causality != "parameter" or info.start is None:
            continue
        raw = str(info.start)
        if info.type == "Real":
            out[name] = float(raw)
        elif info.type == "Boolean":
            out[name] = raw.lower() in ("true", "1")
        elif info.type == "Enumeration":
            names = {code: item for item, code in info.enum_items}
            out[name] = names.get(int(raw), raw)
        else:
            out[name] = int(raw)
    for name, value in (overrides or {}).items():
        info = variables.get(name)
        if info is None:
            raise ValueError(f"{fmu.name} has no variable '{name}'")
        if info.causality != "parameter":
            continue  # a constant for a Boolean/Integer input, set like a start value: not a parameter
        if info.type == "Enumeration" and not isinstance(value, str):
            value = {code: item for item, code in info.enum_items}.get(int(value), str(value))
        out[name] = value
    return out


@dataclass(frozen=True)
class KneeDrive:
    """The numbers of the linear model at one operating point, as the FMUs give them (SI units)."""

    theta0: float  # knee angle of the operating point, rad
    thigh_phi: float  # thigh angle from vertical, rad
    # Actuator parameters (modelDescription + overrides)
    V_supply: float
    I_max: float
    R: float
    L: float
    k_t: float
    tau_coulomb: float
    b_viscous: float
    w_eps: float
    tau_eps: float
    average_torque: bool
    pwm_full_scale: float  # |pwm| that applies V_supply (Actuator README eq. 4)
    # Actuator at theta0 (evaluated)
    eta: float  # eta_gear * eta_screw (calculatedParameter eta_total)
    J_motor: float  # J_rotor + J_gear (calculatedParameter J_rotor_total), kg.m2
    N: float  # ratio d(phi_motor)/d(theta) at theta0
    dN: float  # dN/dtheta at theta0, 1/rad
    J_reflected: float  # J_motor N², kg.m2
    # Leg (modelDescription + overrides, calculated parameters, evaluated)
    mass: float
    com: float
    J_leg: float
    g: float
    b_passive: float
    tau_gravity: float  # gravity torque on the shank at theta0 (+ flexion), from Leg's knee.a, N.m

    # ---- operating point (static holding: the drive cancels gravity, no current through friction at rest)

    @property
    def tau_hold(self) -> float:
        """Drive torque that holds the shank at theta0, N.m."""
        return -self.tau_gravity

    @property
    def i0(self) -> float:
        """Holding current tau_hold / (N k_t), A."""
        return self.tau_hold / (self.N * self.k_t)

    @property
    def pwm0(self) -> float:
        """Holding PWM: at rest the terminal voltage only drives R i0 (no back-EMF)."""
        return self.pwm_full_scale * self.R * self.i0 / self.V_supply

    # ---- coefficients of the linear model

    @property
    def volts_per_pwm(self) -> float:
        return self.V_supply / self.pwm_full_scale

    @property
    def J_total(self) -> float:
        """Shank plus declared rotor inertia, kg.m2 (Leg eq. 2')."""
        return self.J_leg + self.J_reflected

    @property
    def K_gravity(self) -> float:
        """-d(gravity torque)/d(theta) = m g c cos(thigh - theta0), N.m/rad."""
        return self.mass * self.g * self.com * math.cos(self.thigh_phi - self.theta0)

    @property
    def K_ratio(self) -> float:
        """d(N k_t i0)/d(theta) = N' k_t i0: the holding torque grows with the ratio, N.m/rad."""
        return self.dN * self.k_t * self.i0

    @property
    def B_friction(self) -> float:
        """Motor friction seen at the knee: N² (tau_c / w_eps + b_viscous), N.m.s/rad (Actuator eq. 5)."""
        return self.N**2 * (self.tau_coulomb / self.w_eps + self.b_viscous)

    @property
    def B_efficiency(self) -> float:
        """Damping from eta^sigma acting on the holding torque (Actuator eq. 7), N.m.s/rad."""
        sigma_slope = (self.N / self.w_eps) * math.tanh(self.k_t * self.i0 / self.tau_eps)
        return -math.log(self.eta) * sigma_slope * self.tau_hold

    @property
    def B_mechanical(self) -> float:
        """Every damping at the knee except the back-EMF: passive + friction + efficiency, N.m.s/rad."""
        return self.b_passive + self.B_friction + self.B_efficiency

    @property
    def pwm_per_knee_speed(self) -> float:
        """PWM whose voltage equals the back-EMF of one rad/s of knee speed, k_t N / (V_supply / pwm_full_scale)
        (k_e = k_t): the velocity feedforward of a moving target, s/rad. At theta0 = the Actuator's phi_nominal this
        is, to the last bit, the Actuator's calculated parameter pwm_per_knee_speed (same arithmetic)."""
        return self.k_t * self.N / self.volts_per_pwm

    @property
    def B_emf(self) -> float:
        """Electrical damping (N k_t)² / R of the shorted motor (inductance neglected), N.m.s/rad."""
        return (self.N * self.k_t) ** 2 / self.R


def _evaluate_actuator(fmu: Path, overrides: Mapping[str, Value], theta0: float) -> dict[str, float]:
    with FmuHandle(fmu, "actuator_linearization") as h:
        h.set_values(dict(overrides))
        h.set_values({"knee.phi": theta0, "knee.w": 0.0, "knee.a": 0.0, "pwm": 0.0})
        h.initialize(0.0)
        names = ("ratio", "dJ_dphi", "J_rotor_at_knee", "J_rotor_total", "eta_total", "tau_stop")
        return {n: h.get_value(n) for n in names}


def _evaluate_leg(fmu: Path, overrides: Mapping[str, Value], theta0: float, thigh_phi: float) -> dict[str, float]:
    with FmuHandle(fmu, "leg_linearization") as h:
        h.set_values(dict(overrides))
        h.set_values({"init_from_reference": False, "phi_start": theta0, "w_start": 0.0})
        h.set_values({"thigh.phi": thigh_phi, "thigh.w": 0.0, "thigh.a": 0.0, "thigh.j": 0.0})
        h.set_values({"tau_device": 0.0, "J_device": 0.0})
        h.initialize(0.0)
        names = ("segment.mass", "segment.com", "segment.J_knee", "knee.a", "tau_passive")
        return {n: h.get_value(n) for n in names}


def knee_drive(
    actuator_fmu: Path,
    leg_fmu: Path,
    *,
    theta0: float,
    thigh_phi: float = 0.0,
    actuator_parameters: Mapping[str, Value] | None = None,
    leg_parameters: Mapping[str, Value] | None = None,
) -> KneeDrive:
    """The drive's numbers at (theta0, thigh_phi) from the FMUs with the scenario's parameter overrides;
    raises ValueError when the point is not a free, holdable rest position of the prosthesis."""
    act_over = dict(actuator_parameters or {})
    leg_over = dict(leg_parameters or {})
    act = fmu_parameters(actuator_fmu, act_over)
    leg = fmu_parameters(leg_fmu, leg_over)
    if leg["mode"] != "prosthesis":
        raise ValueError(f"the Leg must be in prosthesis mode (mode = {leg['mode']}): the model has no muscle")
    a = _evaluate_actuator(actuator_fmu, act_over, theta0)
    lg = _evaluate_leg(leg_fmu, leg_over, theta0, thigh_phi)
    if lg["tau_passive"] != 0.0 or a["tau_stop"] != 0.0:
        raise ValueError(f"theta0 = {math.degrees(theta0):.2f} deg lies on a knee or nut end stop")
    drive = KneeDrive(
        theta0=theta0,
        thigh_phi=thigh_phi,
        **{k: (bool(act[k]) if k == "average_torque" else float(act[k])) for k in _ACTUATOR_PARAMETERS},  # type: ignore[arg-type]
        eta=a["eta_total"],
        J_motor=a["J_rotor_total"],
        N=a["ratio"],
        dN=a["dJ_dphi"] / (2.0 * a["J_rotor_total"] * a["ratio"]),  # J' = 2 J_m N N' (Actuator eq. 6)
        J_reflected=a["J_rotor_at_knee"],
        mass=lg["segment.mass"],
        com=lg["segment.com"],
        J_leg=lg["segment.J_knee"],
        g=float(leg["g"]),
        b_passive=float(leg["b_passive"]),
        tau_gravity=lg["knee.a"] * lg["segment.J_knee"],
    )
    if abs(drive.i0) >= drive.I_max:
        raise ValueError(
            f"holding theta0 = {math.degrees(theta0):.2f} deg needs {drive.i0:.2f} A, beyond I_max = {drive.I_max} A"
        )
    return drive


# ---------------------------------------------------------------- models

_STATES = ["theta", "omega", "i"]
_OUTPUTS = ["theta", "omega", "i"]


def continuous(drive: KneeDrive) -> control.StateSpace:
    """The continuous plant, input d pwm (1), outputs d theta (rad), d omega (rad/s), d i (A)."""
    d = drive
    J = d.J_total
    A = np.array(
        [
            [0.0, 1.0, 0.0],
            [-(d.K_gravity - d.K_ratio) / J, -d.B_mechanical / J, d.N * d.k_t / J],
            [0.0, -d.k_t * d.N / d.L, -d.R / d.L],
        ]
    )
    B = np.array([[0.0], [0.0], [d.volts_per_pwm / d.L]])
    return control.ss(A, B, np.eye(3), np.zeros((3, 1)), inputs=["pwm"], outputs=_OUTPUTS, states=_STATES)


def discrete_zoh(drive: KneeDrive, H: float) -> control.StateSpace:
    """The continuous plant sampled with a zero-order hold on the PWM at the communication step H: what an
    ideal (monolithic) simulation of the FMUs' equations would give at the communication points."""
    return control.c2d(continuous(drive), H, method="zoh")


def _actuator_step(d: KneeDrive, H: float) -> tuple[np.ndarray, np.ndarray]:
    """One Actuator doStep, linearized: maps xi0 = (i, theta, omega, a, pwm) at t_k to (i(t_k + H), knee.tau_k),
    knee.tau_k being the step mean (README, Coupling) or the instantaneous torque (average_torque false).

    Inside the step the knee moves as the Actuator extrapolates it, theta + omega s + a s²/2, and the current
    follows L di/ds = g pwm - R i - k_t N omega(s); the torque is N k_t i + k_N theta(s) - B_f' omega(s) with
    B_f' = B_friction + B_efficiency. Solved exactly as one augmented linear ODE in (i, q, theta, omega, a, pwm),
    q the integral of the torque."""
    B_act = d.B_friction + d.B_efficiency
    M = np.zeros((6, 6))
    M[0, [0, 3, 5]] = [-d.R / d.L, -d.k_t * d.N / d.L, d.volts_per_pwm / d.L]
    M[1, [0, 2, 3]] = [d.N * d.k_t, d.K_ratio, -B_act]
    M[2, 3] = 1.0
    M[3, 4] = 1.0
    E = expm(M * H)
    pick = [0, 2, 3, 4, 5]  # xi0 has q = 0
    i_next = E[0, pick]
    tau = E[1, pick] / H if d.average_torque else np.array([d.N * d.k_t, d.K_ratio, -B_act, 0.0, 0.0])
    return i_next, tau


def discrete_cosim(drive: KneeDrive, H: float) -> control.StateSpace:
    """The plant as kneecosim's Jacobi master steps it at H (Actuator before Leg, leg.knee.a -> act.knee.a
    evaluated one step late): states (theta_k, omega_k, i_k, tau_{k-1}), input pwm_k, outputs at t_k.

    At t_k the Actuator gets Leg's state (theta_k, omega_k) and the acceleration Leg reported after its last
    step, a_k = (-K_g theta_k - b_p omega_k + tau_{k-1}) / J_tot (the broken loop), returns knee.tau_k over the
    coming step for pwm_k, and Leg integrates its shank with tau_k held (exact matrix exponentials stand in for
    the FMUs' RK4 substeps, whose error at their h_max is below 1e-5). The loop adds no delay: pwm_k acts on
    [t_k, t_k + H], as in the ZOH model; what differs from ZOH is the explicit coupling of Actuator and Leg."""
    d = drive
    J = d.J_total
    i_next, tau = _actuator_step(d, H)
    # xi0 = (i, theta, omega, a, pwm) from x = (theta, omega, i, tau_prev) and pwm
    S = np.zeros((5, 4))
    S[0, 2] = 1.0
    S[1, 0] = 1.0
    S[2, 1] = 1.0
    S[3] = [-d.K_gravity / J, -d.b_passive / J, 0.0, 1.0 / J]
    s_u = np.array([0.0, 0.0, 0.0, 0.0, 1.0])
    tau_x, tau_u = tau @ S, float(tau @ s_u)
    # Leg alone over one step with its device torque held (Leg eq. 2, linearized): x_L = (theta, omega)
    A_leg = np.array([[0.0, 1.0], [-d.K_gravity / J, -d.b_passive / J]])
    B_leg = np.array([[0.0], [1.0 / J]])
    leg = control.c2d(control.ss(A_leg, B_leg, np.eye(2), np.zeros((2, 1))), H, method="zoh")
    Phi, Gam = np.asarray(leg.A), np.asarray(leg.B)[:, 0]
    A = np.zeros((4, 4))
    B = np.zeros((4, 1))
    A[:2, :2] = Phi
    A[:2] += np.outer(Gam, tau_x)
    B[:2, 0] = Gam * tau_u
    A[2] = i_next @ S
    B[2, 0] = i_next @ s_u
    A[3] = tau_x
    B[3, 0] = tau_u
    C = np.zeros((3, 4))
    C[0, 0] = C[1, 1] = C[2, 2] = 1.0
    return control.ss(A, B, C, np.zeros((3, 1)), H, inputs=["pwm"], outputs=_OUTPUTS, states=[*_STATES, "tau_prev"])


def delayed(sys: control.StateSpace, samples: int) -> control.StateSpace:
    """A discrete system followed by `samples` pure unit delays z^-n (e.g. the encoder's one-sample latency)."""
    if samples < 0:
        raise ValueError("a delay cannot be negative")
    if samples == 0:
        return sys
    dt = sys.dt
    z_inv = control.ss(control.tf([1.0], [1.0, *([0.0] * samples)], dt))
    return control.series(sys, z_inv) if sys.noutputs == 1 else control.append(*[z_inv] * sys.noutputs) * sys


def angle_from_pwm(sys: control.StateSpace) -> control.StateSpace:
    """The SISO pwm -> theta channel of a plant model."""
    return sys[0, 0]
