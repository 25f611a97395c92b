"""A plug-in written the way another package would write one, outside orchestrator/: `kneecosim hello`, and
registrations the loader must refuse. test_plugins.py declares them through a temporary dist-info."""

from __future__ import annotations

import argparse
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

import pytest

from orchestrator import plugins
from orchestrator.plugins import Registry


@contextmanager
def installed(entry_points: Mapping[str, str], folder: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """A distribution 'fake-plugins' in `folder` whose entry_points.txt declares `entry_points` (name -> module
    or module:function of this folder), on sys.path as an installed one would be; the registry reloaded."""
    info = folder / "fake_plugins-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fake-plugins\nVersion: 0.1\n", encoding="utf-8")
    lines = [f"{name} = {value}" for name, value in entry_points.items()]
    (info / "entry_points.txt").write_text(f"[{plugins.GROUP}]\n" + "\n".join(lines) + "\n", encoding="utf-8")
    monkeypatch.syspath_prepend(str(folder))
    monkeypatch.syspath_prepend(str(Path(__file__).parent))  # the plug-in modules beside this one
    plugins.registry.cache_clear()
    try:
        yield
    finally:
        plugins.registry.cache_clear()


def _configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--name", default="world", help="whom to greet")


def _run(args: argparse.Namespace) -> int:
    print(f"hello {args.name}")
    return 0


def register(registry: Registry) -> None:
    """The working plug-in: one subcommand."""
    registry.add_command("hello", "print a greeting", _configure, _run)


def register_half(registry: Registry) -> None:
    """Registers a command, then fails: nothing of it may be kept."""
    registry.add_command("half", "never shown", _configure, _run)
    raise RuntimeError("broke after one command\nwith a second line")


def register_builtin(registry: Registry) -> None:
    """Names a built-in command."""
    registry.add_command("run", "shadows kneecosim run", _configure, _run)


def register_taken(registry: Registry) -> None:
    """Names the command another plug-in (analyses) registered first."""
    registry.add_command("analyze", "shadows kneecosim analyze", _configure, _run)


def register_bad_options(registry: Registry) -> None:
    """Options argparse refuses (-h is every parser's help)."""
    registry.add_command("bad-options", "clashing options", lambda p: p.add_argument("-h"), _run)
