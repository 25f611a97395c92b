"""Generate modelDescription.xml and the C header model_vars.h from one variable spec.

Each FMU's variables live in exactly one file, ``fmus/<Model>/variables.yaml``; this tool turns it
into both the FMI 2.0 model description and the value-reference header compiled into the binary,
so the two can never disagree. Run by the CMake build: ``fmugen.py SPEC OUTDIR``.

An input marked ``required: true`` has no sensible default: FMI 2.0 gives every input a start value, so
the mark goes into the variable's tool annotation ``<Annotations><Tool name="kneecosim"><Input
required="true"/></Tool></Annotations>``, which any FMU can carry; a scenario must connect or set such an
input, while every other input keeps its start value when left out.
"""

from __future__ import annotations

import argparse
import hashlib
import math
import re
import sys
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from xml.sax.saxutils import quoteattr

import yaml

# SI base-unit exponents (FMI 2.0 BaseUnit attributes) of the named units the specs may combine.
_BASE: dict[str, dict[str, int]] = {
    "kg": {"kg": 1},
    "m": {"m": 1},
    "s": {"s": 1},
    "A": {"A": 1},
    "K": {"K": 1},
    "rad": {"rad": 1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "J": {"kg": 1, "m": 2, "s": -2},
    "W": {"kg": 1, "m": 2, "s": -3},
    "V": {"kg": 1, "m": 2, "s": -3, "A": -1},
    "Ohm": {"kg": 1, "m": 2, "s": -3, "A": -2},
    "H": {"kg": 1, "m": 2, "s": -2, "A": -2},
    "Hz": {"s": -1},
}
_CAUSALITIES = {"parameter", "calculatedParameter", "input", "output", "local"}
_VARIABILITIES = {"constant", "fixed", "tunable", "discrete", "continuous"}
_TYPES = {"Real", "Integer", "Boolean", "Enumeration"}
_C_CAUS = {
    "parameter": "CAUS_PARAMETER",
    "calculatedParameter": "CAUS_CALCULATED_PARAMETER",
    "input": "CAUS_INPUT",
    "output": "CAUS_OUTPUT",
    "local": "CAUS_LOCAL",
}
_C_TYPE = {"Real": "VT_REAL", "Integer": "VT_INTEGER", "Boolean": "VT_BOOLEAN", "Enumeration": "VT_ENUMERATION"}
_LOG_CATEGORIES = [
    ("logStatusError", "Errors: wrong calling sequence, out-of-range values, failed steps"),
    ("logStatusWarning", "Warnings"),
    ("logEvents", "Discrete events: mode switches, contact with the hard stops"),
    ("logCalls", "Every FMI function call"),
]
H_MAX_VR = 0
#: Tool annotation of an input that a scenario must connect or set (no sensible default).
REQUIRED_TOOL = "kneecosim"


class SpecError(ValueError):
    """A variable spec that cannot become a valid FMU; the message names the file and field."""


def unit_exponents(unit: str) -> dict[str, int]:
    """SI base-unit exponents of a unit written like ``N.m.s/rad`` or ``kg.m2``."""
    num, _, den = unit.partition("/")
    total: dict[str, int] = {}
    for part, sign in ((num, 1), (den, -1)):
        if not part:
            continue
        for factor in part.split("."):
            match = re.fullmatch(r"([A-Za-z]+)(\d*)", factor)
            if match is None or match.group(1) not in _BASE:
                raise SpecError(f"unit '{unit}': unknown factor '{factor}'")
            power = int(match.group(2) or 1) * sign
            for base, exp in _BASE[match.group(1)].items():
                total[base] = total.get(base, 0) + exp * power
    return {k: v for k, v in total.items() if v != 0}


@dataclass
class Variable:
    name: str
    vr: int
    type: str
    causality: str
    variability: str
    description: str
    unit: str | None = None
    start: float | int | bool | None = None
    min: float | None = None
    max: float | None = None
    declared_type: str | None = None
    depends_on: list[str] = field(default_factory=list)
    required: bool = False  # an input with no sensible default: it must be connected or set

    @property
    def c_name(self) -> str:
        return re.sub(r"[^A-Za-z0-9_]", "_", self.name)


@dataclass
class Spec:
    name: str
    description: str
    version: str
    guid: str
    step_size: float
    stop_time: float
    types: dict[str, dict[str, Any]]
    variables: list[Variable]


def _need(entry: dict[str, Any], key: str, where: str) -> Any:
    if key not in entry:
        raise SpecError(f"{where}: missing '{key}'")
    return entry[key]


def load_spec(path: Path) -> Spec:
    """Read and check a variable spec; every problem raises SpecError naming the field."""
    text = path.read_text(encoding="utf-8")
    raw = yaml.safe_load(text)
    model = _need(raw, "model", str(path))
    name = _need(model, "name", f"{path}: model")
    types = raw.get("types", {}) or {}
    variables: list[Variable] = []
    if "h_max" in model:
        variables.append(
            Variable(
                name="solver.h_max",
                vr=H_MAX_VR,
                type="Real",
                causality="parameter",
                variability="fixed",
                unit="s",
                start=float(model["h_max"]),
                min=1e-7,
                max=1.0,
                description="Largest RK4 substep inside doStep; each step of size H takes "
                "ceil(H/h_max) equal substeps and lands exactly on t+H",
            )
        )
    seen_names: set[str] = set()
    seen_vrs: set[int] = set()
    for k, entry in enumerate(_need(raw, "variables", str(path))):
        where = f"{path}: variables[{k}]"
        var = Variable(
            name=_need(entry, "name", where),
            vr=int(_need(entry, "vr", where)),
            type=_need(entry, "type", where),
            causality=_need(entry, "causality", where),
            variability=_need(entry, "variability", where),
            description=_need(entry, "description", where),
            unit=entry.get("unit"),
            start=entry.get("start"),
            min=entry.get("min"),
            max=entry.get("max"),
            declared_type=entry.get("declared_type"),
            depends_on=list(entry.get("depends_on", []) or []),
            required=entry.get("required", False),
        )
        where = f"{path}: variable '{var.name}'"
        try:  # YAML 1.1 reads 1.0e5 as a string; numbers are numbers here
            for attr in ("start", "min", "max"):
                value = getattr(var, attr)
                if value is not None and var.type == "Real":
                    setattr(var, attr, float(value))
        except ValueError as exc:
            raise SpecError(f"{where}: {exc}") from None
        if not isinstance(var.required, bool):
            raise SpecError(f"{where}: required must be true or false, not {var.required!r}")
        if var.required and var.causality != "input":
            raise SpecError(f"{where}: required applies to inputs only, not to a {var.causality}")
        if var.type not in _TYPES:
            raise SpecError(f"{where}: type '{var.type}' not in {sorted(_TYPES)}")
        if var.causality not in _CAUSALITIES:
            raise SpecError(f"{where}: causality '{var.causality}' not in {sorted(_CAUSALITIES)}")
        if var.variability not in _VARIABILITIES:
            raise SpecError(f"{where}: variability '{var.variability}' not in {sorted(_VARIABILITIES)}")
        if var.vr == H_MAX_VR and "h_max" in model:
            raise SpecError(f"{where}: value reference {H_MAX_VR} is reserved for solver.h_max")
        if var.name in seen_names or var.vr in seen_vrs:
            raise SpecError(f"{where}: duplicate name or value reference {var.vr}")
        if var.causality in ("parameter", "input") and var.start is None:
            raise SpecError(f"{where}: a {var.causality} needs a start value")
        if var.causality == "parameter" and "source" not in entry:
            raise SpecError(f"{where}: a parameter needs a 'source' (paper, datasheet or 'assumption: ...')")
        if var.type == "Real" and var.causality in ("parameter", "input") and var.unit is None:
            raise SpecError(f"{where}: a Real {var.causality} needs a unit ('1' if dimensionless)")
        if var.type == "Enumeration" and var.declared_type not in types:
            raise SpecError(f"{where}: declared_type '{var.declared_type}' not in types {sorted(types)}")
        if var.unit not in (None, "1"):
            try:
                unit_exponents(var.unit)
            except SpecError as exc:
                raise SpecError(f"{where}: {exc}") from None
        if "source" in entry:
            var.description = f"{var.description}. Source: {entry['source']}"
        seen_names.add(var.name)
        seen_vrs.add(var.vr)
        variables.append(var)
    names = {v.name: v for v in variables}
    for var in variables:
        for dep in var.depends_on:
            if dep not in names or names[dep].causality != "input":
                raise SpecError(f"{path}: variable '{var.name}': depends_on '{dep}' is not an input")
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()
    guid = "{" + str(uuid.UUID(digest[:32])) + "}"
    experiment = model.get("default_experiment", {}) or {}
    return Spec(
        name=name,
        description=model.get("description", ""),
        version=str(model.get("version", "0.1.0")),
        guid=guid,
        step_size=float(experiment.get("step_size", 1e-3)),
        stop_time=float(experiment.get("stop_time", 1.0)),
        types=types,
        variables=variables,
    )


def _fmt(value: float | int | bool) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    return repr(float(value))


def _initial(var: Variable) -> str | None:
    if var.causality in ("output", "calculatedParameter", "local"):
        return "calculated"
    return None


def model_description_xml(spec: Spec) -> str:
    """FMI 2.0 co-simulation model description of the spec."""
    out: list[str] = ['<?xml version="1.0" encoding="UTF-8"?>']
    out.append(
        f'<fmiModelDescription fmiVersion="2.0" modelName={quoteattr(spec.name)} guid="{spec.guid}" '
        f"description={quoteattr(spec.description)} version={quoteattr(spec.version)} "
        'generationTool="kneecosim fmugen" variableNamingConvention="structured" '
        'numberOfEventIndicators="0">'
    )
    out.append(
        f'  <CoSimulation modelIdentifier="{spec.name}" canHandleVariableCommunicationStepSize="true" '
        'canGetAndSetFMUstate="true" canSerializeFMUstate="true" canNotUseMemoryManagementFunctions="true" '
        'canInterpolateInputs="false" maxOutputDerivativeOrder="0"/>'
    )
    units = sorted({v.unit for v in spec.variables if v.unit not in (None, "1")})
    if units:
        out.append("  <UnitDefinitions>")
        for unit in units:
            assert unit is not None
            attrs = " ".join(f'{k}="{e}"' for k, e in sorted(unit_exponents(unit).items()))
            out.append(f'    <Unit name="{unit}"><BaseUnit {attrs}/></Unit>')
        out.append("  </UnitDefinitions>")
    if spec.types:
        out.append("  <TypeDefinitions>")
        for tname, tdef in spec.types.items():
            desc = quoteattr(tdef.get("description", ""))
            out.append(f'    <SimpleType name="{spec.name}.{tname}" description={desc}>')
            out.append("      <Enumeration>")
            for item in tdef["items"]:
                idesc = quoteattr(item.get("description", ""))
                out.append(f'        <Item name="{item["name"]}" value="{item["value"]}" description={idesc}/>')
            out.append("      </Enumeration>")
            out.append("    </SimpleType>")
        out.append("  </TypeDefinitions>")
    out.append("  <LogCategories>")
    for cat, desc in _LOG_CATEGORIES:
        out.append(f'    <Category name="{cat}" description={quoteattr(desc)}/>')
    out.append("  </LogCategories>")
    out.append(f'  <DefaultExperiment startTime="0" stopTime="{spec.stop_time!r}" stepSize="{spec.step_size!r}"/>')
    out.append("  <ModelVariables>")
    for k, var in enumerate(spec.variables, start=1):
        attrs = [
            f"name={quoteattr(var.name)}",
            f'valueReference="{var.vr}"',
            f'causality="{var.causality}"',
            f'variability="{var.variability}"',
        ]
        initial = _initial(var)
        if initial:
            attrs.append(f'initial="{initial}"')
        attrs.append(f"description={quoteattr(var.description)}")
        type_attrs: list[str] = []
        if var.type == "Enumeration":
            type_attrs.append(f'declaredType="{spec.name}.{var.declared_type}"')
        if var.unit not in (None, "1"):
            type_attrs.append(f'unit="{var.unit}"')
        if var.min is not None:
            type_attrs.append(f'min="{_fmt(var.min)}"')
        if var.max is not None:
            type_attrs.append(f'max="{_fmt(var.max)}"')
        if var.start is not None and initial is None:
            type_attrs.append(f'start="{_fmt(var.start)}"')
        out.append(f"    <!-- index {k} -->")
        out.append(f"    <ScalarVariable {' '.join(attrs)}>")
        out.append(f"      <{var.type} {' '.join(type_attrs)}/>".replace(" />", "/>"))
        if var.required:
            out.append(f'      <Annotations><Tool name="{REQUIRED_TOOL}"><Input required="true"/></Tool></Annotations>')
        out.append("    </ScalarVariable>")
    out.append("  </ModelVariables>")
    index = {v.name: k for k, v in enumerate(spec.variables, start=1)}
    out.append("  <ModelStructure>")
    outputs = [v for v in spec.variables if v.causality == "output"]
    if outputs:
        out.append("    <Outputs>")
        for var in outputs:
            deps = " ".join(str(index[d]) for d in var.depends_on)
            out.append(f'      <Unknown index="{index[var.name]}" dependencies="{deps}"/>')
        out.append("    </Outputs>")
    initial_unknowns = [v for v in spec.variables if v.causality in ("output", "calculatedParameter")]
    if initial_unknowns:
        out.append("    <InitialUnknowns>")
        for var in initial_unknowns:
            out.append(f'      <Unknown index="{index[var.name]}"/>')
        out.append("    </InitialUnknowns>")
    out.append("  </ModelStructure>")
    out.append("</fmiModelDescription>")
    return "\n".join(out) + "\n"


def _c_double(value: float | None, default: str) -> str:
    if value is None:
        return default
    if math.isinf(value):
        return "HUGE_VAL" if value > 0 else "-HUGE_VAL"
    return repr(float(value))


def vars_header(spec: Spec) -> str:
    """C header with value references, slot counts and the variable table of the spec."""
    reals = [v for v in spec.variables if v.type == "Real"]
    ints = [v for v in spec.variables if v.type != "Real"]
    lines = [
        f"/* Generated by fmus/tools/fmugen.py from the {spec.name} variable spec. Do not edit. */",
        "#ifndef KNEECOSIM_MODEL_VARS_H",
        "#define KNEECOSIM_MODEL_VARS_H",
        "#include <math.h>",
        '#include "fmu_types.h"',
        f'#define MODEL_IDENTIFIER "{spec.name}"',
        f'#define MODEL_GUID "{spec.guid}"',
        f"#define N_REAL_SLOTS {max((v.vr for v in reals), default=0) + 1}",
        f"#define N_INT_SLOTS {max((v.vr for v in ints), default=0) + 1}",
    ]
    for var in spec.variables:
        lines.append(f"#define VR_{var.c_name} {var.vr}u")
    for tname, tdef in spec.types.items():
        for item in tdef["items"]:
            lines.append(f"#define {tname.upper()}_{item['name'].upper()} {int(item['value'])}")
    lines.append("#ifdef MODEL_VARS_TABLE")
    lines.append("static const VarInfo MODEL_VARS[] = {")
    for var in spec.variables:
        start = var.start
        has_start = start is not None
        start_c = repr(float(start)) if has_start else "0.0"  # type: ignore[arg-type]
        lines.append(
            f'    {{"{var.name}", {var.vr}u, {_C_TYPE[var.type]}, {_C_CAUS[var.causality]}, '
            f"VAR_{var.variability.upper()}, {int(has_start)}, {start_c}, "
            f"{_c_double(var.min, '-HUGE_VAL')}, {_c_double(var.max, 'HUGE_VAL')}, "
            f'"{var.unit or ""}"}},'
        )
    lines.append("};")
    lines.append("#define N_VARS (sizeof MODEL_VARS / sizeof MODEL_VARS[0])")
    lines.append("#endif")
    lines.append("#endif")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("spec", type=Path)
    parser.add_argument("outdir", type=Path)
    args = parser.parse_args(argv)
    try:
        spec = load_spec(args.spec)
    except (SpecError, yaml.YAMLError, OSError) as exc:
        print(f"fmugen: {exc}", file=sys.stderr)
        return 1
    args.outdir.mkdir(parents=True, exist_ok=True)
    for fname, text in (("modelDescription.xml", model_description_xml(spec)), ("model_vars.h", vars_header(spec))):
        target = args.outdir / fname
        if not target.exists() or target.read_text(encoding="utf-8") != text:
            target.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
