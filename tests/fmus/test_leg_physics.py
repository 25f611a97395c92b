"""Analytic checks of Leg.fmu (fmus/Leg/README.md): pendulum period, energy, mass properties, hard stops,
reference replay and the equation of motion (eq. 2) evaluated independently in Python."""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from fmu_support import readme_quotes

from plants.fmu import FmuError, FmuHandle

H = 1e-3
Value = float | int | bool | str

# Winter, D.A., Biomechanics and Motor Control of Human Movement, 4th ed., Wiley 2009:
# Table 4.1 (segment mass / body mass, CoM and radius-of-gyration fractions of the segment length)
# and Fig. 4.1 (segment lengths / body height).
WINTER_SHANK_MASS = 0.0465  # leg (shank) mass / M
WINTER_SHANK_LENGTH = 0.246  # knee-ankle / H (Fig. 4.1: 0.285 - 0.039)
WINTER_SHANK_COM = 0.433  # CoM from the knee / shank length (proximal)
WINTER_SHANK_ROG_KNEE = 0.528  # radius of gyration about the knee / shank length (proximal)
WINTER_FOOT_MASS = 0.0145  # foot mass / M
WINTER_FOOT_LENGTH = 0.152  # foot length / H
WINTER_FOOT_ROG_COM = 0.475  # foot radius of gyration about its CoM / foot length
WINTER_ANKLE_HEIGHT = 0.039  # ankle height above the sole / H
WINTER_THIGH_LENGTH = 0.245  # hip-knee / H (0.530 - 0.285)


@contextmanager
def leg(fmu: Path, params: Mapping[str, Value], inputs: Mapping[str, float] | None = None) -> Iterator[FmuHandle]:
    """An initialized Leg instance with the given parameters and initial inputs."""
    with FmuHandle(fmu, "leg") as handle:
        handle.set_values(params)
        handle.set_values(inputs or {})
        handle.initialize(0.0)
        yield handle


def mass_properties(h: FmuHandle) -> tuple[float, float, float, float]:
    """J (kg.m2), m (kg), c (m) and g (m/s2) as the FMU computed them."""
    return h.get_value("segment.J_knee"), h.get_value("segment.mass"), h.get_value("segment.com"), h.get_value("g")


def free_run(h: FmuHandle, duration: float, names: Sequence[str], step: float = H) -> np.ndarray:
    """Outputs at t = 0, H, 2H, ... with the inputs left as they are."""
    out = h.buffer(names)
    rows = [h.pull(out).copy()]
    for k in range(round(duration / step)):
        h.do_step(k * step, step)
        rows.append(h.pull(out).copy())
    return np.array(rows)


def pendulum(mode: str, amplitude: float) -> dict[str, Value]:
    """Free pendulum under a fixed vertical thigh: no damping, stops out of the way, released at rest."""
    return {
        "mode": mode,
        "b_passive": 0.0,
        "stop_extension": -0.5,
        "init_from_reference": False,
        "phi_start": amplitude,
        "w_start": 0.0,
    }


# ---------------------------------------------------------------- a. pendulum period


@pytest.mark.parametrize("mode", ["prosthesis", "human"])
def test_small_oscillation_period(leg_fmu: Path, mode: str) -> None:
    """The period over 10 swings equals 2*pi*sqrt(J/(m g c)) (0.5 %) and its amplitude-corrected value (1e-7)."""
    theta0 = 0.02
    with leg(leg_fmu, pendulum(mode, theta0)) as h:
        J, m, c, g = mass_properties(h)
        T0 = 2.0 * math.pi * math.sqrt(J / (m * g * c))
        phi = free_run(h, 10.5 * T0, ["knee.phi"])[:, 0]
    t = np.arange(phi.size) * H
    down = np.flatnonzero((phi[:-1] > 0.0) & (phi[1:] <= 0.0))
    crossings = t[down] + phi[down] / (phi[down] - phi[down + 1]) * H  # linear interpolation
    assert crossings.size >= 11
    period = (crossings[-1] - crossings[0]) / (crossings.size - 1)
    assert abs(period / T0 - 1.0) < 5e-3, (period, T0)
    # Finite amplitude: T = T0 (1 + theta0^2/16 + 11 theta0^4/3072 + ...)
    T_amp = T0 * (1.0 + theta0**2 / 16.0 + 11.0 * theta0**4 / 3072.0)
    assert abs(period / T_amp - 1.0) < 1e-7, (period, T_amp)


# ---------------------------------------------------------------- b. energy


@pytest.mark.parametrize("mode", ["prosthesis", "human"])
def test_energy_of_undamped_pendulum_is_conserved(leg_fmu: Path, mode: str) -> None:
    """E_mech starts at m g c (1 - cos theta0) and drifts < 1e-9 relative over 10 s (RK4, H = 1 ms)."""
    # 0.45 rad, not 0.5: the lowest allowed extension stop is -0.5 rad, which a 0.5 rad swing would graze.
    theta0 = 0.45
    with leg(leg_fmu, pendulum(mode, theta0)) as h:
        _, m, c, g = mass_properties(h)
        rows = free_run(h, 10.0, ["E_mech", "knee.phi", "tau_passive"])
    energy = rows[:, 0]
    assert energy[0] == pytest.approx(m * g * c * (1.0 - math.cos(theta0)), rel=1e-12)
    assert np.all(rows[:, 2] == 0.0)  # never touched a stop
    assert rows[:, 1].min() == pytest.approx(-theta0, abs=1e-6)  # swings through to the other side
    drift = float(np.max(np.abs(energy - energy[0])) / energy[0])
    assert drift < 1e-9, drift


# ---------------------------------------------------------------- c. mass properties


@pytest.mark.parametrize(("body_mass", "body_height"), [(74.3, 1.725), (60.0, 1.6), (110.0, 1.95)])
def test_human_mass_properties_follow_winter(leg_fmu: Path, body_mass: float, body_height: float) -> None:
    """segment.mass/com/J_knee equal README eq. 1 recomputed from Winter's fractions (1e-12 relative)."""
    Ls = WINTER_SHANK_LENGTH * body_height
    ms = WINTER_SHANK_MASS * body_mass
    cs = WINTER_SHANK_COM * Ls
    Js = ms * (WINTER_SHANK_ROG_KNEE * Ls) ** 2
    mf = WINTER_FOOT_MASS * body_mass
    cf = Ls + 0.5 * WINTER_ANKLE_HEIGHT * body_height  # foot CoM on the shank axis, half the ankle height below
    Jf = mf * (WINTER_FOOT_ROG_COM * WINTER_FOOT_LENGTH * body_height) ** 2 + mf * cf**2  # parallel axes
    m, c, J = ms + mf, (ms * cs + mf * cf) / (ms + mf), Js + Jf
    with leg(leg_fmu, {"mode": "human", "body_mass": body_mass, "body_height": body_height}) as h:
        got_J, got_m, got_c, _ = mass_properties(h)
        thigh = h.get_value("thigh_length")
    assert got_m == pytest.approx(m, rel=1e-12)
    assert got_c == pytest.approx(c, rel=1e-12)
    assert got_J == pytest.approx(J, rel=1e-12)
    assert thigh == pytest.approx(WINTER_THIGH_LENGTH * body_height, rel=1e-12)
    if (body_mass, body_height) == (74.3, 1.725):  # README eq. 1 quotes the recomputed figures for WBDS01
        assert readme_quotes("Leg", f"this gives m = {m:.2f} kg, c = {c:.3f} m, J = {J:.3f} kg·m²")


def test_prosthesis_mass_properties(leg_fmu: Path) -> None:
    """Prosthesis: m = 3 kg, c = 0.4 * 0.35 m = 0.14 m, J = 3 (0.5 * 0.35)^2 kg.m2."""
    with leg(leg_fmu, {"mode": "prosthesis"}) as h:
        inertia, m, c, _ = mass_properties(h)
    assert m == 3.0
    assert c == pytest.approx(0.14, rel=1e-12)
    assert inertia == pytest.approx(3.0 * 0.175**2, rel=1e-12)


def test_negative_inertia_about_the_com_is_refused(leg_fmu: Path) -> None:
    """A radius of gyration about the knee below the CoM distance (J < m c^2) fails initialization."""
    with FmuHandle(leg_fmu, "bad") as h:
        h.set_values({"shank_rog_knee_fraction": 0.2})
        with pytest.raises(FmuError, match="inertia"):
            h.initialize(0.0)


def test_crossed_stops_are_refused(leg_fmu: Path) -> None:
    """A flexion stop at or below the extension stop fails initialization naming both."""
    with FmuHandle(leg_fmu, "bad") as h:
        h.set_values({"mode": "prosthesis", "stop_extension": 0.5, "prosthesis_stop_flexion": 0.5})
        with pytest.raises(FmuError, match="flexion stop"):
            h.initialize(0.0)


# ---------------------------------------------------------------- d. hard stops


@pytest.mark.parametrize(
    ("tau", "phi_start", "stop_name", "stop"),
    [(-20.0, 0.0, "stop_extension", 0.0), (20.0, 1.5, "prosthesis_stop_flexion", 1.5708)],
)
def test_constant_push_settles_at_tau_over_k(
    leg_fmu: Path, tau: float, phi_start: float, stop_name: str, stop: float
) -> None:
    """Without gravity a constant device torque T rests in the stop at theta = stop + T/k_stop."""
    params: dict[str, Value] = {"mode": "prosthesis", "g": 0.0, "init_from_reference": False, "phi_start": phi_start}
    with leg(leg_fmu, params, {"tau_device": tau}) as h:
        k_stop = h.get_value("k_stop")
        assert h.get_value(stop_name) == stop
        rows = free_run(h, 1.5, ["knee.phi", "knee.w", "tau_passive", "knee.a"])
    theta, w, passive, acc = rows[-1]
    assert theta == pytest.approx(stop + tau / k_stop, abs=1e-9)
    assert abs(w) < 1e-8 and abs(acc) < 1e-6
    assert passive == pytest.approx(-tau, abs=1e-6)


@pytest.mark.parametrize(
    ("phi_start", "w_start", "stop"),
    [
        (-0.01, 5.0, "extension"),  # leaving fast: the spring-damper sum k*0.01 - b*5 = -40 is clipped to 0
        (-0.01, 0.5, "extension"),  # leaving slowly: the stop still pushes, 10 - 5 = 5 N.m
        (-0.03, -0.2, "extension"),  # entering
        (1.5808, -5.0, "flexion"),
        (1.5808, -0.5, "flexion"),
    ],
)
def test_stop_pushes_but_never_pulls(leg_fmu: Path, phi_start: float, w_start: float, stop: str) -> None:
    """Inside a stop tau_passive = max(0, k (lo - theta) - b w) (min(0, ...) at the flexion stop), never pulling."""
    params: dict[str, Value] = {
        "mode": "prosthesis",
        "g": 0.0,
        "b_passive": 0.0,
        "init_from_reference": False,
        "phi_start": phi_start,
        "w_start": w_start,
    }
    with leg(leg_fmu, params) as h:
        k, b = h.get_value("k_stop"), h.get_value("b_stop")
        lo, hi = h.get_value("stop_extension"), h.get_value("prosthesis_stop_flexion")
        rows = free_run(h, 0.05, ["knee.phi", "knee.w", "tau_passive"], step=2.5e-4)
    theta, w, passive = rows.T
    inside_lo, inside_hi = theta < lo, theta > hi
    assert np.any(inside_lo if stop == "extension" else inside_hi)
    expected = np.where(
        inside_lo,
        np.maximum(0.0, k * (lo - theta) - b * w),
        np.where(inside_hi, np.minimum(0.0, k * (hi - theta) - b * w), 0.0),
    )
    np.testing.assert_allclose(passive, expected, rtol=1e-12, atol=1e-12)
    assert np.all(passive[inside_lo] >= 0.0) and np.all(passive[inside_hi] <= 0.0)
    if abs(w_start) == 5.0:  # clipped all the way out: no torque at all, the knee coasts at w_start
        assert np.all(passive == 0.0)
        np.testing.assert_allclose(w, w_start, rtol=0, atol=1e-12)
        t = np.arange(theta.size) * 2.5e-4
        np.testing.assert_allclose(theta, phi_start + w_start * t, rtol=0, atol=1e-12)
    if (phi_start, w_start) == (-0.01, 0.5):
        assert passive[0] == pytest.approx(k * 0.01 - b * 0.5, rel=1e-12)


# ---------------------------------------------------------------- e. reference replay (human mode)

REPLAY_INPUTS = ("thigh.phi", "thigh.w", "thigh.a", "thigh.j", "ref.phi", "ref.w", "ref.a", "ref.j", "ref.tau")


def replay_inputs(t: float, with_jerk: bool = True) -> list[float]:
    """A consistent synthetic gait: thigh and knee sinusoids with exact derivatives, arbitrary ref.tau."""
    w = 2.0 * math.pi
    st, ct = math.sin(w * t + 0.4), math.cos(w * t + 0.4)
    sk, ck = math.sin(w * t), math.cos(w * t)
    jerk = 1.0 if with_jerk else 0.0
    return [
        0.3 * st,
        0.3 * w * ct,
        -0.3 * w**2 * st,
        -0.3 * w**3 * ct * jerk,
        0.6 + 0.5 * sk,
        0.5 * w * ck,
        -0.5 * w**2 * sk,
        -0.5 * w**3 * ck * jerk,
        10.0 * math.sin(3.0 * t) - 4.0,
    ]


def replay_error(fmu: Path, step: float, with_jerk: bool, duration: float = 2.0) -> float:
    """Largest |knee.phi - ref.phi| at the communication points of a K_h = B_h = 0 replay."""
    with FmuHandle(fmu, "replay") as h:
        h.set_values({"mode": "human", "init_from_reference": True})
        u = h.buffer(REPLAY_INPUTS)
        out = h.buffer(["knee.phi"])
        u.values[:] = replay_inputs(0.0, with_jerk)
        h.push(u)
        h.initialize(0.0)
        err = 0.0
        for k in range(round(duration / step)):
            t = k * step
            u.values[:] = replay_inputs(t, with_jerk)
            h.push(u)
            h.do_step(t, step)
            err = max(err, abs(float(h.pull(out)[0]) - replay_inputs(t + step)[4]))
    return err


def test_replay_follows_the_reference(leg_fmu: Path) -> None:
    """With K_h = B_h = 0 the reconstructed load makes the reference a solution: < 1e-4 rad over 2 s at 1 ms."""
    err = replay_error(leg_fmu, 1e-3, with_jerk=True)
    assert err < 1e-4, err
    # What is left is the third-order input extrapolation: second order in H globally.
    ratio = replay_error(leg_fmu, 2e-3, with_jerk=True) / err
    assert 3.5 < ratio < 4.5, ratio


def test_replay_without_jerk_lags_first_order(leg_fmu: Path) -> None:
    """Jerk inputs left at 0 (acceleration held over a step) give the README's first-order lag, ~H/2."""
    err = replay_error(leg_fmu, 1e-3, with_jerk=False)
    ratio = replay_error(leg_fmu, 2e-3, with_jerk=False) / err
    assert 1.8 < ratio < 2.2, ratio
    assert err > 100.0 * replay_error(leg_fmu, 1e-3, with_jerk=True)


@pytest.mark.parametrize("tau", [0.0, 7.5, -12.0])
def test_knee_acceleration_on_the_reference_is_ref_a_plus_device(leg_fmu: Path, tau: float) -> None:
    """On the reference the knee accelerates at ref.a + tau_device/J, whatever K_h, B_h, the thigh and ref.tau."""
    inputs = dict(zip(REPLAY_INPUTS, replay_inputs(0.37), strict=True))
    inputs.update({"K_h": 50.0, "B_h": 3.0, "tau_device": tau})
    with leg(leg_fmu, {"mode": "human", "init_from_reference": True}, inputs) as h:
        J = h.get_value("segment.J_knee")
        assert h.get_value("knee.phi") == inputs["ref.phi"] and h.get_value("knee.w") == inputs["ref.w"]
        assert h.get_value("knee.a") == pytest.approx(inputs["ref.a"] + tau / J, rel=1e-12, abs=1e-11)
        assert h.get_value("tau_muscle") == pytest.approx(inputs["ref.tau"], rel=1e-12)
        assert h.get_value("tau_device_applied") == tau


# ---------------------------------------------------------------- f. equation of motion (eq. 2)


def passive_eq4(theta: float, omega: float, p: Mapping[str, float]) -> float:
    """README eq. 4: viscous damping plus one-sided spring-damper stops."""
    tau = -p["b_passive"] * omega
    if theta < p["lo"]:
        tau += max(0.0, p["k_stop"] * (p["lo"] - theta) - p["b_stop"] * omega)
    elif theta > p["hi"]:
        tau += min(0.0, p["k_stop"] * (p["hi"] - theta) - p["b_stop"] * omega)
    return tau


def gravity_inertial_eq2(theta: float, th: Sequence[float], p: Mapping[str, float]) -> float:
    """README eq. 2 right-hand side without tau: J a_t + m c L (a_t cos - w_t^2 sin) + m g c sin(phi_t - theta)."""
    phi_t, w_t, a_t = th
    J, m, c, L, g = p["J"], p["m"], p["c"], p["L"], p["g"]
    thigh_motion = m * c * L * (a_t * math.cos(theta) - w_t**2 * math.sin(theta))
    return J * a_t + thigh_motion + m * g * c * math.sin(phi_t - theta)


def energy_eq7(theta: float, omega: float, th: Sequence[float], p: Mapping[str, float]) -> float:
    """README eq. 7: kinetic + potential energy of the shank in the lab frame."""
    phi_t, w_t, _ = th
    J, m, c, L, g = p["J"], p["m"], p["c"], p["L"], p["g"]
    phi, phidot = phi_t - theta, w_t - omega
    vx = L * w_t * math.cos(phi_t) + c * phidot * math.cos(phi)
    vy = L * w_t * math.sin(phi_t) + c * phidot * math.sin(phi)
    kinetic = 0.5 * m * (vx**2 + vy**2) + 0.5 * (J - m * c**2) * phidot**2
    return kinetic + m * g * (L * (1 - math.cos(phi_t)) + c * (1 - math.cos(phi)))


def extrapolated(phi: float, w: float, a: float, j: float, s: float) -> tuple[float, float, float]:
    """Third-order extrapolation of a kinematic input over s seconds (README, inputs within a step)."""
    return phi + w * s + 0.5 * a * s**2 + j * s**3 / 6.0, w + a * s + 0.5 * j * s**2, a + j * s


INPUT_NAMES = (*REPLAY_INPUTS, "K_h", "B_h", "tau_device")
OUTPUT_NAMES = ("knee.phi", "knee.w", "knee.a", "tau_passive", "tau_muscle", "tau_load", "shank.phi", "E_mech")


@pytest.mark.parametrize("mode", ["prosthesis", "human"])
def test_knee_acceleration_matches_equation_2(leg_fmu: Path, mode: str) -> None:
    """At random states and inputs (moving thigh, stops hit) knee.a and all moments equal eqs. 2-7 in Python."""
    rng = np.random.default_rng(20261212)
    with leg(leg_fmu, {"mode": mode, "init_from_reference": False, "phi_start": 0.5}) as h:
        J, m, c, g = mass_properties(h)
        p = {
            "J": J,
            "m": m,
            "c": c,
            "g": g,
            "L": h.get_value("thigh_length"),
            "b_passive": h.get_value("b_passive"),
            "k_stop": h.get_value("k_stop"),
            "b_stop": h.get_value("b_stop"),
            "lo": h.get_value("stop_extension"),
            "hi": h.get_value("stop_flexion" if mode == "human" else "prosthesis_stop_flexion"),
        }
        u = h.buffer(INPUT_NAMES)
        out = h.buffer(OUTPUT_NAMES)
        t, contacts, samples = 0.0, 0, 0
        for _ in range(25):
            u.values[:] = [
                *rng.uniform([-0.6, -4.0, -40.0, -300.0], [0.6, 4.0, 40.0, 300.0]),
                *rng.uniform([-0.3, -5.0, -50.0, -500.0], [1.8, 5.0, 50.0, 500.0]),
                rng.uniform(-40.0, 40.0),
                rng.uniform(0.0, 200.0),
                rng.uniform(0.0, 10.0),
                rng.uniform(-60.0, 60.0),
            ]
            h.push(u)
            for s_since_set in (0.0, H):  # right after setting the inputs, and after one step with them
                if s_since_set > 0.0:
                    h.do_step(t, H)
                    t += H
                theta, omega, acc, passive, muscle, load, shank, energy = (float(x) for x in h.pull(out))
                v = dict(zip(INPUT_NAMES, (float(x) for x in u.values), strict=True))
                th = extrapolated(v["thigh.phi"], v["thigh.w"], v["thigh.a"], v["thigh.j"], s_since_set)
                ref = extrapolated(v["ref.phi"], v["ref.w"], v["ref.a"], v["ref.j"], s_since_set)
                exp_passive = passive_eq4(theta, omega, p)
                if mode == "human":
                    exp_muscle = v["ref.tau"] + v["K_h"] * (ref[0] - theta) + v["B_h"] * (ref[1] - omega)  # eq. 5
                    exp_load = (  # eq. 6
                        J * ref[2] - gravity_inertial_eq2(ref[0], th, p) - v["ref.tau"] - passive_eq4(ref[0], ref[1], p)
                    )
                else:
                    exp_muscle = exp_load = 0.0
                tau = exp_passive + exp_muscle + exp_load + v["tau_device"]  # eq. 3
                assert passive == pytest.approx(exp_passive, rel=1e-12, abs=1e-10)
                assert muscle == pytest.approx(exp_muscle, rel=1e-12, abs=1e-10)
                assert load == pytest.approx(exp_load, rel=1e-12, abs=1e-10)
                assert acc == pytest.approx((gravity_inertial_eq2(theta, th, p) + tau) / J, rel=1e-11, abs=1e-9)
                assert shank == pytest.approx(th[0] - theta, rel=1e-12, abs=1e-14)
                assert energy == pytest.approx(energy_eq7(theta, omega, th, p), rel=1e-12, abs=1e-12)
                contacts += theta < p["lo"] or theta > p["hi"]
                samples += 1
            for _ in range(int(rng.integers(5, 60))):  # wander to a new state with these inputs
                h.do_step(t, H)
                t += H
    assert 0 < contacts < samples  # both free motion and stop contact were checked


# ---------------------------------------------------------------- device inertia (eq. 2')


def test_declared_device_inertia_slows_the_pendulum_and_keeps_energy(leg_fmu: Path) -> None:
    """J_device adds to the knee inertia: period 2*pi*sqrt((J + J_dev)/(m g c)), energy still conserved."""
    theta0, j_dev = 0.02, 0.2
    with leg(leg_fmu, pendulum("prosthesis", theta0), {"J_device": j_dev}) as h:
        J, m, c, g = mass_properties(h)
        T0 = 2.0 * math.pi * math.sqrt((J + j_dev) / (m * g * c))
        rows = free_run(h, 10.5 * T0, ["knee.phi", "E_mech"])
    phi, energy = rows[:, 0], rows[:, 1]
    t = np.arange(phi.size) * H
    down = np.flatnonzero((phi[:-1] > 0.0) & (phi[1:] <= 0.0))
    crossings = t[down] + phi[down] / (phi[down] - phi[down + 1]) * H
    period = (crossings[-1] - crossings[0]) / (crossings.size - 1)
    assert period / (T0 * (1.0 + theta0**2 / 16.0)) == pytest.approx(1.0, abs=1e-6)
    assert float(np.max(np.abs(energy - energy[0])) / energy[0]) < 1e-9
