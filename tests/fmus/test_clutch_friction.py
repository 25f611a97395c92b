"""Analytic checks of Clutch.fmu's disc stack (fmus/Clutch/README.md eq. 4-7, "Stick and slip"): normal force
from the motor datasheet, 115 N.m holding torque, break-away at tau_limit, kinetic/static ratio, chattering,
engagement and release after a power loss. The figures README "Engagement and release" and "Stick and slip"
quote are computed here (`pytest -s` prints them) and checked against the README text."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pytest
from clutch_support import H, Value, clutch, run
from fmpy.validation import validate_fmu
from fmu_support import readme_quotes, spec_start
from scipy.optimize import brentq

from orchestrator.paths import fmu_path
from plants.fmu import FmuError, FmuHandle

# maxon EC 45 flat 30 W, part 339282 (36 V): stall torque 380 mN.m / starting current 5.38 A = 70.6 mN.m/A,
# 36 V / 5.38 A = 6.69 Ohm (as rounded in the spec), nominal current 0.849 A.
K_T = 0.0706
I_NOM = 0.849
R_MOTOR = 6.69
# seed 003 section III.B: 1.5 mm ball screw, 115 N.m static holding torque at the nominal current.
PITCH = 1.5e-3
TAU_HOLD = 115.0
TAU_LIMIT = 80.0
# Spec defaults (assumptions, fmus/Clutch/variables.yaml): the analytic values below are derived from them.
SPEC = {
    "screw.efficiency": 0.9,
    "spring.F0": 10.0,
    "spring.k": 2.0e4,
    "stack.gap": 1.0e-4,
    "stack.k": 2.0e6,
    "stack.zeta": 0.7,
    "mu_s": 0.3,
    "mu_k_ratio": 0.8,
    "n_surfaces": 90,
    "motor.J_rotor": 9.25e-6,
    "motor.L": 1.4e-3,
    "motor.b": 7.9e-6,
    "plate.mass": 0.02,
    "hall.v0": 1.0,
    "hall.gain": 5000.0,
}
README = Path(__file__).resolve().parents[2] / "fmus" / "Clutch" / "README.md"
BREAKAWAY_SETTINGS = [20.0, 50.0, 80.0, 115.0, 200.0]  # tau_limit, N.m: README "Stick and slip" lists them
RELEASE_TIME_DOCUMENTED = 0.010  # README "Engagement and release": F_n = 0 within 10 ms of a power loss


def test_rounded_datasheet_figures() -> None:
    """The spec's k_t and R are the catalogue ratios 380 mN.m / 5.38 A and 36 V / 5.38 A, rounded."""
    assert abs(K_T / (0.380 / 5.38) - 1.0) < 1e-3
    assert abs(R_MOTOR / (36.0 / 5.38) - 1.0) < 1e-3


def screw_force(i: float) -> float:
    """Axial force of the ball screw, F = 2 pi eta k_t i / p (README eq. 4)."""
    return 2.0 * math.pi * SPEC["screw.efficiency"] * K_T * i / PITCH


def static_normal_force(i: float) -> float:
    """Stack force at the static equilibrium of eq. 6: k_st (F_s - F0 - k_s g) / (k_s + k_st)."""
    ks, kst = SPEC["spring.k"], SPEC["stack.k"]
    return kst * (screw_force(i) - SPEC["spring.F0"] - ks * SPEC["stack.gap"]) / (ks + kst)


def i_engage() -> float:
    """Current at which the plate just touches the stack: F_s = F0 + k_s g."""
    return (SPEC["spring.F0"] + SPEC["spring.k"] * SPEC["stack.gap"]) / screw_force(1.0)


def current_for(tau: float) -> float:
    """Current whose static capacity is tau: capacity is affine in i above i_engage through (i_nom, 115 N.m)."""
    return i_engage() + tau / TAU_HOLD * (I_NOM - i_engage())


def m_eq() -> float:
    """Plate mass plus the rotor reflected through the screw, J (2 pi / p)^2."""
    return SPEC["plate.mass"] + SPEC["motor.J_rotor"] * (2.0 * math.pi / PITCH) ** 2


def test_fmu_validates(clutch_dir: Path) -> None:
    """fmpy's validator finds nothing wrong with the model description."""
    assert validate_fmu(str(fmu_path("Clutch"))) == []


def test_spec_defaults_are_the_ones_the_analysis_uses(clutch_dir: Path) -> None:
    """The parameter values behind the analytic figures of this file are the FMU's defaults."""
    with clutch(clutch_dir) as h:
        for name, value in SPEC.items():
            assert h.get_value(name) == pytest.approx(value, rel=1e-12), name
        assert h.get_value("motor.k_t") == K_T
        assert h.get_value("motor.R") == R_MOTOR
        assert h.get_value("motor.i_nominal") == I_NOM
        assert h.get_value("screw.pitch") == PITCH
        assert h.get_value("tau_hold_nominal") == TAU_HOLD


def test_normal_force_hall_and_capacity_after_engagement(clutch_dir: Path) -> None:
    """From open, nominal current settles at F_n = k_st (F_s - F0 - k_s g)/(k_s + k_st); x, hall.v, capacity follow."""
    with clutch(clutch_dir, {"tau_limit": TAU_HOLD}, {"knee.phi": 0.5}) as h:
        assert h.get_value("normal_force") == 0.0 and h.get_value("stuck") == 0.0
        rows = run(h, ["engage"], lambda t: [1.0], ["normal_force", "plate.x", "hall.v", "tau_capacity"], 400)
        fn, x, hall, cap = rows[-1]
        r_eff = h.get_value("r_eff")
        fn_nominal = h.get_value("F_n_nominal")
    expected = static_normal_force(I_NOM)
    assert f"F_n,nominal = {expected:.2f} N" in README.read_text(encoding="utf-8")  # the figure the README quotes
    assert fn_nominal == pytest.approx(expected, rel=1e-12)
    assert fn == pytest.approx(expected, rel=1e-6)
    assert x == pytest.approx(SPEC["stack.gap"] + expected / SPEC["stack.k"], rel=1e-6)
    assert hall == pytest.approx(SPEC["hall.v0"] + SPEC["hall.gain"] * x, rel=1e-12)
    # r_eff is the derived parameter: 115 N.m = mu_s n r_eff F_n at the nominal current
    assert r_eff == pytest.approx(TAU_HOLD / (SPEC["mu_s"] * SPEC["n_surfaces"] * expected), rel=1e-12)
    assert 0.010 < r_eff < 0.030  # fits a wafer stack inside a brace-mounted housing
    assert cap == pytest.approx(TAU_HOLD, rel=1e-6)


def test_first_contact_time_of_the_plate(clutch_dir: Path) -> None:
    """A nominal-current step closes the gap when m_eq x'' = F_s - F0 - k_s x reaches x = g (undamped: 12.3 ms)."""
    ks, g = SPEC["spring.k"], SPEC["stack.gap"]
    x_rest = -SPEC["spring.F0"] / (ks + 1.0e7)  # resting on the back stop
    x_inf = (screw_force(I_NOM) - SPEC["spring.F0"]) / ks
    t_contact = math.acos((x_inf - g) / (x_inf - x_rest)) / math.sqrt(ks / m_eq())
    step = 1e-5
    with clutch(clutch_dir, {"tau_limit": TAU_HOLD}) as h:
        rows = run(h, ["engage"], lambda t: [1.0], ["normal_force", "hall.v"], 1400, step)
    assert rows[0, 1] == pytest.approx(SPEC["hall.v0"] + SPEC["hall.gain"] * x_rest, rel=1e-9)
    measured = np.argmax(rows[:, 0] > 0.0) * step
    # later by the 0.2 ms current loop and the screw's viscous friction (0.04 of critical)
    assert 0.0 < measured - t_contact < 0.4e-3, (measured, t_contact)
    quoted = f"closes the gap in {measured * 1e3:.1f} ms (undamped estimate {t_contact * 1e3:.1f} ms"
    print(f"\nClutch README, Engagement and release: {quoted})")
    assert readme_quotes("Clutch", quoted), quoted


def test_engagement_transient_is_the_one_the_readme_quotes(clutch_dir: Path) -> None:
    """The 162 kg reflected mass hits the stack: peak F_n and capacity, settling to 2 % of the static F_n, and the
    capacity peak at the 80 N.m setting (10 us steps; `pytest -s` prints the figures the README quotes)."""
    step, n = 1e-5, 10000
    peaks = {}
    for tau_limit in (TAU_HOLD, TAU_LIMIT):
        with clutch(clutch_dir, {"tau_limit": tau_limit}) as h:
            rows = run(h, ["engage"], lambda t: [1.0], ["normal_force", "tau_capacity"], n, step)
        fn, cap = rows.T
        final = static_normal_force(current_for(tau_limit))  # eq. 6 at rest, the value it settles to
        assert fn[-1] == pytest.approx(final, rel=5e-3)
        assert cap[-1] == pytest.approx(tau_limit, rel=5e-3)
        outside = np.flatnonzero(np.abs(fn - final) > 0.02 * final)
        assert outside[-1] < n - 1000  # settled well before the end of the run
        peaks[tau_limit] = (float(fn.max()), float(cap.max()), (outside[-1] + 1) * step)
    fn_peak, cap_peak, settle = peaks[TAU_HOLD]
    ratio = fn_peak / static_normal_force(I_NOM)
    assert ratio > 1.0  # the plate arrives at the stack moving: an overshoot
    quoted = [
        f"F_n overshoots to {fn_peak:.0f} N ({ratio:.2f} × the final value; capacity {cap_peak:.0f} N·m)",
        f"settles within 2 % after {settle * 1e3:.0f} ms",
        f"the transient capacity peaks at {peaks[TAU_LIMIT][1]:.0f} N·m",
    ]
    print("\nClutch README, Engagement and release: " + "; ".join(quoted))
    for text in quoted:
        assert readme_quotes("Clutch", text), text


def breakaway(h: FmuHandle, rate: float, n: int) -> np.ndarray:
    """Barrel held, knee pushed into flexion at `rate` through the cuff; rows of tau_clutch, stuck, capacity, ratio."""
    phi0 = h.get_value("knee.phi")
    return run(
        h,
        ["knee.phi", "knee.w"],
        lambda t: [phi0 + rate * t, rate],
        ["tau_clutch", "stuck", "tau_capacity", "knee.tau", "ratio"],
        n,
    )


def test_holding_torque_at_nominal_current(clutch_dir: Path) -> None:
    """Stuck at nominal current, a slowly pushed knee breaks the stack loose at 115 +- 2 N.m."""
    with clutch(clutch_dir, {"init_engaged": True, "tau_limit": TAU_HOLD}, {"engage": 1.0, "knee.phi": 0.5}) as h:
        assert h.get_value("stuck") == 1.0
        rows = breakaway(h, 0.05, 2500)
        switches = h.get_value("switch_count")
    tau, stuck = rows[:, 0], rows[:, 1]
    first_slip = int(np.argmax(stuck < 0.5))
    assert first_slip > 0 and np.all(stuck[:first_slip] == 1.0) and np.all(stuck[first_slip:] == 0.0)
    hold = float(np.max(np.abs(tau[:first_slip])))
    assert hold == pytest.approx(TAU_HOLD, abs=2.0)
    assert hold == pytest.approx(TAU_HOLD, abs=0.1)  # the torque grows 0.06 N.m per step at this rate
    assert switches == 1.0
    quoted = f"holding torque {hold:.1f} N·m at the nominal current"
    print(f"\nClutch README, Stick and slip: {quoted}")
    assert readme_quotes("Clutch", quoted), quoted


def test_80_nm_setting_sticks_below_and_slips_above(clutch_dir: Path) -> None:
    """At the current of the 80 N.m setting a torque ramp is held up to 80 N.m and slips at 0.8 x 80 above it."""
    i80 = current_for(TAU_LIMIT)
    # README eq. 7a, the closed form the FMU inverts, gives the same current as the affine capacity above ...
    ks, kst = SPEC["spring.k"], SPEC["stack.k"]
    r_eff = TAU_HOLD / (SPEC["mu_s"] * SPEC["n_surfaces"] * static_normal_force(I_NOM))
    fn_lim = TAU_LIMIT / (SPEC["mu_s"] * SPEC["n_surfaces"] * r_eff)
    eq_7a = (SPEC["spring.F0"] + ks * SPEC["stack.gap"] + fn_lim * (ks + kst) / kst) / screw_force(1.0)
    assert i80 == pytest.approx(eq_7a, rel=1e-12)
    # ... and the figure README eq. 7a quotes is this computed one, to its 4 decimals
    assert f"{i80:.4f} A for 80 N·m" in README.read_text(encoding="utf-8")
    with clutch(clutch_dir, {"init_engaged": True}, {"engage": 1.0, "knee.phi": 0.3}) as h:
        assert h.get_value("tau_limit") == TAU_LIMIT  # the default setting
        assert h.get_value("i_hold") == pytest.approx(i80, rel=1e-12)
        assert h.get_value("tau_capacity") == pytest.approx(TAU_LIMIT, rel=1e-9)
        rows = breakaway(h, 0.05, 2500)
        switches = h.get_value("switch_count")
    tau, stuck, cap = np.abs(rows[:, 0]), rows[:, 1], rows[:, 2]
    first_slip = int(np.argmax(stuck < 0.5))
    assert np.all(cap == pytest.approx(TAU_LIMIT, rel=1e-9))
    assert np.all(tau[:first_slip] <= TAU_LIMIT)  # held everywhere below the limit
    assert tau[first_slip - 1] > TAU_LIMIT - 0.1  # ... and right up to it
    assert np.all(stuck[first_slip:] == 0.0)  # no re-sticking while the push continues
    slipping = tau[first_slip + 50 :]
    np.testing.assert_allclose(slipping, SPEC["mu_k_ratio"] * TAU_LIMIT, rtol=1e-3)
    assert switches == 1.0
    print(f"\nClutch README, Stick and slip: after the 80 N·m break-away {slipping.mean() / TAU_LIMIT:.3f} × static")


@pytest.mark.parametrize("tau_limit", BREAKAWAY_SETTINGS)
def test_breakaway_torque_is_the_tau_limit_parameter(clutch_dir: Path, tau_limit: float) -> None:
    """For any tau_limit the holding current is the closed-form current_for(tau_limit) (the capacity is affine
    in i through i_engage and (i_nom, 115 N.m)), and a slowly pushed knee breaks the stack loose at tau_limit."""
    with clutch(clutch_dir, {"init_engaged": True, "tau_limit": tau_limit}, {"engage": 1.0, "knee.phi": 0.3}) as h:
        assert h.get_value("i_hold") == pytest.approx(current_for(tau_limit), rel=1e-12)
        assert h.get_value("motor.i") == pytest.approx(current_for(tau_limit), rel=1e-12)
        assert h.get_value("tau_capacity") == pytest.approx(tau_limit, rel=1e-9)
        rate = 0.05 * tau_limit / TAU_LIMIT  # the same number of steps up to the limit for every setting
        rows = breakaway(h, rate, 2500)
    tau, stuck = np.abs(rows[:, 0]), rows[:, 1]
    first_slip = int(np.argmax(stuck < 0.5))
    assert first_slip > 0 and np.all(stuck[:first_slip] == 1.0)
    hold = float(np.max(tau[:first_slip]))
    # per 1 ms step the cuff (k_cuff, against the held tibial link) raises the torque at the crank by
    # k_cuff rate H / r: the last held sample lies within one such increment below tau_limit
    increment = spec_start("Clutch", "k_cuff") * rate * H / rows[first_slip - 1, 4]
    np.testing.assert_allclose(np.diff(tau[first_slip - 20 : first_slip]), increment, rtol=1e-3)
    assert tau_limit - increment < hold <= tau_limit
    quoted = [f"at {hold / tau_limit:.4f} τ_lim", f"= {increment / tau_limit * 100:.3f} % of τ_lim per step"]
    print(
        f"\nClutch README, Stick and slip: tau_lim {tau_limit:g} N·m, break-away "
        + ", raising the torque by k_cuff w H / r ".join(quoted)
    )
    for text in quoted:
        assert readme_quotes("Clutch", text), text


def test_readme_lists_the_holding_currents_of_the_breakaway_settings() -> None:
    """The i_hold list of README "Stick and slip" is current_for (eq. 7a) of the settings tested above."""
    quoted = "i_hold = " + ", ".join(f"{current_for(tau):.3f}" for tau in BREAKAWAY_SETTINGS) + " A"
    print(f"\nClutch README, Stick and slip: {quoted}")
    assert readme_quotes("Clutch", quoted), quoted


def test_engage_is_a_fraction_of_the_holding_current(clutch_dir: Path) -> None:
    """engage scales the current setpoint (0.5 -> i_hold / 2); engage > 1 (more than tau_limit) is refused."""
    with clutch(clutch_dir, {"init_engaged": True}, {"engage": 0.5, "knee.phi": 0.3}) as h:
        i_hold = h.get_value("i_hold")
        assert h.get_value("motor.i") == pytest.approx(0.5 * i_hold, rel=1e-12)
        expected = TAU_HOLD * (0.5 * i_hold - i_engage()) / (I_NOM - i_engage())  # affine capacity, eq. 7
        assert h.get_value("tau_capacity") == pytest.approx(expected, rel=1e-9)
        with pytest.raises(FmuError, match=r"outside \[0, 1\]"):  # no command can ask for more than tau_limit
            h.set_values({"engage": 1.5})


def test_kinetic_torque_in_a_steady_slip_without_chattering(clutch_dir: Path) -> None:
    """Barrel driven at 2 rad/s against a held knee: one break-away, then tau = mu_k/mu_s tau_s (1 %), slip.w = -2."""
    with clutch(clutch_dir, {"init_engaged": True}, {"engage": 1.0, "knee.phi": 0.5}) as h:
        rows = run(
            h,
            ["barrel.phi", "barrel.w"],
            lambda t: [2.0 * t, 2.0],
            ["tau_clutch", "tau_capacity", "stuck", "slip.w"],
            1500,
        )
        switches = h.get_value("switch_count")
    tau, cap, stuck, slip = rows.T
    toggles = int(np.count_nonzero(np.diff(stuck)))
    assert toggles == 1 and switches == 1.0  # switch_count also sees substep switches
    steady = slice(500, None)
    np.testing.assert_allclose(np.abs(tau[steady]) / cap[steady], SPEC["mu_k_ratio"], rtol=1e-2)
    np.testing.assert_allclose(slip[steady], -2.0, atol=1e-3)
    quoted = f"kinetic torque {float(np.mean(np.abs(tau[steady]) / cap[steady])):.3f} × static"
    print(f"\nClutch README, Stick and slip: {quoted} in a steady slip")
    assert readme_quotes("Clutch", quoted), quoted
    # the crank lags: friction drags it forward (+) and the barrel is braked (-)
    assert np.all(tau[steady] > 0.0)


def test_steady_stick_with_a_moving_barrel_never_toggles(clutch_dir: Path) -> None:
    """Barrel turning at 1 rad/s, shank following the tibial link with a 0.04 rad cuff offset: stuck throughout."""
    with clutch(clutch_dir, {"init_engaged": True}, {"engage": 1.0, "knee.phi": 0.2}) as h:
        u = h.buffer(["barrel.phi", "barrel.w", "knee.phi", "knee.w"])
        out = h.buffer(["tibia.phi", "tibia.w", "stuck", "tau_clutch", "slip.w"])
        tib, tib_w = 0.2, 0.0
        rows = []
        for k in range(1200):
            t = k * H
            u.values[:] = [t, 1.0, tib + 0.04, tib_w]
            h.push(u)
            rows.append(h.pull(out).copy())
            h.do_step(t, H)
            tib, tib_w = h.pull(out)[:2]
        switches = h.get_value("switch_count")
    rows_a = np.array(rows)
    assert switches == 0.0 and np.all(rows_a[:, 2] == 1.0)
    assert np.all(rows_a[:, 4] == 0.0)
    # about 40 N.m at the knee, i.e. 40 / 0.83 at the crank: well inside the 80 N.m capacity
    assert 35.0 < float(np.min(np.abs(rows_a[10:, 3]))) < 60.0


def release_time_closed_form() -> float:
    """First zero of F_n = k_st (x - g) + b x' after the current decays with L/R from the nominal equilibrium.

    m x'' + c x' + K x = F_s exp(-t/tau_e) - F0 + k_st g on the stack (README eq. 6), solved in closed form.
    """
    m, ks, kst, g = m_eq(), SPEC["spring.k"], SPEC["stack.k"], SPEC["stack.gap"]
    b = 2.0 * SPEC["stack.zeta"] * math.sqrt(kst * m)
    c = b + SPEC["motor.b"] * (2.0 * math.pi / PITCH) ** 2
    kk = ks + kst
    tau_e = SPEC["motor.L"] / R_MOTOR
    fs = screw_force(I_NOM)
    x0 = (fs - SPEC["spring.F0"] + kst * g) / kk
    xe = (kst * g - SPEC["spring.F0"]) / kk
    amp = fs / (m / tau_e**2 - c / tau_e + kk)  # particular solution A exp(-t / tau_e)
    wn, zeta = math.sqrt(kk / m), c / (2.0 * math.sqrt(kk * m))
    wd = wn * math.sqrt(1.0 - zeta**2)
    c1 = x0 - xe - amp
    c2 = (amp / tau_e + zeta * wn * c1) / wd

    def force(t: float) -> float:
        e = math.exp(-zeta * wn * t)
        x = xe + amp * math.exp(-t / tau_e) + e * (c1 * math.cos(wd * t) + c2 * math.sin(wd * t))
        v = -amp / tau_e * math.exp(-t / tau_e) + e * (
            (wd * c2 - zeta * wn * c1) * math.cos(wd * t) - (wd * c1 + zeta * wn * c2) * math.sin(wd * t)
        )
        return kst * (x - g) + b * v

    ts = np.linspace(1e-6, 0.05, 5001)
    k = int(np.argmax([force(t) <= 0.0 for t in ts]))
    return float(brentq(force, ts[k - 1], ts[k]))


def test_release_after_power_loss_matches_the_closed_form(clutch_dir: Path) -> None:
    """power_ok = false: the normal force vanishes at the closed-form time (9.2 ms) to 20 us; the knee is let go."""
    t_release = release_time_closed_form()
    step = 1e-5
    with clutch(clutch_dir, {"init_engaged": True, "tau_limit": TAU_HOLD}, {"engage": 1.0, "knee.phi": 0.55}) as h:
        assert h.get_value("t_release_current") == pytest.approx(SPEC["motor.L"] / R_MOTOR, rel=1e-12)
        # a cuff load of 30 N.m at the knee (36 N.m at the crank) is held when the power fails at t = 0
        h.set_values({"knee.phi": 0.58, "power_ok": False})
        assert h.get_value("stuck") == 1.0
        rows = run(
            h,
            ["knee.phi"],
            lambda t: [0.58],
            ["normal_force", "motor.i", "stuck", "tau_clutch", "tau_capacity"],
            1500,
            step,
        )
    fn, current, stuck, tau, cap = rows.T
    measured = np.argmax(fn <= 0.0) * step
    assert measured == pytest.approx(t_release, abs=20e-6)
    tau_e = SPEC["motor.L"] / R_MOTOR
    assert current[50] == pytest.approx(I_NOM * math.exp(-50 * step / tau_e), rel=1e-3)  # L/R decay, eq. 4
    assert current[100] < 0.01 * I_NOM  # "gone within 1 ms": exp(-1 ms / 0.21 ms) < 1 %
    quoted = f"closed-form solution of eq. 6: {t_release * 1e3:.2f} ms; FMU at 10 µs steps: {measured * 1e3:.2f} ms"
    print(f"\nClutch README, Engagement and release: {quoted}")
    assert readme_quotes("Clutch", quoted), quoted
    assert np.all(fn[int(measured / step) :] == 0.0)
    # the stack lets go of the loaded crank while the capacity drops through the load
    slip_at = np.argmax(stuck < 0.5)
    assert 0 < slip_at * step < measured
    assert cap[slip_at] < np.abs(tau[slip_at - 1]) + 1.0
    assert np.all(np.abs(tau[int(measured / step) :]) < 0.01)  # only film drag left


def test_release_is_within_the_documented_time_at_1ms(clutch_dir: Path) -> None:
    """At 1 ms communication steps the normal force is zero at the documented 10 ms after the failure."""
    with clutch(clutch_dir, {"init_engaged": True, "tau_limit": TAU_HOLD}, {"engage": 1.0, "knee.phi": 0.5}) as h:
        assert h.get_value("normal_force") == pytest.approx(static_normal_force(I_NOM), rel=1e-9)
        h.set_values({"power_ok": False})
        rows = run(h, ["engage"], lambda t: [1.0], ["normal_force", "tau_capacity", "plate.x"], 200)
    k_doc = round(RELEASE_TIME_DOCUMENTED / H)
    assert rows[k_doc - 2, 0] > 0.0  # still some force 8 ms after the failure: the bound is not loose
    assert np.all(rows[k_doc:, 0] == 0.0) and np.all(rows[k_doc:, 1] == 0.0)
    assert rows[-1, 2] < SPEC["stack.gap"]  # the return spring has pulled the plate off the stack


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"mu_s": 0.02}, "effective friction radius"),
        ({"spring.F0": 300.0}, "does not overcome"),
        ({"tau_limit": 500.0, "motor.i_max": 2.0}, "more than the driver"),
    ],
)
def test_inconsistent_parameters_are_refused(clutch_dir: Path, params: Mapping[str, Value], message: str) -> None:
    """A parameter set that needs an implausible r_eff, cannot close the stack or needs more current than the
    driver has for tau_limit fails initialization."""
    with FmuHandle(fmu_path("Clutch"), "bad", unzip_dir=clutch_dir) as h:
        h.set_values(params)
        with pytest.raises(FmuError, match=message):
            h.initialize(0.0)
