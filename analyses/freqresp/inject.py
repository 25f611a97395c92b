"""The experiment scenario of `kneecosim freqresp`: the user's scenario with an excitation added at one input,
or (`--excitation`) the user's scenario with the multisine it already carries (existing()).

The connection `src -> C.P` becomes `src -> sum.u`, `excitation -> sum.d`, `sum.y -> C.P`, the adder being
controllers.signal_blocks:Sum; a constant or unconnected (start-value) input becomes sum.u's constant. The
excitation is a seeded random-phase odd multisine (a `kind: signals` source, its phases drawn from the
scenario seed and its component name) or a periodic chirp (analyses.freqresp.chirp:PeriodicChirp). The run
length becomes the experiment's, every tick is recorded, and metrics and plots (which the experiment does not
compute, and whose windows may not fit its length) are dropped. Everything else is the user's scenario: the
change is written as `--set` overrides of whole keys and loaded by the same loader, so every check applies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import ValidationError

from orchestrator.errors import ScenarioError, did_you_mean
from orchestrator.scenario import Scenario, apply_overrides, load_scenario
from orchestrator.scenario_schema import MultisineSignal, SignalSourceConfig, parse_connection
from orchestrator.sources import SignalSource
from orchestrator.yaml_lines import line_of, load_with_lines

ADDER_CLASS = "controllers.signal_blocks:Sum"
CHIRP_CLASS = "analyses.freqresp.chirp:PeriodicChirp"


@dataclass(frozen=True)
class ExcitationSettings:
    """What the command's options ask of the excitation (SI units; amplitude in the input's unit: per line for
    the multisine, peak for the chirp)."""

    signal: Literal["multisine", "chirp"] = "multisine"
    amplitude: float = 1.0
    period_s: float = 10.0
    f_min_hz: float | None = None  # default: the first line, 1 / period_s
    f_max_hz: float | None = None  # default: 1 / (10 step_s)
    lines_per_decade: int = 10
    periods: int = 3  # periods estimated from, per realization
    settle_periods: int = 1  # periods of each realization left to the transient
    realizations: int = 1  # multisine phase realizations

    def band(self, step_s: float) -> tuple[float, float]:
        """(f_min_hz, f_max_hz) with the defaults filled in."""
        f_min = 1.0 / self.period_s if self.f_min_hz is None else self.f_min_hz
        f_max = 1.0 / (10.0 * step_s) if self.f_max_hz is None else self.f_max_hz
        return f_min, f_max

    def realizations_used(self) -> int:
        """Phase realizations: a chirp has one."""
        return self.realizations if self.signal == "multisine" else 1

    def duration_s(self) -> float:
        return self.realizations_used() * (self.settle_periods + self.periods) * self.period_s


@dataclass(frozen=True)
class Injection:
    """The experiment scenario and where its signals are ('component.port')."""

    scenario: Scenario
    input: str  # the excited input C.P
    driver: str | None  # what drove it in the user's scenario (None: a constant or its start value)
    constant: float | None  # sum.u's constant when nothing drove it
    excitation: str  # the excitation signal d
    adder: str | None  # the Sum component: sum.u = c (the driver's signal), sum.y = u = c + d; None: the
    # scenario's own multisine (--excitation), u then being the driver's signal
    lines: MultisineSignal  # the line grid (harmonics of 1 / period_s) and the multisine itself
    phases: np.ndarray | None  # multisine phases, realizations x lines
    excitation_seed: int | None  # the multisine source's seed (derived from the scenario seed)
    overrides: tuple[str, ...]  # what the experiment adds to the user's --set

    @property
    def plant_input(self) -> str:
        """u, the signal at the input: the adder's output, or (--excitation) what is connected there."""
        if self.adder is not None:
            return f"{self.adder}.y"
        assert self.driver is not None  # existing() refuses an unconnected input
        return self.driver


def _fail(scenario: Scenario, option: str, problem: str) -> ScenarioError:
    return ScenarioError(str(scenario.file), option, problem)


def _real_inputs(scenario: Scenario, comp: str) -> tuple[list[str], dict[str, str]]:
    """A component's inputs that can carry an excitation, and the type of those that cannot."""
    fmu = scenario.fmus.get(comp)
    if fmu is not None:
        inputs = {n: v.type for n, v in fmu.variables.items() if v.causality == "input"}
        return [n for n, t in inputs.items() if t == "Real"], {n: t for n, t in inputs.items() if t != "Real"}
    ctrl = scenario.controllers.get(comp)
    return ([p.name for p in ctrl.controller.inputs] if ctrl is not None else []), {}


def input_port(scenario: Scenario, text: str) -> tuple[str, str]:
    """(component, port) of `--input`: a Real input of an FMU or a controller; a one-line error naming the
    allowed ports otherwise."""
    comp, _, port = text.partition(".")
    with_inputs = [n for n in scenario.spec.components if _real_inputs(scenario, n)[0]]
    if not port:
        problem = f"'{text}' must read COMPONENT.PORT; components with inputs: {', '.join(with_inputs)}"
        raise _fail(scenario, "--input", problem)
    real, other = _real_inputs(scenario, comp)
    if not real:
        known = f"'{comp}' has no Real inputs" if comp in scenario.spec.components else f"unknown component '{comp}'"
        problem = f"{known}{did_you_mean(comp, with_inputs)}; components with inputs: {', '.join(with_inputs)}"
        raise _fail(scenario, "--input", problem)
    allowed = ", ".join(f"{comp}.{p}" for p in real)
    if port in other:
        article = "an" if other[port][0] in "AEIOU" else "a"
        problem = (
            f"{text} is {article} {other[port]} input: only a Real input can carry an excitation; allowed: {allowed}"
        )
        raise _fail(scenario, "--input", problem)
    if port not in real:
        problem = f"'{comp}' has no input '{port}'{did_you_mean(port, real)}; allowed: {allowed}"
        raise _fail(scenario, "--input", problem)
    return comp, port


def output_port(scenario: Scenario, text: str, option: str = "--output") -> str:
    """`--output` (or `--loop`): an output of a component, as 'component.port'."""
    if text in scenario.port_units:
        return text
    comp = text.partition(".")[0]
    ports = [p for p in scenario.port_units if p.startswith(comp + ".")]
    if not ports:
        names = list(scenario.spec.components)
        hint = did_you_mean(comp, names)
        raise _fail(scenario, option, f"'{text}': unknown component '{comp}'{hint}; allowed: {', '.join(names)}")
    problem = (
        f"'{comp}' has no output '{text.partition('.')[2]}'{did_you_mean(text, ports)}; allowed: {', '.join(ports)}"
    )
    raise _fail(scenario, option, problem)


def _unique(taken: dict[str, Any], name: str) -> str:
    k, out = 1, name
    while out in taken:
        k += 1
        out = f"{name}_{k}"
    return out


def _flow(value: Any) -> str:
    """A value as one line of YAML flow style, read back unchanged by `--set` (PyYAML reads '1e-05' as text,
    its own dump writes 1.0e-05)."""
    return yaml.safe_dump(value, default_flow_style=True, width=math.inf).strip().removesuffix("...").strip()


def _line_grid(scenario: Scenario, settings: ExcitationSettings, unit: str) -> MultisineSignal:
    """The multisine (and line grid) the settings describe, checked against the base step; errors name the
    option."""
    H = scenario.spec.step_s
    f_min, f_max = settings.band(H)
    n = settings.period_s / H
    if abs(n - round(n)) > 1e-9 * n or round(n) < 2:
        raise _fail(scenario, "--period-s", f"{settings.period_s:g} s must be a multiple of step_s = {H:g} s")
    if f_max >= 0.5 / H:
        raise _fail(scenario, "--f-max-hz", f"{f_max:g} Hz must lie below the Nyquist frequency 1/(2 step_s)")
    checks = (
        ("--periods", settings.periods >= 1, "must be at least 1"),
        ("--settle-periods", settings.settle_periods >= 0, "must be at least 0"),
        ("--realizations", settings.realizations >= 1, "must be at least 1"),
        ("--amplitude", settings.amplitude > 0 and math.isfinite(settings.amplitude), "must be a positive number"),
    )
    for option, ok, problem in checks:
        if not ok:
            raise _fail(scenario, option, problem)
    try:
        return MultisineSignal(
            type="multisine",
            unit=unit,
            period_s=settings.period_s,
            f_min_hz=f_min,
            f_max_hz=f_max,
            amplitude=settings.amplitude,
            lines_per_decade=settings.lines_per_decade,
            odd_only=settings.signal == "multisine",
            realizations=settings.realizations_used(),
            periods_per_realization=settings.settle_periods + settings.periods,
        )
    except ValidationError as exc:
        err = exc.errors()[0]
        field = str(err["loc"][0]) if err["loc"] else ""
        option = _OPTIONS.get(field, "--f-min-hz/--f-max-hz")
        raise _fail(scenario, option, err["msg"].removeprefix("Value error, ")) from None


#: The multisine field each option sets (for the schema's messages).
_OPTIONS = {
    "period_s": "--period-s",
    "f_min_hz": "--f-min-hz",
    "f_max_hz": "--f-max-hz",
    "amplitude": "--amplitude",
    "lines_per_decade": "--lines-per-decade",
    "realizations": "--realizations",
    "periods_per_realization": "--periods/--settle-periods (their sum)",
}


def _rewire(
    data: dict[str, Any], comp: str, port: str, adder: str, excitation: str
) -> tuple[list[str], list[str], str | None]:
    """(connections, break_loops_at, driver): `src -> C.P` becomes `src -> adder.u`, `excitation -> adder.d`,
    `adder.y -> C.P`; a broken loop stays broken where it was (`src -> adder.u`)."""
    connections: list[str] = []
    driver = None
    for text in data.get("connections") or []:
        src, sport, dst, dport = parse_connection(text)
        if (dst, dport) == (comp, port):
            driver = f"{src}.{sport}"
            connections.append(f"{driver} -> {adder}.u")
        else:
            connections.append(text)
    connections += [f"{excitation} -> {adder}.d", f"{adder}.y -> {comp}.{port}"]
    broken = []
    for text in data.get("break_loops_at") or []:
        src, sport, dst, dport = parse_connection(text)
        broken.append(f"{src}.{sport} -> {adder}.u" if (dst, dport) == (comp, port) else text)
    return connections, broken, driver


def _unit_and_constant(scenario: Scenario, comp: str, port: str) -> tuple[str, float | None]:
    """The unit of an input and its constant (given, or for an FMU its start value), None when connected."""
    fmu = scenario.fmus.get(comp)
    if fmu is not None:
        value = fmu.inputs.get(port)
        return fmu.variables[port].unit or "1", None if value is None else float(value)
    ctrl = scenario.controllers[comp]
    unit = next(p.unit for p in ctrl.controller.inputs if p.name == port)
    value = ctrl.inputs.get(port)
    return unit, None if value is None else float(value)


def inject(
    base: Scenario,
    overrides: list[str],
    input_text: str,
    settings: ExcitationSettings,
    controller_dirs: list[Path] | None = None,
) -> Injection:
    """The experiment scenario of `base` (loaded from its file with `overrides`): the excitation added at
    `input_text`, loaded again through load_scenario with the change as further overrides."""
    comp, port = input_port(base, input_text)
    unit, given = _unit_and_constant(base, comp, port)
    spec = _line_grid(base, settings, "1" if unit == "*" else unit)
    raw, _ = load_with_lines(base.text)
    data = apply_overrides(raw, overrides, str(base.file))
    components = data["components"]
    adder = _unique(components, "freqresp_sum")
    source = _unique({**components, adder: None}, "freqresp_excitation")
    excitation = f"{source}.d"
    connections, broken, driver = _rewire(data, comp, port, adder, excitation)
    sets: dict[str, Any] = {}
    constant = None
    adder_cfg: dict[str, Any] = {"kind": "controller", "class": ADDER_CLASS}
    if driver is None:
        constant = given
        adder_cfg["inputs"] = {"u": constant}
        cfg = dict(components[comp])
        inputs = dict(cfg.get("inputs") or {})
        if port in inputs:
            del inputs[port]
            cfg["inputs"] = inputs
            sets[f"components.{comp}"] = cfg
    if settings.signal == "multisine":
        source_cfg: dict[str, Any] = {"kind": "signals", "outputs": {"d": spec.model_dump(exclude_defaults=False)}}
    else:
        params = {k: getattr(spec, k) for k in ("period_s", "f_min_hz", "f_max_hz", "amplitude")}
        source_cfg = {"kind": "controller", "class": CHIRP_CLASS, "parameters": params}
    sets[f"components.{adder}"] = adder_cfg
    sets[f"components.{source}"] = source_cfg
    sets["connections"] = connections
    sets["break_loops_at"] = broken
    sets["duration"] = {"seconds": settings.duration_s()}
    sets["recording"] = {"decimation": 1, "select": []}
    sets["metrics"] = []
    sets["plots"] = []
    added = tuple(f"{key}={_flow(value)}" for key, value in sets.items())
    scenario = load_scenario(base.file, overrides=[*overrides, *added], controller_dirs=controller_dirs)
    src = scenario.sources.get(source)
    phases = src.phases["d"] if isinstance(src, SignalSource) else None
    seed = src.seed if isinstance(src, SignalSource) else None
    return Injection(scenario, f"{comp}.{port}", driver, constant, excitation, adder, spec, phases, seed, added)


# ---------------------------------------------------------------- --excitation: the scenario's own multisine

#: What an experiment changes in the user's scenario besides the excitation: every tick recorded, no metrics
#: or plots (the run is an experiment; its windows may not fit).
_EXPERIMENT = {"recording": {"decimation": 1, "select": []}, "metrics": [], "plots": []}


def multisine_outputs(scenario: Scenario) -> dict[str, MultisineSignal]:
    """The multisine outputs of the scenario's `kind: signals` sources, 'component.port' -> spec."""
    return {
        f"{name}.{key}": spec
        for name, cfg in scenario.spec.components.items()
        if isinstance(cfg, SignalSourceConfig)
        for key, spec in cfg.outputs.items()
        if isinstance(spec, MultisineSignal)
    }


def multisine_phases_of(scenario: Scenario, excitation: str) -> tuple[np.ndarray, int]:
    """The phases (realizations x lines) and seed of a multisine output of the loaded scenario: those its
    source drew and plays (as analyses/knee_loop/freqresp.py find_experiment reads them), not redrawn."""
    src, _, key = excitation.partition(".")
    source = scenario.sources[src]
    assert isinstance(source, SignalSource), excitation
    return source.phases[key], source.seed


def scenario_error(scenario: Scenario, path: tuple[object, ...], problem: str) -> ScenarioError:
    """A one-line error at the scenario line of a key path."""
    _, lines = load_with_lines(scenario.text)
    field = ".".join(str(p) for p in path) or "(top level)"
    return ScenarioError(str(scenario.file), field, problem, line_of(lines, path))


def _reaches(scenario: Scenario, source: str, target: str) -> bool:
    """Whether a chain of connections leads from component `source` to component `target`."""
    seen, todo = {source}, [source]
    while todo:
        comp = todo.pop()
        for c in scenario.connections:
            if c.source == comp and c.target not in seen:
                seen.add(c.target)
                todo.append(c.target)
    return target in seen


def check_multisine(scenario: Scenario, excitation: str, settle_periods: int) -> MultisineSignal:
    """The spec of the multisine output `excitation`, checked as find_experiment checks it: its period a
    multiple of step_s, more periods per realization than the settling ones, and a run of one realization at
    least; errors at the scenario line of the field (the settling ones name --settle-periods)."""
    spec = multisine_outputs(scenario)[excitation]
    src, _, key = excitation.partition(".")
    where = ("components", src, "outputs", key)
    n = spec.period_s / scenario.spec.step_s
    if abs(n - round(n)) > 1e-9 * n:
        raise scenario_error(scenario, (*where, "period_s"), "must be a multiple of step_s")
    if settle_periods < 0:
        raise _fail(scenario, "--settle-periods", "must be at least 0")
    if spec.periods_per_realization <= settle_periods:
        problem = (
            f"{settle_periods} leaves no period of {excitation}'s realizations to estimate from "
            f"(periods_per_realization: {spec.periods_per_realization})"
        )
        raise _fail(scenario, "--settle-periods", problem)
    if scenario.n_steps < spec.periods_per_realization * round(n):
        problem = f"shorter than one realization ({spec.periods_per_realization} periods of {spec.period_s} s)"
        raise scenario_error(scenario, ("duration",), problem)
    return spec


def existing(
    base: Scenario,
    overrides: list[str],
    excitation_text: str,
    input_text: str,
    settle_periods: int = 1,
    controller_dirs: list[Path] | None = None,
) -> Injection:
    """The experiment of `--excitation`: the scenario's own multisine output `excitation_text` is d, u is the
    signal connected to `input_text` (which d must reach), nothing is injected; the scenario is loaded again
    with every tick recorded and without metrics and plots."""
    found = multisine_outputs(base)
    if excitation_text not in found:
        has = f"multisine outputs: {', '.join(found)}" if found else "the scenario has no multisine output"
        problem = f"'{excitation_text}' is not the multisine output of a `kind: signals` source; {has}"
        raise _fail(base, "--excitation", problem)
    comp, port = input_port(base, input_text)
    driver = next(
        (f"{c.source}.{c.source_port}" for c in base.connections if (c.target, c.target_port) == (comp, port)), None
    )
    if driver is None:
        problem = f"nothing is connected to {comp}.{port}: with --excitation, u is the signal connected there"
        raise _fail(base, "--input", problem)
    src = excitation_text.partition(".")[0]
    if driver != excitation_text and not _reaches(base, src, driver.partition(".")[0]):
        raise _fail(base, "--excitation", f"{excitation_text} does not reach {comp}.{port} (driven by {driver})")
    added = tuple(f"{key}={_flow(value)}" for key, value in _EXPERIMENT.items())
    scenario = load_scenario(base.file, overrides=[*overrides, *added], controller_dirs=controller_dirs)
    spec = check_multisine(scenario, excitation_text, settle_periods)
    phases, seed = multisine_phases_of(scenario, excitation_text)
    return Injection(scenario, f"{comp}.{port}", driver, None, excitation_text, None, spec, phases, seed, added)


def settings_of(spec: MultisineSignal, settle_periods: int) -> ExcitationSettings:
    """The settings a scenario's multisine amounts to (for the report; the run's length stays the scenario's)."""
    return ExcitationSettings(
        signal="multisine",
        amplitude=spec.amplitude,
        period_s=spec.period_s,
        f_min_hz=spec.f_min_hz,
        f_max_hz=spec.f_max_hz,
        lines_per_decade=spec.lines_per_decade,
        periods=spec.periods_per_realization - settle_periods,
        settle_periods=settle_periods,
        realizations=spec.realizations,
    )
