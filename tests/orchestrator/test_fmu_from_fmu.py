"""FMU parameters taken from another FMU when the scenario loads (issue 10 section 2): the thigh IMU's hip
distance and g come from the Leg. A Sensors parameter written {from: leg.thigh_length} is the Leg's calculated
thigh length (0.245 x body height, Winter Fig. 4.1) for whatever the Leg is given, whichever of the two the
scenario lists first; a reference cycle or an unknown name is a one-line error."""

from __future__ import annotations

import glob
from pathlib import Path

import pytest
import yaml

from orchestrator import paths
from orchestrator.errors import ScenarioError
from orchestrator.scenario import load_scenario

TREADMILL = paths.ROOT / "scenarios" / "prosthesis_treadmill.yaml"
THIGH_FRACTION = 0.245  # Leg.thigh_length_fraction, Winter Fig. 4.1
STRINGPOT = {  # Sensors parameter <- Clutch calculated parameter (the brace four-bar's frontal pins)
    "stringpot.d_min": "fourbar.pin_d_extension",
    "stringpot.d_max": "fourbar.pin_d_flexion",
    "stringpot.fit_offset": "fourbar.pin_fit_offset",
    "stringpot.fit_slope": "fourbar.pin_fit_slope",
}


@pytest.fixture(scope="module", autouse=True)
def built() -> None:
    for name in ("Leg", "Sensors"):
        if not paths.fmu_path(name).is_file():
            pytest.skip(f"{name}.fmu is not built: run `kneecosim build` first")


@pytest.mark.parametrize("height", [1.5, 1.725, 1.95])
def test_the_imu_thigh_follows_the_leg_body_height(height: float) -> None:
    s = load_scenario(TREADMILL, overrides=[f"leg.body_height={height}", "leg.g=9.81"])
    sensors = s.fmus["sensors"].parameters
    assert sensors["imu.thigh_length"] == pytest.approx(THIGH_FRACTION * height, rel=1e-12)
    assert sensors["imu.g"] == 9.81


def _scenario(tmp_path: Path, sensors_params: str, leg_params: str = "{}", sensors_first: bool = True) -> Path:
    kin = "thigh.phi: 0.0, thigh.w: 0.0, thigh.a: 0.0"
    sensors_inputs = f"{{{kin}, knee.phi: 0.0, knee.w: 0.0}}"
    leg_inputs = f"{{{kin}, ref.phi: 0.0, ref.w: 0.0, ref.a: 0.0}}"
    sensors = f"  sensors: {{kind: fmu, fmu: Sensors, parameters: {sensors_params}, inputs: {sensors_inputs}}}\n"
    leg = f"  leg: {{kind: fmu, fmu: Leg, parameters: {leg_params}, inputs: {leg_inputs}}}\n"
    text = "name: from_fmu\nstep_s: 0.001\nduration: {seconds: 0.01}\ncomponents:\n" + (
        sensors + leg if sensors_first else leg + sensors
    )
    path = tmp_path / "from_fmu.yaml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("sensors_first", [True, False])
def test_order_of_the_components_does_not_matter(tmp_path: Path, sensors_first: bool) -> None:
    params = "{imu.thigh_length: {from: leg.thigh_length}, imu.g: {from: leg.g}}"
    s = load_scenario(_scenario(tmp_path, params, "{body_height: 1.8, g: 9.7}", sensors_first))
    assert s.fmus["sensors"].parameters["imu.thigh_length"] == pytest.approx(THIGH_FRACTION * 1.8, rel=1e-12)
    assert s.fmus["sensors"].parameters["imu.g"] == 9.7
    assert list(s.fmus) == (["sensors", "leg"] if sensors_first else ["leg", "sensors"])


@pytest.mark.parametrize(
    ("sensors_params", "leg_params", "message"),
    [
        ("{imu.g: {from: leg.gravity}}", "{}", "names no number of Leg.fmu"),
        ("{imu.g: {from: leg.g}}", "{g: {from: sensors.imu_g}}", "in a cycle"),
        ("{imu.g: {from: nobody.g}}", "{}", "names no value"),
    ],
)
def test_bad_references_are_one_line_errors(tmp_path: Path, sensors_params: str, leg_params: str, message: str) -> None:
    with pytest.raises(ScenarioError, match=message) as info:
        load_scenario(_scenario(tmp_path, sensors_params, leg_params))
    assert "\n" not in str(info.value)


def test_every_shipped_scenario_takes_the_imu_thigh_and_g_from_its_leg() -> None:
    """One source: a scenario with a Sensors and a Leg FMU gives neither value twice (and one with a Sensors
    and a Clutch takes the string pot's curve from the Clutch)."""
    checked = 0
    for file in sorted(glob.glob(str(paths.ROOT / "scenarios" / "*.yaml"))):
        spec = yaml.safe_load(Path(file).read_text(encoding="utf-8"))
        comps = spec.get("components", {})
        legs = [n for n, c in comps.items() if c.get("kind") == "fmu" and c.get("fmu") == "Leg"]
        clutches = [n for n, c in comps.items() if c.get("kind") == "fmu" and c.get("fmu") == "Clutch"]
        for comp in comps.values():
            if comp.get("kind") == "fmu" and comp.get("fmu") == "Sensors" and legs:
                params = comp.get("parameters", {})
                assert params.get("imu.thigh_length") == {"from": f"{legs[0]}.thigh_length"}, file
                assert params.get("imu.g") == {"from": f"{legs[0]}.g"}, file
                checked += 1
            if comp.get("kind") == "fmu" and comp.get("fmu") == "Sensors" and clutches:  # the string pot's curve
                for mine, theirs in STRINGPOT.items():
                    assert comp.get("parameters", {}).get(mine) == {"from": f"{clutches[0]}.{theirs}"}, file
    assert checked >= 3


def test_a_dotted_calculated_parameter_of_the_clutch_can_be_named(tmp_path: Path) -> None:
    """{from: clutch.fourbar.pin_d_extension}: the component is the part before the first dot."""
    text = (
        "name: pot\nstep_s: 0.001\nduration: {seconds: 0.01}\ncomponents:\n"
        "  clutch: {kind: fmu, fmu: Clutch, inputs: {barrel.phi: 0.0, barrel.w: 0.0, knee.phi: 0.0, knee.w: 0.0,"
        " engage: 0.0}}\n"
        "  sensors: {kind: fmu, fmu: Sensors, parameters: {"
        + ", ".join(f"{k}: {{from: clutch.{v}}}" for k, v in STRINGPOT.items())
        + "}, inputs: {thigh.phi: 0.0, thigh.w: 0.0, thigh.a: 0.0, knee.phi: 0.0, knee.w: 0.0}}\n"
    )
    path = tmp_path / "pot.yaml"
    path.write_text(text, encoding="utf-8")
    params = load_scenario(path).fmus["sensors"].parameters
    assert 0.02 < params["stringpot.d_min"] < params["stringpot.d_max"] < 0.09
    assert params["stringpot.fit_slope"] > 0.0
