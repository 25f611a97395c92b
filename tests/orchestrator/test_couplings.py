"""Coupling accuracy of the device plants at a 1 ms communication step, against the same scenario at
0.05 ms: the knee angles must agree within 0.2 deg over the run (issue 3, acceptance 4)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from orchestrator import paths
from orchestrator.master import RunResult, run_master
from orchestrator.scenario import load_scenario


def _signal(result: RunResult, component: str, port: str) -> np.ndarray:
    ports, values = result.channels[component]
    return values[:, [p.name for p in ports].index(port)]


def _coarse_vs_fine(scenario: str, fine_step: float, extra: list[str] | None = None) -> tuple[float, RunResult]:
    path = paths.ROOT / "scenarios" / scenario
    coarse = run_master(load_scenario(path, overrides=extra))
    fine = run_master(load_scenario(path, overrides=[*(extra or []), f"step_s={fine_step}"]))
    assert coarse.error is None and fine.error is None
    ratio = round(coarse.times_s[1] / fine.times_s[1])
    b = _signal(fine, "leg", "knee.phi")[::ratio]
    a = _signal(coarse, "leg", "knee.phi")[: b.size]
    assert a.size >= b.size - 1 and a.size > 100
    return math.degrees(float(np.max(np.abs(a - b)))), coarse


@pytest.mark.parametrize("phi_start", [0.0, 0.5236])
def test_actuator_and_prosthetic_leg_at_1ms(phi_start: float) -> None:
    """PWM +-120 square wave on the BLDC + ball screw driving the 3 kg prosthesis, 5 s: the knee angle at
    H = 1 ms against 0.05 ms (printed with -s)."""
    if not paths.fmu_path("Actuator").is_file():
        pytest.skip("Actuator.fmu is not built")
    error_deg, coarse = _coarse_vs_fine("prosthesis_pwm_square.yaml", 5e-5, [f"leg.phi_start={phi_start}"])
    print(f"prosthesis_pwm_square, phi_start {phi_start} rad: max knee error 1 ms vs 0.05 ms = {error_deg:.3f} deg")
    knee = np.degrees(_signal(coarse, "leg", "knee.phi"))
    assert knee.max() - knee.min() > 40.0  # the square wave really swings the knee
    assert error_deg < 0.2


@pytest.mark.parametrize("engage_s", [1.10, 1.16, 1.22, 1.28])
def test_flexshaft_clutch_and_walking_leg_at_1ms(engage_s: float) -> None:
    """Seed 003's protocol on a walking leg: the clutch engages for 100 ms at four stance instants, the
    drive imposes a 28 ms, 3000 rpm pulse (~10 deg at the knee) 30 ms after, then the clutch releases; the
    knee angle at H = 1 ms against 0.05 ms is printed with -s."""
    for name in ("FlexShaft", "Clutch"):
        if not paths.fmu_path(name).is_file():
            pytest.skip(f"{name}.fmu is not built")
    extra = [
        f"cmd.outputs.clutch_engage.start_s={engage_s}",
        f"cmd.outputs.w_drive.start_s={round(engage_s + 0.03, 3)}",
    ]
    error_deg, coarse = _coarse_vs_fine("perturbator_walk.yaml", 5e-5, extra)
    stuck = _signal(coarse, "clutch", "stuck")
    assert 40 < stuck.sum() < 100  # engaged for most of the 100 ms window, released otherwise
    assert stuck[-200:].sum() == 0 and stuck[:900].sum() == 0
    barrel = _signal(coarse, "flex", "barrel.phi")
    assert barrel.max() > 0.1  # the drive really turned the barrel
    print(f"perturbator_walk, engage at {engage_s} s: max knee error 1 ms vs 0.05 ms = {error_deg:.3f} deg")
    assert error_deg < 0.2
