"""Analytic checks of Actuator.fmu (fmus/Actuator/README.md): motor and amplifier against the maxon datasheet
(no-load speed, stall, speed-torque line, current limit, RL response), efficiency by power-flow direction, the
slider-crank geometry against an independent construction, nut travel per motor turn, the reflected inertia
and its Lagrange term, the nut end stops and the step-averaged coupling torque."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu
from fmu_support import built_fmu, readme_quotes, spec_start

from plants.fmu import FmuError, FmuHandle, describe

Value = float | int | bool

# maxon catalogue, March 2021, p. 261: EC-4pole 30, 200 W, 36 V winding (305014); line numbers in brackets.
DS_NOMINAL_V = 36.0  # [1]
DS_NO_LOAD_RPM = 16700.0  # [2]
DS_NO_LOAD_A = 0.482  # [3]
DS_R = 0.21  # [10] Ohm, phase to phase
DS_L = 0.037e-3  # [11] H
DS_KT = 20.6e-3  # [12] N.m/A
DS_SPEED_CONSTANT = 465.0  # [13] rpm/V
DS_GRADIENT = 4.75  # [14] rpm/mNm
DS_J_ROTOR = 33.3e-7  # [16] kg.m2 (33.3 gcm2)
DS_STALL_A = 171.0  # [8] A, starting current (three significant figures)
DEC_I_MAX = 10.0  # maxon DEC Module 50/5 (380200): current limit adjustable up to 10 A
SEED_RATIO = 22.4  # seed 001 section 2.2.3
SEED_LEAD = 0.015  # seed 001 section 2.2.3, m
#: PWM that applies the full supply: the driver's range (seed 001 section 2.2.1), as the spec states it.
FULL = spec_start("Actuator", "pwm_full_scale")

RPM = 30.0 / math.pi  # rad/s -> rpm
DYNO_STEP = 1e-5  # s: the knee is re-set to its pose every step, so it strays at most w * 5 us
INPUTS = ("knee.phi", "knee.w", "knee.a", "pwm")
READ = (
    "i_motor",
    "w_motor",
    "v_terminal",
    "current_limited",
    "tau_motor",
    "tau_friction",
    "tau_instant",
    "knee.tau",
    "tau_stop",
    "eta_applied",
    "ratio",
    "lever_arm",
    "dJ_dphi",
    "J_reflected",
    "J_instant",
    "J_rotor_at_knee",
    "tau_mesh",
    "nut.x",
    "nut.force",
    "P_elec",
    "P_mech",
    "P_loss",
)


@pytest.fixture(scope="module")
def actuator_fmu() -> Path:
    """Path of the built Actuator.fmu (skipped with a hint when it is not built)."""
    return built_fmu("Actuator")


@contextmanager
def actuator(fmu: Path, params: Mapping[str, Value] | None = None, theta: float = 0.5) -> Iterator[FmuHandle]:
    """An initialized Actuator instance with the knee at theta."""
    with FmuHandle(fmu, "actuator") as h:
        h.set_values(params or {})
        h.set_values({"knee.phi": theta})
        h.initialize(0.0)
        yield h


class Dyno:
    """The actuator on a dynamometer: knee held at one pose with a prescribed velocity input, run from the
    initial state until the current settles (28 electrical time constants)."""

    def __init__(self, h: FmuHandle) -> None:
        self.h = h
        self.start = h.get_state()
        self.u = h.buffer(INPUTS)

    def run(self, theta: float, w: float, pwm: float, settle: float = 5e-3) -> dict[str, float]:
        self.h.set_state(self.start)
        # each step starts half a step's travel before the pose, so the knee sweeps theta +- w h / 2
        self.u.values[:] = [theta - 0.5 * w * DYNO_STEP, w, 0.0, pwm]
        for k in range(round(settle / DYNO_STEP)):
            self.h.push(self.u)
            self.h.do_step(k * DYNO_STEP, DYNO_STEP)
        self.u.values[0] = theta
        self.h.push(self.u)  # outputs at the pose itself
        return {name: self.h.get_value(name) for name in READ}


def ratio_at(h: FmuHandle, theta: float) -> float:
    """N(theta) as the FMU reports it at the knee angle theta."""
    h.set_values({"knee.phi": theta})
    return h.get_value("ratio")


def secant(f: Callable[[float], float], x0: float, x1: float, tol: float = 1e-11) -> float:
    """Root of f by the secant method (f is smooth and nearly linear here)."""
    f0, f1 = f(x0), f(x1)
    for _ in range(40):
        if f1 == f0:
            return x1
        x2 = x1 - f1 * (x1 - x0) / (f1 - f0)
        x0, f0, x1 = x1, f1, x2
        f1 = f(x1)
        if abs(x1 - x0) < tol * (1.0 + abs(x1)):
            return x1
    raise AssertionError("secant did not converge")


def friction(w_m: float, tc: float, b: float, eps: float) -> float:
    """Motor friction of README eq. 5 (recomputed here)."""
    return tc * math.tanh(w_m / eps) + b * w_m


# ---------------------------------------------------------------- FMU and datasheet


def test_fmu_validates(actuator_fmu: Path) -> None:
    """fmpy's validator finds nothing wrong with the model description."""
    assert validate_fmu(str(actuator_fmu)) == []


def test_defaults_are_the_datasheet_values(actuator_fmu: Path) -> None:
    """Default parameters equal the catalogue lines and seed 001 figures they cite; k_t matches the speed constant."""
    with actuator(actuator_fmu) as h:
        assert h.get_value("R") == DS_R
        assert h.get_value("L") == DS_L
        assert h.get_value("k_t") == DS_KT
        assert h.get_value("J_rotor") == DS_J_ROTOR
        assert h.get_value("V_supply") == DS_NOMINAL_V
        assert h.get_value("I_max") == DEC_I_MAX
        assert h.get_value("gear_ratio") == SEED_RATIO
        assert h.get_value("lead") == SEED_LEAD
        # the two halves of the no-load friction add up to k_t I_0 at the no-load speed
        w0 = DS_NO_LOAD_RPM / RPM
        total = h.get_value("tau_coulomb") + h.get_value("b_viscous") * w0
        assert total == pytest.approx(DS_KT * DS_NO_LOAD_A, rel=2e-3)
        assert h.get_value("tau_electrical") == pytest.approx(DS_L / DS_R, rel=1e-12)
    # SI: k_e [V.s/rad] = 1 / speed constant [rad/s/V] = k_t [N.m/A]
    assert pytest.approx(DS_KT, rel=5e-3) == 1.0 / (DS_SPEED_CONSTANT / RPM)


def test_pwm_full_scale_is_the_input_range_and_sets_the_voltage(actuator_fmu: Path) -> None:
    """The spec states the driver's full scale as a parameter and as the pwm input's range: they agree, and a
    parameter above the range is refused. A driver set to a lower full scale applies V_supply at that PWM."""
    pwm_var = describe(read_model_description(str(actuator_fmu)))["pwm"]
    assert pwm_var.max == FULL and pwm_var.min == -FULL
    with actuator(actuator_fmu) as h:
        assert h.get_value("pwm_full_scale") == FULL
    with FmuHandle(actuator_fmu, "bad") as h, pytest.raises(FmuError, match="pwm_full_scale"):
        h.set_values({"pwm_full_scale": FULL + 1.0})
    theta, full, pwm = 0.4, 0.8 * FULL, 4.0
    with actuator(actuator_fmu, {"pwm_full_scale": full}, theta=theta) as h:
        V, R = h.get_value("V_supply"), h.get_value("R")
        out = Dyno(h).run(theta, 0.0, pwm)
    assert out["current_limited"] == 0.0
    assert out["v_terminal"] == pytest.approx(pwm / full * V, rel=1e-12)
    assert out["i_motor"] == pytest.approx(pwm / full * V / R, rel=1e-6)


@pytest.mark.parametrize("params", [{}, {"phi_nominal": 1.2, "V_supply": 24.0, "pwm_full_scale": 200.0}])
def test_pwm_per_knee_speed_cancels_the_back_emf(actuator_fmu: Path, params: dict[str, Value]) -> None:
    """ratio_nominal is the output ratio at knee.phi = phi_nominal, and pwm_per_knee_speed = k_t N / (V_supply /
    pwm_full_scale) there: without friction, PWM = pwm_per_knee_speed * w at that angle and knee speed w
    leaves no current (the terminal voltage equals the back-EMF)."""
    frictionless = {**params, "tau_coulomb": 0.0, "b_viscous": 0.0}
    with actuator(actuator_fmu, frictionless) as h:
        phi = h.get_value("phi_nominal")
        kv, n_nom = h.get_value("pwm_per_knee_speed"), h.get_value("ratio_nominal")
        V, kt, full = h.get_value("V_supply"), h.get_value("k_t"), h.get_value("pwm_full_scale")
        assert n_nom == ratio_at(h, phi)  # the same arithmetic: bit for bit
        assert kv == kt * n_nom / (V / full)
        w_knee = 2.0
        out = Dyno(h).run(phi, w_knee, kv * w_knee, settle=2e-3)
        stall = (kv * w_knee / full) * V / h.get_value("R")  # the current of that PWM on a blocked knee
    assert abs(out["i_motor"]) < 1e-3 * stall
    if not params:  # the default is the operating point of `kneecosim analyze`: 30 deg
        assert math.degrees(phi) == pytest.approx(30.0, abs=1e-12)


# ---------------------------------------------------------------- motor and amplifier


@pytest.mark.parametrize("with_friction", [True, False])
def test_no_load_speed(actuator_fmu: Path, with_friction: bool) -> None:
    """At full-scale PWM the speed where k_t i balances friction is V/k_e (1 %) and the datasheet 16 700 rpm (1 %);
    it solves k_t (V - k_e w)/R = friction(w) to 1e-6, and equals V/k_e to 1e-6 without friction."""
    params: dict[str, Value] = {} if with_friction else {"tau_coulomb": 0.0, "b_viscous": 0.0}
    theta = 0.7
    with actuator(actuator_fmu, params, theta) as h:
        V, kt, R = h.get_value("V_supply"), h.get_value("k_t"), h.get_value("R")
        tc, b, eps = h.get_value("tau_coulomb"), h.get_value("b_viscous"), h.get_value("w_eps")
        N = ratio_at(h, theta)
        dyno = Dyno(h)

        def net_torque(w_knee: float) -> float:
            out = dyno.run(theta, w_knee, FULL)
            return out["tau_motor"] - out["tau_friction"]

        w_knee = secant(net_torque, 0.9 * V / kt / N, V / kt / N)
        out = dyno.run(theta, w_knee, FULL)
    w_m = out["w_motor"]
    assert w_m == pytest.approx(N * w_knee, rel=1e-12)
    assert out["current_limited"] == 0.0
    # independent solution of k_t (V - k_t w)/R = tc tanh(w/eps) + b w by bisection
    lo, hi = 0.5 * V / kt, V / kt
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if kt * (V - kt * mid) / R - friction(mid, tc, b, eps) > 0.0:
            lo = mid
        else:
            hi = mid
    assert w_m == pytest.approx(lo, rel=1e-6)
    assert w_m == pytest.approx(V / kt, rel=1e-2)
    if with_friction:  # the README quotes the independent solution and V/k_e
        quoted = f"{lo:.1f} rad/s = {lo * RPM:,.0f} rpm with friction (V/k_e = {V / kt:.1f} rad/s = "
        quoted += f"{V / kt * RPM:,.0f} rpm"
        assert readme_quotes("Actuator", quoted.replace(",", " "))
    assert w_m * RPM == pytest.approx(DS_NO_LOAD_RPM, rel=1e-2)
    if with_friction:
        assert out["i_motor"] == pytest.approx(friction(w_m, tc, b, eps) / kt, rel=1e-6)
        assert out["i_motor"] == pytest.approx(DS_NO_LOAD_A, rel=2e-2)  # datasheet no-load current
    else:
        assert w_m == pytest.approx(V / kt, rel=1e-6)
        assert abs(out["i_motor"]) < 1e-6


@pytest.mark.parametrize("pwm", [FULL, 8.0, -FULL])
def test_stall_current_and_torque(actuator_fmu: Path, pwm: float) -> None:
    """Blocked knee: i = sign * min(|V|/R, I_max), motor torque k_t i, knee torque N k_t i (standstill,
    eta^0 = 1); above the limit the amplifier applies only R I_max instead of V."""
    theta = 0.4
    with actuator(actuator_fmu, theta=theta) as h:
        V, R, kt, I_max = h.get_value("V_supply"), h.get_value("R"), h.get_value("k_t"), h.get_value("I_max")
        N = ratio_at(h, theta)
        out = Dyno(h).run(theta, 0.0, pwm)
    v_cmd = pwm / FULL * V
    i_expected = math.copysign(min(abs(v_cmd) / R, I_max), pwm)
    assert out["i_motor"] == pytest.approx(i_expected, rel=1e-6)
    assert out["tau_motor"] == pytest.approx(kt * i_expected, rel=1e-6)
    assert out["tau_instant"] == pytest.approx(N * kt * i_expected, rel=1e-6)
    limited = abs(v_cmd) / R > I_max
    assert out["current_limited"] == (1.0 if limited else 0.0)
    assert out["v_terminal"] == pytest.approx(R * i_expected if limited else v_cmd, rel=1e-6)
    if pwm == FULL:  # the figures quoted in the README: from the datasheet and DEC values, and V/R on its 3 figures
        assert kt * I_max == pytest.approx(DS_KT * DEC_I_MAX, rel=1e-12)
        assert pytest.approx(DS_STALL_A, abs=0.5) == V / R
        assert readme_quotes("Actuator", f"= {kt:.4f} × min({V / R:.0f} A, {I_max:.0f} A) = {kt * I_max:.3f} N·m")


@pytest.mark.parametrize("load", [10.0, 30.0])
def test_loaded_speed_lies_on_the_speed_torque_line(actuator_fmu: Path, load: float) -> None:
    """Driving a knee load T at constant speed and PWM 200: the motor supplies T/(N eta) through the mesh plus
    its rotor's J_m N' w^2 and friction, and its speed is (V - R i)/k_e; the speed-torque gradient R/k_t^2 is
    the datasheet 4.75 rpm/mNm (1 %)."""
    theta, pwm = 0.9, 200.0
    with actuator(actuator_fmu, theta=theta) as h:
        V = pwm / FULL * h.get_value("V_supply")
        kt, R, eta = h.get_value("k_t"), h.get_value("R"), h.get_value("eta_total")
        tc, b, eps = h.get_value("tau_coulomb"), h.get_value("b_viscous"), h.get_value("w_eps")
        N = ratio_at(h, theta)
        dyno = Dyno(h)

        def delivered(w_knee: float) -> float:
            out = dyno.run(theta, w_knee, pwm)
            return out["tau_instant"] - out["tau_stop"] - load  # knee not accelerating: all of it reaches the load

        w_knee = secant(delivered, 0.9 * V / kt / N, 0.97 * V / kt / N)  # below the current limit
        out = dyno.run(theta, w_knee, pwm)
    w_m = out["w_motor"]
    rotor = 0.5 * out["dJ_dphi"] * w_knee**2 / N  # J_m N' w^2: the rotor speeds up as N(theta) changes
    tau_motor_load = load / (N * eta) + rotor  # forward power flow: the motor supplies the losses
    assert out["current_limited"] == 0.0
    assert out["eta_applied"] == pytest.approx(eta, rel=1e-9)
    assert out["i_motor"] == pytest.approx((tau_motor_load + friction(w_m, tc, b, eps)) / kt, rel=1e-6)
    assert w_m == pytest.approx((V - R * out["i_motor"]) / kt, rel=1e-6)
    gradient = R / kt**2 * RPM / 1e3  # rpm per mN.m
    assert gradient == pytest.approx(DS_GRADIENT, rel=1e-2)
    assert readme_quotes("Actuator", f"R/k_t² = {gradient:.2f} rpm/mN·m")


@pytest.mark.parametrize("pwm", [FULL, -FULL])
def test_current_limit_lowers_the_terminal_voltage(actuator_fmu: Path, pwm: float) -> None:
    """Where V/R would drive more than I_max at 40 % of the no-load speed, the amplifier applies e + R I_max
    (below the command) and holds |i| = I_max; the state is never clamped."""
    theta = 1.2
    with actuator(actuator_fmu, theta=theta) as h:
        V, R, kt, I_max = h.get_value("V_supply"), h.get_value("R"), h.get_value("k_t"), h.get_value("I_max")
        N = ratio_at(h, theta)
        w_knee = math.copysign(0.4 * V / kt / N, pwm)
        out = Dyno(h).run(theta, w_knee, pwm)
    e = kt * out["w_motor"]
    assert abs(pwm / FULL * V - e) / R > 5.0 * I_max  # unlimited, the current would be > 50 A
    assert out["current_limited"] == 1.0
    assert out["i_motor"] == pytest.approx(math.copysign(I_max, pwm), rel=1e-6)
    assert out["v_terminal"] == pytest.approx(e + R * math.copysign(I_max, pwm), rel=1e-6)
    assert abs(out["v_terminal"]) < 0.5 * V


def test_back_emf_beyond_the_supply_is_not_limited(actuator_fmu: Path) -> None:
    """Back-driven above the no-load speed by more than R I_max: the amplifier saturates at V_supply and the
    regenerated current (V - e)/R exceeds I_max (the bridge cannot hold it)."""
    theta = 0.3
    with actuator(actuator_fmu, theta=theta) as h:
        V, R, kt, I_max = h.get_value("V_supply"), h.get_value("R"), h.get_value("k_t"), h.get_value("I_max")
        N = ratio_at(h, theta)
        w_knee = 1.2 * V / kt / N
        out = Dyno(h).run(theta, w_knee, FULL)
    assert out["v_terminal"] == pytest.approx(V, rel=1e-12)
    assert out["i_motor"] == pytest.approx((V - kt * out["w_motor"]) / R, rel=1e-6)
    assert out["i_motor"] < -I_max


@pytest.mark.parametrize(
    ("pwm", "h_max", "rel"),
    [(8.0, 4e-5, 5e-5), (FULL, 4e-5, 5e-4), (8.0, 1e-6, 1e-10), (FULL, 1e-6, 1e-10)],
)
def test_current_step_response(actuator_fmu: Path, pwm: float, h_max: float, rel: float) -> None:
    """Blocked rotor, voltage step at t = 0: i = V/R (1 - exp(-t R/L)) below the limit; at the limit the
    amplifier's loop gives i = I_max (1 - exp(-2 t R/L)) (README eq. 4). At 0.2 ms the default RK4 substep
    (h/tau = 0.23 and 0.45) is within 5e-5 and 5e-4; a 1 us substep within 1e-10."""
    with actuator(actuator_fmu, {"solver.h_max": h_max}, theta=0.5) as h:
        V, R, L, I_max = h.get_value("V_supply"), h.get_value("R"), h.get_value("L"), h.get_value("I_max")
        h.set_values({"pwm": pwm})
        t = 2e-4
        h.do_step(0.0, t)
        i = h.get_value("i_motor")
    tau_e = L / R
    if pwm / FULL * V / R < I_max:
        expected = pwm / FULL * V / R * (1.0 - math.exp(-t / tau_e))
    else:
        expected = I_max * (1.0 - math.exp(-2.0 * t / tau_e))
    assert i == pytest.approx(expected, rel=rel)


def test_step_averaged_torque_carries_the_step_impulse(actuator_fmu: Path) -> None:
    """knee.tau at a PWM edge is the mean of N k_t i(t) over the coming 1 ms step (i rising as
    I_max (1 - exp(-2t/tau_e))), not the instantaneous zero; tau_instant stays the instantaneous value."""
    theta, H = 0.5, 1e-3
    with actuator(actuator_fmu, theta=theta) as h:
        R, L, I_max, kt = h.get_value("R"), h.get_value("L"), h.get_value("I_max"), h.get_value("k_t")
        N = ratio_at(h, theta)
        h.set_values({"pwm": FULL})
        averaged, instant = h.get_value("knee.tau"), h.get_value("tau_instant")
        h.do_step(0.0, H)
        torque_at_end = h.get_value("tau_instant")
    tau2 = 0.5 * L / R
    mean_i = I_max * (1.0 - tau2 / H * (1.0 - math.exp(-H / tau2)))
    assert instant == 0.0
    assert averaged == pytest.approx(N * kt * mean_i, rel=1e-5)
    assert torque_at_end == pytest.approx(N * kt * I_max * (1.0 - math.exp(-H / tau2)), rel=1e-6)


# ---------------------------------------------------------------- efficiency and power


@pytest.mark.parametrize(("speed_fraction", "direction"), [(0.92, "forward"), (1.08, "back-driven")])
def test_efficiency_follows_the_power_flow(actuator_fmu: Path, speed_fraction: float, direction: str) -> None:
    """Below the no-load speed the motor drives: torque and declared inertia are eta times their lossless
    values N tau_net - J' w^2/2 and J_m N^2; above it the load back-drives the motor and both carry 1/eta.
    Losses are positive and P_elec = P_loss + (tau - tau_stop) w + J' w^3 / 2 (steady: the inductor's and the
    rotor's energy only change through N(theta))."""
    theta, pwm = 0.6, 128.0
    with actuator(actuator_fmu, theta=theta) as h:
        eta = h.get_value("eta_gear") * h.get_value("eta_screw")
        w0 = h.get_value("w_noload") * pwm / FULL  # roughly the no-load speed at this PWM
        N = ratio_at(h, theta)
        w_knee = speed_fraction * w0 / N
        out = Dyno(h).run(theta, w_knee, pwm)
    tau_net = out["tau_motor"] - out["tau_friction"]
    lossless = N * tau_net - 0.5 * out["dJ_dphi"] * w_knee**2
    delivered = out["tau_instant"] - out["tau_stop"]
    factor = eta if direction == "forward" else 1.0 / eta
    assert out["current_limited"] == 0.0
    assert out["eta_applied"] == pytest.approx(factor, rel=1e-9)
    assert delivered == pytest.approx(factor * lossless, rel=1e-9)
    assert out["J_instant"] == pytest.approx(factor * out["J_rotor_at_knee"], rel=1e-12)
    assert out["tau_mesh"] == pytest.approx(lossless / N, rel=1e-12)  # the knee does not accelerate
    assert (out["tau_mesh"] > 0.0) == (direction == "forward")
    assert abs(delivered) > abs(lossless) if direction == "back-driven" else abs(delivered) < abs(lossless)
    assert out["P_loss"] > 0.0
    balance = out["P_loss"] + delivered * w_knee + 0.5 * out["dJ_dphi"] * w_knee**3
    assert out["P_elec"] == pytest.approx(balance, rel=1e-6, abs=1e-6)
    assert out["P_mech"] == pytest.approx(out["tau_instant"] * w_knee, rel=1e-12)  # no acceleration: tau_shank


@pytest.mark.parametrize(
    ("current", "load"), [(8.0, 0.0), (-8.0, 0.0), (8.0, -20.0), (0.5, 20.0), (-0.5, -20.0), (0.0, 5.0)]
)
def test_declared_inertia_reproduces_the_rotor_and_shank(actuator_fmu: Path, current: float, load: float) -> None:
    """Leg's equation (J_leg + J_instant) a = F + tau_instant, iterated on knee.a as the coupling does step by
    step, gives the acceleration of the two bodies it stands for: rotor J_m w_m' = tau_net - tau_mesh, shank
    J_leg a = F + N eta^s tau_mesh with s the sign of the mesh power - also where the load reverses the mesh
    torque against the motor (0.5 A with F = +20 N.m) (1e-6: tanh regularization of the direction); tau_shank
    is the torque on the shank in that equation."""
    theta, w_knee, J_leg = 0.8, 1.5, 0.0919
    with actuator(actuator_fmu, {"i_start": current}, theta=theta) as h:
        eta, Jm = h.get_value("eta_total"), h.get_value("J_rotor_total")
        h.set_values({"knee.w": w_knee})
        a = 0.0
        for _ in range(60):
            h.set_values({"knee.a": a})
            a_next = (load + h.get_value("tau_instant")) / (J_leg + h.get_value("J_instant"))
            converged = abs(a_next - a) < 1e-12 * (1.0 + abs(a))
            a = a_next
            if converged:
                break
        assert converged
        h.set_values({"knee.a": a})
        names = ("tau_mesh", "tau_motor", "tau_friction", "ratio", "dJ_dphi", "w_motor", "tau_shank")
        tau_mesh, tau_m, fr, N, dJ, w_m, tau_shank = (h.get_value(n) for n in names)
        assert tau_shank == pytest.approx(h.get_value("tau_instant") - h.get_value("J_instant") * a, rel=1e-9)
    dN = dJ / (2.0 * Jm * N)
    # two-body model, solved for a with the power direction of its own mesh torque
    solutions = []
    for s in (1.0, -1.0):
        e = eta**s
        a2 = (load + e * N * (tau_m - fr - Jm * dN * w_knee**2)) / (J_leg + e * Jm * N**2)
        t_mesh = tau_m - fr - Jm * (N * a2 + dN * w_knee**2)
        if np.sign(t_mesh * w_m) == s:
            solutions.append((a2, t_mesh))
    assert len(solutions) == 1
    a_true, mesh_true = solutions[0]
    assert a == pytest.approx(a_true, rel=1e-6)
    assert tau_mesh == pytest.approx(mesh_true, rel=1e-5)
    assert J_leg * a == pytest.approx(load + tau_shank, rel=1e-9)  # the shank's own equation
    if (current, load) == (0.5, 20.0):
        assert mesh_true < 0.0 < tau_m - fr  # the shank back-drives the rotor although the motor pushes


# ---------------------------------------------------------------- slider-crank geometry and inertia


def lever_reference(theta: np.ndarray, length: float, pivot: float, alpha0: float) -> tuple[np.ndarray, np.ndarray]:
    """Screw length |A - P| and the perpendicular distance of the knee axis K = 0 from the line P-A, from
    points: nut joint A on the lever at angle alpha0 + theta, screw pivot P on the shank axis below K."""
    alpha = alpha0 + theta
    A = np.stack([length * np.cos(alpha), length * np.sin(alpha)], axis=-1)
    P = np.array([0.0, -pivot])
    d = A - P
    s = np.hypot(d[:, 0], d[:, 1])
    arm = np.abs(d[:, 0] * (0.0 - P[1]) - d[:, 1] * (0.0 - P[0])) / s  # |d x (K - P)| / |d|
    return s, arm


def sweep(h: FmuHandle, thetas: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
    """Outputs at a list of knee angles (knee at rest)."""
    rows = []
    for th in thetas:
        h.set_values({"knee.phi": float(th)})
        rows.append([h.get_value(n) for n in names])
    return np.array(rows)


def test_lever_arm_matches_the_slider_crank(actuator_fmu: Path) -> None:
    """r(theta) equals the perpendicular knee-to-screw distance of the construction (1e-12), stays 30-42.5 mm
    over 0-90 deg, N = 22.4 * 2 pi * r / lead, and nut.x = s(theta) - s(0) with d(nut.x)/dtheta = r."""
    thetas = np.radians(np.linspace(0.0, 90.0, 31))
    with actuator(actuator_fmu) as h:
        geometry = [h.get_value(n) for n in ("lever_length", "pivot_distance", "lever_angle_straight")]
        kt_i_max, eta = h.get_value("k_t") * h.get_value("I_max"), h.get_value("eta_total")
        rows = sweep(h, thetas, ("lever_arm", "ratio", "nut.x"))
        delta = 1e-6
        plus = sweep(h, thetas + delta, ("nut.x",))[:, 0]
        minus = sweep(h, thetas - delta, ("nut.x",))[:, 0]
    s, arm = lever_reference(thetas, *geometry)
    s0, _ = lever_reference(np.array([0.0]), *geometry)
    r, N, x = rows.T
    np.testing.assert_allclose(r, arm, rtol=1e-12)
    np.testing.assert_allclose(N, SEED_RATIO * 2.0 * np.pi * arm / SEED_LEAD, rtol=1e-12)
    np.testing.assert_allclose(x, s - s0[0], rtol=0, atol=1e-15)
    np.testing.assert_allclose((plus - minus) / (2.0 * delta), r, rtol=1e-7)
    assert r.min() > 0.030 and r.max() < 0.0426  # the 30-50 mm band asked for a 350 mm prosthesis
    # The arm is at most |K A| = the lever length, reached where the screw is normal to the lever (42 deg); the
    # smallest arm of 0-90 deg is at an end. The README quotes this range.
    n_max = SEED_RATIO * 2.0 * np.pi * geometry[0] / SEED_LEAD
    n_ends = SEED_RATIO * 2.0 * np.pi * arm[[0, -1]] / SEED_LEAD
    assert N.max() <= n_max * (1 + 1e-12) and N.max() == pytest.approx(n_max, rel=1e-3)
    assert N.min() == pytest.approx(n_ends.min(), rel=1e-12)
    assert readme_quotes("Actuator", f"Over 0–90° N = {n_ends.min():.0f} … {n_max:.0f}.")
    # ... and the knee's stall torque N k_t I_max over it, at standstill and (times eta) driving
    lo, hi = n_ends.min() * kt_i_max, n_max * kt_i_max
    assert readme_quotes("Actuator", f"N k_t I_max = {lo:.1f} N·m (0°, 90°) … {hi:.1f} N·m (42°)")
    assert readme_quotes("Actuator", f"({eta * lo:.1f} … {eta * hi:.1f} N·m)")


def test_nut_travel_per_motor_turn_is_lead_over_ratio(actuator_fmu: Path) -> None:
    """Over a 0.1 -> 1.5 rad knee sweep the nut travels lead / 22.4 per motor revolution (motor angle integrated
    from w_motor with Simpson's rule, 1e-9 relative)."""
    T, n = 1.0, 2000  # even number of intervals for Simpson
    t = np.linspace(0.0, T, n + 1)
    span = 1.4
    theta = 0.1 + span * (t / T - np.sin(2 * np.pi * t / T) / (2 * np.pi))  # monotonic, smooth
    w = span / T * (1.0 - np.cos(2 * np.pi * t / T))
    with actuator(actuator_fmu, theta=0.1) as h:
        u = h.buffer(("knee.phi", "knee.w"))
        rows = []
        for th, om in zip(theta, w, strict=True):
            u.values[:] = [th, om]
            h.push(u)
            rows.append((h.get_value("w_motor"), h.get_value("nut.x")))
    w_motor, x = np.array(rows).T
    dt = T / n
    motor_angle = dt / 3.0 * (w_motor[0] + w_motor[-1] + 4.0 * w_motor[1:-1:2].sum() + 2.0 * w_motor[2:-1:2].sum())
    per_turn = (x[-1] - x[0]) / (motor_angle / (2.0 * np.pi))
    assert per_turn == pytest.approx(SEED_LEAD / SEED_RATIO, rel=1e-9)


def test_reflected_inertia_and_its_lagrange_term(actuator_fmu: Path) -> None:
    """J_rotor_at_knee = (J_rotor + J_gear) N^2; dJ_dphi is its derivative (central difference, 1e-7); with no
    current and no friction the knee torque is -1/2 J' w^2 through the mesh (times eta_applied), and the
    declared inertia is eta_applied J_rotor_at_knee."""
    thetas = np.radians(np.linspace(0.0, 90.0, 91))
    params: dict[str, Value] = {"tau_coulomb": 0.0, "b_viscous": 0.0}
    with actuator(actuator_fmu, params) as h:
        J_motor = h.get_value("J_rotor") + h.get_value("J_gear")
        geometry = [h.get_value(n) for n in ("lever_length", "pivot_distance", "lever_angle_straight")]
        rows = sweep(h, thetas, ("J_rotor_at_knee", "ratio", "dJ_dphi"))
        delta = 1e-6
        jp = sweep(h, thetas + delta, ("J_rotor_at_knee",))[:, 0]
        jm = sweep(h, thetas - delta, ("J_rotor_at_knee",))[:, 0]
        moving = []
        for th in thetas:
            h.set_values({"knee.phi": float(th), "knee.w": 3.0})
            moving.append([h.get_value(n) for n in ("tau_instant", "eta_applied", "J_instant")])
    J, N, dJ = rows.T
    tau, factor, J_decl = np.array(moving).T
    np.testing.assert_allclose(J, J_motor * N**2, rtol=1e-12)
    fd = (jp - jm) / (2.0 * delta)
    np.testing.assert_allclose(dJ, fd, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(tau / factor, -0.5 * fd * 9.0, rtol=1e-7, atol=1e-8)
    np.testing.assert_allclose(J_decl, factor * J, rtol=1e-12)
    # J = J_m N^2 over the ratio's range (test_lever_arm_matches_the_slider_crank): the figures the README quotes
    J_max = J_motor * (SEED_RATIO * 2.0 * np.pi * geometry[0] / SEED_LEAD) ** 2
    assert J.min() == pytest.approx(J_motor * N.min() ** 2, rel=1e-12) and J.max() <= J_max * (1 + 1e-12)
    assert readme_quotes("Actuator", f"J_m = {J_motor * 1e7:.1f} g·cm²")
    assert readme_quotes("Actuator", f"J = {J.min():.2f} … {J_max:.2f} kg·m²")


def test_lagrange_term_supplies_the_rotor_kinetic_energy(actuator_fmu: Path) -> None:
    """Lossless drive at constant knee speed w from 0.1 to 1.5 rad: the work of -1/2 J' w^2 equals
    -(1/2) w^2 (J(1.5) - J(0.1)), the rotor's kinetic-energy change that Leg (carrying J) does not see (Simpson)."""
    w, n = 1.4, 2000
    theta = np.linspace(0.1, 1.5, n + 1)
    lossless: dict[str, Value] = {"tau_coulomb": 0.0, "b_viscous": 0.0, "eta_gear": 1.0, "eta_screw": 1.0}
    with actuator(actuator_fmu, lossless) as h:
        u = h.buffer(("knee.phi", "knee.w"))
        rows = []
        for th in theta:
            u.values[:] = [th, w]
            h.push(u)
            rows.append((h.get_value("tau_instant"), h.get_value("J_rotor_at_knee")))
    tau, J = np.array(rows).T
    dth = (theta[-1] - theta[0]) / n
    work = dth / 3.0 * (tau[0] + tau[-1] + 4.0 * tau[1:-1:2].sum() + 2.0 * tau[2:-1:2].sum())  # int tau dtheta
    assert work == pytest.approx(-0.5 * w**2 * (J[-1] - J[0]), rel=1e-9)


# ---------------------------------------------------------------- nut end stops


@pytest.mark.parametrize(
    ("side", "penetration", "velocity"),
    [("max", 1e-3, 0.0), ("max", 1e-3, -5.0), ("min", 5e-4, 0.0), ("min", 5e-4, -0.01)],
)
def test_nut_end_stops_push_and_never_pull(actuator_fmu: Path, side: str, penetration: float, velocity: float) -> None:
    """Past an end stop by d the nut feels k d - b v toward the stroke (clipped at 0, never pulling); the knee
    sees that force times r(theta), inside tau_stop and nut.force (massless rotor, no current: nothing else)."""
    params: dict[str, Value] = {"tau_coulomb": 0.0, "b_viscous": 0.0, "J_rotor": 0.0, "J_gear": 0.0}
    with actuator(actuator_fmu, params) as h:
        k, b = h.get_value("k_nut"), h.get_value("b_nut")
        x_stop = h.get_value("nut_x_max") if side == "max" else h.get_value("nut_x_min")
        target = x_stop + penetration if side == "max" else x_stop - penetration

        def nut_gap(theta: float) -> float:
            h.set_values({"knee.phi": theta})
            return h.get_value("nut.x") - target

        theta = secant(nut_gap, 1.5 if side == "max" else -0.05, 1.6 if side == "max" else -0.06, tol=1e-14)
        h.set_values({"knee.phi": theta, "knee.w": velocity})
        r, x, stop = h.get_value("lever_arm"), h.get_value("nut.x"), h.get_value("tau_stop")
        force = h.get_value("nut.force")
    assert x == pytest.approx(target, abs=1e-12)
    spring_damper = k * (x_stop - x) - b * r * velocity
    F = min(0.0, spring_damper) if side == "max" else max(0.0, spring_damper)
    assert stop == pytest.approx(F * r, rel=1e-9, abs=1e-12)
    assert force == pytest.approx(F, rel=1e-9, abs=1e-9)  # no current: the nut force is the stop alone
    if velocity == -5.0:  # leaving the extended stop fast: the damper would pull, so the stop lets go
        assert spring_damper > 0.0 and stop == 0.0
    else:
        assert abs(F) >= k * penetration * (1.0 - 1e-9)


# ---------------------------------------------------------------- refused parameter sets


@pytest.mark.parametrize(
    ("params", "message"),
    [({"lever_angle_straight": 0.2}, "dead point"), ({"nut_x_min": 0.01, "nut_x_max": 0.0}, "end stops crossed")],
)
def test_inconsistent_parameters_are_refused(actuator_fmu: Path, params: dict[str, Value], message: str) -> None:
    """A lever through its dead point within 0-90 deg, or crossed nut stops, fail initialization with a reason."""
    with FmuHandle(actuator_fmu, "bad") as h:
        h.set_values(params)
        with pytest.raises(FmuError, match=message):
            h.initialize(0.0)
