"""plants/knee_drive_linear.py against closed forms computed here from the FMUs' modelDescription.xml (the
lever geometry of Actuator README eq. 1-2, the prosthesis mass properties), against central differences of
the FMUs' own outputs, and against a small PWM step co-simulated by the master."""

from __future__ import annotations

import math
from pathlib import Path

import control
import numpy as np
import pytest
import yaml
from fmpy import read_model_description

from analyses.knee_loop.loop_analysis import frequency_response
from orchestrator.master import run_master
from orchestrator.paths import fmu_path
from orchestrator.scenario import load_scenario
from plants.fmu import FmuHandle, describe
from plants.knee_drive_linear import (
    KneeDrive,
    continuous,
    delayed,
    discrete_cosim,
    discrete_zoh,
    fmu_parameters,
    knee_drive,
)

THETA0 = math.radians(30.0)
H = 1e-3
LEG_PROSTHESIS = {"mode": "prosthesis"}


def _starts(fmu: Path) -> dict[str, float]:
    """Real parameter start values straight from the model description."""
    return {
        n: float(v.start)
        for n, v in describe(read_model_description(str(fmu))).items()
        if v.type == "Real" and v.causality == "parameter"
    }


@pytest.fixture(scope="module")
def fmus() -> tuple[Path, Path]:
    paths = (fmu_path("Actuator"), fmu_path("Leg"))
    for path in paths:
        if not path.is_file():
            pytest.skip(f"{path} is not built: run `kneecosim build` (or `make fmus`) first")
    return paths


@pytest.fixture(scope="module")
def drive(fmus: tuple[Path, Path]) -> KneeDrive:
    return knee_drive(*fmus, theta0=THETA0, leg_parameters=LEG_PROSTHESIS)


def _lever(a: dict[str, float], theta: float) -> tuple[float, float]:
    """N(theta) and N'(theta) from the slider-crank (Actuator README eqs. 1-2)."""
    arm, p = a["lever_length"], a["pivot_distance"]
    alpha = a["lever_angle_straight"] + theta
    s = math.sqrt(arm * arm + p * p + 2 * arm * p * math.sin(alpha))
    r = arm * p * math.cos(alpha) / s
    dr = -(arm * p * math.sin(alpha) + r * r) / s
    K = a["gear_ratio"] * 2 * math.pi / a["lead"]
    return K * r, K * dr


def test_numbers_are_the_fmus_at_the_operating_point(fmus: tuple[Path, Path], drive: KneeDrive) -> None:
    """Ratio, its slope, reflected inertia and mass properties equal the closed forms of the spec's values."""
    a, leg = _starts(fmus[0]), _starts(fmus[1])
    ratio, slope = _lever(a, THETA0)
    assert ratio == pytest.approx(drive.N, rel=1e-12)
    assert drive.dN == pytest.approx(slope, rel=1e-9)
    assert drive.J_reflected == pytest.approx((a["J_rotor"] + a["J_gear"]) * ratio**2, rel=1e-12)
    assert drive.eta == pytest.approx(a["eta_gear"] * a["eta_screw"], rel=1e-12)
    L = leg["prosthesis_length"]
    assert drive.mass == leg["prosthesis_mass"]
    assert drive.com == pytest.approx(leg["prosthesis_com_fraction"] * L, rel=1e-12)
    assert drive.J_leg == pytest.approx(leg["prosthesis_mass"] * (leg["prosthesis_rog_knee_fraction"] * L) ** 2)
    assert drive.tau_gravity == pytest.approx(-drive.mass * leg["g"] * drive.com * math.sin(THETA0), rel=1e-12)


def test_pwm_per_knee_speed_is_the_actuators_at_its_nominal_angle(fmus: tuple[Path, Path]) -> None:
    """KneeDrive's velocity feedforward k_t N / (V_supply / pwm_full_scale) at theta0 = the Actuator's phi_nominal
    is, bit for bit, the Actuator's calculated parameter pwm_per_knee_speed; also with overrides (here the lever,
    the supply and the full scale) and at another nominal angle."""
    for over in ({}, {"lever_length": 0.05, "V_supply": 24.0, "pwm_full_scale": 200.0, "phi_nominal": 1.1}):
        phi = fmu_parameters(fmus[0], over)["phi_nominal"]
        d = knee_drive(*fmus, theta0=float(phi), actuator_parameters=over, leg_parameters={"mode": "prosthesis"})
        with FmuHandle(fmus[0], "nominal") as h:
            h.set_values(over)
            h.initialize(0.0)
            assert d.pwm_per_knee_speed == h.get_value("pwm_per_knee_speed")
            assert h.get_value("ratio_nominal") == d.N
        assert d.pwm_full_scale == over.get("pwm_full_scale", _starts(fmus[0])["pwm_full_scale"])


def test_overrides_reach_the_model(fmus: tuple[Path, Path]) -> None:
    """Scenario parameter overrides change the model's numbers (here R, the lever and the Leg's mass)."""
    d = knee_drive(
        *fmus,
        theta0=THETA0,
        actuator_parameters={"R": 0.3, "lever_length": 0.05},
        leg_parameters={"mode": "prosthesis", "prosthesis_mass": 4.0},
    )
    a = _starts(fmus[0]) | {"lever_length": 0.05}
    assert (d.R, d.mass) == (0.3, 4.0)
    ratio = _lever(a, THETA0)[0]
    assert ratio == pytest.approx(d.N, rel=1e-12)
    assert fmu_parameters(fmus[1], {"mode": 2})["mode"] == "prosthesis"
    with pytest.raises(ValueError, match="prosthesis mode"):
        knee_drive(*fmus, theta0=THETA0)  # Leg's default mode is human


def test_holding_pwm_and_dc_gain_match_closed_form(fmus: tuple[Path, Path], drive: KneeDrive) -> None:
    """Static holding: N k_t i0 = m g c sin(theta0); DC gain g N k_t / (R (m g c cos theta0 - N' k_t i0))."""
    a, leg = _starts(fmus[0]), _starts(fmus[1])
    N, dN = _lever(a, THETA0)
    m, c = leg["prosthesis_mass"], leg["prosthesis_com_fraction"] * leg["prosthesis_length"]
    i0 = m * leg["g"] * c * math.sin(THETA0) / (N * a["k_t"])
    full = a["pwm_full_scale"]  # the Actuator's PWM that applies V_supply
    pwm0 = full * a["R"] * i0 / a["V_supply"]
    dc = (a["V_supply"] / full) * N * a["k_t"] / (a["R"] * (m * leg["g"] * c * math.cos(THETA0) - dN * a["k_t"] * i0))
    assert drive.pwm0 == pytest.approx(pwm0, rel=1e-9)
    assert float(continuous(drive)[0, 0].dcgain()) == pytest.approx(dc, rel=1e-9)
    assert float(discrete_cosim(drive, H)[0, 0].dcgain()) == pytest.approx(dc, rel=1e-9)
    assert float(discrete_zoh(drive, H)[0, 0].dcgain()) == pytest.approx(dc, rel=1e-9)


def test_poles_and_the_back_emf_pole(fmus: tuple[Path, Path], drive: KneeDrive) -> None:
    """Poles = roots of (J s² + B s + K)(L s + R) + (N k_t)² s; as L -> 0 the mechanical pole tends to
    -(N² k_t² / R + B) / J, the back-EMF damping of the shorted motor over the knee's inertia."""
    a = _starts(fmus[0])
    N = _lever(a, THETA0)[0]
    J, B, K = drive.J_total, drive.B_mechanical, drive.K_gravity - drive.K_ratio
    char = np.polyadd(np.polymul([J, B, K], [a["L"], a["R"]]), [0.0, 0.0, (N * a["k_t"]) ** 2, 0.0])
    np.testing.assert_allclose(
        np.sort(np.linalg.eigvals(continuous(drive).A).real), np.sort(np.roots(char).real), rtol=1e-9
    )
    small_L = knee_drive(*fmus, theta0=THETA0, actuator_parameters={"L": 1e-7}, leg_parameters=LEG_PROSTHESIS)
    poles = np.sort(np.linalg.eigvals(continuous(small_L).A).real)
    b_emf = (N * a["k_t"]) ** 2 / a["R"]
    assert small_L.B_emf == pytest.approx(b_emf, rel=1e-12)
    assert poles[1] == pytest.approx(-(b_emf + B) / J, rel=2e-3)


def test_coefficients_are_the_fmus_slopes(fmus: tuple[Path, Path], drive: KneeDrive) -> None:
    """Central differences of Actuator.tau_instant (knee speed, angle at the holding current) and of Leg's
    gravity torque give the model's damping, ratio stiffness and gravity stiffness."""
    with FmuHandle(fmus[0], "act") as act:
        act.set_values({"i_start": drive.i0, "knee.phi": THETA0})
        act.initialize(0.0)

        def tau(**inputs: float) -> float:
            act.set_values({"knee.phi": THETA0, "knee.w": 0.0, **inputs})
            return act.get_value("tau_instant")

        dw, dphi = 1e-4, 1e-5
        B_act = -(tau(**{"knee.w": dw}) - tau(**{"knee.w": -dw})) / (2 * dw)
        K_act = (tau(**{"knee.phi": THETA0 + dphi}) - tau(**{"knee.phi": THETA0 - dphi})) / (2 * dphi)
    assert B_act == pytest.approx(drive.B_friction + drive.B_efficiency, rel=1e-6)
    assert K_act == pytest.approx(drive.K_ratio, rel=1e-6)
    gravity = []
    for phi in (THETA0 + dphi, THETA0 - dphi):
        with FmuHandle(fmus[1], "leg") as leg:
            leg.set_values({"mode": "prosthesis", "init_from_reference": False, "phi_start": phi})
            leg.initialize(0.0)
            gravity.append(leg.get_value("knee.a") * leg.get_value("segment.J_knee"))
    assert -(gravity[0] - gravity[1]) / (2 * dphi) == pytest.approx(drive.K_gravity, rel=1e-6)


def _step_scenario(tmp_path: Path, drive: KneeDrive, step: float, average_torque: bool = True) -> Path:
    leg_inputs = dict.fromkeys(
        ["thigh.phi", "thigh.w", "thigh.a", "thigh.j", "ref.phi", "ref.w", "ref.a", "ref.j", "ref.tau", "K_h", "B_h"],
        0.0,
    )
    data = {
        "name": "knee_step",
        "step_s": H,
        "duration": {"seconds": 0.4},
        "algorithm": {"kind": "jacobi"},
        "components": {
            "cmd": {
                "kind": "signals",
                "outputs": {
                    "pwm": {
                        "type": "pulse",
                        "unit": "1",
                        "value": drive.pwm0 + step,
                        "base": drive.pwm0,
                        "start_s": 0.1,
                        "width_s": 0.2,
                    }
                },
            },
            "act": {
                "kind": "fmu",
                "fmu": "Actuator",
                "parameters": {"i_start": drive.i0, "average_torque": average_torque},
            },
            "leg": {
                "kind": "fmu",
                "fmu": "Leg",
                "parameters": {"mode": "prosthesis", "init_from_reference": False, "phi_start": THETA0},
                "inputs": leg_inputs,
            },
        },
        "connections": [
            "cmd.pwm -> act.pwm",
            "leg.knee.phi -> act.knee.phi",
            "leg.knee.w -> act.knee.w",
            "leg.knee.a -> act.knee.a",
            "act.knee.tau -> leg.tau_device",
            "act.J_reflected -> leg.J_device",
        ],
        "break_loops_at": ["leg.knee.a -> act.knee.a"],
    }
    path = tmp_path / "step.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.mark.parametrize("average_torque", [True, False])
def test_small_pwm_step_matches_the_cosimulation(
    tmp_path: Path, fmus: tuple[Path, Path], drive: KneeDrive, average_torque: bool
) -> None:
    """The holding PWM holds the FMUs at theta0 (measured 2e-10 rad over 0.1 s); a 0.2 s pulse of +0.2 PWM on
    top moves the knee 0.037 deg, and the co-simulation model follows the master's run to 0.019 % of the peak
    with the Actuator's step-averaged torque and with its instantaneous one (the ZOH model of the continuous
    plant to 0.065 % and 0.22 %: its coupling is not the FMUs'). `pytest -s -k small_pwm_step` prints these figures."""
    if not average_torque:
        drive = knee_drive(
            *fmus, theta0=THETA0, actuator_parameters={"average_torque": False}, leg_parameters=LEG_PROSTHESIS
        )
    result = run_master(load_scenario(_step_scenario(tmp_path, drive, 0.2, average_torque)))
    assert result.error is None
    ports, values = result.channels["leg"]
    theta = values[:, [p.name for p in ports].index("knee.phi")] - THETA0
    pwm = result.channels["cmd"][1][:, 0] - drive.pwm0
    assert np.abs(theta[:100]).max() < 1e-8
    peak = np.abs(theta).max()
    errors = {}
    for name, model in (("cosim", discrete_cosim(drive, H)), ("zoh", discrete_zoh(drive, H))):
        y = control.forced_response(model[0, 0], T=result.times_s, U=pwm).outputs.reshape(-1)
        errors[name] = np.abs(y - theta).max() / peak
    print(
        f"\naverage_torque={average_torque}: held to {np.abs(theta[:100]).max():.1e} rad, pulse peak "
        f"{np.degrees(peak):.3f} deg, cosim model {errors['cosim']:.3%}, zoh model {errors['zoh']:.3%} of the peak"
    )
    assert errors["cosim"] < 3e-4
    assert errors["zoh"] > errors["cosim"]


def test_delayed_adds_whole_samples(drive: KneeDrive) -> None:
    """delayed(P, n) = z^-n P on every output (the encoder's latency on the knee angle)."""
    P = discrete_cosim(drive, H)
    w = np.array([1.0, 30.0, 300.0])
    z = np.exp(1j * w * H)
    for n in (0, 1, 3):
        D = delayed(P, n)
        for out in range(3):
            np.testing.assert_allclose(
                frequency_response(D[out, 0], w), z**-n * frequency_response(P[out, 0], w), rtol=1e-9
            )
