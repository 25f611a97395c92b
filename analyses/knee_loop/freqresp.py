"""Frequency-response validation of the knee drive's linear model: run a scenario whose PWM carries a periodic
multisine, estimate the plant pwm -> knee angle (and the loop gain) line by line, compare with the model.

Estimator (the generic one, analyses/freqresp/estimate.py): per period, the DFT at each excited line (the
multisine is exactly periodic on the period, so there is no leakage once transients have died). With the
excitation d as instrument, cross-spectra summed over the periods give P = S_d,theta / S_d,pwm and
L = -S_d,c / S_d,pwm (c the controller's share of the PWM, pwm = c + d): the ratio of two H1 estimates,
unbiased in a closed loop where an H1 from pwm to theta would pick up whatever the feedback feeds back (here
the encoder's quantization). Coherence is the magnitude-squared coherence of pwm and theta over the periods;
with several phase realizations, nonlinear distortion lowers it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from analyses.freqresp.analysis import signals_of
from analyses.freqresp.estimate import Comparison, compare, estimate, period_starts
from analyses.freqresp.inject import multisine_outputs, multisine_phases_of
from analyses.knee_loop.loop import (
    build_drive,
    default_operating_point,
    driver,
    find_knee_loop,
    fmu_component,
    scenario_error,
)
from analyses.knee_loop.loop_analysis import PidGains, frequency_response, loop_gain
from controllers.excitation import PlantInputInjection
from orchestrator.scenario import Scenario
from orchestrator.scenario_schema import MultisineSignal
from orchestrator.sources import multisine_lines
from plants.knee_drive_linear import KneeDrive, angle_from_pwm, discrete_cosim, discrete_zoh

# ---------------------------------------------------------------- what the scenario measures


@dataclass(frozen=True)
class Experiment:
    """The signals of a frequency-response scenario, as 'component.port'."""

    excitation: str  # the multisine source output
    spec: MultisineSignal
    phases: np.ndarray  # realizations x lines
    plant_input: str  # what drives the Actuator's pwm
    plant_output: str  # the Leg's knee.phi
    controller_output: str | None  # the command the excitation is added to (loop gain), when injected
    actuator: str
    leg: str


def find_experiment(scenario: Scenario) -> Experiment:
    """The excitation, plant input and output of a scenario; ScenarioError naming the field when one is missing."""
    found = [(*name.split(".", 1), s) for name, s in multisine_outputs(scenario).items()]
    if len(found) != 1:
        problem = "no multisine signal" if not found else f"{len(found)} multisine signals, need exactly one"
        raise scenario_error(
            scenario, ("components",), f"a frequency-response scenario needs one excitation: {problem}"
        )
    src, key, spec = found[0]
    act, leg = fmu_component(scenario, "Actuator"), fmu_component(scenario, "Leg")
    if act is None or leg is None:
        raise scenario_error(scenario, ("components",), "a frequency-response scenario needs an Actuator and a Leg FMU")
    plant_input = driver(scenario, act, "pwm")
    if plant_input is None:
        raise scenario_error(scenario, ("components", act, "inputs"), "the Actuator's pwm must be connected")
    controller_output = None
    block = plant_input.split(".")[0]
    ctrl = scenario.controllers.get(block)
    if ctrl is not None and isinstance(ctrl.controller, PlantInputInjection):
        if driver(scenario, block, "d") != f"{src}.{key}":
            raise scenario_error(scenario, ("connections",), f"{block}.d must be driven by the excitation {src}.{key}")
        controller_output = driver(scenario, block, "u")
    elif plant_input != f"{src}.{key}":
        raise scenario_error(scenario, ("connections",), f"the excitation {src}.{key} does not reach {act}.pwm")
    where = ("components", src, "outputs", key)
    n = spec.period_s / scenario.spec.step_s
    if abs(n - round(n)) > 1e-9 * n:
        raise scenario_error(scenario, (*where, "period_s"), "must be a multiple of step_s")
    if spec.periods_per_realization < 2:
        problem = "must be at least 2: the first period of each realization is its transient"
        raise scenario_error(scenario, (*where, "periods_per_realization"), problem)
    if scenario.n_steps < spec.periods_per_realization * round(n):
        problem = f"shorter than one realization ({spec.periods_per_realization} periods of {spec.period_s} s)"
        raise scenario_error(scenario, ("duration",), problem)
    phases, _ = multisine_phases_of(scenario, f"{src}.{key}")
    return Experiment(f"{src}.{key}", spec, phases, plant_input, f"{leg}.knee.phi", controller_output, act, leg)


# ---------------------------------------------------------------- estimation


@dataclass(frozen=True)
class LineEstimates:
    """Per excited line: frequency, plant and loop-gain estimates, coherences; and how many periods were used."""

    f_hz: np.ndarray
    plant: np.ndarray  # theta / pwm, rad per PWM
    loop: np.ndarray | None  # L = -c / pwm
    coherence: np.ndarray  # gamma² of pwm and theta
    coherence_excitation: np.ndarray  # min of gamma²(d, pwm) and gamma²(d, theta)
    coherence_loop: np.ndarray | None  # gamma² of pwm and the controller's command c
    periods: int
    theta_mean: float  # mean knee angle over the periods used (the operating point), rad


def period_blocks(spec: MultisineSignal, n_per_period: int, n_samples: int) -> list[int]:
    """Start samples of the periods that are used: every period but the first of each realization (its
    transient), within the run."""
    return period_starts(n_per_period, n_samples, spec.periods_per_realization, settle=1)


def estimate_lines(
    signals: dict[str, np.ndarray], experiment: Experiment, step_s: float, n_samples: int | None = None
) -> LineEstimates:
    """Per-line estimates from recorded signals at every tick ('component.port' -> values), by the generic
    estimator (analyses/freqresp/estimate.py) with the excitation as instrument."""
    spec = experiment.spec
    n = round(spec.period_s / step_s)
    k, _ = multisine_lines(spec)
    d = signals[experiment.excitation]
    n_samples = d.size if n_samples is None else n_samples
    starts = period_blocks(spec, n, n_samples)
    if not starts:
        raise ValueError("the run holds no period after the transient one of its realization")
    y = signals[experiment.plant_output]
    feedback = None if experiment.controller_output is None else signals[experiment.controller_output]
    est = estimate(d, signals[experiment.plant_input], {"y": y}, k, spec.period_s, starts, n, feedback)
    response = est.outputs["y"]
    used = np.concatenate([y[s : s + n] for s in starts])
    return LineEstimates(
        f_hz=est.f_hz,
        plant=response.frf,
        loop=est.loop,
        coherence=response.coherence,
        coherence_excitation=response.coherence_excitation,
        coherence_loop=est.coherence_loop,
        periods=est.periods,
        theta_mean=float(used.mean()),
    )


def run_experiment(scenario: Scenario) -> tuple[Experiment, LineEstimates, dict[str, np.ndarray]]:
    """Run the scenario in memory and estimate its lines; the signals are returned for plots."""
    experiment = find_experiment(scenario)
    if scenario.spec.recording.decimation != 1:
        raise scenario_error(
            scenario, ("recording", "decimation"), "a frequency response needs every tick (decimation 1)"
        )
    signals = signals_of(scenario)
    for name in (experiment.excitation, experiment.plant_input, experiment.plant_output, experiment.controller_output):
        if name is not None and name not in signals:
            raise scenario_error(scenario, ("recording", "select"), f"the frequency response needs {name} recorded")
    return experiment, estimate_lines(signals, experiment, scenario.spec.step_s), signals


# ---------------------------------------------------------------- comparison with a model


def rad_per_s(f_hz: np.ndarray) -> np.ndarray:
    return 2.0 * math.pi * f_hz


# ---------------------------------------------------------------- validation of the linear model


@dataclass(frozen=True)
class Validation:
    """A frequency-response run against the linear models built from the same scenario."""

    experiment: Experiment
    estimates: LineEstimates
    drive: KneeDrive  # linearized at the run's mean knee angle
    step_s: float
    model_plant: np.ndarray  # discrete co-simulation model at the lines
    model_zoh: np.ndarray  # ZOH of the continuous plant at the lines
    model_loop: np.ndarray | None
    plant: Comparison
    zoh: Comparison
    loop: Comparison | None
    loop_gains: PidGains | None  # the PID around the injection, for the loop-gain model
    loop_delay: int

    @property
    def acceptance_hz(self) -> float:
        """The band the model is held to: up to a tenth of the communication rate, 1 / (10 H)."""
        return 1.0 / (10.0 * self.step_s)

    def summary(self) -> dict[str, Any]:
        f_acc = self.acceptance_hz
        est = self.estimates
        keep = est.f_hz <= f_acc * (1 + 1e-12)
        out: dict[str, Any] = {
            "excitation": self.experiment.excitation,
            "periods_used": est.periods,
            "theta_mean_deg": math.degrees(est.theta_mean),
            "acceptance_band_hz": [float(est.f_hz.min()), f_acc],
            "plant": self.plant.within(f_acc).summary(),
            "plant_min_coherence": float(est.coherence[keep].min()),
            "excitation_min_coherence": float(est.coherence_excitation[keep].min()),
            "zoh_model_plant": self.zoh.within(f_acc).summary(),
        }
        if self.loop is not None:
            out["loop_gain"] = self.loop.within(f_acc).summary()
        return out


def validate(scenario: Scenario) -> Validation:
    """Run a frequency-response scenario and compare it with the co-simulation model (and the ZOH model, and
    the loop gain when a PID closes the loop around the injection)."""
    experiment, est, _ = run_experiment(scenario)
    loop = find_knee_loop(scenario, need_pid=False)
    _, thigh = default_operating_point(scenario, loop)
    drive = build_drive(scenario, loop, est.theta_mean, thigh)
    H = scenario.spec.step_s
    w = rad_per_s(est.f_hz)
    cosim = discrete_cosim(drive, H)
    model_plant = frequency_response(angle_from_pwm(cosim), w)
    model_zoh = frequency_response(angle_from_pwm(discrete_zoh(drive, H)), w)
    model_loop = loop_cmp = None
    if est.loop is not None and loop.gains is not None:
        model_loop = frequency_response(loop_gain(angle_from_pwm(cosim), loop.gains, loop.delay_samples), w)
        loop_cmp = compare(est.f_hz, est.loop, model_loop)
    return Validation(
        experiment,
        est,
        drive,
        H,
        model_plant,
        model_zoh,
        model_loop,
        compare(est.f_hz, est.plant, model_plant),
        compare(est.f_hz, est.plant, model_zoh),
        loop_cmp,
        loop.gains,
        loop.delay_samples,
    )
