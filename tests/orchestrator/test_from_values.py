"""Values one component takes from another when the scenario loads (issue 10, one source for every constant):
controller parameters, constant controller inputs and saturation limits written {from: <component>.<name>}
follow the FMU's parameter (its scenario value, else its start value) or calculated parameter, and anything
else is a one-line error naming the field."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml
from fmpy import read_model_description

from orchestrator import paths
from orchestrator.errors import ScenarioError
from orchestrator.scenario import load_scenario
from plants.fmu import FmuHandle, describe
from plants.knee_drive_linear import knee_drive

TREADMILL = paths.ROOT / "scenarios" / "prosthesis_treadmill.yaml"
TRAJECTORY = paths.ROOT / "scenarios" / "prosthesis_treadmill_trajectory.yaml"
FREQRESP = paths.ROOT / "scenarios" / "prosthesis_freqresp.yaml"


@pytest.fixture(scope="module")
def actuator() -> Path:
    path = paths.fmu_path("Actuator")
    if not path.is_file():
        pytest.skip(f"{path} is not built: run `kneecosim build` first")
    return path


def _start(fmu: Path, name: str) -> float:
    return float(str(describe(read_model_description(str(fmu)))[name].start))


def _error(path: Path, overrides: list[str]) -> ScenarioError:
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, overrides=overrides)
    assert "\n" not in str(info.value)
    return info.value


def test_pwm_full_scale_reaches_every_controller_and_the_metric(actuator: Path) -> None:
    """The FSM's and the PID's pwm_max and the saturation metric's limit are the Actuator's pwm_full_scale:
    its start value, and whatever the scenario sets it to."""
    for overrides, expected in (([], _start(actuator, "pwm_full_scale")), (["act.pwm_full_scale=200"], 200.0)):
        s = load_scenario(TREADMILL, overrides=overrides)
        assert s.controllers["fsm"].controller.values["pwm_max"] == expected
        assert s.controllers["pid"].controller.values["pwm_max"] == expected
        limits = {m.name: getattr(m, "limit", None) for m in s.spec.metrics}
        assert limits["pwm_at_full_scale"] == expected  # the number the metric uses (and resolved.yaml shows)
        assert limits["pwm_at_limit"] == "fsm.speed_limit"
    f = load_scenario(FREQRESP, overrides=["act.pwm_full_scale=180"])
    # constant inputs, from the Actuator's parameter and from the Leg's (the angle the PID holds)
    leg = f.fmus["leg"].parameters["phi_start"]
    assert f.controllers["pid"].inputs == {"knee_target": leg, "speed_limit": 180.0}
    assert f.controllers["inject"].controller.values["limit"] == 180.0


@pytest.mark.parametrize("overrides", [[], ["act.V_supply=24", "act.phi_nominal=1.0", "act.lever_length=0.05"]])
def test_kv_is_the_actuators_calculated_parameter(actuator: Path, overrides: list[str]) -> None:
    """Kv: {from: act.pwm_per_knee_speed} is the Actuator's calculated parameter with the scenario's parameters,
    i.e. the linear model's PWM per knee speed at theta0 = phi_nominal."""
    s = load_scenario(TRAJECTORY, overrides=overrides)
    kv = s.controllers["pid"].controller.values["Kv"]
    act = s.fmus["act"].parameters
    with FmuHandle(actuator, "check") as h:
        h.set_values(act)
        h.initialize(0.0)
        assert kv == h.get_value("pwm_per_knee_speed")
        phi = h.get_value("phi_nominal")
    leg = paths.fmu_path("Leg")
    drive = knee_drive(actuator, leg, theta0=phi, actuator_parameters=act, leg_parameters={"mode": "prosthesis"})
    assert kv == drive.pwm_per_knee_speed
    if not overrides:
        assert math.degrees(phi) == pytest.approx(30.0, abs=1e-12)


def test_a_gait_source_value_may_be_named() -> None:
    s = load_scenario(TREADMILL, overrides=["pid.Kp={from: gait.mass_kg}"])
    assert s.controllers["pid"].controller.values["Kp"] == s.sources["gait"].mass_kg  # type: ignore[union-attr]


@pytest.mark.parametrize(
    ("overrides", "field", "problem"),
    [
        (["pid.pwm_max={from: act.pwm_max}"], "components.pid.parameters.pwm_max", "no such variable"),
        (["pid.pwm_max={from: act.average_torque}"], "components.pid.parameters.pwm_max", "Boolean parameter"),
        (["pid.pwm_max={from: act.i_motor}"], "components.pid.parameters.pwm_max", "Real output"),
        (["pid.pwm_max={from: akt.pwm_full_scale}"], "components.pid.parameters.pwm_max", "did you mean act"),
        (["pid.pwm_max={from: gait.stride_s}"], "components.pid.parameters.pwm_max", "names no value"),
        (["pid.pwm_max={from: act}"], "components.pid.parameters.pwm_max.from", "should match pattern"),
        (["pid.pwm_max=abc"], "components.pid.parameters.pwm_max", "must be a number or {from:"),
        (["components.pid.parameters={}"], "components.pid.parameters", "pwm_max has no default and must be given"),
        (["pid.pwm_max={from: act.V_supply}", "act.V_supply=0.5"], "components.act.parameters.V_supply", "[6, 50]"),
    ],
)
def test_what_cannot_be_named_is_a_one_line_error(overrides: list[str], field: str, problem: str) -> None:
    err = _error(TREADMILL, overrides)
    assert err.field == field and problem in err.problem, str(err)


def test_a_limit_and_a_calculated_parameter_that_cannot_be_had(actuator: Path, tmp_path: Path) -> None:
    data = yaml.safe_load(TREADMILL.read_text())
    assert data["metrics"][2]["name"] == "pwm_at_full_scale"
    data["metrics"][2]["limit"] = {"from": "act.nope"}
    broken = tmp_path / "treadmill.yaml"
    broken.write_text(yaml.safe_dump(data, sort_keys=False))
    err = _error(broken, [])
    assert err.field == "metrics.2.limit" and "no such variable" in err.problem
    err = _error(broken, ["metrics=[{kind: saturation, name: s, signal: pid.pwm, limit: {from: act.i_start}}]"])
    assert err.field == "metrics.0.limit" and "a limit must be > 0" in err.problem  # i_start is 0 A
    err = _error(TRAJECTORY, ["act.lever_angle_straight=0.2"])  # the FMU refuses to initialize
    assert err.field == "components.pid.parameters.Kv" and "cannot be evaluated" in err.problem
    assert "dead point" in err.problem
    err = _error(TREADMILL, ["pid.pwm_max={from: act.phi_nominal}", "act.phi_nominal=0"])
    assert "pwm_max = 0.0 must lie in [1, inf]" in err.problem  # the controller's own range check
