"""FMU inputs left out of a scenario keep their start value unless the FMU marks them required (issue 10,
section 3): the defaults are listed in scenario.resolved.yaml and the MCAP's resolved_yaml, a required input
left out is a one-line error, and a resolved file re-runs to the same bytes."""

from __future__ import annotations

import io
import shutil
import zipfile
from collections.abc import Callable
from contextlib import redirect_stderr
from pathlib import Path
from typing import Any
from xml.etree import ElementTree

import pytest
import yaml

from orchestrator import paths
from orchestrator.cli import main
from orchestrator.errors import ScenarioError
from orchestrator.recording import read_run
from orchestrator.run import run_scenario
from orchestrator.scenario import load_scenario
from plants.fmu_archive import required_inputs

#: The smallest scenario that runs Sensors.fmu: its true knee and thigh motion connected, nothing else listed
#: (before, its component alone took 21 lines: 14 fault inputs and an unused crank torque had to be set).
SMALLEST_SENSORS = """\
name: sensors_smallest
step_s: 0.001
duration: {seconds: 0.2}
components:
  motion:
    kind: signals
    outputs:
      phi: {type: sine, unit: rad, amplitude: 0.5, frequency_hz: 1.0}
      w: {type: sine, unit: rad/s, amplitude: 0.5, frequency_hz: 1.0, derivative: 1}
      a: {type: sine, unit: rad/s2, amplitude: 0.5, frequency_hz: 1.0, derivative: 2}
  sensors: {kind: fmu, fmu: Sensors}
connections:
  - motion.phi -> sensors.knee.phi
  - motion.w -> sensors.knee.w
  - motion.phi -> sensors.thigh.phi
  - motion.w -> sensors.thigh.w
  - motion.a -> sensors.thigh.a
"""

#: Inputs with no sensible default, per FMU: the motion of a body the FMU is coupled to or measures (a 0 there
#: is a body fixed at 0, not an unconnected one) and device commands (whose 0 means a different thing per
#: device: shorted motor, speed hold, open clutch). Loads (0 = nothing attached), gains, fault injections,
#: power_ok and derivatives used only to extrapolate inside a step (0 = lower order) keep their start values.
REQUIRED = {
    "Actuator": {"pwm", "knee.phi", "knee.w", "knee.a"},  # knee.a also sets the mesh torque
    "Clutch": {"barrel.phi", "barrel.w", "knee.phi", "knee.w", "engage"},  # knee.a: optional extrapolation
    "FlexShaft": {"motor.w_cmd"},  # barrel.tau_load 0 = unloaded barrel
    "Inertia": set(),  # other.phi/w act only through the optional spring (k = b = 0 by default)
    "Leg": {"thigh.phi", "thigh.w", "thigh.a", "ref.phi", "ref.w", "ref.a"},
    "Sensors": {"knee.phi", "knee.w", "thigh.phi", "thigh.w", "thigh.a"},  # knee.a: extrapolation only
}


def _write(folder: Path, text: str, name: str = "scenario.yaml") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def _resolved(folder: Path) -> dict[str, Any]:
    return yaml.safe_load((folder / "scenario.resolved.yaml").read_text(encoding="utf-8"))


def _start(text: str, fmu_type: str) -> float | bool:
    return text == "true" if fmu_type == "Boolean" else float(text)


@pytest.mark.parametrize("model", sorted(REQUIRED))
def test_required_marks_of_the_project_fmus(model: str) -> None:
    """Exactly the inputs judged to have no sensible default carry the mark; every input has a start value."""
    path = paths.fmu_path(model)
    assert required_inputs(path) == REQUIRED[model]
    with zipfile.ZipFile(path) as zf:
        root = ElementTree.fromstring(zf.read("modelDescription.xml"))
    inputs = root.findall("ModelVariables/ScalarVariable[@causality='input']")
    assert inputs and all(sv[0].get("start") is not None for sv in inputs)


def test_smallest_sensors_scenario_lists_its_defaults(tmp_path: Path) -> None:
    """Left-out inputs run at their start values, and scenario.resolved.yaml and the MCAP's resolved_yaml
    list every one of them under the component's inputs (the connected ones are not listed)."""
    scenario = load_scenario(_write(tmp_path, SMALLEST_SENSORS), output_dir=tmp_path / "out")
    sensors = scenario.fmus["sensors"]
    connected = {c.target_port for c in scenario.connections}
    inputs = {n: v for n, v in sensors.variables.items() if v.causality == "input"}
    expected = {n: _start(str(v.start), v.type) for n, v in inputs.items() if n not in connected}
    assert set(expected) == set(inputs) - REQUIRED["Sensors"]
    assert len(expected) == 17  # knee.a, stringpot.length, crank.tau and 14 fault inputs
    assert sensors.inputs == {n: v for n, v in expected.items() if inputs[n].type == "Real"}
    assert sensors.parameters["encoder.fault_dropout"] is False  # Booleans are set like start values

    run_scenario(scenario)
    resolved = _resolved(tmp_path / "out")
    assert resolved["components"]["sensors"]["inputs"] == expected
    assert list(resolved["components"]["sensors"]["inputs"]) == [n for n in inputs if n in expected]  # FMU order
    mcap = yaml.safe_load(read_run(tmp_path / "out" / "run.mcap").metadata["scenario"]["resolved_yaml"])
    assert mcap == resolved


def test_defaults_follow_the_given_inputs(tmp_path: Path) -> None:
    """Inputs the scenario sets stay first, in its order; the defaults follow in the FMU's order, with their
    own start values (the Clutch's power_ok is true)."""
    text = """\
name: clutch_alone
step_s: 0.001
duration: {seconds: 0.01}
components:
  clutch:
    kind: fmu
    fmu: Clutch
    inputs: {engage: 0.3, knee.w: 0.0, knee.phi: 0.2, barrel.w: 0.0, barrel.phi: 0.0}
"""
    scenario = load_scenario(_write(tmp_path, text))
    inputs = scenario.spec.model_dump(mode="json")["components"]["clutch"]["inputs"]
    assert inputs == {
        "engage": 0.3,
        "knee.w": 0.0,
        "knee.phi": 0.2,
        "barrel.w": 0.0,
        "barrel.phi": 0.0,
        "knee.a": 0.0,
        "power_ok": True,
    }
    assert list(inputs)[-2:] == ["knee.a", "power_ok"]
    assert scenario.fmus["clutch"].parameters["power_ok"] is True
    assert scenario.fmus["clutch"].inputs["knee.a"] == 0.0


def test_required_input_left_out_is_one_line(
    base_scenario: dict[str, Any], write_scenario: Callable[..., Path], tmp_path: Path
) -> None:
    """A required input neither connected nor set stops the load with one line naming the component, the
    input and the FMU that marks it; through the CLI, exit 2 with that single stderr line and no results."""
    data = dict(base_scenario)
    data["connections"] = [c for c in base_scenario["connections"] if not c.endswith("leg.thigh.w")]
    path = write_scenario(data)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    err = info.value
    assert err.field == "components.leg.inputs"
    assert err.problem == "leg.thigh.w: no default (Leg.fmu marks it required); connect it or set it in inputs"
    assert "\n" not in str(err) and str(err).startswith(f"{path}:")
    stderr = io.StringIO()
    with redirect_stderr(stderr):
        code = main(["run", str(path), "--out", str(tmp_path / "never")])
    assert code == 2 and stderr.getvalue().count("\n") == 1 and "leg.thigh.w: no default" in stderr.getvalue()
    assert not (tmp_path / "never").exists()

    alone = _write(
        tmp_path / "act",
        "name: a\nstep_s: 0.001\nduration: {seconds: 1}\ncomponents:\n  act: {kind: fmu, fmu: Actuator}\n",
    )
    with pytest.raises(
        ScenarioError,
        match=r"components\.act\.inputs: act\.pwm, act\.knee\.phi, act\.knee\.w, "
        r"act\.knee\.a: no default \(Actuator\.fmu marks them required\); connect them or set them",
    ):
        load_scenario(alone)


def test_a_required_input_may_be_set(tmp_path: Path) -> None:
    """Setting a required input to a constant satisfies it (a vertical, still thigh is a real rig)."""
    path = paths.ROOT / "scenarios" / "prosthesis_pwm_square.yaml"
    scenario = load_scenario(path)
    assert scenario.fmus["leg"].inputs["thigh.phi"] == 0.0
    assert {"ref.tau", "K_h", "B_h"} <= set(scenario.fmus["leg"].inputs)  # defaulted, no longer in the file


@pytest.mark.parametrize("source", ["smallest_sensors", "prosthesis_pwm_square"])
def test_resolved_file_reruns_to_identical_bytes(tmp_path: Path, source: str) -> None:
    """Running scenario.resolved.yaml again gives the same run.mcap and the same resolved file, byte for byte:
    with the defaults listed, the resolved file says everything the run used."""
    if source == "smallest_sensors":
        first = _write(tmp_path / "src", SMALLEST_SENSORS)
    else:
        first = paths.ROOT / "scenarios" / f"{source}.yaml"
    run_scenario(load_scenario(first, ["duration.seconds=0.5"], tmp_path / "first"))
    again = tmp_path / "again.yaml"
    shutil.copyfile(tmp_path / "first" / "scenario.resolved.yaml", again)
    run_scenario(load_scenario(again, output_dir=tmp_path / "second"))
    for name in ("run.mcap", "scenario.resolved.yaml", "summary.json"):
        assert (tmp_path / "first" / name).read_bytes() == (tmp_path / "second" / name).read_bytes(), name


def _strip_marks(src: Path, dst: Path) -> None:
    """A copy of an FMU whose modelDescription carries no kneecosim annotations, like a foreign FMU."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                text = data.decode("utf-8")
                mark = '      <Annotations><Tool name="kneecosim"><Input required="true"/></Tool></Annotations>\n'
                assert mark in text
                data = text.replace(mark, "").encode("utf-8")
            zout.writestr(item, data)


def test_foreign_fmu_without_marks_defaults_every_input(tmp_path: Path) -> None:
    """An FMU from elsewhere knows nothing of the mark: every input (each has a start value in FMI 2.0)
    defaults to its start value, so the Actuator alone loads with all four inputs at 0."""
    fmu = tmp_path / "ForeignActuator.fmu"
    _strip_marks(paths.fmu_path("Actuator"), fmu)
    assert required_inputs(fmu) == frozenset()
    text = f"name: a\nstep_s: 0.001\nduration: {{seconds: 0.01}}\ncomponents:\n  act: {{kind: fmu, fmu: {fmu}}}\n"
    scenario = load_scenario(_write(tmp_path, text))
    assert scenario.fmus["act"].inputs == {"pwm": 0.0, "knee.phi": 0.0, "knee.w": 0.0, "knee.a": 0.0}
    assert scenario.spec.model_dump(mode="json")["components"]["act"]["inputs"] == scenario.fmus["act"].inputs


def test_set_reaches_an_input_left_at_its_default(tmp_path: Path) -> None:
    """`--set comp.x=v` for an input the file does not list sets that input (found in the FMU), not a
    parameter; scenario.resolved.yaml then shows it under inputs with the other defaults."""
    path = _write(tmp_path, SMALLEST_SENSORS)
    scenario = load_scenario(path, ["sensors.imu.fault_bias=0.1", "sensors.bridge.fault_stuck=true"])
    sensors = scenario.fmus["sensors"]
    assert sensors.inputs["imu.fault_bias"] == 0.1 and sensors.parameters["bridge.fault_stuck"] is True
    inputs = scenario.spec.model_dump(mode="json")["components"]["sensors"]["inputs"]
    assert list(inputs)[:2] == ["imu.fault_bias", "bridge.fault_stuck"] and inputs["crank.tau"] == 0.0
    assert scenario.spec.model_dump(mode="json")["components"]["sensors"]["parameters"] == {}
    with pytest.raises(ScenarioError, match=r"components\.sensors\.inputs\.imu\.fault_bias: 'x' is not a number"):
        load_scenario(path, ["sensors.imu.fault_bias=x"])
