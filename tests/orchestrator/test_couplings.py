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
    """PWM +-120 square wave on the BLDC + ball screw driving the 3 kg prosthesis, 5 s: measured
    0.058 deg (30 deg start) between H = 1 ms and 0.05 ms."""
    if not paths.fmu_path("Actuator").is_file():
        pytest.skip("Actuator.fmu is not built")
    error_deg, coarse = _coarse_vs_fine("prosthesis_pwm_square.yaml", 5e-5, [f"leg.phi_start={phi_start}"])
    knee = np.degrees(_signal(coarse, "leg", "knee.phi"))
    assert knee.max() - knee.min() > 40.0  # the square wave really swings the knee
    assert error_deg < 0.2


@pytest.mark.parametrize("engage_s", [1.10, 1.16, 1.22, 1.28])
def test_flexshaft_clutch_and_walking_leg_at_1ms(engage_s: float) -> None:
    """Seed 003's protocol on a walking leg: the clutch engages for 100 ms at four stance instants, the
    drive imposes a 28 ms, 3000 rpm pulse (~10 deg at the knee) 30 ms after, then the clutch releases.
    Measured 0.05-0.15 deg between H = 1 ms and 0.05 ms (0.36 deg if the leg is held for 300 ms)."""
    for name in ("FlexShaft", "Clutch"):
        if not paths.fmu_path(name).is_file():
            pytest.skip(f"{name}.fmu is not built")
    extra = [
        f"cmd.outputs.clutch_engage.start_s={engage_s}",
        f"cmd.outputs.w_drive.start_s={round(engage_s + 0.03, 3)}",
    ]
    error_deg, coarse = _coarse_vs_fine("perturbator_walk.yaml", 5e-5, extra)
    stuck = _signal(coarse, "clutch", "stuck")
    assert 40 < stuck.sum() < 100  # engaged about 70-90 ms of the 100 ms window, released otherwise
    assert stuck[-200:].sum() == 0 and stuck[:900].sum() == 0
    barrel = _signal(coarse, "flex", "barrel.phi")
    assert barrel.max() > 0.1  # the drive really turned the barrel (about 8 deg at the knee side)
    assert error_deg < 0.2
