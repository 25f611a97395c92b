"""Fixtures for the controller tests: the Actuator's PWM full scale, the number a scenario hands the controllers
as {from: act.pwm_full_scale}, read from the built Actuator.fmu (skipped with a hint when it is not built)."""

from __future__ import annotations

import pytest
from fmpy import read_model_description

from orchestrator.paths import fmu_path
from plants.fmu import describe


@pytest.fixture(scope="session")
def pwm_full_scale() -> float:
    """The start value of the Actuator's pwm_full_scale parameter (fmus/Actuator/variables.yaml)."""
    path = fmu_path("Actuator")
    if not path.is_file():
        pytest.skip(f"{path} is not built: run `kneecosim build` (or `make fmus`) first")
    return float(str(describe(read_model_description(str(path)))["pwm_full_scale"].start))
