"""The analyses package's plug-in (entry point `analyses` of group `kneecosim.plugins`): adds `kneecosim analyze`."""

from __future__ import annotations

from analyses.knee_loop import command
from orchestrator.plugins import Registry


def register(registry: Registry) -> None:
    """Register the knee-loop analysis command; its heavy modules load only when it runs."""
    registry.add_command("analyze", command.HELP, command.configure, command.run)
