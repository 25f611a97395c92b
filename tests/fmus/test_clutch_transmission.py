"""Analytic checks of Clutch.fmu's transmission and crank side (fmus/Clutch/README.md eq. 1-3, 8-11, "Cuff"):
four-bar + pin-slider kinematics both ways, the ~50:1 ratio of seed 003 Fig. 6a, virtual work, transparency of the
released clutch, and the cuff coupling to Leg.fmu at a 1 ms step."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from clutch_support import H, clutch, run
from fmu_support import readme_quotes

from plants.fmu import FmuHandle

WORM = 60.0  # seed 003 section III.C: worm gear 60:1 at the perturbator end of the flexible shaft
# seed 003 Table II (four-bar), read as in README eq. 1; crank and slot: the fitted values of README eq. 2.
L1, L2, L3, L4 = 44.5e-3, 51.6e-3, 40.9e-3, 47.2e-3
PITCH_F, PITCH_T = math.radians(-27.5), math.radians(-19.5)
PIVOT = (12.1e-3, -6.1e-3)
CRANK = 75.0e-3
SLOT_ANGLE, SLOT_OFFSET = math.radians(-3.7), 4.45e-3
J_TIBIAL, J_CRANK = 4.0e-3, 1.5e-4
TAU_BEARING, W_BEARING, B_DRAG = 0.05, 0.05, 1.0e-3
K_CUFF, B_CUFF = 1000.0, 5.0


def crank_direction(theta: float) -> float:
    """Geometric crank direction psi(theta) from the anterior horizontal: four-bar pose, then the pin on the slot."""
    bx, by = L1 * math.cos(PITCH_F), L1 * math.sin(PITCH_F)
    alpha = PITCH_T - theta
    w = np.array([L3 * math.cos(alpha), L3 * math.sin(alpha)])
    centre = np.array([bx, by]) + w  # C is L2 from A (origin) and L4 from B + w
    dist = float(np.hypot(*centre))
    a = (L2**2 - L4**2 + dist**2) / (2.0 * dist)
    h = math.sqrt(L2**2 - a**2)
    u = centre / dist
    c = a * u - h * np.array([-u[1], u[0]])
    d = c - w
    assert abs(float(np.hypot(*c)) - L2) < 1e-12 and abs(float(np.hypot(*(d - [bx, by]))) - L4) < 1e-12
    nang = alpha + SLOT_ANGLE
    n = np.array([math.cos(nang), math.sin(nang)])
    arg = (float(n @ (d - np.array(PIVOT))) + SLOT_OFFSET) / CRANK
    psi = nang - math.acos(arg)
    pin = np.array(PIVOT) + CRANK * np.array([math.cos(psi), math.sin(psi)])
    assert abs(float(n @ (pin - d)) - SLOT_OFFSET) < 1e-12  # the pin is on the slot
    return psi


def crank_angle(theta: float) -> float:
    """crank.phi = psi(0) - psi(theta): 0 at extension, + with flexion."""
    return crank_direction(0.0) - crank_direction(theta)


def ratio(theta: float, e: float = 1e-6) -> float:
    """d crank.phi / d theta by a central difference of the reference geometry."""
    return (crank_angle(theta + e) - crank_angle(theta - e)) / (2.0 * e)


@pytest.mark.parametrize("theta", [0.0, 0.3, 0.8, 1.2, 1.7, 2.09])
def test_kinematics_both_ways_match_the_reference_geometry(clutch_dir: Path, theta: float) -> None:
    """crank.phi and ratio equal the reference four-bar/pin-slider; stuck, the inverse map returns the knee angle."""
    with clutch(
        clutch_dir, {"init_engaged": True, "tau_limit": 115.0}, {"knee.phi": theta, "engage": 1.0, "barrel.phi": 0.1}
    ) as h:
        assert h.get_value("crank.phi_ref") == pytest.approx(crank_direction(0.0), abs=1e-12)
        assert h.get_value("stuck") == 1.0
        crank, r, tibia = h.get_value("crank.phi"), h.get_value("ratio"), h.get_value("tibia.phi")
        # stuck: the tibial-link angle is recomputed from barrel.phi + delta by knee_from_crank
        h.set_values({"barrel.phi": 0.1 + 0.02})
        moved = h.get_value("tibia.phi")
    assert crank == pytest.approx(crank_angle(theta), abs=1e-12)
    assert r == pytest.approx(ratio(theta), rel=1e-8)
    assert tibia == pytest.approx(theta, abs=1e-12)
    assert crank_angle(moved) == pytest.approx(crank_angle(theta) + 0.02, abs=1e-12)


def test_shaft_to_knee_ratio_is_50_to_1_within_3_percent(clutch_dir: Path) -> None:
    """Released, the knee swept 0-120 deg: 60 x ratio has mean 50 +- 1 and stays within 3 % of it (Fig. 6a)."""
    w = 0.3
    n = round(math.radians(120.0) / w / H)
    with clutch(clutch_dir) as h:
        rows = run(h, ["knee.phi", "knee.w"], lambda t: [w * t, w], ["tibia.phi", "crank.phi", "ratio", "stuck"], n + 1)
    tibia, crank, r, stuck = rows.T
    assert np.all(stuck == 0.0)
    span = (tibia >= 0.0) & (tibia <= math.radians(120.0))
    assert tibia[span].max() - tibia[span].min() > math.radians(119.0)
    shaft = WORM * r[span]
    mean = float(shaft.mean())
    assert mean == pytest.approx(50.0, abs=1.0)
    deviation = float(np.max(np.abs(shaft / mean - 1.0)))
    assert deviation < 0.03, deviation
    # the range README "Transmission" quotes is the reference geometry's, which the FMU's matches
    reference = WORM * np.array([ratio(float(th)) for th in tibia[span]])
    np.testing.assert_allclose(shaft, reference, rtol=1e-6)
    assert readme_quotes("Clutch", f"**60 r = {reference.min():.2f} … {reference.max():.2f} over 0–120°")
    spread = float(np.max(np.abs(reference / reference.mean() - 1.0)))
    assert readme_quotes("Clutch", f"mean {reference.mean():.2f}, max deviation {100 * spread:.1f} % from the mean**")
    # the ratio output is the derivative of the crank angle along the swept path
    slope = np.gradient(crank, tibia)
    np.testing.assert_allclose(slope[5:-5], r[5:-5], rtol=1e-6)
    # 100 deg of crank for 120 deg of knee
    assert crank_angle(math.radians(120.0)) == pytest.approx(math.radians(100.0), abs=math.radians(1.0))


def test_virtual_work_through_the_stuck_transmission(clutch_dir: Path) -> None:
    """Barrel held, knee pushed: knee.tau = ratio x tau_clutch (power balance) and the barrel gets -tau_clutch."""
    with clutch(clutch_dir, {"init_engaged": True, "tau_limit": 115.0}, {"engage": 1.0, "knee.phi": 0.9}) as h:
        rows = run(
            h,
            ["knee.phi", "knee.w"],
            lambda t: [0.9 + 0.05 * t, 0.05],
            ["knee.tau", "tau_clutch", "ratio", "barrel.tau_reaction", "stuck", "barrel.J_attached"],
            1500,
        )
    knee_tau, tau, r, reaction, stuck, j_att = rows.T
    assert np.all(stuck == 1.0)
    assert np.abs(knee_tau).max() > 50.0
    np.testing.assert_allclose(knee_tau, r * tau, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(reaction, -tau, rtol=0, atol=0)
    np.testing.assert_allclose(j_att, J_CRANK + J_TIBIAL / r**2, rtol=1e-12)


def test_stuck_crank_turns_with_the_barrel(clutch_dir: Path) -> None:
    """Stuck and driven at 2 rad/s by the barrel: crank.w = 2, tibia.w = 2 / ratio, slip.w = 0, offset kept."""
    with clutch(clutch_dir, {"init_engaged": True, "tau_limit": 115.0}, {"engage": 1.0, "knee.phi": 0.4}) as h:
        u = h.buffer(["barrel.phi", "barrel.w", "knee.phi", "knee.w"])
        out = h.buffer(["crank.phi", "crank.w", "tibia.phi", "tibia.w", "ratio", "slip.w", "stuck"])
        tib, tib_w, rows = 0.4, 0.0, []
        for k in range(400):  # the shank follows the tibial link (relaxed cuff)
            t = k * H
            u.values[:] = [2.0 * t, 2.0, tib, tib_w]
            h.push(u)
            rows.append(h.pull(out).copy())
            h.do_step(t, H)
            tib, tib_w = h.pull(out)[2:4]
    rows_a = np.array(rows)[1:]
    crank, crank_w, _, tibia_w, r, slip, stuck = rows_a.T
    t = np.arange(1, 400) * H
    assert np.all(stuck == 1.0) and np.all(slip == 0.0)
    np.testing.assert_allclose(crank - 2.0 * t, crank_angle(0.4), atol=1e-12)
    np.testing.assert_allclose(crank_w, 2.0, rtol=1e-12)
    np.testing.assert_allclose(tibia_w, 2.0 / r, rtol=1e-12)


def test_released_clutch_is_transparent(clutch_dir: Path) -> None:
    """Released, a 0.3 rad 1 Hz knee swing costs only eq. 9: (J_t + J_c r^2) a + M'/2 w^2 + bearing + drag
    (`pytest -s` prints the peak and its two parts, which the Clutch README quotes)."""
    amp, om, th0 = 0.3, 2.0 * math.pi, 0.6

    def knee(t: float) -> list[float]:
        return [th0 + amp * math.sin(om * t), amp * om * math.cos(om * t), -amp * om**2 * math.sin(om * t)]

    with clutch(clutch_dir, {}, {"knee.phi": th0, "knee.w": amp * om}) as h:
        rows = run(h, ["knee.phi", "knee.w", "knee.a"], knee, ["knee.tau", "tibia.phi", "ratio", "stuck"], 2000)
    t = np.arange(2000) * H
    th, w, a = (np.array(v) for v in zip(*(knee(x) for x in t), strict=True))
    tau, _, r, stuck = rows.T
    assert np.all(stuck == 0.0)
    rp = np.array([(ratio(x + 1e-4) - ratio(x - 1e-4)) / 2e-4 for x in th])
    inertia = (J_TIBIAL + J_CRANK * r**2) * a + J_CRANK * r * rp * w**2
    friction = r * TAU_BEARING * np.tanh(r * w / W_BEARING) + B_DRAG * r**2 * w
    expected = -(inertia + friction)
    steady = t > 0.3
    assert np.abs(tau[steady]).max() < 0.1  # nearly free: the shank feels less than 0.1 N.m
    away = steady & (np.abs(w) > 0.3)  # the tanh of the bearing friction is not resolved near reversals
    np.testing.assert_allclose(tau[away], expected[away], atol=3e-4)
    np.testing.assert_allclose(tau[steady], expected[steady], atol=1e-2)
    peak = float(np.abs(tau[steady]).max())  # the FMU's, within the 1e-2 above of eq. 9's
    quoted = [
        f"peak |knee.tau| = {peak:.3f} N·m",
        f"inertia {float(np.mean(J_TIBIAL + J_CRANK * r**2)) * 1e3:.1f}e-3 kg·m² at the knee",
        f"plus {float(np.mean(r * TAU_BEARING)):.2f} N·m of bearing friction",
    ]
    print("\nClutch README, Stick and slip: released, " + ", ".join(quoted))
    readme_path = Path(__file__).resolve().parents[2] / "fmus" / "Clutch" / "README.md"
    readme = " ".join(readme_path.read_text(encoding="utf-8").split())
    for text in quoted:  # verbatim: the README writes e-3 with a hyphen
        assert text in readme, text


def test_cuff_coupling_to_the_leg_is_stable_and_accurate_at_1ms(clutch_dir: Path, leg_dir: Path, leg_fmu: Path) -> None:
    """Leg (J = 0.42 kg.m2) on the cuff of a stuck tibial link rings at sqrt(k/J), zeta = (b_c + b_p)/2 sqrt(kJ)."""

    def oscillation(step: float) -> tuple[float, float, float, float]:
        with (
            FmuHandle(leg_fmu, "leg", unzip_dir=leg_dir) as leg,
            clutch(clutch_dir, {"init_engaged": True, "tau_limit": 115.0}, {"engage": 1.0, "knee.phi": 0.5}) as c,
        ):
            leg.set_values({"mode": "human", "g": 0.0, "init_from_reference": False, "phi_start": 0.55})
            leg.initialize(0.0)
            inertia, b_passive = leg.get_value("segment.J_knee"), leg.get_value("b_passive")
            kin, acc, tau = leg.buffer(["knee.phi", "knee.w"]), leg.buffer(["knee.a"]), leg.buffer(["tau_device"])
            cin, cout = c.buffer(["knee.phi", "knee.w", "knee.a"]), c.buffer(["knee.tau"])
            phi = []
            for k in range(round(0.6 / step)):
                t = k * step
                cin.values[:2] = leg.pull(kin)
                c.push(cin)  # knee.tau does not depend on knee.a at the communication point
                tau.values[:] = c.pull(cout)
                leg.push(tau)
                cin.values[2] = leg.pull(acc)[0]
                c.push(cin)
                leg.do_step(t, step)
                c.do_step(t, step)
                phi.append(leg.pull(kin)[0])
            assert c.get_value("switch_count") == 0.0
        x = np.array(phi) - 0.5
        down = np.flatnonzero((x[:-1] > 0.0) & (x[1:] <= 0.0))
        period = float(np.diff(down + x[down] / (x[down] - x[down + 1])).mean()) * step
        peaks = np.array([x[down[i] : down[i + 1]].min() for i in range(len(down) - 1)])
        decrement = float(np.log(peaks[:-1] / peaks[1:]).mean())
        return period, decrement, inertia, b_passive

    period, decrement, inertia, b_passive = oscillation(H)
    wn = math.sqrt(K_CUFF / inertia)
    zeta = (B_CUFF + b_passive) / (2.0 * math.sqrt(K_CUFF * inertia))
    period_exact = 2.0 * math.pi / (wn * math.sqrt(1.0 - zeta**2))
    decrement_exact = 2.0 * math.pi * zeta / math.sqrt(1.0 - zeta**2)
    assert period == pytest.approx(period_exact, rel=1e-2)
    assert decrement == pytest.approx(decrement_exact, rel=0.15)  # the held torque's half-step delay: ~ -wH/4 in zeta
    assert decrement > 0.0  # stable
    fine_period, fine_decrement, _, _ = oscillation(1e-4)
    assert fine_period == pytest.approx(period_exact, rel=2e-3)
    assert fine_decrement == pytest.approx(decrement_exact, rel=2e-2)
