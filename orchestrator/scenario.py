"""Load a scenario YAML, apply CLI overrides, validate it against the schema and the FMUs it names.

Everything a run needs is checked here, before any result file exists: YAML syntax, unknown keys,
ranges, trial files, FMU variables (names, causality, ranges, enumeration items), connections
(ports, units, one driver per input) and that every required FMU input is connected or given a value (the
others keep their start values, which the resolved spec lists).
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import math
import os
import zipfile
import zlib
from dataclasses import dataclass, field
from graphlib import CycleError, TopologicalSorter
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from kneecosim.component import Controller, TimeSource
from kneecosim.extension import SourceConfig
from orchestrator import paths
from orchestrator.controller_loader import ControllerRefError, check_folders, resolve_class
from orchestrator.errors import ScenarioError, did_you_mean
from orchestrator.fmu_values import check_value, variable_hint
from orchestrator.plugins import Registry, registry
from orchestrator.result_folder import check_inside
from orchestrator.scenario_schema import (
    ComponentConfig,
    ControllerConfig,
    FmuConfig,
    FromSource,
    ScenarioFile,
    parse_connection,
    scenario_model,
)
from orchestrator.scenario_windows import LoadContext, check_unit_defined, check_windows
from orchestrator.schema_errors import data_loc, schema_problem
from orchestrator.yaml_lines import line_of, load_with_lines, read_text_file
from plants.fmu import FmuError, VariableInfo, calculated_parameter_values, describe
from plants.fmu_archive import FmuArchiveError, check_fmu_archive, fmu_inputs, required_inputs


@dataclass
class Connection:
    source: str
    source_port: str
    target: str
    target_port: str
    unit: str


@dataclass
class ResolvedFmu:
    name: str
    path: Path
    parameters: dict[str, float | int | bool | str]
    inputs: dict[str, float]
    variables: dict[str, VariableInfo]
    feedthrough: frozenset[str] = frozenset()  # outputs that depend directly on an input


@dataclass
class ResolvedController:
    name: str
    controller: Controller
    inputs: dict[str, float]
    period_ticks: int


@dataclass
class Scenario:
    """A validated scenario with files found, references resolved and the run length in steps."""

    file: Path
    spec: ScenarioFile
    text: str
    sources: dict[str, TimeSource]
    fmus: dict[str, ResolvedFmu]
    connections: list[Connection]
    n_steps: int
    output_dir: Path
    port_units: dict[str, str] = field(default_factory=dict)
    controllers: dict[str, ResolvedController] = field(default_factory=dict)
    periods: dict[str, int] = field(default_factory=dict)  # FMU and controller periods in base steps
    order: list[str] = field(default_factory=list)  # evaluation order of FMUs and controllers
    output_origin: str = "--out"  # what chose output_dir (option or file:line: field), for messages
    kinds: dict[str, str] = field(default_factory=dict)  # source name -> its component kind
    unit_seconds: dict[str, float | None] = field(default_factory=dict)  # seconds per duration unit (None: undefined)


class _Checker:
    """Raises ScenarioError with file, line and field for the scenario being checked."""

    def __init__(self, file: Path, lines: dict[tuple[str, ...], int]) -> None:
        self.file = file
        self.lines = lines

    def fail(self, path: tuple[object, ...], problem: str) -> ScenarioError:
        field_name = ".".join(str(p) for p in path) or "(top level)"
        return ScenarioError(str(self.file), field_name, problem, line_of(self.lines, path))


def _parse_override(text: str, file: str) -> tuple[list[str], Any]:
    if "=" not in text:
        raise ScenarioError(file, f"--set {text}", "must read key.path=value")
    key, _, raw = text.partition("=")
    keys = key.strip().split(".")
    if not all(keys):
        raise ScenarioError(file, f"--set {text}", "the key path must be names separated by dots")
    try:
        value = yaml.safe_load(raw)
    except (yaml.YAMLError, ValueError, KeyError, AttributeError, RecursionError) as exc:
        raise ScenarioError(
            file, f"--set {key}", f"value '{raw}' is not valid YAML ({exc.__class__.__name__})"
        ) from None
    return keys, value


_COMPONENT_KEYS = {"kind", "fmu", "parameters", "inputs", "trial", "start_phase", "period_s", "class", "outputs"}


def _fmu_input_names(comp: dict[str, Any], file: str) -> list[str]:
    """Inputs of a component's FMU from its modelDescription, so that `--set comp.x=v` finds an input the
    scenario does not list; empty when the FMU cannot be read (loading the scenario then says why)."""
    ref = comp.get("fmu")
    if comp.get("kind") != "fmu" or not isinstance(ref, str):
        return []
    try:
        path = _fmu_file(ref, Path(file).parent)
        return list(fmu_inputs(path)) if path is not None else []
    except (OSError, ValueError, KeyError, EOFError, RuntimeError, zipfile.BadZipFile, zlib.error, SyntaxError):
        return []  # missing, not a zip, no or malformed modelDescription.xml (ParseError is a SyntaxError)


def apply_overrides(data: dict[str, Any], overrides: list[str], file: str = "--set") -> dict[str, Any]:
    """Apply `--set` overrides: `comp.param=v` (parameter or constant input), or any key path;
    `duration.seconds` and `duration.<unit>` of a registered duration unit each replace the other (a run has
    one length)."""
    data = copy.deepcopy(data)
    for text in overrides:
        keys, value = _parse_override(text, file)
        components = data.get("components") if isinstance(data.get("components"), dict) else {}
        if keys[0] in components and len(keys) >= 2 and keys[1] in _COMPONENT_KEYS:
            keys = ["components", *keys]  # comp.outputs.x.value=1: a path inside the component
        elif keys[0] in components and len(keys) >= 2 and isinstance(components[keys[0]], dict):
            comp = components[keys[0]]
            if not isinstance(comp.get("inputs") or {}, dict):
                raise ScenarioError(file, f"components.{keys[0]}.inputs", "must be a mapping of input values")
            name = ".".join(keys[1:])
            params = comp.get("parameters")
            listed = name in (comp.get("inputs") or {}) or (isinstance(params, dict) and name in params)
            # An input the file leaves at its default is found in the FMU: `--set sensors.imu.fault_bias=0.1`.
            is_input = name in (comp.get("inputs") or {}) or (not listed and name in _fmu_input_names(comp, file))
            keys = ["components", keys[0], "inputs" if is_input else "parameters", name]
        node = data
        for depth, key in enumerate(keys[:-1]):
            if key not in node:
                node[key] = {}
            if not isinstance(node[key], dict):
                where = ".".join(keys[: depth + 1])
                raise ScenarioError(file, f"--set {'.'.join(keys)}", f"{where} is not a mapping, so it has no keys")
            node = node[key]
        node[keys[-1]] = value
        lengths = ("seconds", *registry().duration_units)
        if len(keys) == 2 and keys[0] == "duration" and keys[1] in lengths:
            for other in lengths:  # one run length replaces the other
                if other != keys[1]:
                    node.pop(other, None)
    return data


def _fmu_file(ref: str, scenario_dir: Path) -> Path | None:
    if ref.endswith(".fmu"):
        path = Path(ref)
        return path if path.is_absolute() else (scenario_dir / path)
    if ref in paths.fmu_names():
        return paths.fmu_path(ref)
    return None


def _resolve_file(scenario_dir: Path, text: str) -> Path:
    try:
        path = Path(text).expanduser()
    except RuntimeError:  # ~user that does not exist
        path = Path(text)
    return path if path.is_absolute() else scenario_dir / path


def derived_seed(scenario_seed: int, component: str) -> int:
    """Deterministic per-component seed in [0, 2^31 - 1] from the scenario seed and the component name."""
    digest = hashlib.sha256(f"{scenario_seed}:{component}".encode()).digest()
    return int.from_bytes(digest[:4], "little") & 0x7FFFFFFF


def _start_value(info: VariableInfo) -> float | int | bool | str | None:
    """An input's start value from the modelDescription (text there) as a scenario would write it: a number,
    true/false, or an enumeration's item name; None when it has none."""
    start = info.start
    if not isinstance(start, str):
        return start
    if info.type == "Real":
        return float(start)
    if info.type == "Boolean":
        return start.strip() in ("true", "1")
    number = int(start)
    return next((item for item, value in info.enum_items if value == number), number)


def _resolve_fmu(
    name: str,
    cfg: FmuConfig,
    chk: _Checker,
    base: Path,
    sources: dict[str, TimeSource],
    scenario_seed: int = 0,
    values: _LoadValues | None = None,
) -> ResolvedFmu:
    """An FMU component with its file checked and its parameters and constant inputs resolved; a parameter
    written {from: ...} takes a source's value or an already resolved FMU component's parameter or
    calculated parameter (_LoadValues.value)."""
    path = _fmu_file(cfg.fmu, base)
    if path is None:
        raise chk.fail(
            ("components", name, "fmu"),
            f"unknown FMU '{cfg.fmu}'{did_you_mean(cfg.fmu, paths.fmu_names())}; allowed: "
            f"{', '.join(paths.fmu_names())} or a path to a .fmu file",
        )
    if not path.is_file():
        hint = " (run `kneecosim build`)" if path.parent == paths.FMU_DIST else ""
        raise chk.fail(("components", name, "fmu"), f"file '{path}' does not exist{hint}")

    try:
        md = check_fmu_archive(path).model_description  # zip, member paths, XML, co-simulation, binary
    except FmuArchiveError as exc:
        raise chk.fail(("components", name, "fmu"), str(exc)) from None
    variables = describe(md)
    feedthrough = frozenset(u.variable.name for u in md.outputs if u.dependencies is None or u.dependencies)
    params = {n: v for n, v in variables.items() if v.causality == "parameter"}
    inputs = {n: v for n, v in variables.items() if v.causality == "input"}
    resolved_params: dict[str, float | int | bool | str] = {}
    for pname, value in cfg.parameters.items():
        where = ("components", name, "parameters", pname)
        if pname not in params:
            hint = variable_hint(pname, variables, "parameter")
            raise chk.fail(where, f"unknown parameter of {path.name}{hint}; allowed: {', '.join(params)}")
        if isinstance(value, FromSource):
            value = (values or _LoadValues({}, sources)).value(chk, where, value)
            if params[pname].type == "Integer" and float(value).is_integer():
                value = int(value)
        resolved_params[pname] = check_value(chk, where, params[pname], value)
    seed_var = params.get("seed")
    if seed_var is not None and seed_var.type == "Integer" and "seed" not in resolved_params:
        # Every random source takes its seed from the scenario: an FMU's `seed` parameter, unless set
        # explicitly, is derived from the scenario seed and the component name (distinct streams).
        resolved_params["seed"] = derived_seed(scenario_seed, name)
    resolved_inputs: dict[str, float] = {}
    for iname, ivalue in cfg.inputs.items():
        where = ("components", name, "inputs", iname)
        if iname not in inputs:
            hint = variable_hint(iname, variables, "input")
            raise chk.fail(where, f"unknown input of {path.name}{hint}; allowed: {', '.join(inputs)}")
        checked = check_value(chk, where, inputs[iname], ivalue)
        if inputs[iname].type == "Real":
            resolved_inputs[iname] = float(checked)
        else:  # Boolean/Integer inputs are not routed: their constant is set like a start value
            resolved_params[iname] = checked
    return ResolvedFmu(name, path, resolved_params, resolved_inputs, variables, feedthrough)


def _period_ticks(chk: _Checker, name: str, period_s: float | None, step_s: float) -> int:
    if period_s is None:
        return 1
    ticks = round(period_s / step_s)
    if ticks < 1 or abs(ticks * step_s - period_s) > 1e-9 * period_s:
        raise chk.fail(
            ("components", name, "period_s"), f"{period_s} s is not an integer multiple of step_s = {step_s} s"
        )
    return ticks


def _fmu_order(spec: ScenarioFile, chk: _Checker) -> list[str]:
    """FMU components ordered so that each comes after the FMU components its {from: ...} parameters name."""
    deps: dict[str, list[str]] = {}
    for name, cfg in spec.components.items():
        if isinstance(cfg, FmuConfig):
            deps[name] = []
            for value in cfg.parameters.values():
                if isinstance(value, FromSource):
                    src = value.from_.split(".")[0]
                    if isinstance(spec.components.get(src), FmuConfig) and src != name:
                        deps[name].append(src)
    try:
        return list(TopologicalSorter(deps).static_order())
    except CycleError as exc:
        cycle = " -> ".join(exc.args[1])
        problem = f"FMU parameters written {{from: ...}} refer to each other in a cycle: {cycle}"
        raise chk.fail(("components",), problem) from None


class _LoadValues:
    """What a {from: <component>.<name>} may name at load time: the resolved FMU components and the
    sources; calculated parameters are evaluated once per FMU component."""

    def __init__(self, fmus: dict[str, ResolvedFmu], sources: dict[str, TimeSource]) -> None:
        self.fmus = fmus
        self.sources = sources
        self._calculated: dict[str, dict[str, float]] = {}

    def value(self, chk: _Checker, where: tuple[object, ...], ref: FromSource) -> float:
        """An FMU component's parameter (its scenario value, else its start value), its calculated parameter
        (the FMU initialized with the scenario's parameters and constant inputs), or a value a source offers
        (TimeSource.values); a one-line error naming what may be named otherwise."""
        comp, name = ref.from_.split(".", 1)
        fmu = self.fmus.get(comp)
        if fmu is not None:
            kinds = ("parameter", "calculatedParameter")
            numbers = [n for n, v in fmu.variables.items() if v.causality in kinds and v.type in ("Real", "Integer")]
            info = fmu.variables.get(name)
            if info is None or info.causality not in kinds or info.type not in ("Real", "Integer"):
                what = "no such variable" if info is None else f"{name} is a {info.type} {info.causality}"
                raise chk.fail(
                    where,
                    f"'{ref.from_}' names no number of {fmu.path.name} ({what}){did_you_mean(name, numbers)}; "
                    f"allowed: its Real or Integer parameters and calculated parameters: {', '.join(numbers)}",
                )
            if info.causality == "parameter":
                return float(fmu.parameters.get(name, str(info.start)))
            if comp not in self._calculated:
                try:
                    self._calculated[comp] = calculated_parameter_values(fmu.path, {**fmu.parameters, **fmu.inputs})
                except (FmuError, FmuArchiveError) as exc:
                    raise chk.fail(where, f"'{ref.from_}' cannot be evaluated: {exc}") from None
            return self._calculated[comp][name]
        source = self.sources.get(comp)
        offered = source.values() if source is not None else {}
        if name in offered:
            value = offered[name]
            if value is None:
                raise chk.fail(where, f"'{comp}' has no {name} for its data; give the value explicitly")
            return float(value)
        names = list(offered) if source is not None else [*self.fmus, *self.sources]
        hint = did_you_mean(name if source is not None else comp, names)
        values = [f"{n}.{v}" for n, s in self.sources.items() for v in s.values()]
        raise chk.fail(
            where,
            f"'{ref.from_}' names no value{hint}; allowed: <fmu component>.<parameter or calculated parameter>"
            + "".join(f", {v}" for v in values),
        )


def _resolve_controller(
    name: str,
    cfg: ControllerConfig,
    chk: _Checker,
    step_s: float,
    base: Path,
    controller_dirs: tuple[Path, ...],
    values: _LoadValues,
) -> ResolvedController:
    """Instantiate a controller from the project's packages, the scenario's folder or a --controllers folder
    (nothing else is imported); a class or parameter it cannot use is a one-line error. A parameter or
    constant input written {from: <component>.<name>} takes that component's value (_LoadValues.value)."""
    try:
        cls = resolve_class(cfg.class_, base, controller_dirs)
    except ControllerRefError as exc:
        raise chk.fail(("components", name, "class"), str(exc)) from None
    params = {
        k: values.value(chk, ("components", name, "parameters", k), v) if isinstance(v, FromSource) else v
        for k, v in cfg.parameters.items()
    }
    constants = {
        k: values.value(chk, ("components", name, "inputs", k), v) if isinstance(v, FromSource) else v
        for k, v in cfg.inputs.items()
    }
    try:
        controller = cls(name, **params)
    except (ValueError, TypeError) as exc:  # a value the class rejects, or one of a type it cannot use
        problem = str(exc) if isinstance(exc, ValueError) else f"{cls.__name__} rejects them (TypeError: {exc})"
        raise chk.fail(("components", name, "parameters"), problem or type(exc).__name__) from None
    inputs = [p.name for p in controller.inputs]
    for iname in cfg.inputs:
        if iname not in inputs:
            problem = f"unknown input{did_you_mean(iname, inputs)}; allowed: {', '.join(inputs)}"
            raise chk.fail(("components", name, "inputs", iname), problem)
    return ResolvedController(name, controller, constants, 1)


def _metric_values(chk: _Checker, spec: ScenarioFile, values: _LoadValues) -> ScenarioFile:
    """The spec with every metric field written {from: ...} replaced by the number it names (which the metric
    uses and scenario.resolved.yaml shows)."""
    metrics = list(spec.metrics)
    for k, metric in enumerate(metrics):
        update = {
            key: values.value(chk, ("metrics", k, key), value)
            for key in type(metric).model_fields
            if isinstance(value := getattr(metric, key), FromSource)
        }
        if update:
            metrics[k] = metric.model_copy(update=update)
    return spec.model_copy(update={"metrics": metrics}) if metrics != list(spec.metrics) else spec


def _evaluation_order(
    chk: _Checker,
    spec: ScenarioFile,
    fmus: dict[str, ResolvedFmu],
    controllers: dict[str, ResolvedController],
    connections: list[Connection],
) -> list[str]:
    """Dependency order of FMUs and controllers over direct-feedthrough connections (a state output
    imposes no order); an algebraic loop is an error unless one of its connections is listed in
    break_loops_at, where the consumer then reads the value of the previous evaluation."""
    broken = {parse_connection(c) for c in spec.break_loops_at}
    known = {(c.source, c.source_port, c.target, c.target_port) for c in connections}
    for k, edge in enumerate(spec.break_loops_at):
        if parse_connection(edge) not in known:
            hint = did_you_mean(edge, spec.connections)
            raise chk.fail(("break_loops_at", k), f"'{edge}' is not one of the scenario's connections{hint}")
    graph: dict[str, set[str]] = {name: set() for name in spec.components if name in fmus or name in controllers}
    links: list[Connection] = []  # the connections that impose an order
    for c in connections:
        if c.source not in graph or c.source == c.target:
            continue
        feedthrough = c.source in controllers or c.source_port in fmus[c.source].feedthrough
        if feedthrough and (c.source, c.source_port, c.target, c.target_port) not in broken:
            graph[c.target].add(c.source)
            links.append(c)
    try:
        return list(TopologicalSorter(graph).static_order())
    except CycleError as exc:
        cycle = exc.args[1]
        hops = []
        for a, b in itertools.pairwise(cycle):
            ports = [
                f"{c.source}.{c.source_port} -> {c.target}.{c.target_port}"
                for c in links
                if c.source == a and c.target == b
            ]
            hops.append(ports[0] if ports else f"{a} -> {b}")
        raise chk.fail(
            ("connections",),
            f"algebraic loop through {', '.join(hops)}: every link passes its input to its output in the same "
            "instant; list one of these connections under break_loops_at to evaluate it one step late",
        ) from None


Sources = dict[str, TimeSource]


def _read_spec(file: Path, overrides: list[str] | None, plugins: Registry) -> tuple[str, _Checker, ScenarioFile]:
    """The file's text, a checker that names its lines, and the spec after overrides and schema validation."""
    text = read_text_file(file, "scenario")
    try:
        raw, lines = load_with_lines(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ScenarioError(str(file), "(yaml)", f"not valid YAML: {problem}", line) from None
    except RecursionError:
        raise ScenarioError(str(file), "(yaml)", "not valid YAML: nested too deeply or a recursive alias") from None
    except (ValueError, KeyError, AttributeError, TypeError, OverflowError) as exc:
        raise ScenarioError(str(file), "(yaml)", f"not valid YAML: a value cannot be read ({exc})") from None
    if not isinstance(raw, dict):
        raise ScenarioError(str(file), "(top level)", "must be a mapping of scenario keys")
    chk = _Checker(file, lines)
    data = apply_overrides(raw, overrides or [], str(file))
    model = scenario_model(plugins)
    try:
        spec = model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = data_loc(data, err["loc"], model)
        raise chk.fail(loc, schema_problem(err, loc, model)) from None
    return text, chk, spec


@dataclass(frozen=True)
class _SourceContext:
    """What a source kind's build function gets (kneecosim.extension.SourceContext)."""

    folder: Path
    seed: int
    chk: _Checker
    name: str

    def fail(self, path: tuple[object, ...], problem: str) -> ScenarioError:
        return self.chk.fail(("components", self.name, *path), problem)

    def path(self, text: str) -> Path:
        return _resolve_file(self.folder, text)


def _build_sources(spec: ScenarioFile, chk: _Checker, base: Path, plugins: Registry) -> Sources:
    """The source components, each built by its registered kind, in the scenario's order (each seeded from
    the scenario seed and its name)."""
    sources: Sources = {}
    for name, cfg in spec.components.items():
        if isinstance(cfg, SourceConfig):
            kind = plugins.source_kinds[cfg.kind]  # type: ignore[attr-defined]  # the schema admitted only these
            sources[name] = kind.build(name, cfg, _SourceContext(base, derived_seed(spec.seed, name), chk, name))
    return sources


def _resolve_fmus(
    spec: ScenarioFile, chk: _Checker, base: Path, sources: Sources
) -> tuple[dict[str, ResolvedFmu], _LoadValues]:
    """The FMUs, resolved in the order of their {from:} references to each other but kept in the scenario's
    order, and the {from:} lookup over them (which the controllers and metric limits use next)."""
    fmus: dict[str, ResolvedFmu] = {}
    load_values = _LoadValues(fmus, sources)
    resolved: dict[str, ResolvedFmu] = {}
    for name in _fmu_order(spec, chk):
        cfg = spec.components[name]
        assert isinstance(cfg, FmuConfig)
        fmus[name] = resolved[name] = _resolve_fmu(name, cfg, chk, base, sources, spec.seed, load_values)
    fmus.clear()  # the same dict: load_values reads it
    fmus.update({n: resolved[n] for n, c in spec.components.items() if isinstance(c, FmuConfig)})
    return fmus, load_values


def _resolve_controllers(
    spec: ScenarioFile, chk: _Checker, base: Path, dirs: tuple[Path, ...], load_values: _LoadValues
) -> tuple[dict[str, ResolvedController], dict[str, int]]:
    """The controllers, and every FMU's and controller's period in ticks, checked component by component."""
    controllers: dict[str, ResolvedController] = {}
    periods: dict[str, int] = {}
    for name, cfg in spec.components.items():
        if isinstance(cfg, ControllerConfig):
            controllers[name] = _resolve_controller(name, cfg, chk, spec.step_s, base, dirs, load_values)
        if isinstance(cfg, FmuConfig | ControllerConfig):
            periods[name] = _period_ticks(chk, name, cfg.period_s, spec.step_s)
            if isinstance(cfg, ControllerConfig):
                controllers[name].period_ticks = periods[name]
    return controllers, periods


def _port_units(
    sources: Sources, fmus: dict[str, ResolvedFmu], controllers: dict[str, ResolvedController]
) -> dict[str, str]:
    """The unit of every output port a connection, metric, plot or recording may name (component.port)."""
    port_units: dict[str, str] = {}
    for sname, source in sources.items():
        for port in source.outputs:
            port_units[f"{sname}.{port.name}"] = port.unit
    for fname, fmu in fmus.items():
        for vname, info in fmu.variables.items():
            if info.causality == "output" and info.type == "Real":
                port_units[f"{fname}.{vname}"] = info.unit or "1"
    for cname, ctrl in controllers.items():
        for port in ctrl.controller.outputs:
            port_units[f"{cname}.{port.name}"] = port.unit
    return port_units


def _input_ports(
    fmus: dict[str, ResolvedFmu], controllers: dict[str, ResolvedController]
) -> tuple[dict[str, dict[str, str]], dict[str, dict[str, object]]]:
    """Each component's input units, and the inputs given a constant (for an FMU, also as a parameter)."""
    input_units: dict[str, dict[str, str]] = {
        fname: {n: v.unit or "1" for n, v in fmu.variables.items() if v.causality == "input"}
        for fname, fmu in fmus.items()
    }
    input_units |= {cname: {p.name: p.unit for p in c.controller.inputs} for cname, c in controllers.items()}
    constants: dict[str, dict[str, object]] = {
        n: {**f.inputs, **{k: v for k, v in f.parameters.items() if k in input_units[n]}} for n, f in fmus.items()
    }
    constants |= {n: c.inputs for n, c in controllers.items()}
    return input_units, constants


def _check_connections(
    spec: ScenarioFile,
    chk: _Checker,
    fmus: dict[str, ResolvedFmu],
    port_units: dict[str, str],
    input_units: dict[str, dict[str, str]],
    constants: dict[str, dict[str, object]],
) -> tuple[list[Connection], dict[tuple[str, str], int]]:
    """The connections, each checked (ports, Real type, units, one driver, no constant as well), and which
    connection drives each (component, input)."""
    connections: list[Connection] = []
    driven: dict[tuple[str, str], int] = {}
    for k, text_c in enumerate(spec.connections):
        where = ("connections", k)
        src, sport, dst, dport = parse_connection(text_c)
        if src not in spec.components:
            hint = did_you_mean(src, spec.components)
            raise chk.fail(where, f"unknown component '{src}'{hint}; allowed: {', '.join(spec.components)}")
        if f"{src}.{sport}" not in port_units:
            allowed = sorted(p.split(".", 1)[1] for p in port_units if p.startswith(src + "."))
            hint = did_you_mean(sport, allowed)
            raise chk.fail(where, f"'{src}' has no output '{sport}'{hint}; allowed: {', '.join(allowed)}")
        if dst not in input_units:
            hint = "" if dst in spec.components else did_you_mean(dst, input_units)
            raise chk.fail(where, f"'{dst}' is not a component with inputs{hint}; allowed: {', '.join(input_units)}")
        if dport not in input_units[dst]:
            hint = did_you_mean(dport, input_units[dst])
            raise chk.fail(where, f"'{dst}' has no input '{dport}'{hint}; allowed: {', '.join(input_units[dst])}")
        if dst in fmus and fmus[dst].variables[dport].type != "Real":
            raise chk.fail(
                where,
                f"{dst}.{dport} is {fmus[dst].variables[dport].type}: only Real inputs are "
                "routed; give it a constant in inputs",
            )
        unit_src, unit_dst = port_units[f"{src}.{sport}"], input_units[dst][dport]
        if unit_src != unit_dst and "*" not in (unit_src, unit_dst):
            raise chk.fail(where, f"unit mismatch: {src}.{sport} is in {unit_src}, {dst}.{dport} in {unit_dst}")
        if (dst, dport) in driven:
            raise chk.fail(where, f"{dst}.{dport} is already driven by connection {driven[(dst, dport)]}")
        if dport in constants[dst]:
            raise chk.fail(where, f"{dst}.{dport} is connected and also given a constant in inputs")
        driven[(dst, dport)] = k
        connections.append(Connection(src, sport, dst, dport, unit_src))
    return connections, driven


def _fill_defaults(
    spec: ScenarioFile,
    chk: _Checker,
    fmus: dict[str, ResolvedFmu],
    input_units: dict[str, dict[str, str]],
    constants: dict[str, dict[str, object]],
    driven: dict[tuple[str, str], int],
) -> ScenarioFile:
    """Check every input is connected or set; an FMU input left out keeps its start value unless the FMU
    marks it required. The defaults go into the FMU and the spec (so scenario.resolved.yaml re-runs the same)."""
    defaulted: dict[str, ComponentConfig] = {}
    for name, units in input_units.items():
        missing = [n for n in units if (name, n) not in driven and n not in constants[name]]
        if not missing:
            continue
        fmu = fmus.get(name)
        if fmu is None:
            raise chk.fail(
                ("components", name, "inputs"),
                f"inputs neither connected nor given a value: {', '.join(missing)}",
            )
        required = required_inputs(fmu.path)
        no_default = [n for n in missing if n in required or fmu.variables[n].start is None]
        if no_default:
            listed = ", ".join(f"{name}.{n}" for n in no_default)
            them = "it" if len(no_default) == 1 else "them"
            raise chk.fail(
                ("components", name, "inputs"),
                f"{listed}: no default ({fmu.path.name} marks {them} required); connect {them} or set {them} in inputs",
            )
        cfg = spec.components[name]
        assert isinstance(cfg, FmuConfig)
        values = {}
        for iname in missing:
            info = fmu.variables[iname]
            checked = check_value(chk, ("components", name, "inputs", iname), info, _start_value(info))
            if info.type == "Real":
                fmu.inputs[iname] = float(checked)
            else:  # as an explicit Boolean/Integer constant: set like a start value
                fmu.parameters[iname] = checked
            values[iname] = checked
        defaulted[name] = cfg.model_copy(update={"inputs": {**cfg.inputs, **values}})
    if not defaulted:
        return spec
    components = {n: defaulted.get(n, c) for n, c in spec.components.items()}
    return spec.model_copy(update={"components": components})


def _check_metrics(chk: _Checker, spec: ScenarioFile, port_units: dict[str, str], load: LoadContext) -> None:
    """Every metric names known signals, and windows in units this scenario defines."""
    for k, metric in enumerate(spec.metrics):
        for key, signal in metric.signals().items():
            if signal not in port_units:
                hint = did_you_mean(signal, port_units)
                raise chk.fail(("metrics", k, key), f"unknown signal '{signal}'{hint}; signals are component.port")
        check_unit_defined(load, ("metrics", k), metric)


def _check_recording(chk: _Checker, spec: ScenarioFile, port_units: dict[str, str]) -> None:
    """Every recording.select item is a component or a component.port output."""
    for k, item in enumerate(spec.recording.select):
        if item not in spec.components and item not in port_units:
            hint = did_you_mean(item, [*spec.components, *port_units])
            problem = f"'{item}' is neither a component nor a component.port output{hint}"
            raise chk.fail(("recording", "select", k), problem)


def _check_plots(chk: _Checker, spec: ScenarioFile, port_units: dict[str, str], load: LoadContext) -> None:
    """Every plot names known signals, windows in units this scenario defines, and decorations it can draw."""
    decorations = registry().plot_decorations
    for k, plot in enumerate(spec.plots):
        for key, entry in decorations.items():
            value = getattr(plot, key, None)
            if value is not None:
                entry.decoration.check(value, load, ("plots", k, key))
        check_unit_defined(load, ("plots", k), plot)
        for j, signal in enumerate(plot.signals):
            if signal not in port_units:
                hint = did_you_mean(signal, port_units)
                raise chk.fail(("plots", k, "signals", j), f"unknown signal '{signal}'{hint}")
        for i, panel in enumerate(plot.panels):
            for j, signal in enumerate(panel):
                if signal not in port_units:
                    hint = did_you_mean(signal, port_units)
                    raise chk.fail(("plots", k, "panels", i, j), f"unknown signal '{signal}'{hint}")


def _check_references(chk: _Checker, spec: ScenarioFile, port_units: dict[str, str], load: LoadContext) -> None:
    """The signals, sources and units that metrics, recording.select and plots name exist, in that order."""
    _check_metrics(chk, spec, port_units, load)
    _check_recording(chk, spec, port_units)
    _check_plots(chk, spec, port_units, load)


def _unit_seconds(sources: Sources, plugins: Registry) -> dict[str, float | None]:
    """Seconds per registered duration unit in this scenario (None where no source defines it)."""
    return {name: entry.unit.seconds(sources) for name, entry in plugins.duration_units.items()}


def _run_length(chk: _Checker, spec: ScenarioFile, unit_s: dict[str, float | None], plugins: Registry) -> int:
    """The run's number of base steps, from duration.seconds or the duration in a registered unit."""
    unit, amount = spec.duration.unit, spec.duration.amount
    if unit == "seconds":
        seconds = amount
        n_steps = round(seconds / spec.step_s)
    else:
        per = unit_s.get(unit)
        if per is None:
            raise chk.fail(("duration", unit), f"needs {plugins.duration_units[unit].unit.needs}; use seconds instead")
        seconds = amount * per
        n_steps = math.ceil(seconds / spec.step_s - 1e-9)  # a run of N units covers them completely
    if n_steps < 1:
        raise chk.fail(("duration",), f"{seconds} s is shorter than one step of {spec.step_s} s")
    return n_steps


def load_scenario(
    file: Path | str,
    overrides: list[str] | None = None,
    output_dir: Path | None = None,
    *,
    controller_dirs: list[Path] | None = None,
) -> Scenario:
    """Read, override, validate and resolve a scenario; raises ScenarioError on any problem. Controller
    classes come from the project's packages, the scenario's folder and controller_dirs only."""
    file = Path(file)
    dirs = check_folders(controller_dirs)
    plugins = registry()
    text, chk, spec = _read_spec(file, overrides, plugins)
    base = file.parent
    sources = _build_sources(spec, chk, base, plugins)
    # FMUs first: a controller may take {from:} values of them (and an FMU of another FMU).
    fmus, load_values = _resolve_fmus(spec, chk, base, sources)
    controllers, periods = _resolve_controllers(spec, chk, base, dirs, load_values)
    port_units = _port_units(sources, fmus, controllers)
    input_units, constants = _input_ports(fmus, controllers)
    connections, driven = _check_connections(spec, chk, fmus, port_units, input_units, constants)
    spec = _fill_defaults(spec, chk, fmus, input_units, constants, driven)
    order = _evaluation_order(chk, spec, fmus, controllers, connections)
    spec = _metric_values(chk, spec, load_values)
    unit_s = _unit_seconds(sources, plugins)
    n_steps = _run_length(chk, spec, unit_s, plugins)
    kinds = {name: spec.components[name].kind for name in sources}
    units = {name: entry.unit for name, entry in plugins.duration_units.items()}
    load = LoadContext(chk, spec.step_s, n_steps, spec.duration, sources, kinds, units, unit_s)
    _check_references(chk, spec, port_units, load)
    check_windows(load, spec)
    out, origin = _output_dir(spec, file, chk, output_dir)
    return Scenario(
        file, spec, text, sources, fmus, connections, n_steps, out, port_units, controllers, periods, order, origin,
        kinds, unit_s,
    )


def _output_dir(spec: ScenarioFile, file: Path, chk: _Checker, given: Path | None) -> tuple[Path, str]:
    """Where the results go and who said so (named in any refusal): `--out`, else the scenario's
    output_dir, which must stay inside results/ or the scenario's folder, else results/<name>."""
    if given is not None:
        return Path(given), "--out"
    if not spec.output_dir:
        return paths.RESULTS / spec.name, f"{file}: name (results/<name>)"
    out = _resolve_file(file.parent, spec.output_dir)
    allowed = (paths.RESULTS, file.parent)
    if not check_inside(out, allowed):
        raise chk.fail(
            ("output_dir",),
            f"'{spec.output_dir}' leads to '{os.path.normpath(out)}', outside the project's results/ and the "
            "scenario's folder; a scenario writes only there (pass --out to write elsewhere)",
        )
    line = line_of(chk.lines, ("output_dir",))
    return out, f"{file}:{line}: output_dir" if line is not None else f"{file}: output_dir"
