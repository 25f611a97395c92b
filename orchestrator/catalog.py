"""`kneecosim list` and `kneecosim describe`: what a scenario can use, and the ports and parameters of one part.

Everything is discovered, not hard-coded: FMUs from fmus/ and fmus/dist/, controllers by importing every
module of the `controllers` package, component kinds, signal types and metric kinds from the tagged unions
of the scenario schema. Builders return small dataclasses (checked by tests); `format_*` turn them into
text aligned for a 100-column terminal.
"""

from __future__ import annotations

import importlib
import inspect
import math
import pkgutil
import re
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, get_args

from pydantic import BaseModel

from kneecosim.component import Controller, Parameter, Port
from orchestrator import paths, scenario_schema
from orchestrator.controller_loader import ControllerRefError, resolve_class
from orchestrator.errors import KneecosimError, did_you_mean, one_line
from orchestrator.plugins import registry
from orchestrator.scenario_schema import scenario_model
from plants.fmu import VariableInfo
from plants.fmu import describe as describe_variables
from plants.fmu_archive import FmuArchiveError, check_fmu_archive, required_inputs

#: Columns the text is laid out for.
WIDTH = 100
#: How fmus/tools/fmugen.py appends a parameter's source to its description in modelDescription.xml.
_SOURCE_MARK = ". Source: "
_SENTENCE_END = re.compile(r"(?<=[.!?])\s+(?=[A-Z`'\"(])")


# ---------------------------------------------------------------- data


@dataclass(frozen=True)
class FmuEntry:
    """One model of the listing: built or not, with its port counts and summary when built."""

    name: str
    path: Path
    built: bool
    project: bool  # has fmus/<name>/variables.yaml
    summary: str = ""
    n_inputs: int = 0
    n_outputs: int = 0
    n_parameters: int = 0
    problem: str = ""  # why a built file could not be read


@dataclass(frozen=True)
class Entry:
    """A named thing a scenario can write (controller `module:Class`, kind or type tag) and its summary."""

    name: str
    summary: str


@dataclass
class Catalog:
    """Everything `kneecosim list` shows."""

    fmus: list[FmuEntry]
    controllers: list[Entry]
    component_kinds: list[Entry]
    signal_types: list[Entry]
    metric_kinds: list[Entry]
    duration_units: list[Entry] = field(default_factory=list)
    plot_keys: list[Entry] = field(default_factory=list)  # the plug-ins' plot decorations
    problems: list[str] = field(default_factory=list)  # modules that could not be imported


@dataclass(frozen=True)
class PortRow:
    """One input or output: name, unit ('1' = none; the type for non-Real FMU variables), range, text."""

    name: str
    unit: str
    causality: str
    description: str
    min: float | None = None
    max: float | None = None
    required: bool = False  # an FMU input with no sensible default: a scenario must connect or set it


@dataclass(frozen=True)
class ParameterRow:
    """One parameter: start (FMU) or default (controller) as text, unit, range, description, source."""

    name: str
    start: str
    unit: str
    min: float | None
    max: float | None
    description: str
    source: str


@dataclass
class Description:
    """Everything `kneecosim describe` shows about one FMU or controller."""

    kind: str  # "fmu" or "controller"
    name: str  # model name or `module:Class`
    location: str  # file it comes from
    usage: str  # how a scenario names it
    header: str  # FMI version and generation tool, or the base class
    text: str  # model description or class docstring
    inputs: list[PortRow]
    outputs: list[PortRow]
    parameters: list[ParameterRow]
    calculated: list[PortRow] = field(default_factory=list)  # FMU calculated parameters
    not_shown: int = 0  # FMU variables of other causalities (locals, independent)


# ---------------------------------------------------------------- discovery


def summary_of(doc: str | None) -> str:
    """First sentence of a docstring's first paragraph, on one line ('' if there is none)."""
    if not doc:
        return ""
    paragraph = inspect.cleandoc(doc).split("\n\n", 1)[0]
    text = " ".join(paragraph.split())
    return _SENTENCE_END.split(text, 1)[0]


def _own_doc(cls: type) -> str | None:
    """A class's own docstring, not one inherited from pydantic's BaseModel or another base."""
    doc = cls.__dict__.get("__doc__")
    return doc if isinstance(doc, str) else None


def _rel(path: Path) -> str:
    path = path.resolve()
    return str(path.relative_to(paths.ROOT)) if path.is_relative_to(paths.ROOT) else str(path)


def fmu_entries() -> list[FmuEntry]:
    """Project models (fmus/*/variables.yaml) and every .fmu in fmus/dist/, built or not."""
    project = set(paths.fmu_names())
    built = {p.stem for p in paths.FMU_DIST.glob("*.fmu") if p.is_file()}
    out: list[FmuEntry] = []
    for name in sorted(project | built, key=str.lower):
        path = paths.fmu_path(name)
        if name not in built:
            out.append(FmuEntry(name, path, built=False, project=True))
            continue
        try:
            md = check_fmu_archive(path).model_description
        except FmuArchiveError as exc:
            out.append(FmuEntry(name, path, True, name in project, problem=exc.problem))
            continue
        variables = describe_variables(md).values()
        count = {c: sum(v.causality == c for v in variables) for c in ("input", "output", "parameter")}
        out.append(
            FmuEntry(
                name,
                path,
                built=True,
                project=name in project,
                summary=summary_of(md.description),
                n_inputs=count["input"],
                n_outputs=count["output"],
                n_parameters=count["parameter"],
            )
        )
    return out


def controller_classes() -> tuple[dict[str, type[Controller]], list[str]]:
    """Every concrete Controller defined in the `controllers` package, keyed by the `module:Class` a scenario
    writes; and the modules that failed to import, with the reason."""
    import controllers

    found: dict[str, type[Controller]] = {}
    problems: list[str] = []

    def walk_error(name: str) -> None:
        problems.append(f"{name}: cannot import its subpackages")

    modules = [m.name for m in pkgutil.walk_packages(controllers.__path__, "controllers.", onerror=walk_error)]
    for module_name in sorted(modules):
        try:
            module = importlib.import_module(module_name)
        except Exception as exc:
            problems.append(f"{module_name}: cannot import ({exc.__class__.__name__}: {one_line(str(exc))})")
            continue
        for cls_name, cls in vars(module).items():
            if (
                isinstance(cls, type)
                and issubclass(cls, Controller)
                and cls is not Controller
                and cls.__module__ == module_name
                and not inspect.isabstract(cls)
            ):
                found[f"{module_name}:{cls_name}"] = cls
    return found, problems


def union_members(union: Any) -> list[tuple[str, type[BaseModel]]]:
    """(tag, model) of each member of a discriminated union of the schema (or of its one model), in
    declaration order."""
    if isinstance(union, type) and issubclass(union, BaseModel):
        members, key = (union,), next(k for k in ("kind", "type") if k in union.model_fields)
    else:
        args = get_args(union)
        spec = args[1] if len(args) == 2 else None
        if getattr(spec, "discriminator", None) is None:
            return []  # no member registered (a metric list no plug-in fills)
        members, key = get_args(args[0]), spec.discriminator
    out: list[tuple[str, type[BaseModel]]] = []
    for model in members:
        out.extend((str(tag), model) for tag in get_args(model.model_fields[key].annotation))
    return out


def scenario_unions() -> dict[str, Any]:
    """The tagged unions of the scenario format with the plug-ins' kinds: components, signals, metrics."""
    model = scenario_model(registry())
    return {
        "components": get_args(model.model_fields["components"].annotation)[1],
        "signals": scenario_schema.Signal,
        "metrics": get_args(model.model_fields["metrics"].annotation)[0],
    }


def _kind_entries(union: Any) -> list[Entry]:
    entries = []
    for tag, model in union_members(union):
        text = summary_of(_own_doc(model))
        if not text:  # undocumented model: its fields say what it is
            text = "fields: " + ", ".join(n for n, f in model.model_fields.items() if n not in ("kind", "type"))
        entries.append(Entry(tag, text))
    return entries


def catalog() -> Catalog:
    """Built and unbuilt FMUs, controllers, component kinds, signal types and metric kinds."""
    classes, problems = controller_classes()
    unions = scenario_unions()
    return Catalog(
        fmus=fmu_entries(),
        controllers=[Entry(ref, summary_of(_own_doc(cls))) for ref, cls in sorted(classes.items())],
        component_kinds=_kind_entries(unions["components"]),
        signal_types=_kind_entries(unions["signals"]),
        metric_kinds=_kind_entries(unions["metrics"]),
        duration_units=[
            Entry(name, f"1 {u.unit.singular} of {u.unit.needs} (plug-in {u.plugin})")
            for name, u in registry().duration_units.items()
        ],
        plot_keys=[
            Entry(name, f"{(d.decoration.note.strip('; ') or 'a decoration')} (plug-in {d.plugin})")
            for name, d in registry().plot_decorations.items()
        ],
        problems=problems,
    )


# ---------------------------------------------------------------- describe


def split_source(description: str) -> tuple[str, str]:
    """(description, source) of an FMU variable; fmugen appends '. Source: ...' to parameters."""
    text, mark, source = description.partition(_SOURCE_MARK)
    return (text, source) if mark else (description, "")


def group_by_connector(names: Sequence[str]) -> list[str]:
    """Names with each connector prefix ('flange.' of 'flange.phi') kept together, groups in order of first
    appearance and members in declaration order, as the connectors of a Modelica component read."""
    groups: dict[str, list[str]] = {}
    for name in names:
        key = name.split(".", 1)[0] if "." in name else f"\0{name}"
        groups.setdefault(key, []).append(name)
    return [name for members in groups.values() for name in members]


def _fmu_unit(v: VariableInfo) -> str:
    return (v.unit or "1") if v.type == "Real" else v.type


def _fmu_start(v: VariableInfo) -> str:
    if v.start is None:
        return ""
    start = str(v.start)
    for item, value in v.enum_items:
        if str(value) == start:
            return f"{start} ({item})"
    return start


def describe_fmu(path: Path, name: str | None = None) -> Description:
    """Ports, parameters and calculated parameters of an FMU file, in connector groups."""
    try:
        md = check_fmu_archive(path).model_description
    except FmuArchiveError as exc:
        raise KneecosimError(f"describe: {exc}") from None
    variables = describe_variables(md)
    project = path.resolve().parent == paths.FMU_DIST.resolve() and path.stem in paths.fmu_names()
    model = path.stem if project else (name or md.modelName)

    def by(causality: str) -> list[VariableInfo]:
        chosen = [v.name for v in variables.values() if v.causality == causality]
        return [variables[n] for n in group_by_connector(chosen)]

    required = required_inputs(path)

    def port(v: VariableInfo) -> PortRow:
        text = split_source(v.description)[0]
        return PortRow(v.name, _fmu_unit(v), v.causality, text, v.min, v.max, v.name in required)

    parameters = []
    for v in by("parameter"):
        text, source = split_source(v.description)
        if not source and project and v.name == "solver.h_max":
            source = f"model.h_max in fmus/{model}/variables.yaml (solver setting)"
        if v.enum_items:
            items = ", ".join(f"{item} = {value}" for item, value in v.enum_items)
            text = f"{text}; items: {items}" if text else f"items: {items}"
        parameters.append(
            ParameterRow(v.name, _fmu_start(v), _fmu_unit(v), v.min, v.max, text, source or "not recorded")
        )
    shown = {"input", "output", "parameter", "calculatedParameter"}
    tool = f", {md.generationTool}" if md.generationTool else ""
    version = f", version {md.version}" if md.version else ""
    kinds = ", ".join(k for k, v in (("co-simulation", md.coSimulation), ("model exchange", md.modelExchange)) if v)
    return Description(
        kind="fmu",
        name=model,
        location=_rel(path),
        usage=f"{{kind: fmu, fmu: {model if project else _rel(path)}}}",
        header=f"FMI {md.fmiVersion} {kinds or 'FMU'}{tool}{version}",
        text=md.description or "",
        inputs=[port(v) for v in by("input")],
        outputs=[port(v) for v in by("output")],
        parameters=parameters,
        calculated=[port(v) for v in by("calculatedParameter")],
        not_shown=sum(v.causality not in shown for v in variables.values()),
    )


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def describe_controller(ref: str, cls: type[Controller]) -> Description:
    """Ports and parameters a Controller class declares, with its docstring."""

    def port(p: Port, causality: str) -> PortRow:
        return PortRow(p.name, p.unit, causality, p.description)

    def order(ports: Sequence[Port]) -> list[Port]:
        named = {p.name: p for p in ports}
        return [named[n] for n in group_by_connector([p.name for p in ports])]

    def parameter(key: str, spec: Parameter) -> ParameterRow:
        return ParameterRow(
            key,
            "required" if spec.default is None else _num(spec.default),
            spec.unit,
            _finite(spec.min),
            _finite(spec.max),
            spec.description,
            spec.source or "not recorded",
        )

    source = inspect.getsourcefile(cls)
    bases = ", ".join(b.__name__ for b in cls.__bases__)
    return Description(
        kind="controller",
        name=ref,
        location=_rel(Path(source)) if source else cls.__module__,
        usage=f"{{kind: controller, class: {ref}}}",
        header=f"Python controller ({bases})",
        text=inspect.cleandoc(_own_doc(cls) or ""),
        inputs=[port(p, "input") for p in order(cls.inputs)],
        outputs=[port(p, "output") for p in order(cls.outputs)],
        parameters=[parameter(k, s) for k, s in cls.parameters.items()],
    )


def _unknown(name: str, candidates: Sequence[str], what: str = "unknown") -> KneecosimError:
    hint = did_you_mean(name, candidates)
    return KneecosimError(f"describe: {what} '{one_line(name)}'{hint}; allowed: {', '.join(candidates)}")


def describe_name(name: str, controller_dirs: Sequence[Path] = ()) -> Description:
    """Description of a built FMU name, a path to a .fmu, or a controller (`module:Class` or a unique class
    name; a user's module from the current folder or `controller_dirs`); KneecosimError with close matches
    otherwise."""
    if name.endswith(".fmu"):
        path = Path(name).expanduser()
        if not path.is_file():
            hint = f"; did you mean {path.stem}?" if path.stem in paths.fmu_names() else ""
            raise KneecosimError(f"describe: no FMU file '{one_line(name)}'{hint}")
        return describe_fmu(path)
    fmus = {e.name: e for e in fmu_entries()}
    if name in fmus:
        if not fmus[name].built:
            raise KneecosimError(f"describe: {name} is not built yet (run `kneecosim build`)")
        return describe_fmu(fmus[name].path, name)
    classes, _ = controller_classes()
    if name in classes:
        return describe_controller(name, classes[name])
    if ":" in name:
        # The same lookup as a scenario's `class:` (nothing outside the project and the named folders is
        # imported); the current folder stands for the scenario's folder.
        try:
            cls = resolve_class(name, Path.cwd(), controller_dirs)
        except ControllerRefError as exc:
            raise KneecosimError(f"describe: {one_line(str(exc))}") from None
        return describe_controller(name, cls)
    short: dict[str, list[str]] = {}
    for ref in classes:
        short.setdefault(ref.rpartition(":")[2], []).append(ref)
    if name in short:
        if len(short[name]) > 1:
            raise KneecosimError(f"describe: '{name}' is ambiguous; give one of {', '.join(sorted(short[name]))}")
        ref = short[name][0]
        return describe_controller(ref, classes[ref])
    raise _unknown(name, [*fmus, *sorted(short)])


# ---------------------------------------------------------------- text


def _wrap(text: str, width: int, indent: int = 0, hanging: int | None = None) -> list[str]:
    """Words of `text` on lines of at most `width` columns (first indented `indent`, the rest `hanging`);
    names, paths and hyphenated words are never split, so they can be searched and copied."""
    return textwrap.wrap(
        " ".join(text.split()),
        width,
        initial_indent=" " * indent,
        subsequent_indent=" " * (indent if hanging is None else hanging),
        break_long_words=False,
        break_on_hyphens=False,
    )


def _fit(text: str, width: int, lines: int = 2) -> list[str]:
    """Text wrapped to `width` columns on at most `lines` lines, the last cut at a word with '…' if needed."""
    wrapped = _wrap(text, width) or [""]
    if len(wrapped) > lines:
        rest = " ".join(wrapped[lines - 1 :])
        wrapped = [*wrapped[: lines - 1], textwrap.shorten(rest, width, placeholder=" …")]
    return wrapped


def _aligned(head: str, text: str) -> list[str]:
    """`head` then `text` wrapped beside it (two lines at most), or below it when `head` leaves under 40
    columns."""
    room = WIDTH - len(head)
    if room < 40:
        return [head.rstrip(), *("      " + line for line in _fit(text, WIDTH - 6))]
    first, *more = _fit(text, room)
    return [(head + first).rstrip(), *(" " * len(head) + line for line in more)]


def _num(value: float) -> str:
    return f"{value:.12g}"


def _range(lo: float | None, hi: float | None) -> str:
    if lo is None and hi is None:
        return ""
    left = "[" + _num(lo) if lo is not None else "(-inf"
    right = _num(hi) + "]" if hi is not None else "inf)"
    return f"{left}, {right}"


def _table(rows: list[list[str]], notes: Sequence[str] = (), indent: int = 2) -> list[str]:
    """Rows aligned in columns, the last column wrapped beside the others (or below them when they leave
    it under 40 columns); notes[i], if given, wrapped on the lines below row i."""
    if not rows:
        return []
    widths = [max(len(r[c]) for r in rows) for c in range(len(rows[0]) - 1)]
    lines: list[str] = []
    for i, row in enumerate(rows):
        head = " " * indent + "".join(cell.ljust(w + 2) for cell, w in zip(row[:-1], widths, strict=True))
        room = WIDTH - len(head)
        if room >= 40:
            first, *more = _wrap(row[-1], room) or [""]
            lines.append((head + first).rstrip())
            lines.extend(" " * len(head) + line for line in more)
        else:
            lines.append(head.rstrip())
            lines.extend(_wrap(row[-1], WIDTH, indent + 4))
        if i < len(notes) and notes[i]:
            lines.extend(_wrap(notes[i], WIDTH, indent + 4, indent + 6))
    return lines


def _entries(title: str, entries: Sequence[Entry]) -> list[str]:
    lines = [title]
    if not entries:
        return [*lines, "  (none)"]
    width = max(len(e.name) for e in entries)
    for e in entries:
        lines += _aligned(f"  {e.name.ljust(width)}  ", e.summary)
    return lines


def format_catalog(c: Catalog) -> str:
    """The text of `kneecosim list`."""
    built = sum(e.built for e in c.fmus)
    lines = [
        f"FMUs ({built} built in {_rel(paths.FMU_DIST)}/, {len(c.fmus) - built} not built)  {{kind: fmu, fmu: NAME}}"
    ]
    if not c.fmus:
        lines.append("  (none)")
    width = max((len(e.name) for e in c.fmus), default=0)
    for e in c.fmus:
        if not e.built:
            status, text = "not built yet", f"fmus/{e.name}/variables.yaml; run `kneecosim build`"
        elif e.problem:
            status, text = "unreadable", e.problem
        else:
            status = f"{e.n_inputs:>2} in {e.n_outputs:>2} out {e.n_parameters:>2} par"
            text = e.summary if e.project else f"(no fmus/{e.name}/variables.yaml) {e.summary}"
        lines += _aligned(f"  {e.name.ljust(width)}  {status:<18}  ", text)
    lines.append("")
    lines += _entries("controllers  {kind: controller, class: MODULE:CLASS}", c.controllers)
    lines.append("")
    lines += _entries("component kinds  {kind: KIND}", c.component_kinds)
    lines.append("")
    lines += _entries("signal types  (kind: signals; outputs: {NAME: {type: TYPE, unit: ...}})", c.signal_types)
    lines.append("")
    lines += _entries("metric kinds  (metrics: [{kind: KIND, name: ...}])", c.metric_kinds)
    lines.append("")
    units = "duration units  (duration: {UNIT: n}; a window UNIT: [first, last] on plots and metrics)"
    lines += _entries(units, [Entry("seconds", "the engine's own"), *c.duration_units])
    if c.plot_keys:
        lines.append("")
        lines += _entries("plot decorations  (plots: [{name: ..., KEY: VALUE}])", c.plot_keys)
    if c.problems:
        lines.append("")
        lines.extend(f"note: {p}" for p in c.problems)
    lines.append("")
    lines.append("`kneecosim describe NAME` shows the ports and parameters of an FMU or controller.")
    return "\n".join(lines)


def _ports(title: str, ports: Sequence[PortRow], note: str = "") -> list[str]:
    if not ports:
        return [f"{title} (none)"]
    rows = [[p.name + (" *" if p.required else ""), p.unit, _range(p.min, p.max), p.description] for p in ports]
    if not any(r[2] for r in rows):
        rows = [[r[0], r[1], r[3]] for r in rows]
    if any(p.required for p in ports):
        note += "; * required: connect or set it, the others keep their start values"
    return [f"{title} ({len(ports)}{note})", *_table(rows)]


def format_description(d: Description) -> str:
    """The text of `kneecosim describe`."""
    title = f"{d.name}  {d.location}"
    lines = [title] if len(title) <= WIDTH else [d.name, f"  {d.location}"]
    lines.append(f"  {d.header}")
    for paragraph in d.text.split("\n\n"):
        if paragraph.strip():
            lines.extend(_wrap(paragraph, WIDTH, 2, 2))
    lines.extend(_wrap(f"in a scenario: {d.usage}", WIDTH, 2, 4))
    lines.append("")
    lines += _ports("inputs", d.inputs)
    lines.append("")
    lines += _ports("outputs", d.outputs)
    lines.append("")
    what = "start" if d.kind == "fmu" else "default"
    if d.parameters:
        lines.append(f"parameters ({len(d.parameters)}): name, {what}, unit, range; below: description; source")
        rows = [[p.name, p.start, p.unit, _range(p.min, p.max), ""] for p in d.parameters]
        notes = [f"{p.description}{'; ' if p.description else ''}source: {p.source}" for p in d.parameters]
        lines += _table(rows, notes)
    else:
        lines.append("parameters (none)")
    if d.calculated:
        lines.append("")
        lines += _ports("calculated parameters", d.calculated, ", read-only, set at initialization")
    if d.not_shown:
        lines.append("")
        lines.append(f"({d.not_shown} local or independent variable(s) not shown)")
    return "\n".join(lines)
