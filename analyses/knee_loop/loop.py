"""Where a scenario's knee position loop is: the Actuator and Leg FMUs, the PID and its measurement path, and
the operating point; and the linear drive model built from their parameters (plants/knee_drive_linear.py).

The linear co-simulation model covers the wiring of scenarios/prosthesis_treadmill.yaml: Jacobi, every block
at the base step, leg.knee.a -> act.knee.a evaluated one step late, the PID reading either Leg's knee angle
(no delay) or the Sensors encoder sampled at the base rate (one sample of latency). Anything else is refused
with the field that differs.
"""

from __future__ import annotations

from dataclasses import dataclass

from fmpy import read_model_description

from analyses.freqresp.inject import scenario_error
from analyses.knee_loop.loop_analysis import PidGains
from orchestrator.scenario import Scenario
from orchestrator.scenario_schema import parse_connection
from plants.fmu import FmuError
from plants.knee_drive_linear import KneeDrive, fmu_parameters, knee_drive


def fmu_component(scenario: Scenario, model: str) -> str | None:
    """The one FMU component of a model ('Actuator', 'Leg', 'Sensors'), by the model name of its description."""
    names = [n for n, f in scenario.fmus.items() if read_model_description(str(f.path)).modelName == model]
    if len(names) > 1:
        raise scenario_error(scenario, ("components", names[1]), f"more than one {model} FMU ({', '.join(names)})")
    return names[0] if names else None


def driver(scenario: Scenario, target: str, port: str) -> str | None:
    """'component.port' connected to target.port, or None."""
    for c in scenario.connections:
        if c.target == target and c.target_port == port:
            return f"{c.source}.{c.source_port}"
    return None


@dataclass(frozen=True)
class KneeLoop:
    """Component names and what the loop model needs from the scenario."""

    actuator: str
    leg: str
    pid: str | None
    gains: PidGains | None  # class defaults + scenario parameters
    delay_samples: int  # of the PID's knee-angle measurement
    sensors: str | None  # the Sensors FMU the PID reads, if any
    encoder_bits: int | None


def _measurement(scenario: Scenario, pid: str, leg: str) -> tuple[int, str | None, int | None]:
    source = driver(scenario, pid, "knee.phi")
    where = ("components", pid)
    if source == f"{leg}.knee.phi":
        return 0, None, None
    sensors = fmu_component(scenario, "Sensors")
    if sensors is None or source != f"{sensors}.encoder.phi":
        raise scenario_error(scenario, where, f"{pid}.knee.phi must come from {leg}.knee.phi or a Sensors encoder")
    params = fmu_parameters(scenario.fmus[sensors].path, scenario.fmus[sensors].parameters)
    ticks = float(params["encoder.rate"]) * scenario.spec.step_s
    if abs(ticks - 1.0) > 1e-9 or scenario.periods[sensors] != 1:
        raise scenario_error(
            scenario,
            ("components", sensors, "parameters"),
            "the encoder must sample once per step_s (one-sample latency)",
        )
    return 1, sensors, int(params["encoder.bits"])


def find_knee_loop(scenario: Scenario, need_pid: bool = True) -> KneeLoop:
    """The loop's components; ScenarioError naming the field when the scenario is outside the model."""
    act, leg = fmu_component(scenario, "Actuator"), fmu_component(scenario, "Leg")
    if act is None or leg is None:
        raise scenario_error(scenario, ("components",), "the knee loop needs an Actuator and a Leg FMU")
    spec = scenario.spec
    if spec.algorithm.kind != "jacobi":
        raise scenario_error(scenario, ("algorithm", "kind"), "the linear co-simulation model covers jacobi only")
    broken = {parse_connection(c)[:4] for c in spec.break_loops_at}
    if (leg, "knee.a", act, "knee.a") not in broken:
        raise scenario_error(scenario, ("break_loops_at",), f"the model needs '{leg}.knee.a -> {act}.knee.a' here")
    for name in (act, leg):
        if scenario.periods[name] != 1:
            raise scenario_error(scenario, ("components", name, "period_s"), "must equal step_s for the loop model")
    pids = [n for n, c in scenario.controllers.items() if {"Kp", "Ki", "Kd"} <= set(c.controller.values)]
    if len(pids) > 1:
        raise scenario_error(scenario, ("components", pids[1]), f"more than one PID controller ({', '.join(pids)})")
    if not pids:
        if need_pid:
            raise scenario_error(scenario, ("components",), "no PID controller (a class with Kp, Ki, Kd parameters)")
        return KneeLoop(act, leg, None, None, 0, None, None)
    pid = pids[0]
    if scenario.periods[pid] != 1:
        raise scenario_error(scenario, ("components", pid, "period_s"), "must equal step_s for the loop model")
    values = scenario.controllers[pid].controller.values
    delay, sensors, bits = _measurement(scenario, pid, leg)
    return KneeLoop(act, leg, pid, PidGains(values["Kp"], values["Ki"], values["Kd"]), delay, sensors, bits)


def default_operating_point(scenario: Scenario, loop: KneeLoop) -> tuple[float, float]:
    """(theta0, thigh_phi): the Leg's phi_start when it starts there, else (a Leg that follows a gait reference)
    the Actuator's phi_nominal, the angle its pwm_per_knee_speed (the Kv a scenario may take) is defined at;
    and the Leg's constant thigh.phi input (else 0, vertical)."""
    leg, act = scenario.fmus[loop.leg], scenario.fmus[loop.actuator]
    params = fmu_parameters(leg.path, leg.parameters)
    if params["init_from_reference"]:
        theta0 = float(fmu_parameters(act.path, act.parameters)["phi_nominal"])
    else:
        theta0 = float(params["phi_start"])
    return theta0, float(leg.inputs.get("thigh.phi", 0.0))


def build_drive(scenario: Scenario, loop: KneeLoop, theta0: float, thigh_phi: float) -> KneeDrive:
    """The linear drive at the operating point from the scenario's Actuator and Leg parameters."""
    act, leg = scenario.fmus[loop.actuator], scenario.fmus[loop.leg]
    try:
        return knee_drive(
            act.path,
            leg.path,
            theta0=theta0,
            thigh_phi=thigh_phi,
            actuator_parameters=act.parameters,
            leg_parameters=leg.parameters,
        )
    except (ValueError, FmuError) as exc:
        raise scenario_error(scenario, ("components", loop.leg), str(exc)) from None
