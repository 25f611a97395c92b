"""Scenario values for FMU variables checked against the variable's modelDescription entry: type, unit,
range and enumeration items, with messages that say what the value must be."""

from __future__ import annotations

from orchestrator.errors import Checker, did_you_mean
from plants.fmu import VariableInfo, check_range


def _variable_text(info: VariableInfo) -> str:
    """What a value of an FMU variable must be, from its modelDescription, e.g. 'K_h is a Real input in
    N.m/rad (allowed [0, 10000])': the second half of every wrong-type message."""
    kind = f"{info.type} {info.causality}"
    if info.type == "Real" and not info.unit:
        kind = f"dimensionless {kind}"
    text = f"{info.name} is {'an' if kind[0] in 'AEIOU' else 'a'} {kind}"
    if info.type == "Enumeration":
        return f"{text}; allowed: {', '.join(name for name, _ in info.enum_items)}"
    if info.type == "Boolean":
        return f"{text}; allowed: true, false"
    text += f" in {info.unit}" if info.unit else ""
    if info.min is None and info.max is None:
        return text

    def bound(x: float | None, default: str) -> str:
        if x is None:
            return default
        return str(int(x)) if info.type == "Integer" and x.is_integer() else f"{x:g}"

    return f"{text} (allowed [{bound(info.min, '-inf')}, {bound(info.max, 'inf')}])"


def _shown(value: object) -> str:
    """A scenario value as the user wrote it in YAML: true/false for booleans, text quoted."""
    return ("true" if value else "false") if isinstance(value, bool) else f"'{value}'"


def check_value(
    chk: Checker, path: tuple[object, ...], info: VariableInfo, value: object
) -> float | int | bool | str:
    """The value converted to the FMU variable's type, or a one-line error naming that type, unit and
    range (the schema lets any scalar through because it cannot know the variable)."""
    fmu_type = info.type
    if fmu_type == "Enumeration":
        items = dict(info.enum_items)
        if isinstance(value, str) and value in items:
            return value
        if isinstance(value, int) and not isinstance(value, bool) and value in items.values():
            return value
        hint = did_you_mean(value, items) if isinstance(value, str) else ""
        raise chk.fail(path, f"{_shown(value)} is not an item{hint}: {_variable_text(info)}")
    if fmu_type == "Boolean":
        if not isinstance(value, bool):
            raise chk.fail(path, f"{_shown(value)} is not a boolean: {_variable_text(info)}")
        return value
    kind = "an integer" if fmu_type == "Integer" else "a number"
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise chk.fail(path, f"{_shown(value)} is not {kind}: {_variable_text(info)}")
    try:
        number = float(value)
    except OverflowError:
        raise chk.fail(path, f"{str(value)[:20]}... is too large for a number") from None
    problem = check_range(info, number)
    if problem is not None:
        raise chk.fail(path, f"{value} {problem}")
    if fmu_type == "Integer":
        if float(value) != int(value):
            raise chk.fail(path, f"{value} is not an integer: {_variable_text(info)}")
        return int(value)
    return float(value)


def variable_hint(name: str, variables: dict[str, VariableInfo], kind: str) -> str:
    """' (it is an output)' for a variable of another causality, else the closest parameters and inputs
    (both: a misspelt K_h may be looked for among the parameters), e.g. ' (did you mean K_h (an input)?)'
    when `kind` is 'parameter'."""

    def a(causality: str) -> str:
        return f"{'an' if causality[0] in 'aeiou' else 'a'} {causality}"

    if name in variables:
        return f" (it is {a(variables[name].causality)})"
    settable = [n for n, v in variables.items() if v.causality in ("parameter", "input")]
    notes = {n: a(variables[n].causality) for n in settable if variables[n].causality != kind}
    return did_you_mean(name, settable, notes)
