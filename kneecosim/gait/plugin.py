"""The gait package's plug-in (entry point `gait` of group `kneecosim.plugins`): the `gait_reference` source
kind, listed under `gait` in summary.json, and the duration unit `strides` (one stride of that reference)."""

from __future__ import annotations

from kneecosim.extension import DurationUnit, Registrar
from kneecosim.gait.source import KIND, GaitReferenceConfig, build_gait_source, stride_seconds


def register(registry: Registrar) -> None:
    """Register the gait reference and its stride as a unit of run length and windows."""
    registry.add_source_kind(GaitReferenceConfig, build_gait_source, summary_section="gait")
    registry.add_duration_unit("strides", DurationUnit("stride", stride_seconds, f"a {KIND} component"))
