"""orchestrator/plugins.py through the real entry-point path: a temporary dist-info on sys.path declares
plug-ins of group kneecosim.plugins (tests/architecture/plugin_support.py), and `kneecosim` gains their
subcommands with nothing in orchestrator/ naming them; a broken plug-in is one line naming it."""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from pathlib import Path

import pytest
from plugin_support import installed

from orchestrator import plugins
from orchestrator.cli import main

PLUGINS = {
    "zz-fake": "plugin_support",
    "broken-half": "plugin_support:register_half",
    "builtin": "plugin_support:register_builtin",
    "taken": "plugin_support:register_taken",  # after 'analyses' in name order: analyses keeps analyze
    "bad-options": "plugin_support:register_bad_options",
    "missing": "no_such_module_for_kneecosim",
}


@pytest.fixture
def fake_distribution(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """A distribution 'fake-plugins' whose entry_points.txt declares PLUGINS; the registry reloaded."""
    with installed(PLUGINS, tmp_path, monkeypatch):
        yield


def test_a_plugin_adds_a_subcommand(fake_distribution: None, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["hello", "--name", "plug-in"]) == 0
    captured = capsys.readouterr()
    assert captured.out == "hello plug-in\n"
    commands = plugins.registry().commands
    assert commands["hello"].plugin == "zz-fake"
    assert commands["analyze"].plugin == "analyses"  # the project's own plug-in, from its installed metadata


def test_each_broken_plugin_is_one_line_naming_it(fake_distribution: None, capsys: pytest.CaptureFixture[str]) -> None:
    """Import errors, exceptions in register(), taken names and bad options leave that plug-in out whole;
    the working plug-ins and the built-in commands still run."""
    assert main(["hello"]) == 0
    lines = capsys.readouterr().err.splitlines()
    broken = [n for n in PLUGINS if n != "zz-fake"]
    assert len(lines) == len(broken)
    for name in broken:
        (line,) = [x for x in lines if f"plug-in '{name}'" in x]
        assert line.startswith("warning: plug-in ")
    text = "\n".join(lines)
    assert "RuntimeError: broke after one command\\nwith a second line" in text
    assert "ModuleNotFoundError" in text and "command 'run' is built in" in text
    assert "command 'analyze' is already registered by plug-in 'analyses'" in text
    commands = plugins.registry().commands
    assert "half" not in commands and "bad-options" not in commands and commands["analyze"].plugin == "analyses"


def test_registry_refuses_what_the_cli_could_not_show() -> None:
    registry = plugins.Registry(plugin="p")

    def run(args: argparse.Namespace) -> int:
        return 0

    for name in ("Hello", "two words", "", "-x", "a--b"):
        with pytest.raises(plugins.PluginError, match="lower-case words"):
            registry.add_command(name, "help", lambda p: None, run)
    with pytest.raises(plugins.PluginError, match="help text"):
        registry.add_command("ok", " ", lambda p: None, run)
    with pytest.raises(plugins.PluginError, match="run must be callable"):
        registry.add_command("ok", "help", lambda p: None, 0)  # type: ignore[arg-type]
    registry.add_command("ok", "help", lambda p: None, run)
    with pytest.raises(plugins.PluginError, match="already registered by plug-in 'p'"):
        registry.add_command("ok", "help", lambda p: None, run)


def test_registry_refuses_kinds_the_scenario_format_could_not_hold() -> None:
    """Models that are not the extension's, without their `kind` tag first, taking the engine's names, or
    missing what the engine calls: refused when registered, with the reason."""
    from typing import Literal

    from pydantic import Field

    from kneecosim.extension import DurationUnit, Metric, PlotDecoration, SourceConfig, Strict

    class NoTag(SourceConfig):
        period_s: float

    class Fmu(SourceConfig):
        kind: Literal["fmu"]

    class Loose(Strict):
        kind: Literal["loose"]

    class Unnamed(Metric):
        kind: Literal["unnamed"]
        signal: str

    class Lazy(Metric):
        kind: Literal["lazy"]
        name: str = Field(pattern=r"^\w+$")

    registry = plugins.Registry(plugin="p")
    refusals = [
        (lambda: registry.add_source_kind(NoTag, lambda *a: None), "first field"),
        (lambda: registry.add_source_kind(Fmu, lambda *a: None), "component kind of the engine"),
        (lambda: registry.add_source_kind(Loose, lambda *a: None), "subclass of kneecosim.extension.SourceConfig"),
        (lambda: registry.add_metric_kind(Unnamed), "`name` as its second field"),
        (lambda: registry.add_metric_kind(Lazy), "must implement entries()"),
        (lambda: registry.add_duration_unit("seconds", DurationUnit("s", lambda s: 1.0, "")), "other than seconds"),
        (lambda: registry.add_plot_decoration("title", PlotDecoration(str, print, print)), "other than name"),
    ]
    for register, reason in refusals:
        with pytest.raises(plugins.PluginError, match=reason):
            register()
    units = plugins.Registry(plugin="u")
    units.add_duration_unit("laps", DurationUnit("lap", lambda s: 1.0, "a track"))
    decorations = plugins.Registry(plugin="d")
    decorations.add_plot_decoration("laps", PlotDecoration(str, print, print))
    with pytest.raises(plugins.PluginError, match="window key of duration unit 'laps'"):
        units.merge(decorations)
