"""Load a scenario YAML, apply CLI overrides, validate it against the schema and the FMUs it names.

Everything a run needs is checked here, before any result file exists: YAML syntax, unknown keys,
ranges, trial files, FMU variables (names, causality, ranges, enumeration items), connections
(ports, units, one driver per input) and that every FMU input is connected or given a value.
"""

from __future__ import annotations

import copy
import hashlib
import importlib
import itertools
import math
from dataclasses import dataclass, field
from graphlib import CycleError, TopologicalSorter
from pathlib import Path
from typing import Any, get_args

import yaml
from fmpy import read_model_description
from pydantic import ValidationError

from kneecosim.component import Controller
from kneecosim.gait import GaitDataError, GaitReference, load_wbds_trial, lookup_trial, trial_paths
from orchestrator import paths, scenario_schema
from orchestrator.errors import ScenarioError
from orchestrator.scenario_schema import (
    ControllerConfig,
    FmuConfig,
    FromSource,
    GaitReferenceConfig,
    ScenarioFile,
    SignalSourceConfig,
    parse_connection,
)
from orchestrator.sources import GaitSource, SignalSource
from orchestrator.yaml_lines import line_of, load_with_lines
from plants.fmu import VariableInfo, check_range, describe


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
    sources: dict[str, GaitSource | SignalSource]
    fmus: dict[str, ResolvedFmu]
    connections: list[Connection]
    n_steps: int
    output_dir: Path
    port_units: dict[str, str] = field(default_factory=dict)
    controllers: dict[str, ResolvedController] = field(default_factory=dict)
    periods: dict[str, int] = field(default_factory=dict)  # FMU and controller periods in base steps
    order: list[str] = field(default_factory=list)  # evaluation order of FMUs and controllers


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


def _union_tags() -> set[str]:
    """Every discriminator value of the scenario format's tagged unions (component kinds, signal types,
    metric kinds), read from the schema so that a new member needs no edit here."""
    tags: set[str] = set()
    for union in (scenario_schema.ComponentConfig, scenario_schema.Signal, scenario_schema.Metric):
        members, spec = get_args(union)
        key = spec.discriminator
        for model in get_args(members):
            tags.update(str(v) for v in get_args(model.model_fields[key].annotation))
    return tags


_KINDS = _union_tags()


def apply_overrides(data: dict[str, Any], overrides: list[str], file: str = "--set") -> dict[str, Any]:
    """Apply `--set` overrides: `comp.param=v` (parameter or constant input), or any key path."""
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
            section = "inputs" if name in (comp.get("inputs") or {}) else "parameters"
            keys = ["components", keys[0], section, name]
        node = data
        for depth, key in enumerate(keys[:-1]):
            if key not in node:
                node[key] = {}
            if not isinstance(node[key], dict):
                where = ".".join(keys[: depth + 1])
                raise ScenarioError(file, f"--set {'.'.join(keys)}", f"{where} is not a mapping, so it has no keys")
            node = node[key]
        node[keys[-1]] = value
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


def _build_source(name: str, cfg: GaitReferenceConfig, chk: _Checker, base: Path) -> GaitSource:
    spec = cfg.trial
    where: tuple[object, ...] = ("components", name, "trial")
    try:
        if spec.subject is not None and spec.trial is not None:
            info = lookup_trial(spec.subject, spec.trial)
            ang, knt = trial_paths(spec.subject, spec.trial)
            mass = spec.mass_kg if spec.mass_kg is not None else info.mass_kg
            stride = spec.stride_s if spec.stride_s is not None else info.stride_s
            height = spec.height_m if spec.height_m is not None else info.height_m
            speed = spec.speed_m_s if spec.speed_m_s is not None else info.speed_m_s
            label = f"{spec.subject}{spec.trial}"
        else:
            assert spec.ang is not None and spec.knt is not None and spec.mass_kg is not None
            assert spec.stride_s is not None
            ang, knt = _resolve_file(base, spec.ang), _resolve_file(base, spec.knt)
            for key, p in (("ang", ang), ("knt", knt)):
                if not p.is_file():
                    raise chk.fail((*where, key), f"file '{p}' does not exist")
            mass, stride, height, speed = spec.mass_kg, spec.stride_s, spec.height_m, spec.speed_m_s
            label = ang.name.removesuffix("ang.txt")
        trial = load_wbds_trial(ang, knt, mass_kg=mass, stride_s=stride, side=spec.side, name=label)
    except GaitDataError as exc:
        raise chk.fail(where, str(exc)) from None
    return GaitSource(name, GaitReference(trial, start_phase=cfg.start_phase), height_m=height, speed_m_s=speed)


def _check_value(
    chk: _Checker, path: tuple[object, ...], info: VariableInfo, value: object
) -> float | int | bool | str:
    fmu_type = info.type
    if fmu_type == "Enumeration":
        items = dict(info.enum_items)
        if isinstance(value, str) and value in items:
            return value
        if isinstance(value, int) and not isinstance(value, bool) and value in items.values():
            return value
        raise chk.fail(path, f"'{value}' is not an item of {info.name}; allowed: {', '.join(items)}")
    if fmu_type == "Boolean":
        if not isinstance(value, bool):
            raise chk.fail(path, f"'{value}' is not a boolean; allowed: true, false")
        return value
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise chk.fail(path, f"'{value}' is not a number ({info.unit or 'dimensionless'})")
    try:
        number = float(value)
    except OverflowError:
        raise chk.fail(path, f"{str(value)[:20]}... is too large for a number") from None
    problem = check_range(info, number)
    if problem is not None:
        raise chk.fail(path, f"{value} {problem}")
    if fmu_type == "Integer":
        if float(value) != int(value):
            raise chk.fail(path, f"{value} is not an integer")
        return int(value)
    return float(value)


def derived_seed(scenario_seed: int, component: str) -> int:
    """Deterministic per-component seed in [0, 2^31 - 1] from the scenario seed and the component name."""
    digest = hashlib.sha256(f"{scenario_seed}:{component}".encode()).digest()
    return int.from_bytes(digest[:4], "little") & 0x7FFFFFFF


def _resolve_fmu(
    name: str,
    cfg: FmuConfig,
    chk: _Checker,
    base: Path,
    sources: dict[str, GaitSource | SignalSource],
    scenario_seed: int = 0,
) -> ResolvedFmu:
    path = _fmu_file(cfg.fmu, base)
    if path is None:
        raise chk.fail(
            ("components", name, "fmu"),
            f"unknown FMU '{cfg.fmu}'; allowed: {', '.join(paths.fmu_names())} or a path to a .fmu file",
        )
    if not path.is_file():
        hint = " (run `kneecosim build`)" if path.parent == paths.FMU_DIST else ""
        raise chk.fail(("components", name, "fmu"), f"file '{path}' does not exist{hint}")
    try:
        md = read_model_description(str(path))
    except Exception as exc:
        raise chk.fail(
            ("components", name, "fmu"), f"'{path}' is not a readable FMU ({exc.__class__.__name__})"
        ) from None
    variables = describe(md)
    feedthrough = frozenset(u.variable.name for u in md.outputs if u.dependencies is None or u.dependencies)
    params = {n: v for n, v in variables.items() if v.causality == "parameter"}
    inputs = {n: v for n, v in variables.items() if v.causality == "input"}
    resolved_params: dict[str, float | int | bool | str] = {}
    for pname, value in cfg.parameters.items():
        where = ("components", name, "parameters", pname)
        if pname not in params:
            kind = f" (it is an {variables[pname].causality})" if pname in variables else ""
            raise chk.fail(where, f"unknown parameter of {path.name}{kind}; allowed: {', '.join(params)}")
        if isinstance(value, FromSource):
            src, attr = value.from_.split(".")
            if src not in sources or attr not in ("mass_kg", "height_m"):
                raise chk.fail(where, f"'{value.from_}' names no value; allowed: <gait source>.mass_kg, .height_m")
            value = getattr(sources[src], attr)
            if value is None:
                raise chk.fail(where, f"'{src}' has no {attr} for this trial; give the value explicitly")
        resolved_params[pname] = _check_value(chk, where, params[pname], value)
    seed_var = params.get("seed")
    if seed_var is not None and seed_var.type == "Integer" and "seed" not in resolved_params:
        # Every random source takes its seed from the scenario: an FMU's `seed` parameter, unless set
        # explicitly, is derived from the scenario seed and the component name (distinct streams).
        resolved_params["seed"] = derived_seed(scenario_seed, name)
    resolved_inputs: dict[str, float] = {}
    for iname, ivalue in cfg.inputs.items():
        where = ("components", name, "inputs", iname)
        if iname not in inputs:
            raise chk.fail(where, f"unknown input of {path.name}; allowed: {', '.join(inputs)}")
        checked = _check_value(chk, where, inputs[iname], ivalue)
        if inputs[iname].type == "Real":
            resolved_inputs[iname] = float(checked)
        else:  # Boolean/Integer inputs are not routed: their constant is set like a start value
            resolved_params[iname] = checked
    return ResolvedFmu(name, path, resolved_params, resolved_inputs, variables, feedthrough)


_TYPE_TAGS = {"bool", "int", "float", "str", "FromSource", "list", "dict"}


def _data_loc(data: Any, loc: tuple[Any, ...]) -> tuple[Any, ...]:
    """A pydantic error location as a path in the user's data: the tags pydantic inserts for unions
    (the discriminator value after a component or signal, the member type such as 'float') are
    dropped; real keys, indices and a missing key stay."""
    out: list[Any] = []
    node = data
    tagged: object = None
    for part in loc:
        is_tag = isinstance(node, dict) and part in _KINDS and part in (node.get("kind"), node.get("type"))
        if is_tag and tagged is not node:
            tagged = node  # the discriminator tag of a tagged union, once per level
            continue
        present = (isinstance(node, dict) and part in node) or (
            isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node)
        )
        if not present and (part in _TYPE_TAGS or str(part).startswith(("function-", "union["))):
            continue  # member of a plain union
        out.append(part)
        node = node[part] if present else None
    return tuple(out)


def _period_ticks(chk: _Checker, name: str, period_s: float | None, step_s: float) -> int:
    if period_s is None:
        return 1
    ticks = round(period_s / step_s)
    if ticks < 1 or abs(ticks * step_s - period_s) > 1e-9 * period_s:
        raise chk.fail(
            ("components", name, "period_s"), f"{period_s} s is not an integer multiple of step_s = {step_s} s"
        )
    return ticks


def _resolve_controller(name: str, cfg: ControllerConfig, chk: _Checker, step_s: float) -> ResolvedController:
    where = ("components", name, "class")
    module_name, _, class_name = cfg.class_.partition(":")
    try:
        cls = getattr(importlib.import_module(module_name), class_name)
    except (ImportError, AttributeError) as exc:
        raise chk.fail(where, f"cannot load '{cfg.class_}' ({exc.__class__.__name__}: {exc})") from None
    if not (isinstance(cls, type) and issubclass(cls, Controller)):
        raise chk.fail(where, f"'{cfg.class_}' is not a kneecosim.component.Controller")
    try:
        controller = cls(name, **cfg.parameters)
    except ValueError as exc:
        raise chk.fail(("components", name, "parameters"), str(exc)) from None
    inputs = {p.name for p in controller.inputs}
    for iname in cfg.inputs:
        if iname not in inputs:
            raise chk.fail(("components", name, "inputs", iname), f"unknown input; allowed: {', '.join(inputs)}")
    return ResolvedController(name, controller, dict(cfg.inputs), 1)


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
            raise chk.fail(("break_loops_at", k), f"'{edge}' is not one of the scenario's connections")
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


def load_scenario(file: Path | str, overrides: list[str] | None = None, output_dir: Path | None = None) -> Scenario:
    """Read, override, validate and resolve a scenario; raises ScenarioError on any problem."""
    file = Path(file)
    if not file.is_file():
        raise ScenarioError(str(file), "(file)", "scenario file does not exist")
    try:
        text = file.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(str(file), "(file)", f"not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise ScenarioError(str(file), "(file)", f"cannot be read ({exc.strerror})") from None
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
    try:
        spec = ScenarioFile.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = _data_loc(data, err["loc"])
        value = err.get("input")
        shown = "" if isinstance(value, dict | list) or value is None else f" (got {value!r})"
        problem = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            problem = "unknown key"
        raise chk.fail(loc, problem + shown) from None
    base = file.parent
    sources: dict[str, GaitSource | SignalSource] = {}
    fmus: dict[str, ResolvedFmu] = {}
    for name, cfg in spec.components.items():
        if isinstance(cfg, GaitReferenceConfig):
            sources[name] = _build_source(name, cfg, chk, base)
        elif isinstance(cfg, SignalSourceConfig):
            sources[name] = SignalSource(name, cfg, seed=derived_seed(spec.seed, name))
    controllers: dict[str, ResolvedController] = {}
    periods: dict[str, int] = {}
    for name, cfg in spec.components.items():
        if isinstance(cfg, FmuConfig):
            fmus[name] = _resolve_fmu(name, cfg, chk, base, sources, spec.seed)
        elif isinstance(cfg, ControllerConfig):
            controllers[name] = _resolve_controller(name, cfg, chk, spec.step_s)
        if isinstance(cfg, FmuConfig | ControllerConfig):
            periods[name] = _period_ticks(chk, name, cfg.period_s, spec.step_s)
            if isinstance(cfg, ControllerConfig):
                controllers[name].period_ticks = periods[name]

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
    input_units: dict[str, dict[str, str]] = {
        fname: {n: v.unit or "1" for n, v in fmu.variables.items() if v.causality == "input"}
        for fname, fmu in fmus.items()
    }
    input_units |= {cname: {p.name: p.unit for p in c.controller.inputs} for cname, c in controllers.items()}
    constants: dict[str, dict[str, object]] = {
        n: {**f.inputs, **{k: v for k, v in f.parameters.items() if k in input_units[n]}} for n, f in fmus.items()
    }
    constants |= {n: c.inputs for n, c in controllers.items()}

    connections: list[Connection] = []
    driven: dict[tuple[str, str], int] = {}
    for k, text_c in enumerate(spec.connections):
        where = ("connections", k)
        src, sport, dst, dport = parse_connection(text_c)
        if src not in spec.components:
            raise chk.fail(where, f"unknown component '{src}'; allowed: {', '.join(spec.components)}")
        if f"{src}.{sport}" not in port_units:
            allowed = sorted(p.split(".", 1)[1] for p in port_units if p.startswith(src + "."))
            raise chk.fail(where, f"'{src}' has no output '{sport}'; allowed: {', '.join(allowed)}")
        if dst not in input_units:
            raise chk.fail(where, f"'{dst}' is not a component with inputs; allowed: {', '.join(input_units)}")
        if dport not in input_units[dst]:
            raise chk.fail(where, f"'{dst}' has no input '{dport}'; allowed: {', '.join(input_units[dst])}")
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
    for name, units in input_units.items():
        missing = [n for n in units if (name, n) not in driven and n not in constants[name]]
        if missing:
            raise chk.fail(
                ("components", name, "inputs"),
                f"inputs neither connected nor given a value: {', '.join(missing)}",
            )
    order = _evaluation_order(chk, spec, fmus, controllers, connections)

    gait_names = [n for n, src in sources.items() if isinstance(src, GaitSource)]
    for k, metric in enumerate(spec.metrics):
        keys = ("signal", "reference") if hasattr(metric, "reference") else ("signal",)
        limit = getattr(metric, "limit", None)
        for key in (*keys, "limit") if isinstance(limit, str) else keys:
            signal = getattr(metric, key)
            if signal not in port_units:
                raise chk.fail(("metrics", k, key), f"unknown signal '{signal}'; signals are component.port")
        gait = getattr(metric, "gait", None)
        if gait is not None and gait not in gait_names:
            allowed = ", ".join(gait_names) or "none in this scenario"
            raise chk.fail(("metrics", k, "gait"), f"'{gait}' is not a gait_reference component (allowed: {allowed})")
        if metric.strides is not None and not gait_names:
            raise chk.fail(("metrics", k, "strides"), "a stride window needs a gait_reference component")
    for k, item in enumerate(spec.recording.select):
        if item not in spec.components and item not in port_units:
            raise chk.fail(("recording", "select", k), f"'{item}' is neither a component nor a component.port output")
    for k, plot in enumerate(spec.plots):
        if plot.shade_stance is not None and plot.shade_stance not in gait_names:
            allowed = ", ".join(gait_names) or "none in this scenario"
            problem = f"'{plot.shade_stance}' is not a gait_reference component (allowed: {allowed})"
            raise chk.fail(("plots", k, "shade_stance"), problem)
        if plot.strides is not None and not gait_names:
            raise chk.fail(("plots", k, "strides"), "a stride window needs a gait_reference component")
        for j, signal in enumerate(plot.signals):
            if signal not in port_units:
                raise chk.fail(("plots", k, "signals", j), f"unknown signal '{signal}'")
        for i, panel in enumerate(plot.panels):
            for j, signal in enumerate(panel):
                if signal not in port_units:
                    raise chk.fail(("plots", k, "panels", i, j), f"unknown signal '{signal}'")

    duration = spec.duration
    gaits = [s for s in sources.values() if isinstance(s, GaitSource)]
    if duration.strides is not None:
        if not gaits:
            raise chk.fail(("duration", "strides"), "needs a gait_reference component; use seconds instead")
        seconds = duration.strides * gaits[0].stride_s
    else:
        assert duration.seconds is not None
        seconds = duration.seconds
    # A run of N strides covers them completely (the last step may end just past the stride).
    n_steps = math.ceil(seconds / spec.step_s - 1e-9) if duration.strides is not None else round(seconds / spec.step_s)
    if n_steps < 1:
        raise chk.fail(("duration",), f"{seconds} s is shorter than one step of {spec.step_s} s")
    if output_dir is None:
        output_dir = Path(spec.output_dir) if spec.output_dir else paths.RESULTS / spec.name
        if not output_dir.is_absolute() and spec.output_dir:
            output_dir = base / output_dir
    return Scenario(
        file, spec, text, sources, fmus, connections, n_steps, Path(output_dir), port_units, controllers, periods, order
    )
