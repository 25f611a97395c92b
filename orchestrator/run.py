"""One scenario run from validated scenario to result folder, written atomically.

Results are assembled in a hidden sibling folder and moved into place only when complete, so a
crash never leaves a half-written result. A run that fails while stepping still produces a
finalized MCAP and a summary.json whose status says what went wrong.
"""

from __future__ import annotations

import json
import platform
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from kneecosim.component import Port
from orchestrator.errors import RunError
from orchestrator.master import RunResult, run_master
from orchestrator.metrics import evaluate, write_phase_table
from orchestrator.plots import plot_signals
from orchestrator.recording import Recorder
from orchestrator.result_folder import atomic_folder
from orchestrator.scenario import Scenario
from orchestrator.scenario_schema import GaitPhaseRmseMetric
from orchestrator.sources import GaitSource


@dataclass
class RunOutcome:
    output_dir: Path
    summary: dict[str, Any]


def _signals(result: RunResult) -> dict[str, np.ndarray]:
    """Every recorded output by 'component.port'."""
    return {
        f"{comp}.{port.name}": values[:, k]
        for comp, (ports, values) in result.channels.items()
        for k, port in enumerate(ports)
    }


def _stride_s(scenario: Scenario) -> float | None:
    """Stride duration of the scenario's (first) gait reference, the unit of stride windows."""
    gaits = [s for s in scenario.sources.values() if isinstance(s, GaitSource)]
    return gaits[0].stride_s if gaits else None


def _summary(scenario: Scenario, result: RunResult) -> dict[str, Any]:
    spec = scenario.spec
    summary: dict[str, Any] = {
        "scenario": spec.name,
        "status": "ok" if result.error is None else "error",
        "error": result.error,
        "step_s": spec.step_s,
        "steps": scenario.n_steps,
        "steps_done": result.steps_done,
        "duration_s": scenario.n_steps * spec.step_s,
        "metrics": {},
        "calculated_parameters": result.calculated,
        "gait": {
            name: {
                "trial": src.reference.trial.name,
                "side": src.reference.trial.side,
                "mass_kg": src.mass_kg,
                "stride_s": src.stride_s,
                "speed_m_s": src.speed_m_s,
                "toe_off_fraction": src.reference.toe_off_fraction,
                "closure_mismatch": src.reference.closure_mismatch,
            }
            for name, src in scenario.sources.items()
            if isinstance(src, GaitSource)
        },
    }
    if result.error is not None:
        return summary
    signals, stride_s = _signals(result), _stride_s(scenario)
    for metric in spec.metrics:
        summary["metrics"].update(evaluate(metric, result.times_s, signals, stride_s))
    return summary


def _selected(scenario: Scenario, result: RunResult) -> dict[str, tuple[tuple[Port, ...], np.ndarray]]:
    """The channels recording.select asks for ('component' or 'component.port'; empty = all)."""
    select = scenario.spec.recording.select
    if not select:
        return result.channels
    out = {}
    for name, (ports, values) in result.channels.items():
        keep = [k for k, p in enumerate(ports) if name in select or f"{name}.{p.name}" in select]
        if keep:
            out[name] = (tuple(ports[k] for k in keep), values[:, keep])
    return out


def _write(scenario: Scenario, result: RunResult, folder: Path) -> dict[str, Any]:
    channels = _selected(scenario, result)
    recorder = Recorder(folder / "run.mcap", {name: ports for name, (ports, _) in channels.items()})
    try:
        for name, (_, values) in channels.items():
            recorder.write_block(name, result.times_s, values)
        resolved = yaml.safe_dump(scenario.spec.model_dump(mode="json", by_alias=True), sort_keys=False)
        recorder.add_metadata("scenario", {"name": scenario.spec.name, "resolved_yaml": resolved})
        recorder.add_metadata(
            "calculated_parameters",
            {f"{c}.{k}": repr(v) for c, values in result.calculated.items() for k, v in values.items()},
        )
        status = "ok" if result.error is None else "error"
        recorder.add_metadata("status", {"status": status, "error": result.error or ""})
    finally:
        recorder.close()
    summary = _summary(scenario, result)
    (folder / "scenario.resolved.yaml").write_text(resolved, encoding="utf-8")
    (folder / "summary.json").write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    if result.error is None:
        signals, stride_s = _signals(result), _stride_s(scenario)
        for metric in scenario.spec.metrics:
            if isinstance(metric, GaitPhaseRmseMetric):
                write_phase_table(metric, summary["metrics"], folder / f"{metric.name}.csv")
        for plot in scenario.spec.plots:
            plot_signals(plot, result.times_s, signals, scenario.port_units, folder / f"{plot.name}.png", stride_s)
    host = {"python": sys.version.split()[0], "platform": platform.platform(), "machine": platform.machine()}
    (folder / "host.json").write_text(json.dumps(host, indent=2) + "\n", encoding="utf-8")
    return summary


def run_scenario(scenario: Scenario) -> RunOutcome:
    """Run a validated scenario and write its result folder; raises RunError when the run failed
    (the folder then holds the finalized log and a summary with the error)."""
    out = scenario.output_dir
    with atomic_folder(out) as partial:
        result = run_master(scenario)
        summary = _write(scenario, result, partial)
    if result.error is not None:
        raise RunError(f"{scenario.file}: run stopped: {result.error} (log and summary in {out})")
    return RunOutcome(out, summary)
