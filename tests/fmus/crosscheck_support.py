"""Test support for the FMU tests (`from crosscheck_support import ...`): step one FMU with the same inputs
under other masters — fmpy.simulate_fmu, libcosim — and a plain FmuHandle loop, to check that a result does
not depend on who steps the FMU.

Common semantics: at t_k = k*H the master sets u(t_k), calls doStep(t_k, H) and reads the outputs
at t_k + H. Each runner returns the outputs at t_1 .. t_n as rows (n = len(samples) - 1).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu

from plants.fmu import FmuHandle

StartValue = float | int | bool


def run_loop(
    fmu: Path,
    start: Mapping[str, StartValue],
    inputs: Sequence[str],
    samples: np.ndarray,
    outputs: Sequence[str],
    h: float,
    include_initial: bool = False,
) -> np.ndarray:
    """The plain master: FmuHandle push / do_step / pull (with include_initial, row 0 is t_0)."""
    with FmuHandle(fmu, "loop") as handle:
        handle.set_values(start)
        u, y = handle.buffer(inputs), handle.buffer(outputs)
        u.values[:] = samples[0]
        handle.push(u)
        handle.initialize(0.0, stop_time=(samples.shape[0] - 1) * h)
        rows = [handle.pull(y).copy()] if include_initial else []
        for k in range(samples.shape[0] - 1):
            u.values[:] = samples[k]
            handle.push(u)
            handle.do_step(k * h, h)
            rows.append(handle.pull(y).copy())
    return np.array(rows)


def zero_order_hold_table(fmu: Path, inputs: Sequence[str], samples: np.ndarray, h: float) -> np.ndarray:
    """fmpy input table holding u(t_k) over [t_k, t_k+1): fmpy interpolates linearly between rows and
    takes the value after the event at a repeated time, so every t_k > 0 appears twice (old, new)."""
    md = read_model_description(str(fmu))
    real_inputs = [v.name for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    starts = {v.name: float(v.start or 0.0) for v in md.modelVariables if v.name in real_inputs}
    t = np.arange(samples.shape[0]) * h
    table = np.zeros(2 * samples.shape[0] - 1, dtype=[("time", np.float64)] + [(n, np.float64) for n in real_inputs])
    table["time"][0], table["time"][1::2], table["time"][2::2] = t[0], t[1:], t[1:]
    for name in real_inputs:
        table[name] = starts[name]
    for j, name in enumerate(inputs):
        table[name][0] = samples[0, j]
        table[name][1::2] = samples[:-1, j]
        table[name][2::2] = samples[1:, j]
    return table


def run_fmpy(
    fmu: Path,
    start: Mapping[str, StartValue],
    inputs: Sequence[str],
    samples: np.ndarray,
    outputs: Sequence[str],
    h: float,
) -> np.ndarray:
    """fmpy.simulate_fmu with a zero-order-hold input table."""
    n = samples.shape[0] - 1
    result = simulate_fmu(
        str(fmu),
        fmi_type="CoSimulation",
        start_values=dict(start),
        input=zero_order_hold_table(fmu, inputs, samples, h),
        output=list(outputs),
        output_interval=h,
        stop_time=n * h,
    )
    return np.column_stack([result[name] for name in outputs])[1:]


def run_libcosim(
    fmu: Path,
    start: Mapping[str, StartValue],
    inputs: Sequence[str],
    samples: np.ndarray,
    outputs: Sequence[str],
    h: float,
) -> np.ndarray:
    """libcosim fixed-step execution: an override manipulator sets u(t_k) before each single step,
    a last-value observer reads the outputs. libcosim cannot set Enumeration variables."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    md = read_model_description(str(fmu))
    variables = {v.name: v for v in md.modelVariables}
    execution = CosimExecution.from_step_size(round(h * 1e9))
    index = execution.add_local_slave(CosimLocalSlave(fmu_path=str(fmu), instance_name="x"))
    manipulator = CosimManipulator.create_override()
    observer = CosimObserver.create_last_value()
    if not (execution.add_manipulator(manipulator) and execution.add_observer(observer)):
        raise RuntimeError("libcosim: could not add the manipulator or observer")
    setters = {
        "Real": (execution.real_initial_value, float),
        "Integer": (execution.integer_initial_value, int),
        "Boolean": (execution.boolean_initial_value, bool),
    }
    for name, value in start.items():
        var = variables[name]
        setter = setters.get(var.type)
        if setter is None or not setter[0](index, int(var.valueReference), setter[1](value)):
            raise RuntimeError(f"libcosim cannot set {name} ({var.type})")
    in_vrs = [int(variables[n].valueReference) for n in inputs]
    out_vrs = [int(variables[n].valueReference) for n in outputs]
    rows = []
    for k in range(samples.shape[0] - 1):
        manipulator.slave_real_values(index, in_vrs, [float(x) for x in samples[k]])
        if not execution.step(1):
            raise RuntimeError(f"libcosim step {k} failed")
        rows.append(observer.last_real_values(index, out_vrs))
    return np.array(rows)
