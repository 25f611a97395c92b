"""What domain packages add to the generic engine, read once from the entry points of group `kneecosim.plugins`.

A package declares, in its pyproject.toml,

    [project.entry-points."kneecosim.plugins"]
    analyses = "analyses.plugin"

naming a module with `def register(registry: Registry) -> None` (or the function itself, `"pkg.mod:func"`).
The engine never imports a domain package by name: it reads `registry()`. A plug-in that cannot be imported,
raises in register() or registers something invalid or taken is left out whole, with one line in
`Registry.problems` naming it; the other plug-ins and the built-in commands keep working.

Kinds of things registered (kneecosim/extension.py defines what each is): CLI subcommands (`add_command`),
source kinds (`add_source_kind`), metric kinds (`add_metric_kind`), duration units (`add_duration_unit`) and
plot decorations (`add_plot_decoration`). Each kind is one dict field: loading, staging, clash checks and
problem lines are written once for all. The engine's own kinds (the `signals` source) are registered the
same way, first, by orchestrator.builtins.
"""

from __future__ import annotations

import argparse
import functools
import importlib.metadata
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, fields
from types import ModuleType
from typing import Any, Literal, get_args, get_origin

from kneecosim.extension import BuildSource, DurationUnit, Metric, PlotDecoration, SourceConfig
from orchestrator import builtins
from orchestrator.errors import KneecosimError, one_line

#: The entry-point group plug-ins are declared in.
GROUP = "kneecosim.plugins"
#: A subcommand name: what a user types after `kneecosim`.
_COMMAND_NAME = re.compile(r"^[a-z][a-z0-9]*(-[a-z0-9]+)*$")
#: A kind, unit or plot key: what a user writes in a scenario.
_KEY_NAME = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)*$")
#: Component kinds and plot keys of the engine itself, which no plug-in may take.
ENGINE_COMPONENT_KINDS = ("fmu", "controller")
ENGINE_PLOT_KEYS = ("name", "signals", "panels", "unit", "title", "seconds")
#: The plug-in name the engine's own registrations carry.
ENGINE = "kneecosim"

Configure = Callable[[argparse.ArgumentParser], None]
Run = Callable[[argparse.Namespace], int]


class PluginError(KneecosimError):
    """Why a plug-in's registration is refused, in one line (the loader adds the plug-in's name)."""


@dataclass(frozen=True)
class Command:
    """A subcommand `kneecosim <name>`: its one-line help, how it adds its options, what it runs (exit code)."""

    name: str
    help: str
    configure: Configure
    run: Run
    plugin: str  # the entry point that registered it, for messages


@dataclass(frozen=True)
class SourceKind:
    """A component kind that is a time source: its scenario model, how it is built, where summary.json lists it."""

    config: type[SourceConfig]
    build: BuildSource
    summary_section: str
    plugin: str


@dataclass(frozen=True)
class MetricKind:
    config: type[Metric]
    plugin: str


@dataclass(frozen=True)
class Unit:
    unit: DurationUnit
    plugin: str


@dataclass(frozen=True)
class Decoration:
    decoration: PlotDecoration
    plugin: str


def _tag(model: type[Any], base: type[Any], what: str) -> str:
    """The one value of a model's `kind: Literal[...]` field, the first field it declares."""
    if not isinstance(model, type) or not issubclass(model, base):
        raise PluginError(f"{what} {model!r} must be a subclass of kneecosim.extension.{base.__name__}")
    fields_ = list(model.model_fields.items())
    if not fields_ or fields_[0][0] != "kind":
        raise PluginError(f"{what} {model.__name__} must declare `kind: Literal['<name>']` as its first field")
    annotation = fields_[0][1].annotation
    values = get_args(annotation) if get_origin(annotation) is Literal else ()
    if len(values) != 1 or not isinstance(values[0], str) or not _KEY_NAME.match(values[0]):
        raise PluginError(f"{what} {model.__name__}: kind must be one lower_case name, a Literal['...']")
    return values[0]


@dataclass
class Registry:
    """Everything the plug-ins registered: one dict per kind, keyed by the name a user writes, each entry
    carrying the `plugin` that added it; `problems` has one line per plug-in that was left out."""

    # metadata "kind": what one entry is called in messages; every such dict is staged, merged and checked
    commands: dict[str, Command] = field(default_factory=dict, metadata={"kind": "command"})
    source_kinds: dict[str, SourceKind] = field(default_factory=dict, metadata={"kind": "source kind"})
    metric_kinds: dict[str, MetricKind] = field(default_factory=dict, metadata={"kind": "metric kind"})
    duration_units: dict[str, Unit] = field(default_factory=dict, metadata={"kind": "duration unit"})
    plot_decorations: dict[str, Decoration] = field(default_factory=dict, metadata={"kind": "plot decoration"})
    problems: list[str] = field(default_factory=list)
    plugin: str = ""  # whose register() is running: recorded as the owner of what it adds

    def add_command(self, name: str, help: str, configure: Configure, run: Run) -> None:
        """A subcommand: `configure(parser)` adds its arguments, `run(args)` does the work and returns the
        exit code (a KneecosimError it raises is printed as one line, exit 2, like a built-in command's)."""
        if not isinstance(name, str) or not _COMMAND_NAME.match(name):
            raise PluginError(f"command name {name!r} must be lower-case words joined by '-'")
        if not isinstance(help, str) or not help.strip():
            raise PluginError(f"command '{name}' needs a one-line help text")
        for what, fn in (("configure", configure), ("run", run)):
            if not callable(fn):
                raise PluginError(f"command '{name}': {what} must be callable, not {type(fn).__name__}")
        configure(argparse.ArgumentParser(prog=f"kneecosim {name}"))  # options that clash fail here, not in the CLI
        self._add("commands", name, Command(name, help, configure, run, self.plugin))

    def add_source_kind(self, config: type[SourceConfig], build: BuildSource, summary_section: str = "") -> None:
        """A component kind sampled as a function of time: `build(name, config, context)` returns its TimeSource;
        with `summary_section`, summary.json lists each such source's summary() under that key."""
        name = _tag(config, SourceConfig, "source kind")
        if name in ENGINE_COMPONENT_KINDS:
            raise PluginError(f"source kind '{name}' is a component kind of the engine")
        if not callable(build):
            raise PluginError(f"source kind '{name}': build must be callable, not {type(build).__name__}")
        if summary_section and not _KEY_NAME.match(summary_section):
            raise PluginError(f"source kind '{name}': summary section {summary_section!r} must be a lower_case name")
        self._add("source_kinds", name, SourceKind(config, build, summary_section, self.plugin))

    def add_metric_kind(self, config: type[Metric]) -> None:
        """A metric kind: its model checks itself at load and evaluates itself on the recorded signals."""
        name = _tag(config, Metric, "metric kind")
        if list(config.model_fields)[1:2] != ["name"]:
            raise PluginError(f"metric kind '{name}' must declare `name` as its second field")
        for method in ("entries", "evaluate"):
            if getattr(config, method) is getattr(Metric, method):
                raise PluginError(f"metric kind '{name}' must implement {method}()")
        self._add("metric_kinds", name, MetricKind(config, self.plugin))

    def add_duration_unit(self, name: str, unit: DurationUnit) -> None:
        """A unit of run length and windows besides seconds: `duration: {name: n}`, `name: [first, last]`."""
        if not isinstance(name, str) or not _KEY_NAME.match(name) or name == "seconds":
            raise PluginError(f"duration unit {name!r} must be a lower_case name other than seconds")
        if not isinstance(unit, DurationUnit) or not callable(unit.seconds):
            raise PluginError(f"duration unit '{name}' must be a kneecosim.extension.DurationUnit")
        self._add("duration_units", name, Unit(unit, self.plugin))

    def add_plot_decoration(self, name: str, decoration: PlotDecoration) -> None:
        """An optional plot key drawn on every panel of a plot that sets it."""
        if not isinstance(name, str) or not _KEY_NAME.match(name) or name in ENGINE_PLOT_KEYS:
            taken = ", ".join(ENGINE_PLOT_KEYS)
            raise PluginError(f"plot decoration {name!r} must be a lower_case name other than {taken}")
        if not isinstance(decoration, PlotDecoration) or not callable(decoration.draw):
            raise PluginError(f"plot decoration '{name}' must be a kneecosim.extension.PlotDecoration")
        self._add("plot_decorations", name, Decoration(decoration, self.plugin))

    def _tables(self) -> dict[str, tuple[str, dict[str, Any]]]:
        """The registered kinds: field name -> (word for messages, its dict)."""
        return {f.name: (f.metadata["kind"], getattr(self, f.name)) for f in fields(self) if "kind" in f.metadata}

    def _check_free(self, kind: str, name: str) -> None:
        """PluginError naming the owner when `name` is taken in that kind: one owner per name, no silent override."""
        word, table = self._tables()[kind]
        if name in table:
            raise PluginError(f"{word} '{name}' is already registered by plug-in '{table[name].plugin}'")

    def _add(self, kind: str, name: str, entry: Any) -> None:
        """Record one entry of a kind under a free name."""
        self._check_free(kind, name)
        getattr(self, kind)[name] = entry

    def merge(self, staged: Registry) -> None:
        """Take everything one plug-in registered into `staged`, or nothing when any of its names is taken."""
        tables = staged._tables()
        for kind, (_, table) in tables.items():
            for name in table:
                self._check_free(kind, name)
        # a duration unit is a plot key too (its window): no decoration may take its name, nor the reverse
        for units, decorations in ((staged, self), (self, staged), (staged, staged)):
            for name in set(units.duration_units) & set(decorations.plot_decorations):
                raise PluginError(f"plot decoration '{name}' would be the window key of duration unit '{name}'")
        for kind, (_, table) in tables.items():
            getattr(self, kind).update(table)


def _register_function(entry_point: importlib.metadata.EntryPoint) -> Callable[[Registry], None]:
    """The register() an entry point names: a module's `register`, or the callable itself."""
    target = entry_point.load()
    register = getattr(target, "register", None) if isinstance(target, ModuleType) else target
    if not callable(register):
        raise PluginError(f"{entry_point.value} has no register(registry) function")
    return register


def load(entry_points: Iterable[importlib.metadata.EntryPoint] | None = None) -> Registry:
    """A registry filled by every plug-in of GROUP (or by the entry points given), in name order, so that of
    two plug-ins claiming one name the first keeps it, whatever the install order; each plug-in registers into
    a staging registry that is merged only when all of it is valid."""
    registry = Registry(plugin=ENGINE)
    builtins.register(registry)  # the engine's own kinds first: no plug-in may take their names
    found = importlib.metadata.entry_points(group=GROUP) if entry_points is None else entry_points
    for entry_point in sorted(found, key=lambda e: (e.name, e.value)):
        staged = Registry(plugin=entry_point.name)
        try:
            _register_function(entry_point)(staged)
            registry.merge(staged)
        except Exception as exc:
            why = str(exc) if isinstance(exc, PluginError) else f"{type(exc).__name__}: {exc}"
            registry.problems.append(f"plug-in '{entry_point.name}' ({entry_point.value}) left out: {one_line(why)}")
    return registry


@functools.cache
def registry() -> Registry:
    """The plug-ins' registry, loaded on first use and kept for the process."""
    return load()
