"""The engine's own registrations, made the way a plug-in makes its own: the `signals` source kind."""

from __future__ import annotations

from typing import TYPE_CHECKING

from kneecosim.extension import SourceContext
from orchestrator.scenario_schema import SignalSourceConfig
from orchestrator.sources import SignalSource

if TYPE_CHECKING:
    from orchestrator.plugins import Registry


def _build_signals(name: str, config: SignalSourceConfig, context: SourceContext) -> SignalSource:
    return SignalSource(name, config, seed=context.seed)


def register(registry: Registry) -> None:
    """Test signals as functions of time (sine, square, pulse, constant, multisine)."""
    registry.add_source_kind(SignalSourceConfig, _build_signals)
