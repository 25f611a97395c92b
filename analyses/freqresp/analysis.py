"""`kneecosim freqresp`'s work: run the experiment scenario in memory, estimate the response of each output
(and the loop gain) line by line, compare with a linear model, and write the result folder."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from analyses.freqresp.estimate import Comparison, Estimate, compare, estimate, period_starts
from analyses.freqresp.inject import ExcitationSettings, Injection
from analyses.freqresp.model import LinearModel
from orchestrator.errors import RunError
from orchestrator.master import run_master
from orchestrator.result_folder import claim
from orchestrator.scenario import Scenario


@dataclass(frozen=True)
class Request:
    """What the user asked: the outputs, the loop-gain signal (None: no loop gain) and the model."""

    outputs: tuple[str, ...]
    loop: str | None = None
    model: LinearModel | None = None


@dataclass(frozen=True)
class FreqResp:
    """The experiment, its estimates and, with a model, the model's response and the errors per output."""

    injection: Injection
    settings: ExcitationSettings
    request: Request
    estimate: Estimate
    model: dict[str, np.ndarray]  # per output, the model's response at the lines
    errors: dict[str, Comparison]

    @property
    def step_s(self) -> float:
        return self.injection.scenario.spec.step_s


def signals_of(scenario: Scenario) -> dict[str, np.ndarray]:
    """Run the scenario in memory: every output at every tick, as 'component.port' -> values."""
    result = run_master(scenario)
    if result.error is not None:
        raise RunError(f"{scenario.file}: run stopped: {result.error}")
    return {
        f"{comp}.{port.name}": values[:, j]
        for comp, (ports, values) in result.channels.items()
        for j, port in enumerate(ports)
    }


def measure(injection: Injection, settings: ExcitationSettings, request: Request) -> FreqResp:
    """Run the experiment and estimate: H = S_d,y / S_d,u per output (u the injected input), the loop gain
    L = -S_d,c / S_d,u when asked (c = request.loop), over every period after the settling ones."""
    scenario = injection.scenario
    signals = signals_of(scenario)
    spec = injection.lines
    n = round(spec.period_s / scenario.spec.step_s)
    d = signals[injection.excitation]
    starts = period_starts(n, d.size, spec.periods_per_realization, settings.settle_periods)
    k = np.asarray(spec.harmonics(), dtype=np.int64)
    outputs = {name: signals[name] for name in request.outputs}
    feedback = None if request.loop is None else signals[request.loop]
    est = estimate(d, signals[injection.plant_input], outputs, k, spec.period_s, starts, n, feedback)
    model: dict[str, np.ndarray] = {}
    errors: dict[str, Comparison] = {}
    if request.model is not None:
        response = request.model.response(est.f_hz, scenario.spec.step_s)
        for j, name in enumerate(request.outputs):
            model[name] = response[j]
            errors[name] = compare(est.f_hz, est.outputs[name].frf, response[j])
    return FreqResp(injection, settings, request, est, model, errors)


def default_folder(scenario: Scenario) -> Path:
    """results/<scenario name>_freqresp, next to where the scenario's runs go."""
    return scenario.output_dir.parent / f"{scenario.output_dir.name}_freqresp"


def run_freqresp(
    base: Scenario,
    injection: Injection,
    settings: ExcitationSettings,
    request: Request,
    output_dir: Path | None = None,
    wait: bool = False,
) -> tuple[Path, FreqResp]:
    """Claim the result folder (before anything runs, as `kneecosim run` does), measure, write freqresp.csv,
    freqresp.json, freqresp.png and the experiment's scenario.resolved.yaml, and commit the folder."""
    from analyses.freqresp.plots import plot_bode
    from analyses.freqresp.report import write_csv, write_json

    out = output_dir or default_folder(base)
    origin = "--out" if output_dir is not None else f"{base.output_origin} + '_freqresp'"
    with claim(out, origin, "freqresp", [base.file], wait=wait) as folder:
        result = measure(injection, settings, request)
        write_csv(result, folder.partial / "freqresp.csv")
        write_json(result, folder.partial / "freqresp.json")
        plot_bode(result, folder.partial / "freqresp.png")
        # the experiment as it ran (the user's scenario with the excitation), for `kneecosim run` to repeat
        spec = injection.scenario.spec.model_dump(mode="json", by_alias=True)
        resolved = yaml.safe_dump(spec, sort_keys=False)
        (folder.partial / "scenario.resolved.yaml").write_text(resolved, encoding="utf-8")
        written = folder.commit()
    return written, result
