"""`kneecosim analyze`: the linear knee loop of a scenario — margins, bandwidth and step figures of its PID and
of a PID retuned for margin targets — plus the frequency-response validation of the model, written to
results/<scenario name>_analysis/ (analysis.json, bode.png, step.png, freqresp.png, freqresp.csv)."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from analyses.knee_loop.freqresp import Validation, validate
from analyses.knee_loop.loop import KneeLoop, build_drive, default_operating_point, find_knee_loop, fmu_component
from analyses.knee_loop.loop_analysis import LoopReport, TuningTargets, analyze_loop, tune_pid
from analyses.knee_loop.plots import plot_bode, plot_freqresp, plot_steps
from orchestrator import paths
from orchestrator.errors import ScenarioError
from orchestrator.result_folder import claim
from orchestrator.scenario import Scenario, load_scenario
from orchestrator.scenario_schema import MultisineSignal, SignalSourceConfig
from plants.knee_drive_linear import NEGLECTED, STATES, KneeDrive, continuous, discrete_cosim

#: The validation experiment for scenarios that carry no excitation of their own.
DEFAULT_VALIDATION = paths.ROOT / "scenarios" / "prosthesis_freqresp.yaml"
#: Leg parameters that set the validation's own operating point, not the plant.
_OPERATING_POINT_PARAMETERS = {"init_from_reference", "phi_start", "w_start"}


@dataclass(frozen=True)
class AnalysisOptions:
    """CLI options; degrees at this edge only."""

    theta0_deg: float | None = None  # default: the Leg's phi_start, or 30 deg when it starts from a reference
    thigh_deg: float | None = None  # default: the Leg's constant thigh.phi, or 0
    pm_deg: float = 60.0
    gm_db: float = 10.0
    step_deg: float = 5.0
    pwm_max: float | None = None  # None: the Actuator's pwm_full_scale
    validation: Path | None = None  # default: the scenario itself when it has a multisine, else DEFAULT_VALIDATION
    validate: bool = True
    controller_dirs: tuple[Path, ...] = ()  # --controllers: also for the validation scenario's controllers


@dataclass(frozen=True)
class AnalysisOutcome:
    output_dir: Path
    summary: dict[str, Any]


def has_excitation(scenario: Scenario) -> bool:
    """Whether the scenario carries a multisine, i.e. is a frequency-response experiment itself."""
    return any(
        isinstance(s, MultisineSignal)
        for c in scenario.spec.components.values()
        if isinstance(c, SignalSourceConfig)
        for s in c.outputs.values()
    )


def _report(report: LoopReport, drive: KneeDrive, loop: KneeLoop, H: float) -> dict[str, Any]:
    """One PID's figures; step peaks include the holding PWM and current the step starts from."""
    g, m = report.gains, report.margins
    out: dict[str, Any] = {
        "Kp": g.Kp,
        "Ki": g.Ki,
        "Kd": g.Kd,
        "gain_margin_db": m.gain_margin_db,
        "phase_margin_deg": m.phase_margin_deg,
        "crossover_hz": m.crossover_hz,
        "phase_crossover_hz": m.phase_crossover_hz,
        "stable": m.stable,
        "bandwidth_hz": report.bandwidth_hz,
        "step_deg": math.degrees(report.step_rad),
        "rise_time_s": report.rise_time_s,
        "overshoot_pct": report.overshoot_pct,
        "settling_time_s": report.settling_time_s,
        "step_peak_pwm": report.peak_pwm + abs(drive.pwm0),
        "step_peak_current_a": report.peak_current_a + abs(drive.i0),
        # the largest step whose linear response keeps within the current limit
        "step_deg_within_current_limit": math.degrees(report.step_rad)
        * max(drive.I_max - abs(drive.i0), 0.0)
        / report.peak_current_a,
    }
    if loop.encoder_bits is not None:
        # one encoder count q moves the next PWM by C_y's first sample (Kp + Ki H + Kd / H) q
        q = 2.0 * math.pi / 2**loop.encoder_bits
        out["pwm_per_encoder_count"] = (g.Kp + g.Ki * H + g.Kd / H) * q
    return out


def _model(drive: KneeDrive, H: float) -> dict[str, Any]:
    """The model's structure and coefficients (poles as [real, imaginary])."""
    poles = np.linalg.eigvals(np.asarray(continuous(drive).A))
    dc = float(np.asarray(continuous(drive)[0, 0].dcgain()))
    return {
        "states": list(STATES),
        "discrete_states": [
            *STATES,
            "tau_prev: knee.tau of the last step, N.m (Jacobi: Actuator sees Leg's old knee.a)",
        ],
        "neglects": list(NEGLECTED),
        "step_s": H,
        "ratio_N": drive.N,
        "ratio_slope_dN_per_rad": drive.dN,
        "J_total_kg_m2": drive.J_total,
        "J_reflected_kg_m2": drive.J_reflected,
        "K_gravity_nm_per_rad": drive.K_gravity,
        "K_ratio_nm_per_rad": drive.K_ratio,
        "B_emf_nms_per_rad": drive.B_emf,
        "B_friction_nms_per_rad": drive.B_friction,
        "B_efficiency_nms_per_rad": drive.B_efficiency,
        "B_passive_nms_per_rad": drive.b_passive,
        "continuous_poles_rad_per_s": [[float(p.real), float(p.imag)] for p in sorted(poles, key=lambda x: x.real)],
        "dc_gain_rad_per_pwm": dc,
        "pwm_per_knee_speed_s_per_rad": drive.pwm_per_knee_speed,
    }


def _validation_scenario(scenario: Scenario, loop: KneeLoop, options: AnalysisOptions) -> Scenario | None:
    """The frequency-response scenario, with the analyzed plant's Actuator and Leg parameters applied."""
    if not options.validate:
        return None
    if options.validation is None and has_excitation(scenario):
        return scenario
    path = options.validation or DEFAULT_VALIDATION
    if Path(path).resolve() == Path(scenario.file).resolve():
        return scenario
    base = load_scenario(path, controller_dirs=list(options.controller_dirs))
    act, leg = fmu_component(base, "Actuator"), fmu_component(base, "Leg")
    if act is None or leg is None:
        raise ScenarioError(str(path), "components", "the validation scenario needs an Actuator and a Leg FMU")
    sets = [f"{act}.{k}={json.dumps(v)}" for k, v in scenario.fmus[loop.actuator].parameters.items()]
    sets += [
        f"{leg}.{k}={json.dumps(v)}"
        for k, v in scenario.fmus[loop.leg].parameters.items()
        if k not in _OPERATING_POINT_PARAMETERS
    ]
    return load_scenario(path, overrides=sets, controller_dirs=list(options.controller_dirs))


def _write_lines(validation: Validation, path: Path) -> None:
    est = validation.estimates
    with path.open("w", newline="", encoding="utf-8") as fh:
        out = csv.writer(fh)
        out.writerow(
            ["f_hz", "plant_db", "plant_deg", "model_db", "model_deg", "error_db", "error_deg", "coherence"]
            + (["loop_error_db", "loop_error_deg"] if validation.loop is not None else [])
        )
        for j, f in enumerate(est.f_hz):
            row = [
                f,
                20 * math.log10(abs(est.plant[j])),
                math.degrees(np.angle(est.plant[j])),
                20 * math.log10(abs(validation.model_plant[j])),
                math.degrees(np.angle(validation.model_plant[j])),
                validation.plant.error_db[j],
                validation.plant.error_deg[j],
                est.coherence[j],
            ]
            if validation.loop is not None:
                row += [validation.loop.error_db[j], validation.loop.error_deg[j]]
            out.writerow([f"{v:.6g}" for v in row])


def _check_options(scenario: Scenario, options: AnalysisOptions) -> None:
    checks = (
        ("--pm-deg", options.pm_deg, 0.0 < options.pm_deg < 90.0, "must lie in (0, 90) deg"),
        ("--gm-db", options.gm_db, 0.0 < options.gm_db < 60.0, "must lie in (0, 60) dB"),
        ("--step-deg", options.step_deg, 0.0 < options.step_deg <= 90.0, "must lie in (0, 90] deg"),
    )
    for flag, value, ok, problem in checks:
        if not (ok and math.isfinite(value)):
            raise ScenarioError(str(scenario.file), flag, f"{value:g} {problem}")


def output_folder(scenario: Scenario) -> Path:
    """results/<scenario name>_analysis, next to where the scenario's runs go."""
    return scenario.output_dir.parent / f"{scenario.output_dir.name}_analysis"


def _operating_point(scenario: Scenario, loop: KneeLoop, options: AnalysisOptions) -> tuple[float, float]:
    theta0, thigh = default_operating_point(scenario, loop)
    if options.theta0_deg is not None:
        theta0 = math.radians(options.theta0_deg)
    if options.thigh_deg is not None:
        thigh = math.radians(options.thigh_deg)
    return theta0, thigh


def _summary(
    scenario: Scenario,
    loop: KneeLoop,
    drive: KneeDrive,
    targets: TuningTargets,
    reports: tuple[LoopReport, LoopReport],
    validation: tuple[Scenario, Validation] | None,
) -> dict[str, Any]:
    H = scenario.spec.step_s
    return {
        "scenario": scenario.spec.name,
        "operating_point": {
            "theta0_deg": math.degrees(drive.theta0),
            "thigh_deg": math.degrees(drive.thigh_phi),
            "holding_torque_nm": drive.tau_hold,
            "holding_current_a": drive.i0,
            "holding_pwm": drive.pwm0,
        },
        "model": _model(drive, H),
        "loop": {"pid": loop.pid, "measurement_delay_samples": loop.delay_samples, "encoder_bits": loop.encoder_bits},
        "targets": {
            "phase_margin_deg": targets.phase_margin_deg,
            "gain_margin_db": targets.gain_margin_db,
            "step_deg": math.degrees(targets.step_rad),
            "pwm_max": targets.pwm_max,
            "integral_ratio": targets.integral_ratio,
        },
        "pid_scenario": _report(reports[0], drive, loop, H),
        "pid_retuned": _report(reports[1], drive, loop, H),
        "validation": None if validation is None else {"scenario": validation[0].spec.name, **validation[1].summary()},
    }


def analyze(
    scenario: Scenario, options: AnalysisOptions, output_dir: Path | None = None, wait: bool = False
) -> AnalysisOutcome:
    """Build the model, analyze the scenario's PID and a retuned one, validate, write the folder atomically
    (claimed before anything is computed, so a folder that may not be written is refused at once)."""
    _check_options(scenario, options)
    out = output_dir or output_folder(scenario)
    origin = "--out" if output_dir is not None else f"{scenario.output_origin} + '_analysis'"
    with claim(out, origin, "analysis", [scenario.file], wait=wait) as folder:
        summary = _analyze_into(scenario, options, folder.partial)
        written = folder.commit()
    return AnalysisOutcome(written, summary)


def _analyze_into(scenario: Scenario, options: AnalysisOptions, folder: Path) -> dict[str, Any]:
    loop = find_knee_loop(scenario)
    assert loop.gains is not None
    drive = build_drive(scenario, loop, *_operating_point(scenario, loop, options))
    plant = discrete_cosim(drive, scenario.spec.step_s)
    full = drive.pwm_full_scale
    pwm_max = full if options.pwm_max is None else options.pwm_max
    if not (0.0 < pwm_max <= full and math.isfinite(pwm_max)):
        problem = f"{pwm_max:g} must lie in (0, {full:g}] PWM (the Actuator's pwm_full_scale)"
        raise ScenarioError(str(scenario.file), "--pwm-max", problem)
    targets = TuningTargets(
        phase_margin_deg=options.pm_deg,
        gain_margin_db=options.gm_db,
        step_rad=math.radians(options.step_deg),
        pwm_max=pwm_max,
    )
    try:
        tuned = tune_pid(plant, loop.delay_samples, targets)
    except ValueError as exc:
        raise ScenarioError(str(scenario.file), "--pm-deg/--gm-db/--step-deg/--pwm-max", str(exc)) from None
    reports = (
        analyze_loop(plant, loop.gains, loop.delay_samples, targets.step_rad),
        analyze_loop(plant, tuned.gains, loop.delay_samples, targets.step_rad),
    )
    experiment = _validation_scenario(scenario, loop, options)
    validation = None if experiment is None else (experiment, validate(experiment))
    summary = _summary(scenario, loop, drive, targets, reports, validation)
    labelled = [("scenario PID", reports[0]), ("retuned PID", reports[1])]
    plot_bode(plant, labelled, loop.delay_samples, folder / "bode.png")
    plot_steps(plant, labelled, loop.delay_samples, folder / "step.png")
    if validation is not None:
        plot_freqresp(validation[1], folder / "freqresp.png")
        _write_lines(validation[1], folder / "freqresp.csv")
    text = json.dumps(_finite(summary), indent=2, sort_keys=True, allow_nan=False) + "\n"
    (folder / "analysis.json").write_text(text, encoding="utf-8")
    return summary


def _finite(value: Any) -> Any:
    """JSON-ready: numpy scalars as Python numbers, nan as null and infinities as "inf"/"-inf" strings."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    return value
