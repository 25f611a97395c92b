"""One scenario run from validated scenario to result folder, written atomically.

Results are assembled in a hidden sibling folder and moved into place only when complete, so a
crash never leaves a half-written result. A run that fails while stepping still produces a
finalized MCAP and a summary.json whose status says what went wrong.
"""

from __future__ import annotations

import json
import math
import platform
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from kneecosim.component import Port
from orchestrator.errors import RunError
from orchestrator.master import RunResult, run_master
from orchestrator.metrics import RunData
from orchestrator.plots import plot_signals
from orchestrator.plugins import registry
from orchestrator.recording import Recorder
from orchestrator.result_folder import claim
from orchestrator.scenario import Scenario

#: Runs shorter than this (wall time) show no progress bar.
PROGRESS_DELAY_S = 2.0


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


def _run_data(scenario: Scenario, result: RunResult) -> RunData:
    """The full-rate run as metric kinds see it."""
    return RunData(result.times_s, _signals(result), scenario.unit_seconds)


def _source_sections(scenario: Scenario) -> dict[str, dict[str, dict[str, object]]]:
    """summary.json's section of each source kind that asks for one: source name -> its summary()."""
    sections: dict[str, dict[str, dict[str, object]]] = {}
    for kind_name, kind in registry().source_kinds.items():
        if kind.summary_section:
            sections[kind.summary_section] = {
                name: src.summary() for name, src in scenario.sources.items() if scenario.kinds[name] == kind_name
            }
    return sections


def _json_numbers(values: dict[str, dict[str, float]]) -> dict[str, dict[str, float | str]]:
    """FMU-calculated values for JSON: a non-finite one (an FMU's own bug or a degenerate parameter set)
    is written as its text ('nan', 'inf'), never as bare NaN."""
    return {c: {k: v if math.isfinite(v) else repr(v) for k, v in d.items()} for c, d in values.items()}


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
        "calculated_parameters": _json_numbers(result.calculated),
        **_source_sections(scenario),
    }
    if result.error is not None:
        return summary
    run = _run_data(scenario, result)
    summary["metrics_undefined"] = {}  # metric entry -> why it is null (an empty window, ...)
    for metric in spec.metrics:
        computed = metric.evaluate(run)
        summary["metrics"].update(computed.values)
        summary["metrics_undefined"].update(computed.undefined)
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


def _logged(scenario: Scenario, result: RunResult) -> tuple[np.ndarray, dict[str, tuple[tuple[Port, ...], np.ndarray]]]:
    """Times and channels written to the log: recording.select's channels, every `decimation`-th tick
    (metrics and plots are computed from the full-rate result, whatever the log keeps)."""
    dec = scenario.spec.recording.decimation
    channels = {name: (ports, values[::dec]) for name, (ports, values) in _selected(scenario, result).items()}
    return result.times_s[::dec], channels


def _write(scenario: Scenario, result: RunResult, folder: Path) -> dict[str, Any]:
    times, channels = _logged(scenario, result)
    recorder = Recorder(folder / "run.mcap", {name: ports for name, (ports, _) in channels.items()})
    try:
        for name, (_, values) in channels.items():
            recorder.write_block(name, times, values)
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
    text = json.dumps(summary, indent=2, sort_keys=True, allow_nan=False) + "\n"  # NaN is not JSON
    (folder / "summary.json").write_text(text, encoding="utf-8")
    if result.error is None:
        signals = _signals(result)
        for metric in scenario.spec.metrics:
            metric.write(summary["metrics"], folder)
        decorations = {key: d.decoration for key, d in registry().plot_decorations.items()}
        for plot in scenario.spec.plots:
            path = folder / f"{plot.name}.png"
            plot_signals(plot, result.times_s, signals, scenario.port_units, path, scenario.unit_seconds, decorations)
    host = {"python": sys.version.split()[0], "platform": platform.platform(), "machine": platform.machine()}
    (folder / "host.json").write_text(json.dumps(host, indent=2) + "\n", encoding="utf-8")
    return summary


@contextmanager
def _progress_bar(scenario: Scenario, enabled: bool) -> Iterator[Callable[[int], None] | None]:
    """A bar of simulated seconds on stderr (rate and estimated end), shown only on a terminal and only
    once the run has taken a couple of seconds."""
    if not enabled or not sys.stderr.isatty():
        yield None
        return
    from tqdm import tqdm

    h = scenario.spec.step_s
    total = scenario.n_steps * h
    with tqdm(total=total, unit="s sim", file=sys.stderr, delay=PROGRESS_DELAY_S, dynamic_ncols=True) as bar:
        bar.bar_format = "{l_bar}{bar}| {n:.1f}/{total:.1f} s sim [{elapsed}<{remaining}, {rate_fmt}]"
        done = [0]

        def tick(k: int) -> None:
            bar.update((k - done[0]) * h)
            done[0] = k

        yield tick


def run_scenario(scenario: Scenario, wait: bool = False, progress: bool = False) -> RunOutcome:
    """Run a validated scenario and write its result folder; raises RunError when the run failed
    (the folder then holds the finalized log and a summary with the error). The folder is claimed
    before the run starts (orchestrator.result_folder): checked, locked, written whole or not at all."""
    with claim(scenario.output_dir, scenario.output_origin, "run", [scenario.file], wait=wait) as folder:
        with _progress_bar(scenario, progress) as tick:
            result = run_master(scenario, tick)
        summary = _write(scenario, result, folder.partial)
        out = folder.commit()
    if result.error is not None:
        raise RunError(f"{scenario.file}: run stopped: {result.error} (log and summary in {out})")
    return RunOutcome(out, summary)
