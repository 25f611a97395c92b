"""Bad scenarios stop with one line naming file, line, field and what is allowed; nothing is written."""

from __future__ import annotations

import copy
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml

from orchestrator import paths
from orchestrator.cli import main
from orchestrator.errors import ScenarioError
from orchestrator.scenario import load_scenario


def _error(path: Path, overrides: list[str] | None = None) -> ScenarioError:
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, overrides=overrides)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(str(path))
    return info.value


def test_missing_trial_file(base_scenario: dict[str, Any], write_scenario: Callable[..., Path]) -> None:
    data = copy.deepcopy(base_scenario)
    data["components"]["gait"]["trial"] = {
        "ang": "nowhere_ang.txt",
        "knt": "nowhere_knt.txt",
        "mass_kg": 70.0,
        "stride_s": 1.1,
    }
    err = _error(write_scenario(data))
    assert err.field == "components.gait.trial.ang"
    assert "nowhere_ang.txt" in err.problem and "does not exist" in err.problem
    assert err.line is not None


def test_unknown_fmu_variable(base_scenario: dict[str, Any], write_scenario: Callable[..., Path]) -> None:
    data = copy.deepcopy(base_scenario)
    data["components"]["leg"]["parameters"]["shank_lenght_fraction"] = 0.25
    err = _error(write_scenario(data))
    assert err.field == "components.leg.parameters.shank_lenght_fraction"
    assert "unknown parameter of Leg.fmu" in err.problem
    assert "shank_length_fraction" in err.problem  # the allowed names are listed
    assert "unknown parameter of Leg.fmu (did you mean shank_length_fraction?); allowed: " in err.problem


def test_output_is_not_a_parameter(base_scenario: dict[str, Any], write_scenario: Callable[..., Path]) -> None:
    data = copy.deepcopy(base_scenario)
    data["components"]["leg"]["parameters"]["knee.phi"] = 0.1
    err = _error(write_scenario(data))
    assert "it is an output" in err.problem


def test_out_of_range_parameter(base_scenario: dict[str, Any], write_scenario: Callable[..., Path]) -> None:
    data = copy.deepcopy(base_scenario)
    data["components"]["leg"]["parameters"]["k_stop"] = -5.0
    path = write_scenario(data)
    err = _error(path)
    assert err.field == "components.leg.parameters.k_stop"
    assert "[0, 100000] N.m/rad" in err.problem
    lines = path.read_text().splitlines()
    assert err.line is not None and "k_stop" in lines[err.line - 1]


def test_bad_enumeration_lists_items(base_scenario: dict[str, Any], write_scenario: Callable[..., Path]) -> None:
    data = copy.deepcopy(base_scenario)
    data["components"]["leg"]["parameters"]["mode"] = "robot"
    err = _error(write_scenario(data))
    assert "allowed: human, prosthesis" in err.problem


def test_unknown_key_and_schema_range(base_scenario: dict[str, Any], write_scenario: Callable[..., Path]) -> None:
    data = copy.deepcopy(base_scenario)
    data["stepsize"] = 0.001
    assert _error(write_scenario(data)).problem.startswith("unknown key (did you mean step_s?); allowed: name,")
    data = copy.deepcopy(base_scenario)
    data["step_s"] = -1.0
    err = _error(write_scenario(data))
    assert err.field == "step_s" and "greater than 0" in err.problem and "-1.0" in err.problem


def test_connection_errors(base_scenario: dict[str, Any], write_scenario: Callable[..., Path]) -> None:
    data = copy.deepcopy(base_scenario)
    data["connections"][0] = "gait.thigh.w -> leg.thigh.phi"
    assert "unit mismatch" in _error(write_scenario(data)).problem
    data = copy.deepcopy(base_scenario)
    data["connections"][0] = "gait.thigh.phi -> leg.thigh.angle"
    assert "has no input 'thigh.angle'" in _error(write_scenario(data)).problem
    data = copy.deepcopy(base_scenario)
    del data["connections"][0]
    err = _error(write_scenario(data))
    assert err.field == "components.leg.inputs" and "thigh.phi" in err.problem


def test_bad_yaml_and_missing_scenario(tmp_path: Path, write_scenario: Callable[..., Path]) -> None:
    err = _error(write_scenario("name: x\nstep_s: [0.001\n"))
    assert err.field == "(yaml)" and err.line is not None
    with pytest.raises(ScenarioError, match="scenario file does not exist"):
        load_scenario(tmp_path / "missing.yaml")


def test_override_errors_name_the_field(base_scenario: dict[str, Any], write_scenario: Callable[..., Path]) -> None:
    path = write_scenario(base_scenario)
    err = _error(path, ["leg.body_mass=1000"])
    assert err.field == "components.leg.parameters.body_mass" and "[20, 250] kg" in err.problem
    with pytest.raises(ScenarioError, match=r"key\.path=value"):
        load_scenario(path, overrides=["leg.body_mass"])


def test_cli_prints_one_line_and_writes_nothing(
    base_scenario: dict[str, Any],
    write_scenario: Callable[..., Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    data = copy.deepcopy(base_scenario)
    data["components"]["leg"]["parameters"]["b_passive"] = 1e9
    path = write_scenario(data)
    out = tmp_path / "results"
    code = main(["run", str(path), "--out", str(out / "run1")])
    captured = capsys.readouterr()
    assert code == 2
    assert captured.err.count("\n") == 1 and captured.err.startswith("error: ")
    assert "Traceback" not in captured.err
    assert not out.exists() or not any(out.iterdir())


@pytest.mark.parametrize(
    ("field", "old", "new"),
    [
        ("connections", "gait.thigh_phi -> leg.thigh.phi", "has no output 'thigh_phi' (did you mean thigh.phi?)"),
        ("connections", "gait.knee_tau -> leg.ref.tau", "'gait' has no output 'knee_tau' (did you mean knee.tau?)"),
        ("metrics", "gait.knee_phi", "unknown signal 'gait.knee_phi' (did you mean gait.knee.phi?)"),
    ],
)
def test_old_port_names_suggest_the_dotted_ones(
    base_scenario: dict[str, Any], write_scenario: Callable[..., Path], field: str, old: str, new: str
) -> None:
    """The gait reference's ports were renamed thigh_phi -> thigh.phi (one convention for every block): a
    scenario still using an old name gets a one-line error naming the new one."""
    data = copy.deepcopy(base_scenario)
    if field == "connections":
        data["connections"][0] = old
    else:
        data["metrics"][0]["reference"] = old
    assert new in _error(write_scenario(data)).problem


def test_old_controller_port_names_suggest_the_new_ones(write_scenario: Callable[..., Path]) -> None:
    """The controllers' thigh-IMU inputs were hip.phi/hip.w (a name the gait source gives the hip angle,
    thigh relative to pelvis) and the PID's target input knee.target (the target blocks' output knee_target)."""
    data = yaml.safe_load((paths.ROOT / "scenarios" / "prosthesis_treadmill.yaml").read_text())
    data["connections"] = [c.replace("fsm.thigh.w", "fsm.hip.w") for c in data["connections"]]
    assert "'fsm' has no input 'hip.w' (did you mean thigh.w?)" in _error(write_scenario(data)).problem
    data = yaml.safe_load((paths.ROOT / "scenarios" / "prosthesis_freqresp.yaml").read_text())
    data["components"]["pid"]["inputs"] = {"knee.target": 0.5, "speed_limit": 100.0}
    err = _error(write_scenario(data))
    assert err.field == "components.pid.inputs.knee.target"
    assert "unknown input (did you mean knee_target?); allowed: knee_target, knee.phi, speed_limit" in err.problem
