"""The analyses package's plug-in (entry point `analyses` of group `kneecosim.plugins`): the metric kinds of
the gait studies, the stance shading of plots, `kneecosim analyze` and `kneecosim freqresp`."""

from __future__ import annotations

from analyses.freqresp import command as freqresp_command
from analyses.knee_loop import command
from analyses.metrics.gait_phase_rmse import GaitPhaseRmseMetric
from analyses.metrics.rmse import RmseMetric
from analyses.metrics.saturation import SaturationMetric
from analyses.stance_shading import SHADE_STANCE
from orchestrator.plugins import Registry


def register(registry: Registry) -> None:
    """Register the metrics, the stance shading, the knee-loop command and the frequency-response command (their
    heavy modules load only when they run)."""
    for metric in (RmseMetric, GaitPhaseRmseMetric, SaturationMetric):
        registry.add_metric_kind(metric)
    registry.add_plot_decoration("shade_stance", SHADE_STANCE)
    registry.add_command("analyze", command.HELP, command.configure, command.run)
    registry.add_command("freqresp", freqresp_command.HELP, freqresp_command.configure, freqresp_command.run)
