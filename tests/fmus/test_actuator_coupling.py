"""Actuator.fmu coupled to Leg.fmu (prosthesis mode, thigh fixed vertical, default stops) by a plain FmuHandle
loop: Leg.knee.phi/w/a -> Actuator, Actuator.knee.tau -> Leg.tau_device, Actuator.J_reflected -> Leg.J_device.
Checks that a 1 ms communication step reproduces a 0.05 ms one (lead's acceptance: 0.2 deg) and the seed-001
figure of 0 -> 60 deg in about 400 ms at PWM 135."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

from orchestrator.paths import fmu_path
from plants.fmu import FmuHandle, describe

Value = float | int | bool | str


@pytest.fixture(scope="module")
def fmus() -> tuple[Path, Path]:
    """Paths of the built Actuator.fmu and Leg.fmu (skipped with a hint when either is missing)."""
    paths = (fmu_path("Actuator"), fmu_path("Leg"))
    for path in paths:
        if not path.is_file():
            pytest.skip(f"{path} is not built: build it with cmake (see fmus/README.md)")
    return paths


@dataclass
class Run:
    """Knee angle and velocity, actuator torque and current at every communication point."""

    t: np.ndarray
    phi: np.ndarray
    w: np.ndarray
    tau: np.ndarray
    i: np.ndarray


def square_pwm(t: float, amplitude: float, period: float) -> float:
    """+amplitude in the first half of each period, -amplitude in the second."""
    return amplitude if (t % period) < 0.5 * period - 1e-12 else -amplitude


def coupled_run(
    fmus: tuple[Path, Path],
    H: float,
    *,
    duration: float = 5.0,
    amplitude: float = 120.0,
    period: float = 1.0,
    actuator_first: bool = True,
    actuator_params: Mapping[str, Value] | None = None,
    phi_start: float = 0.0,
) -> Run:
    """Leg + Actuator on one time grid. actuator_first: at each t_k the actuator gets Leg's outputs, reports its
    torque for them and Leg gets that torque (Gauss-Seidel); otherwise Leg gets the torque the actuator reported
    right after its last step (what a master does that sets Leg's inputs first)."""
    act_path, leg_path = fmus
    with FmuHandle(leg_path, "leg") as leg, FmuHandle(act_path, "actuator") as act:
        act.set_values(dict(actuator_params or {}))
        act.set_values({"knee.phi": phi_start})
        act.initialize(0.0)
        leg.set_values({"mode": "prosthesis", "init_from_reference": False, "phi_start": phi_start, "w_start": 0.0})
        leg.set_values({"J_device": act.get_value("J_reflected")})
        leg.initialize(0.0)
        leg_out, leg_in = leg.buffer(["knee.phi", "knee.w", "knee.a"]), leg.buffer(["tau_device", "J_device"])
        act_in, act_out = (
            act.buffer(["knee.phi", "knee.w", "knee.a", "pwm"]),
            act.buffer(["knee.tau", "J_reflected", "i_motor"]),
        )
        n = round(duration / H)
        rows = np.empty((n + 1, 5))
        held = act.pull(act_out).copy()
        for k in range(n + 1):
            t = k * H
            act_in.values[:3] = leg.pull(leg_out)
            act_in.values[3] = square_pwm(t, amplitude, period)
            act.push(act_in)
            fresh = act.pull(act_out)
            leg_in.values[:] = (fresh if actuator_first else held)[:2]
            leg.push(leg_in)
            rows[k] = (t, act_in.values[0], act_in.values[1], leg_in.values[0], fresh[2])
            if k == n:
                break
            act.do_step(t, H)
            leg.do_step(t, H)
            held = act.pull(act_out).copy()
    return Run(*rows.T)


def max_angle_difference_deg(coarse: Run, fine: Run) -> float:
    """Largest |knee angle difference| at the coarse run's communication points, in degrees."""
    stride = round((coarse.t[1] - coarse.t[0]) / (fine.t[1] - fine.t[0]))
    return float(np.degrees(np.max(np.abs(coarse.phi - fine.phi[::stride]))))


@pytest.mark.parametrize("phi_start_deg", [0.0, 30.0])
def test_one_millisecond_step_matches_a_fine_step(fmus: tuple[Path, Path], phi_start_deg: float) -> None:
    """PWM +-120 square wave (1 s period) for 5 s from a straight or a 30 deg knee: the knee angle at H = 1 ms
    stays within 0.2 deg of H = 0.05 ms, which agrees with 0.025 ms to 0.01 deg; the step-averaged torque
    beats holding the instantaneous one."""
    phi0 = np.radians(phi_start_deg)
    fine = coupled_run(fmus, 5e-5, phi_start=phi0)
    finer = coupled_run(fmus, 2.5e-5, phi_start=phi0)
    coarse = coupled_run(fmus, 1e-3, phi_start=phi0)
    held = coupled_run(fmus, 1e-3, phi_start=phi0, actuator_params={"average_torque": False})
    leg_first = coupled_run(fmus, 1e-3, phi_start=phi0, actuator_first=False)
    err = max_angle_difference_deg(coarse, fine)
    err_held = max_angle_difference_deg(held, fine)
    err_leg_first = max_angle_difference_deg(leg_first, fine)
    reference = max_angle_difference_deg(fine, finer)
    print(
        f"\nstart {phi_start_deg:.0f} deg: knee range {np.degrees(fine.phi.min()):.2f} .. "
        f"{np.degrees(fine.phi.max()):.2f} deg, |w| <= {np.abs(fine.w).max():.2f} rad/s, "
        f"|tau| <= {np.abs(fine.tau).max():.1f} N.m, |i| <= {np.abs(fine.i).max():.2f} A"
    )
    print(f"max |phi(1 ms) - phi(0.05 ms)|: {err:.4f} deg (step-averaged torque, actuator evaluated first)")
    print(f"  instantaneous torque held over the step:          {err_held:.4f} deg")
    print(f"  torque read before Leg's inputs (Leg first):      {err_leg_first:.4f} deg")
    print(f"  reference check |phi(0.05 ms) - phi(0.025 ms)|:   {reference:.5f} deg")
    assert reference < 0.01
    assert err < 0.2
    assert err < err_held
    assert np.degrees(np.ptp(fine.phi)) > 55.0  # the square wave really swings the knee


def test_seed_001_swing_flexion_timing(fmus: tuple[Path, Path]) -> None:
    """From a straight knee at PWM 135 the prosthesis reaches 60 deg in 0.40 +- 0.06 s (seed 001 section 2.1:
    PWM 135 of the driver's full scale actuates 0 -> 60 deg in 400 ms); at full scale it needs about 0.25 s."""
    full = float(str(describe(read_model_description(str(fmus[0])))["pwm_full_scale"].start))
    times = {}
    for pwm in (135.0, full):
        run = coupled_run(fmus, 1e-3, duration=0.6, amplitude=pwm, period=10.0)
        times[pwm] = float(run.t[np.argmax(np.degrees(run.phi) >= 60.0)])
        print(f"\nPWM {pwm:.0f}: 0 -> 60 deg in {times[pwm]:.3f} s, peak knee velocity {run.w.max():.2f} rad/s")
    assert times[135.0] == pytest.approx(0.40, abs=0.06)
    assert times[full] < 0.6 * times[135.0]
