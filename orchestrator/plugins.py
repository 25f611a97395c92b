"""What domain packages add to the generic engine, read once from the entry points of group `kneecosim.plugins`.

A package declares, in its pyproject.toml,

    [project.entry-points."kneecosim.plugins"]
    analyses = "analyses.plugin"

naming a module with `def register(registry: Registry) -> None` (or the function itself, `"pkg.mod:func"`).
The engine never imports a domain package by name: it reads `registry()`. A plug-in that cannot be imported,
raises in register() or registers something invalid or taken is left out whole, with one line in
`Registry.problems` naming it; the other plug-ins and the built-in commands keep working.

Kinds of things registered: CLI subcommands (`add_command`). Later kinds (metric kinds, source kinds, plot
decorations, duration units) are one more dict field and one more `add_*` method each: loading, staging,
clash checks and problem lines are written once for every dict field.
"""

from __future__ import annotations

import argparse
import functools
import importlib.metadata
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, fields
from types import ModuleType
from typing import Any

from orchestrator.errors import KneecosimError, one_line

#: The entry-point group plug-ins are declared in.
GROUP = "kneecosim.plugins"
#: A subcommand name: what a user types after `kneecosim`.
_COMMAND_NAME = re.compile(r"^[a-z][a-z0-9]*(-[a-z0-9]+)*$")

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


@dataclass
class Registry:
    """Everything the plug-ins registered: one dict per kind, keyed by the name a user writes, each entry
    carrying the `plugin` that added it; `problems` has one line per plug-in that was left out."""

    # metadata "kind": what one entry is called in messages; every such dict is staged, merged and checked
    commands: dict[str, Command] = field(default_factory=dict, metadata={"kind": "command"})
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
    registry = Registry()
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
