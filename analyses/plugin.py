"""The analyses package's plug-in (entry point `analyses` of group `kneecosim.plugins`): the metric kinds of
the gait studies, the stance shading of plots, and `kneecosim analyze`."""

from __future__ import annotations

from analyses.knee_loop import command
from analyses.metrics.gait_phase_rmse import GaitPhaseRmseMetric
from analyses.metrics.rmse import RmseMetric
from analyses.metrics.saturation import SaturationMetric
from analyses.stance_shading import SHADE_STANCE
from orchestrator.plugins import Registry


def register(registry: Registry) -> None:
    """Register the metrics, the stance shading and the knee-loop command (its heavy modules load only when it runs)."""
    for metric in (RmseMetric, GaitPhaseRmseMetric, SaturationMetric):
        registry.add_metric_kind(metric)
    registry.add_plot_decoration("shade_stance", SHADE_STANCE)
    registry.add_command("analyze", command.HELP, command.configure, command.run)
