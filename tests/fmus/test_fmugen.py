"""Tests of fmus/tools/fmugen.py: unit exponents, spec errors, and the generated Leg description/header."""

from __future__ import annotations

import importlib.util
import re
import sys
import xml.etree.ElementTree as ET
import zipfile
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest
import yaml
from fmpy.validation import validate_fmu

REPO_ROOT = Path(__file__).resolve().parents[2]
FMUGEN = REPO_ROOT / "fmus" / "tools" / "fmugen.py"
LEG_SPEC = REPO_ROOT / "fmus" / "Leg" / "variables.yaml"
BUILT_HEADER = REPO_ROOT / "build" / "fmus" / "gen" / "Leg" / "model_vars.h"


def _load_fmugen() -> ModuleType:
    # fmus/tools is not a package: load the script as a module (registered first, for dataclasses).
    spec = importlib.util.spec_from_file_location("kneecosim_fmugen_under_test", FMUGEN)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


fmugen = _load_fmugen()

# SI base-unit exponents derived by hand (N = kg.m/s2, J = N.m, rad kept as its own base unit as
# FMI 2.0 BaseUnit allows) for every unit the Leg spec uses.
HAND_EXPONENTS: dict[str, dict[str, int]] = {
    "s": {"s": 1},
    "m": {"m": 1},
    "kg": {"kg": 1},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "rad/s3": {"rad": 1, "s": -3},
    "m/s2": {"m": 1, "s": -2},
    "kg.m2": {"kg": 1, "m": 2},
    "J": {"kg": 1, "m": 2, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1},
    "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
}


@pytest.mark.parametrize(
    ("unit", "expected"),
    [
        ("N.m.s/rad", {"kg": 1, "m": 2, "s": -1, "rad": -1}),  # (kg.m.s-2).m.s / rad
        ("kg.m2", {"kg": 1, "m": 2}),
        ("rad/s2", {"rad": 1, "s": -2}),
        ("N.m/rad", {"kg": 1, "m": 2, "s": -2, "rad": -1}),
        ("J/s", {"kg": 1, "m": 2, "s": -3}),  # = W
        ("kg.m/s2", {"kg": 1, "m": 1, "s": -2}),  # = N
        ("m/m", {}),  # dimensionless ratio: zero exponents dropped
    ],
)
def test_unit_exponents_match_hand_derivation(unit: str, expected: dict[str, int]) -> None:
    """unit_exponents turns a dotted/slashed unit into the SI base-unit exponents derived by hand."""
    assert fmugen.unit_exponents(unit) == expected


def test_unit_exponents_of_named_units_are_consistent() -> None:
    """Named derived units agree with their definitions (W = J/s, N.m = J, Hz = 1/s)."""
    assert fmugen.unit_exponents("W") == fmugen.unit_exponents("J/s")
    assert fmugen.unit_exponents("N.m") == fmugen.unit_exponents("J")
    assert fmugen.unit_exponents("Hz") == fmugen.unit_exponents("m/m.s")


def test_unknown_unit_factor_raises() -> None:
    """A unit with an unknown factor is refused with a SpecError naming the factor."""
    with pytest.raises(fmugen.SpecError, match="furlong"):
        fmugen.unit_exponents("furlong/s")


# ---- spec errors


def _minimal_spec() -> dict[str, Any]:
    return {
        "model": {"name": "Tiny", "h_max": 1e-3},
        "variables": [
            {
                "name": "p.gain",
                "vr": 1,
                "type": "Real",
                "causality": "parameter",
                "variability": "fixed",
                "unit": "N.m/rad",
                "start": 2.0,
                "description": "a gain",
                "source": "assumption: test",
            },
            {
                "name": "u.in",
                "vr": 2,
                "type": "Real",
                "causality": "input",
                "variability": "continuous",
                "unit": "rad",
                "start": 0.0,
                "description": "an input",
            },
            {
                "name": "y.out",
                "vr": 3,
                "type": "Real",
                "causality": "output",
                "variability": "continuous",
                "unit": "N.m",
                "description": "an output",
                "depends_on": ["u.in"],
            },
        ],
    }


def _write(tmp_path: Path, spec: dict[str, Any]) -> Path:
    path = tmp_path / "variables.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False), encoding="utf-8")
    return path


def test_minimal_spec_loads(tmp_path: Path) -> None:
    """The control spec of the error cases is valid: h_max becomes vr 0, the three variables follow."""
    spec = fmugen.load_spec(_write(tmp_path, _minimal_spec()))
    assert [(v.name, v.vr) for v in spec.variables] == [("solver.h_max", 0), ("p.gain", 1), ("u.in", 2), ("y.out", 3)]


SpecBreaker = Callable[[dict[str, Any]], str]  # breaks a spec in place, returns the variable to blame


def _duplicate_vr(spec: dict[str, Any]) -> str:
    spec["variables"][2]["vr"] = 2
    return "y.out"


def _parameter_without_source(spec: dict[str, Any]) -> str:
    del spec["variables"][0]["source"]
    return "p.gain"


def _input_without_unit(spec: dict[str, Any]) -> str:
    del spec["variables"][1]["unit"]
    return "u.in"


def _reserved_vr(spec: dict[str, Any]) -> str:
    spec["variables"][1]["vr"] = 0
    return "u.in"


def _depends_on_non_input(spec: dict[str, Any]) -> str:
    spec["variables"][2]["depends_on"] = ["p.gain"]
    return "y.out"


def _required_parameter(spec: dict[str, Any]) -> str:
    spec["variables"][0]["required"] = True
    return "p.gain"


def _required_not_boolean(spec: dict[str, Any]) -> str:
    spec["variables"][1]["required"] = "yes"
    return "u.in"


@pytest.mark.parametrize(
    ("break_spec", "words"),
    [
        (_duplicate_vr, "duplicate"),
        (_parameter_without_source, "source"),
        (_input_without_unit, "unit"),
        (_reserved_vr, "reserved"),
        (_depends_on_non_input, "depends_on"),
        (_required_parameter, "inputs only"),
        (_required_not_boolean, "true or false"),
    ],
)
def test_bad_spec_raises_naming_the_variable(tmp_path: Path, break_spec: SpecBreaker, words: str) -> None:
    """Each broken spec raises SpecError naming the file, the offending variable and the problem."""
    spec = _minimal_spec()
    name = break_spec(spec)
    path = _write(tmp_path, spec)
    with pytest.raises(fmugen.SpecError) as err:
        fmugen.load_spec(path)
    message = str(err.value)
    assert f"'{name}'" in message
    assert words in message
    assert str(path) in message


def test_unknown_unit_in_spec_names_the_variable(tmp_path: Path) -> None:
    """A variable with an unknown unit raises SpecError naming that variable (and the file)."""
    spec = _minimal_spec()
    spec["variables"][1]["unit"] = "furlong"
    path = _write(tmp_path, spec)
    with pytest.raises(fmugen.SpecError) as err:
        fmugen.load_spec(path)
    assert "'u.in'" in str(err.value)
    assert "furlong" in str(err.value)


def test_required_input_is_a_tool_annotation(tmp_path: Path) -> None:
    """`required: true` on an input becomes <Annotations><Tool name="kneecosim"><Input required="true"/> after
    the type element (FMI 2.0 gives every input a start value, so only a tool annotation can say it has no
    sensible default); the start value stays, and an input without the key gets no annotation."""
    spec = _minimal_spec()
    spec["variables"][1]["required"] = True
    root = ET.fromstring(fmugen.model_description_xml(fmugen.load_spec(_write(tmp_path, spec))))
    variables = {sv.get("name"): sv for sv in root.iter("ScalarVariable")}
    u_in = variables["u.in"]
    assert [child.tag for child in u_in] == ["Real", "Annotations"]
    assert u_in[0].get("start") == "0.0"
    (mark,) = u_in.findall("Annotations/Tool[@name='kneecosim']/Input")
    assert mark.attrib == {"required": "true"}
    assert [child.tag for child in variables["p.gain"]] == ["Real"]


# ---- the generated Leg description and header


@pytest.fixture(scope="module")
def leg_spec() -> Any:
    return fmugen.load_spec(LEG_SPEC)


@pytest.fixture(scope="module")
def built_xml(leg_fmu: Path) -> ET.Element:
    with zipfile.ZipFile(leg_fmu) as zf:
        return ET.fromstring(zf.read("modelDescription.xml"))


def test_built_description_is_from_the_current_spec(leg_spec: Any, built_xml: ET.Element) -> None:
    """The GUID (a hash of variables.yaml) of the built FMU equals the spec's: the build is not stale."""
    assert built_xml.get("guid") == leg_spec.guid, "Leg.fmu was built from another variables.yaml: rebuild it"
    assert built_xml.get("fmiVersion") == "2.0"
    cs = built_xml.find("CoSimulation")
    assert cs is not None and cs.get("modelIdentifier") == "Leg"


def test_every_spec_variable_appears_with_its_attributes(leg_spec: Any, built_xml: ET.Element) -> None:
    """Each spec variable is one ScalarVariable with its vr, causality, variability, type, unit, start, range."""
    xml_vars = {sv.get("name"): sv for sv in built_xml.iter("ScalarVariable")}
    assert set(xml_vars) == {v.name for v in leg_spec.variables}
    for var in leg_spec.variables:
        sv = xml_vars[var.name]
        assert int(sv.get("valueReference", "-1")) == var.vr, var.name
        assert sv.get("causality") == var.causality, var.name
        assert sv.get("variability") == var.variability, var.name
        typed = sv[0]
        assert typed.tag == var.type, var.name
        marks = sv.findall("Annotations/Tool[@name='kneecosim']/Input[@required='true']")
        assert [child.tag for child in sv] == [var.type, *(["Annotations"] if var.required else [])], var.name
        assert len(marks) == int(var.required), var.name
        expected_unit = None if var.unit in (None, "1") else var.unit
        assert typed.get("unit") == expected_unit, var.name
        if var.causality in ("parameter", "input"):
            assert typed.get("start") is not None, var.name
            if var.type == "Boolean":
                assert typed.get("start") == ("true" if var.start else "false"), var.name
            else:
                assert float(typed.get("start", "nan")) == float(var.start), var.name
        else:
            assert typed.get("start") is None and sv.get("initial") == "calculated", var.name
        for bound in ("min", "max"):
            value = getattr(var, bound)
            assert (typed.get(bound) is None) == (value is None), (var.name, bound)
            if value is not None:
                assert float(typed.get(bound, "nan")) == float(value), (var.name, bound)
        if var.type == "Enumeration":
            assert typed.get("declaredType") == f"Leg.{var.declared_type}"


def test_vrs_are_unique_per_type(built_xml: ET.Element) -> None:
    """No two variables of the same base type share a value reference."""
    seen: set[tuple[str, int]] = set()
    for sv in built_xml.iter("ScalarVariable"):
        key = (next(iter(sv)).tag, int(sv.get("valueReference", "-1")))
        assert key not in seen, key
        seen.add(key)


def test_unit_definitions_cover_used_units_with_correct_exponents(leg_spec: Any, built_xml: ET.Element) -> None:
    """UnitDefinitions hold exactly the used units, each BaseUnit with the hand-derived SI exponents."""
    used = {v.unit for v in leg_spec.variables if v.unit not in (None, "1")}
    defs = {u.get("name"): u for u in built_xml.iter("Unit")}
    assert set(defs) == used
    for name, unit in defs.items():
        (base,) = unit.findall("BaseUnit")
        got = {k: int(v) for k, v in base.attrib.items()}
        expected = HAND_EXPONENTS.get(str(name))
        assert expected is not None, f"unit {name} is new: add its hand-derived exponents to HAND_EXPONENTS"
        assert got == expected, name


def test_output_dependencies_match_depends_on(leg_spec: Any, built_xml: ET.Element) -> None:
    """ModelStructure/Outputs lists every output once, with the 1-based indices of its declared inputs."""
    order = [sv.get("name") for sv in built_xml.iter("ScalarVariable")]
    structure = built_xml.find("ModelStructure/Outputs")
    assert structure is not None
    unknowns = {order[int(u.get("index", "0")) - 1]: u.get("dependencies", "") for u in structure}
    outputs = {v.name: v for v in leg_spec.variables if v.causality == "output"}
    assert set(unknowns) == set(outputs)
    for name, deps in unknowns.items():
        names = [order[int(i) - 1] for i in deps.split()]
        assert names == outputs[name].depends_on, name


def _header_defines(text: str) -> dict[str, str]:
    return dict(re.findall(r"^#define (\w+) (.+)$", text, flags=re.MULTILINE))


def test_header_vr_defines_match_spec(leg_spec: Any) -> None:
    """model_vars.h defines VR_<c name> = vr for every variable, and the GUID of the spec."""
    defines = _header_defines(fmugen.vars_header(leg_spec))
    vr_defines = {k[3:]: v for k, v in defines.items() if k.startswith("VR_")}
    assert vr_defines == {var.c_name: f"{var.vr}u" for var in leg_spec.variables}
    assert defines["MODEL_GUID"] == f'"{leg_spec.guid}"'
    assert defines["MODEL_IDENTIFIER"] == '"Leg"'
    reals = [v.vr for v in leg_spec.variables if v.type == "Real"]
    assert int(defines["N_REAL_SLOTS"]) == max(reals) + 1


def test_built_header_guid_equals_built_xml_guid(leg_spec: Any, built_xml: ET.Element) -> None:
    """The header compiled into Leg.so is the generator's output, with the GUID of the shipped XML."""
    if not BUILT_HEADER.is_file():
        pytest.skip(f"{BUILT_HEADER} not found (FMUs built elsewhere)")
    text = BUILT_HEADER.read_text(encoding="utf-8")
    assert text == fmugen.vars_header(leg_spec), "build/fmus/gen/Leg/model_vars.h is stale: rebuild"
    assert _header_defines(text)["MODEL_GUID"] == f'"{built_xml.get("guid")}"'


def test_generated_xml_is_what_the_fmu_ships(leg_spec: Any, leg_fmu: Path) -> None:
    """Regenerating modelDescription.xml from the spec reproduces the shipped file byte for byte."""
    with zipfile.ZipFile(leg_fmu) as zf:
        shipped = zf.read("modelDescription.xml").decode("utf-8")
    assert shipped == fmugen.model_description_xml(leg_spec)


def test_fmpy_validation_reports_no_problems(leg_fmu: Path) -> None:
    """fmpy.validation.validate_fmu finds nothing wrong with the built Leg.fmu."""
    assert validate_fmu(str(leg_fmu)) == []
