"""Analytic checks of FlexShaft.fmu (fmus/FlexShaft/README.md): calculated parameters, static twist, the
first torsional mode and its damping against the lumped-chain eigenproblem and the continuous shaft, speed
ratio, worm-gear efficiencies per direction, self-locking, breakaway thresholds, drive limits, the energy
balance, direct feedthrough, state rollback and a 1 ms coupling to a spring-damper barrel load."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from fmpy.validation import validate_fmu
from fmu_support import built_fmu, readme_quotes
from scipy.optimize import brentq

from plants.fmu import FmuHandle

H = 1e-3
Value = float | int | bool
Inputs = Callable[[float], Mapping[str, float]]

# An ideal, free drive train: no mesh friction, no servo, no damping (linear, conservative).
FREE_IDEAL: dict[str, Value] = {
    "gear.mu": 0.0,
    "motor.K_p": 0.0,
    "motor.K_i": 0.0,
    "shaft.b_internal": 0.0,
    "shaft.b_casing": 0.0,
}


@pytest.fixture(scope="module")
def fmu() -> Path:
    """Path of the built FlexShaft.fmu (skipped with a hint when it is not built)."""
    return built_fmu("FlexShaft")


@contextmanager
def drive(
    fmu: Path, params: Mapping[str, Value] | None = None, inputs: Mapping[str, float] | None = None
) -> Iterator[FmuHandle]:
    """An initialized FlexShaft instance with the given parameters and initial inputs."""
    with FmuHandle(fmu, "flexshaft") as handle:
        handle.set_values(params or {})
        handle.set_values(inputs or {})
        handle.initialize(0.0)
        yield handle


def run(h: FmuHandle, inputs: Inputs, duration: float, names: Sequence[str], step: float = H) -> np.ndarray:
    """Outputs after each step of a plain master: inputs set at t_k (zero-order hold), then doStep(t_k, step)."""
    names_in = list(inputs(0.0))
    u = h.buffer(names_in)
    out = h.buffer(names)
    rows = []
    for k in range(round(duration / step)):
        t = k * step
        u.values[:] = [inputs(t)[n] for n in names_in]
        h.push(u)
        h.do_step(t, step)
        rows.append(h.pull(out).copy())
    return np.array(rows)


def const(**values: float) -> Inputs:
    """Constant inputs; keyword names use '__' for '.' (motor__w_cmd)."""
    fixed = {k.replace("__", "."): v for k, v in values.items()}
    return lambda t: fixed


def values(h: FmuHandle, names: Sequence[str]) -> dict[str, float]:
    """Current values of some variables by name."""
    return {n: h.get_value(n) for n in names}


def test_fmu_validates(fmu: Path) -> None:
    """fmpy's validator finds nothing to complain about in the model description."""
    assert validate_fmu(str(fmu)) == []


# ---------------------------------------------------------------- calculated parameters (README eqs. 2, 4)


def test_calculated_parameters_follow_the_formulas(fmu: Path) -> None:
    """k = kappa G pi d^4/(32 L), J = m' L d^2/8, node lumping, eta_f = tan l/tan(l+rho), eta_b = tan(l-rho)/tan l."""
    with drive(fmu) as h:
        p = values(h, ["shaft.stiffness_factor", "shaft.G", "shaft.diameter", "shaft.length", "shaft.mass_per_length"])
        n = int(h.get_value("shaft.n_segments"))
        k = p["shaft.stiffness_factor"] * p["shaft.G"] * math.pi * p["shaft.diameter"] ** 4 / (32 * p["shaft.length"])
        J = p["shaft.mass_per_length"] * p["shaft.length"] * p["shaft.diameter"] ** 2 / 8
        assert h.get_value("shaft.k_total") == pytest.approx(k, rel=1e-12)
        assert h.get_value("shaft.k_segment") == pytest.approx(n * k, rel=1e-12)
        assert h.get_value("shaft.b_segment") == pytest.approx(n * h.get_value("shaft.b_internal"), rel=1e-12)
        assert h.get_value("shaft.J_total") == pytest.approx(J, rel=1e-12)
        assert h.get_value("shaft.J_node") == pytest.approx(J / n, rel=1e-12)
        assert h.get_value("motor.J_node") == pytest.approx(h.get_value("motor.J") + J / (2 * n), rel=1e-12)
        assert h.get_value("worm.J_node") == pytest.approx(h.get_value("worm.J") + J / (2 * n), rel=1e-12)
        lam, mu, ratio = h.get_value("gear.lead_angle"), h.get_value("gear.mu"), h.get_value("gear.ratio")
        rho = math.atan(mu)
        assert h.get_value("gear.friction_angle") == pytest.approx(rho, rel=1e-12)
        assert h.get_value("gear.eta_forward") == pytest.approx(math.tan(lam) / math.tan(lam + rho), rel=1e-12)
        assert h.get_value("gear.eta_back") == pytest.approx(math.tan(lam - rho) / math.tan(lam), rel=1e-12)
        # Defaults (spec inputs; the spec writes 3.0 deg as 0.05236 rad): mu = 0.06, ratio 60, lam < rho: self-locking.
        assert ratio == 60.0 and lam == pytest.approx(math.radians(3.0), abs=1e-5) and mu == 0.06
        assert h.get_value("gear.self_locking") == 1.0 and h.get_value("gear.eta_back") < 0.0
        # the efficiencies the README quotes are these closed forms of the defaults, to its 4 decimals
        eta_f, eta_b = math.tan(lam) / math.tan(lam + rho), math.tan(lam - rho) / math.tan(lam)
        quoted = f"ρ = {math.degrees(rho):.2f}°, **η_f = {eta_f:.4f}, η_b = {eta_b:.4f}: self-locking**"
        assert readme_quotes("FlexShaft", quoted)
        lam20 = math.radians(20.0)  # the tests' non-self-locking gear (test_back_driving_follows_eta_back)
        eta_f20, eta_b20 = math.tan(lam20) / math.tan(lam20 + rho), math.tan(lam20 - rho) / math.tan(lam20)
        assert readme_quotes("FlexShaft", f"η_f = {eta_f20:.4f}, η_b = {eta_b20:.4f}.")
        # The drive meets seed 003's 0.9 N.m at 3000 rpm: peak torque and power above that point.
        w3000 = 3000 * 2 * math.pi / 60
        assert min(h.get_value("motor.tau_peak"), h.get_value("motor.P_max") / w3000) >= 0.9
        assert h.get_value("motor.w_max") >= w3000


# ---------------------------------------------------------------- static twist (README eq. 2)


@pytest.mark.parametrize("load", [6.0, -15.0])
def test_static_twist_is_load_over_ratio_over_k(fmu: Path, load: float) -> None:
    """Ideal gear, motor holding (w_cmd = 0): a barrel load T twists the shaft by T/(ratio k_total) (within 1e-6)."""
    with drive(fmu, {"gear.mu": 0.0}) as h:
        k, ratio = h.get_value("shaft.k_total"), h.get_value("gear.ratio")
        rows = run(h, const(motor__w_cmd=0.0, barrel__tau_load=load), 1.5, ["shaft.twist", "motor.tau", "worm.w"])
    twist, tau_m, w = rows[-1]
    assert twist == pytest.approx(load / (ratio * k), rel=1e-6)
    assert tau_m == pytest.approx(-load / ratio, rel=1e-6)  # the motor holds the reflected load
    assert abs(w) < 1e-9


# ---------------------------------------------------------------- first torsional mode (README "Modes")


def chain_matrices(h: FmuHandle, reflected: float) -> tuple[np.ndarray, np.ndarray]:
    """Mass and stiffness matrices of the lumped chain from the FMU's calculated parameters."""
    n = int(h.get_value("shaft.n_segments"))
    J = np.full(n + 1, h.get_value("shaft.J_node"))
    J[0] = h.get_value("motor.J_node")
    J[-1] = h.get_value("worm.J_node") + reflected
    K = np.zeros((n + 1, n + 1))
    for i in range(n):
        K[i : i + 2, i : i + 2] += h.get_value("shaft.k_segment") * np.array([[1.0, -1.0], [-1.0, 1.0]])
    return np.diag(J), K


def continuous_first_mode(k: float, J_shaft: float, J_a: float, J_b: float) -> float:
    """First non-zero natural frequency (rad/s) of a uniform free-free shaft with end inertias J_a, J_b.

    Wave equation with J_a theta_tt = GJ theta_x at x = 0 and J_b theta_tt = -GJ theta_x at x = L gives, with
    beta = omega sqrt(J_shaft/k) and alpha = J_end/J_shaft: (alpha_a + alpha_b) beta cos beta + (1 - alpha_a alpha_b
    beta^2) sin beta = 0.
    """
    aa, ab = J_a / J_shaft, J_b / J_shaft

    def f(b: float) -> float:
        return (aa + ab) * b * math.cos(b) + (1.0 - aa * ab * b * b) * math.sin(b)

    grid = np.linspace(1e-4, math.pi, 20001)
    vals = np.array([f(b) for b in grid])
    i = int(np.flatnonzero(vals[:-1] * vals[1:] < 0)[0])
    return brentq(f, grid[i], grid[i + 1]) * math.sqrt(k / J_shaft)


def spectral_peak(x: np.ndarray, step: float, lo: float, hi: float) -> float:
    """Frequency (Hz) of the largest spectral peak in [lo, hi], Hann window, parabolic interpolation of log|X|."""
    X = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(x.size)))
    f = np.fft.rfftfreq(x.size, step)
    i = int(np.argmax(np.where((f > lo) & (f < hi), X, 0.0)))
    a, b, c = np.log(X[i - 1 : i + 2])
    return (i + 0.5 * (a - c) / (a - 2 * b + c)) * (f[1] - f[0])


def impulse_response(h: FmuHandle, duration: float, step: float, names: Sequence[str]) -> np.ndarray:
    """Outputs after a 1 N.m barrel torque held over the first step only."""
    return run(h, lambda t: {"barrel.tau_load": 1.0 if t == 0.0 else 0.0}, duration, names, step)


def test_first_torsional_mode_matches_the_lumped_eigenvalue(fmu: Path) -> None:
    """Free ideal drive: the twist's spectral peak is the lumped first eigenfrequency (2 %); continuous shaft +1.5 %."""
    step = 1e-4
    with drive(fmu, FREE_IDEAL) as h:
        ratio, Jb = h.get_value("gear.ratio"), h.get_value("barrel.J")
        M, K = chain_matrices(h, Jb / ratio**2)  # ideal gear: the barrel rides on the worm node
        k, J_shaft = h.get_value("shaft.k_total"), h.get_value("shaft.J_total")
        J_a = h.get_value("motor.J")
        J_b = h.get_value("worm.J") + Jb / ratio**2
        twist = impulse_response(h, 2.0, step, ["shaft.twist"])[:, 0]
    omega = np.sqrt(np.abs(np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)))
    assert omega[0] < 1e-3 * omega[1]  # free-free: a rigid-body mode
    f_lumped = omega[1] / (2 * math.pi)
    f_measured = spectral_peak(twist, step, 0.3 * f_lumped, 1.5 * f_lumped)
    assert f_measured == pytest.approx(f_lumped, rel=0.02)
    assert f_measured == pytest.approx(f_lumped, rel=1e-3)  # what the FMU actually achieves (86.99 Hz)
    # The analytic value is the lumped chain's; the continuous shaft with the same end inertias lies 0.8 %
    # higher (4 segments lump the shaft's own inertia at the nodes).
    f_cont = continuous_first_mode(k, J_shaft, J_a, J_b) / (2 * math.pi)
    assert 0.0 < f_cont / f_lumped - 1.0 < 0.015, (f_cont, f_lumped)
    print(f"\nfirst mode: lumped {f_lumped:.3f} Hz, measured {f_measured:.3f} Hz, continuous {f_cont:.3f} Hz")
    # the README's "Modes" table quotes these two closed forms (and the measured value this prints)
    assert readme_quotes("FlexShaft", f"**{f_lumped:.3f} Hz**")
    assert readme_quotes("FlexShaft", f"{f_cont:.3f} Hz (+{100 * (f_cont / f_lumped - 1):.2f} %)")


@pytest.mark.parametrize("h_max", [2.5e-4, 5e-4])
def test_first_mode_is_insensitive_to_the_substep(fmu: Path, h_max: float) -> None:
    """RK4 substeps of 0.25 and 0.5 ms (one per communication step) still give the lumped first mode (1e-3)."""
    with drive(fmu, {**FREE_IDEAL, "solver.h_max": h_max}) as h:
        ratio, Jb = h.get_value("gear.ratio"), h.get_value("barrel.J")
        M, K = chain_matrices(h, Jb / ratio**2)
        twist = impulse_response(h, 2.0, h_max, ["shaft.twist"])[:, 0]
    f_lumped = np.sort(np.sqrt(np.abs(np.linalg.eigvals(np.linalg.solve(M, K)).real)))[1] / (2 * math.pi)
    f_measured = spectral_peak(twist, h_max, 0.3 * f_lumped, 1.5 * f_lumped)
    print(f"\nfirst mode at h_max = {h_max * 1e3:g} ms: measured {f_measured:.3f} Hz (lumped {f_lumped:.3f} Hz)")
    assert f_measured == pytest.approx(f_lumped, rel=1e-3)


def test_first_mode_damping_is_stiffness_proportional(fmu: Path) -> None:
    """With internal damping only, C = (b/k) K: the first mode decays at sigma_1 = b omega_1^2 / (2 k) (1 %)."""
    step = 1e-4
    params = {**FREE_IDEAL, "shaft.b_internal": 5e-4}
    with drive(fmu, params) as h:
        ratio, Jb = h.get_value("gear.ratio"), h.get_value("barrel.J")
        M, K = chain_matrices(h, Jb / ratio**2)
        b, k = h.get_value("shaft.b_internal"), h.get_value("shaft.k_total")
        twist = impulse_response(h, 0.4, step, ["shaft.twist"])[:, 0]
    omega1 = np.sort(np.sqrt(np.abs(np.linalg.eigvals(np.linalg.solve(M, K)).real)))[1]
    sigma = b * omega1**2 / (2 * k)
    # Eigenvalues of the damped chain agree with the modal formula (stiffness-proportional damping).
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -(b / k) * np.linalg.solve(M, K)]])
    lam = np.linalg.eigvals(A)
    lam1 = lam[np.argmin(np.abs(np.abs(lam.imag) - omega1 * math.sqrt(1 - (sigma / omega1) ** 2)))]
    assert -lam1.real == pytest.approx(sigma, rel=1e-6)
    # Positive peaks after the higher modes (sigma_i grows as omega_i^2) have died out.
    t = (np.arange(twist.size) + 1) * step
    peaks = [i for i in range(1, twist.size - 1) if twist[i - 1] < twist[i] >= twist[i + 1] and twist[i] > 0]
    peaks = [i for i in peaks if t[i] > 0.06]
    assert len(peaks) > 20
    measured = -np.polyfit(t[peaks], np.log(twist[peaks]), 1)[0]
    assert measured == pytest.approx(sigma, rel=0.01)
    print(f"\nfirst mode decay: sigma_1 = {sigma:.2f} 1/s (zeta_1 = {sigma / omega1:.2%}), measured {measured:.2f} 1/s")
    # b_internal here is the default's, so the README quotes these closed forms for the default shaft
    with drive(fmu) as h:
        assert h.get_value("shaft.b_internal") == b
    assert readme_quotes("FlexShaft", f"σ₁ = b ω₁²/(2k) = {sigma:.2f} s⁻¹ (ζ₁ = {100 * sigma / omega1:.1f} %)")


# ---------------------------------------------------------------- forward drive: ratio, efficiency, twist


STEADY = ["motor.w", "worm.w", "barrel.w", "worm.tau", "motor.tau", "shaft.twist", "barrel.tau", "barrel.P"]
STEADY += ["gear.P_loss", "gear.eta", "gear.locked", "barrel.a"]


@pytest.mark.parametrize("lead_deg", [3.0, 20.0])
def test_forward_drive_ratio_efficiency_and_twist(fmu: Path, lead_deg: float) -> None:
    """Worm driving against a load T: speed ratio exactly 60, worm torque T/(ratio eta_f), twist = -sum(tau_j)/k_j."""
    load, w_cmd = 20.0, 200.0
    with drive(fmu, {"gear.lead_angle": math.radians(lead_deg)}) as h:
        p = values(h, ["gear.ratio", "gear.eta_forward", "shaft.b_casing", "shaft.k_segment", "shaft.n_segments"])
        rows = run(h, const(motor__w_cmd=w_cmd, barrel__tau_load=-load), 1.5, STEADY)
        assert h.get_value("gear.switches") <= 1.0  # at most the breakaway from rest
    s = dict(zip(STEADY, rows[-1], strict=True))
    ratio, eta_f, b_c, n = p["gear.ratio"], p["gear.eta_forward"], p["shaft.b_casing"], int(p["shaft.n_segments"])
    assert s["worm.w"] / w_cmd == pytest.approx(1.0, rel=1e-9)
    assert s["motor.w"] / s["worm.w"] == pytest.approx(1.0, rel=1e-9)
    assert s["barrel.w"] * ratio / s["worm.w"] == pytest.approx(1.0, rel=1e-12)
    assert abs(s["barrel.a"]) < 1e-6
    tau_w = load / (ratio * eta_f)
    assert s["worm.tau"] == pytest.approx(tau_w, rel=1e-6)
    assert s["barrel.tau"] == pytest.approx(load, rel=1e-9)
    assert s["barrel.P"] / (s["worm.tau"] * s["worm.w"]) == pytest.approx(eta_f, rel=1e-6)
    assert s["gear.P_loss"] == pytest.approx((1 - eta_f) * tau_w * w_cmd, rel=1e-6)
    assert s["gear.eta"] == eta_f and s["gear.locked"] == 0.0
    # Casing drag: node i takes b_i w; segment j carries tau_w plus the drag of the nodes beyond it.
    assert s["motor.tau"] == pytest.approx(tau_w + b_c * w_cmd, rel=1e-6)
    seg = [tau_w + b_c * w_cmd * (0.5 / n + (n - j) / n) for j in range(1, n + 1)]
    assert s["shaft.twist"] == pytest.approx(-sum(seg) / p["shaft.k_segment"], rel=1e-6)


# ---------------------------------------------------------------- back-driving (README eq. 4)


def test_back_driving_follows_eta_back(fmu: Path) -> None:
    """Non-self-locking 20 deg lead, load T aiding the motion, motor braking: worm torque -eta_b T/ratio (1e-6)."""
    load, w_cmd = 20.0, 100.0
    with drive(fmu, {"gear.lead_angle": math.radians(20.0)}) as h:
        ratio, eta_b = h.get_value("gear.ratio"), h.get_value("gear.eta_back")
        assert h.get_value("gear.self_locking") == 0.0 and 0.0 < eta_b < 1.0
        rows = run(h, const(motor__w_cmd=w_cmd, barrel__tau_load=load), 1.5, STEADY)
    s = dict(zip(STEADY, rows[-1], strict=True))
    assert s["worm.w"] == pytest.approx(w_cmd, rel=1e-9)
    assert s["barrel.tau"] == pytest.approx(-load, rel=1e-9)  # the mesh holds the barrel back
    assert s["worm.tau"] == pytest.approx(-eta_b * load / ratio, rel=1e-6)  # the shaft brakes the worm
    power_in = -s["barrel.P"]  # the barrel pushes power into the mesh
    assert (-s["worm.tau"] * s["worm.w"]) / power_in == pytest.approx(eta_b, rel=1e-6)
    assert s["gear.eta"] == eta_b


def test_free_back_drive_accelerates_as_the_efficiency_predicts(fmu: Path) -> None:
    """Motor off, 20 deg lead: a barrel load T accelerates all at T / (J_b + ratio^2 J_drive / eta_b) (1e-4)."""
    load = 2.0
    params = {"gear.lead_angle": math.radians(20.0), "motor.K_p": 0.0, "motor.K_i": 0.0, "shaft.b_casing": 0.0}
    with drive(fmu, params, {"barrel.tau_load": load}) as h:
        ratio, eta_b, Jb = h.get_value("gear.ratio"), h.get_value("gear.eta_back"), h.get_value("barrel.J")
        J_drive = h.get_value("motor.J") + h.get_value("shaft.J_total") + h.get_value("worm.J")
        rows = run(h, const(barrel__tau_load=load), 1.0, ["barrel.w", "shaft.twist"], step=1e-3)
    # Rigid-body motion (the shaft's oscillation is damped out): the worm side receives eta_b of the power.
    # (J_b + ratio^2 J_drive / eta_b) a_b = T, so the barrel speed grows linearly at that rate.
    a_b = load / (Jb + ratio**2 * J_drive / eta_b)
    t = (np.arange(rows.shape[0]) + 1) * 1e-3
    slope = np.polyfit(t[500:], rows[500:, 0], 1)[0]
    assert slope == pytest.approx(a_b, rel=1e-4)


# ---------------------------------------------------------------- self-locking (README eqs. 6, 7)


@pytest.mark.parametrize("servo_on", [True, False])
def test_self_locking_gear_holds_any_barrel_load(fmu: Path, servo_on: bool) -> None:
    """Default 3 deg lead: a +-40 N.m alternating load never moves the worm, with the motor holding or switched off."""
    params: dict[str, Value] = {} if servo_on else {"motor.K_p": 0.0, "motor.K_i": 0.0}
    names = ["barrel.w", "worm.phi", "gear.locked", "barrel.tau", "shaft.twist", "motor.w", "barrel.a"]
    with drive(fmu, params) as h:

        def load(t: float) -> dict[str, float]:
            return {"motor.w_cmd": 0.0, "barrel.tau_load": 40.0 * math.sin(2 * math.pi * 1.5 * t)}

        rows = run(h, load, 2.0, names)
        assert h.get_value("gear.switches") == 0.0
    t = np.arange(rows.shape[0]) * H  # the load applied during each step
    assert np.all(rows[:, 2] == 1.0)
    assert np.all(rows[:, 0] == 0.0) and np.all(rows[:, 1] == 0.0) and np.all(rows[:, 6] == 0.0)
    assert np.all(rows[:, 4] == 0.0) and np.all(rows[:, 5] == 0.0)  # nothing reaches the shaft
    np.testing.assert_allclose(rows[:, 3], -40.0 * np.sin(2 * math.pi * 1.5 * t), rtol=0, atol=1e-12)


def test_lowering_a_self_locked_load_needs_worm_torque(fmu: Path) -> None:
    """Load T aiding the motion of a self-locking gear: the worm must push with -eta_b T/ratio > 0 (1e-6)."""
    load, w_cmd = 20.0, 100.0
    with drive(fmu) as h:
        ratio, eta_b = h.get_value("gear.ratio"), h.get_value("gear.eta_back")
        rows = run(h, const(motor__w_cmd=w_cmd, barrel__tau_load=load), 1.5, STEADY)
    s = dict(zip(STEADY, rows[-1], strict=True))
    assert eta_b < 0.0 and s["worm.w"] == pytest.approx(w_cmd, rel=1e-9)
    assert s["worm.tau"] == pytest.approx(-eta_b * load / ratio, rel=1e-6)
    assert s["worm.tau"] > 0.0 and s["gear.eta"] == eta_b
    # Both sides feed the friction: loss = worm power + barrel-load power.
    assert s["gear.P_loss"] == pytest.approx(s["worm.tau"] * s["worm.w"] + load * s["barrel.w"], rel=1e-9)


@pytest.mark.parametrize(
    ("case", "w_cmd", "sign"),
    [("forward", 2.0, -1.0), ("lowering", 1.0, 1.0)],
)
def test_breakaway_thresholds_of_the_self_locking_gear(fmu: Path, case: str, w_cmd: float, sign: float) -> None:
    """Motor at its torque limit tau_p, load ramped down: the worm breaks away at T = ratio eta_f tau_p (against)
    or T = ratio tau_p / |eta_b| (aiding), within 1 %, with one switch."""
    tau_p = 0.5 if case == "forward" else 0.05
    # A slow command winds the shaft up almost quasi-statically (torque overshoot w_cmd sqrt(k J_motor) < 5 %
    # of tau_p) and a damped shaft rings down before the ramp starts.
    params = {"motor.tau_peak": tau_p, "shaft.b_internal": 2e-3}
    with drive(fmu, params) as h:
        ratio, eta_f, eta_b = (h.get_value(n) for n in ("gear.ratio", "gear.eta_forward", "gear.eta_back"))
        threshold = ratio * eta_f * tau_p if case == "forward" else ratio * tau_p / abs(eta_b)
        T0, ramp, t_hold = 1.5 * threshold, 1.0 * threshold, 0.5  # hold while the shaft winds up, then ramp

        def load(t: float) -> dict[str, float]:
            return {"motor.w_cmd": w_cmd, "barrel.tau_load": sign * (T0 - ramp * max(0.0, t - t_hold))}

        rows = run(h, load, 1.3, ["gear.locked", "motor.tau", "shaft.tau"])
        assert h.get_value("gear.switches") == 1.0
    locked = rows[:, 0]
    k = int(np.argmax(locked == 0.0))
    assert k > round(t_hold / H) and np.all(locked[:k] == 1.0) and np.all(locked[k:] == 0.0)
    assert rows[k - 1, 1] == tau_p  # the motor pushed with its full torque while locked
    T_break = abs(load(k * H)["barrel.tau_load"])
    assert T_break == pytest.approx(threshold, rel=0.01)


# ---------------------------------------------------------------- drive limits (README eq. 1)


def test_speed_command_is_clipped_and_power_limit_sets_the_loaded_speed(fmu: Path) -> None:
    """No load: the motor runs at w_max; a large load: speed where P_max/w = T/(ratio eta_f) + b_c w."""
    with drive(fmu) as h:
        w_max = h.get_value("motor.w_max")
        rows = run(h, const(motor__w_cmd=2000.0, barrel__tau_load=0.0), 1.0, ["motor.w"])
        assert rows[-1, 0] == pytest.approx(w_max, rel=1e-9)
    load = 70.0
    with drive(fmu) as h:
        p = values(h, ["gear.ratio", "gear.eta_forward", "shaft.b_casing", "motor.P_max", "motor.tau_peak"])
        rows = run(h, const(motor__w_cmd=600.0, barrel__tau_load=-load), 2.0, ["motor.w", "motor.tau"])
    tau_w = load / (p["gear.ratio"] * p["gear.eta_forward"])
    b, P = p["shaft.b_casing"], p["motor.P_max"]
    w = (-tau_w + math.sqrt(tau_w**2 + 4 * b * P)) / (2 * b)  # b w^2 + tau_w w - P = 0
    assert w < 600.0 and tau_w + b * w < p["motor.tau_peak"]  # the power limit, not the peak torque, binds
    assert rows[-1, 0] == pytest.approx(w, rel=1e-6)
    assert rows[-1, 1] * rows[-1, 0] == pytest.approx(P, rel=1e-9)


# ---------------------------------------------------------------- energy (README eq. 9)


def test_energy_balance_over_a_mixed_run(fmu: Path) -> None:
    """W_in = E_mech - E_mech(0) + E_loss through reversals, stick phases and back-driving (1e-6 of W_in)."""

    def inputs(t: float) -> dict[str, float]:
        w_cmd = 300.0 * math.sin(2 * math.pi * 1.3 * t) if t < 1.2 else 0.0
        return {"motor.w_cmd": w_cmd, "barrel.tau_load": 25.0 * math.sin(2 * math.pi * 0.7 * t) - 5.0}

    names = ["energy.W_in", "energy.E_mech", "energy.E_loss", "gear.locked", "motor.P"]
    with drive(fmu) as h:
        rows = run(h, inputs, 2.0, names)
        switches = h.get_value("gear.switches")
    W, E, L, locked = rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3]
    assert 0.0 < locked.mean() < 1.0 and switches >= 3  # both modes were visited
    assert np.all(np.diff(L) >= -1e-12)  # dissipation never runs backwards
    residual = np.abs(W - E - L)
    assert residual.max() < 1e-6 * np.abs(W).max(), residual.max()
    # No chattering: every stuck or moving phase lasts at least two communication steps.
    changes = np.flatnonzero(np.diff(locked) != 0.0)
    assert changes.size == switches  # no switch is undone within a step
    assert np.all(np.diff(changes) >= 2)


# ---------------------------------------------------------------- coupling at 1 ms


def spring_coupled(
    fmu: Path, step: float, k_c: float, c_c: float, w_cmd: float, duration: float
) -> tuple[np.ndarray, float]:
    """Barrel tied to ground by a spring-damper computed by the master from the outputs at t_k (held over the step)."""
    with drive(fmu) as h:
        u = h.buffer(["motor.w_cmd", "barrel.tau_load"])
        out = h.buffer(["barrel.phi", "barrel.w", "gear.locked"])
        y = h.pull(out).copy()
        rows = []
        for k in range(round(duration / step)):
            u.values[:] = [w_cmd, -k_c * y[0] - c_c * y[1]]
            h.push(u)
            h.do_step(k * step, step)
            y = h.pull(out).copy()
            rows.append([*y, u.values[1]])
        return np.array(rows), h.get_value("gear.switches")


def test_driving_into_a_spring_stalls_and_self_locks_at_1ms(fmu: Path) -> None:
    """Stall on a 150 N.m/rad barrel spring: T = ratio eta_f tau_peak (+1.5 %), then locked; 1 ms = 0.1 ms to 1e-4."""
    k_c, c_c, w_cmd = 150.0, 1.0, 20.0
    coarse, switches = spring_coupled(fmu, 1e-3, k_c, c_c, w_cmd, 3.0)
    fine, _ = spring_coupled(fmu, 1e-4, k_c, c_c, w_cmd, 3.0)
    with drive(fmu) as h:
        stall = h.get_value("gear.ratio") * h.get_value("gear.eta_forward") * h.get_value("motor.tau_peak")
    assert switches == 2.0  # breakaway at the start, stick at the stall: no chattering in between
    assert coarse[-1, 2] == 1.0 and np.all(coarse[-300:, 2] == 1.0)
    T_end = -coarse[-1, 3]
    gap = float(np.max(np.abs(coarse[:, 0] - fine[9::10, 0])))
    print(f"\nstall {stall:.1f} N.m, held {T_end:.1f} N.m ({T_end / stall - 1:+.1%}), {switches:.0f} switches, "
          f"1 ms vs 0.1 ms: {gap:.1e} rad")  # fmt: skip
    assert readme_quotes("FlexShaft", f"T = n \u03b7_f \u03c4_peak = {stall:.1f} N\u00b7m")
    assert stall <= T_end <= 1.015 * stall, (T_end, stall)  # held: at least the stall torque, little overshoot
    assert gap < 1e-4


def test_barrel_feels_the_reflected_worm_inertia_at_once(fmu: Path) -> None:
    """Direct feedthrough: while the worm drives, d(barrel.a)/d(tau_load) = 1/(J_b + ratio^2 J_w eta_f) (1e-9)."""
    with drive(fmu) as h:
        run(h, const(motor__w_cmd=150.0, barrel__tau_load=-10.0), 0.3, ["barrel.a"])
        ratio, eta_f = h.get_value("gear.ratio"), h.get_value("gear.eta_forward")
        J_app = h.get_value("barrel.J") + ratio**2 * h.get_value("worm.J_node") * eta_f
        a0 = h.get_value("barrel.a")
        h.set_values({"barrel.tau_load": -12.0})  # no step: same state, new input
        a1 = h.get_value("barrel.a")
    assert (a1 - a0) / -2.0 == pytest.approx(1.0 / J_app, rel=1e-9)
    assert readme_quotes("FlexShaft", f"J_b + n² J_w η_f = {J_app:.4f} kg·m²")  # the README's, for the Clutch coupling


def test_state_rollback_reproduces_the_stick_slip_history(fmu: Path) -> None:
    """get/set FMU state mid-run (gear moving, then locking) replays the same outputs bit for bit."""

    def inputs(t: float) -> dict[str, float]:
        return {"motor.w_cmd": 200.0 if t < 0.25 else 0.0, "barrel.tau_load": -15.0}

    names = ["barrel.phi", "worm.w", "gear.locked", "energy.E_loss"]
    with drive(fmu) as h:
        run(h, inputs, 0.2, names)
        state = h.get_state()
        u, out = h.buffer(["motor.w_cmd", "barrel.tau_load"]), h.buffer(names)
        histories = []
        for _ in range(2):
            h.set_state(state)
            rows = []
            for k in range(200, 500):
                u.values[:] = list(inputs(k * H).values())
                h.push(u)
                h.do_step(k * H, H)
                rows.append(h.pull(out).copy())
            histories.append(np.array(rows))
        h.free_state(state)
    first, second = histories
    assert first[0, 2] == 0.0 and first[-1, 2] == 1.0  # the replay crosses a stop
    np.testing.assert_array_equal(first, second)
