"""Acceptance: Leg.fmu stepped by a plain FmuHandle loop, by fmpy.simulate_fmu and by libcosim gives the
same outputs (within 1e-9) for the same inputs and step.

The common step semantics: at communication point t_k the master sets the input samples u(t_k), then
calls doStep(t_k, H); the outputs read afterwards belong to t_k + H. `reference_loop` is that master in
a dozen lines; other masters (the orchestrator's) are compared against it with `max_abs_difference`.
"""

from __future__ import annotations

import math
import re
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pytest
import yaml
from crosscheck_support import run_libcosim, run_loop, zero_order_hold_table
from fmpy import read_model_description, simulate_fmu
from fmpy.simulation import Input

H = 1e-3
N_STEPS = 2000  # 2 s
TOL = 1e-9

# Prosthesis rig: driven thigh, device torque, released off the reference.
PARAMETERS: dict[str, float | int | bool] = {"mode": 2, "init_from_reference": False, "phi_start": 0.3, "w_start": 0.0}
INPUTS = ("thigh.phi", "thigh.w", "thigh.a", "thigh.j", "tau_device")
OUTPUTS = ("knee.phi", "knee.w")


def input_samples(n_steps: int = N_STEPS, step: float = H) -> np.ndarray:
    """u(t_k) for k = 0..n: thigh sinusoid with exact derivatives, square-wave device torque (period 0.274 s)."""
    t = np.arange(n_steps + 1) * step
    w = 2.0 * math.pi * 0.9
    tau = np.where(np.floor(t / 0.137) % 2 == 0, 8.0, -5.0)
    return np.column_stack(
        [0.4 * np.sin(w * t), 0.4 * w * np.cos(w * t), -0.4 * w**2 * np.sin(w * t), -0.4 * w**3 * np.cos(w * t), tau]
    )


def reference_loop(
    fmu: Path,
    parameters: Mapping[str, float | int | bool | str],
    inputs: Sequence[str],
    samples: np.ndarray,
    outputs: Sequence[str],
    step: float = H,
) -> np.ndarray:
    """The plain master (set u(t_k), doStep(t_k, H), read outputs); rows are t_0 .. t_n (t_k = k * H)."""
    return run_loop(fmu, parameters, inputs, samples, outputs, step, include_initial=True)


def max_abs_difference(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per-column largest |a - b| of two output tables of the same shape."""
    assert a.shape == b.shape, (a.shape, b.shape)
    return np.max(np.abs(a - b), axis=0)


@pytest.fixture(scope="module")
def samples() -> np.ndarray:
    return input_samples()


@pytest.fixture(scope="module")
def reference(leg_fmu: Path, samples: np.ndarray) -> np.ndarray:
    return reference_loop(leg_fmu, PARAMETERS, INPUTS, samples, OUTPUTS)


def test_comparison_detects_a_one_step_input_lag(leg_fmu: Path, samples: np.ndarray, reference: np.ndarray) -> None:
    """The 1e-9 criterion is discriminating: applying u(t_{k-1}) instead of u(t_k) differs by far more."""
    lagged = np.vstack([samples[:1], samples[:-1]])
    diff = max_abs_difference(reference_loop(leg_fmu, PARAMETERS, INPUTS, lagged, OUTPUTS), reference)
    assert np.all(diff > 1e-4), diff
    assert np.ptp(reference[:, 0]) > 0.2  # a lively trajectory, not a knee at rest


# ---------------------------------------------------------------- fmpy.simulate_fmu


def test_fmpy_simulate_fmu_matches_reference_loop(leg_fmu: Path, samples: np.ndarray, reference: np.ndarray) -> None:
    """fmpy.simulate_fmu with a zero-order-hold input table gives the reference outputs within 1e-9."""
    result = simulate_fmu(
        str(leg_fmu),
        fmi_type="CoSimulation",
        start_values=dict(PARAMETERS),
        input=zero_order_hold_table(leg_fmu, INPUTS, samples, H),
        output=[*OUTPUTS, "tau_device_applied", "shank.phi"],
        output_interval=H,
        stop_time=N_STEPS * H,
    )
    np.testing.assert_array_equal(result["time"], np.arange(N_STEPS + 1) * H)  # one row per communication point
    # fmpy really applied u(t_k) over the step t_k -> t_k + H: the device torque the FMU used over the
    # step ending at t_(k+1) is the sample at t_k, and the shank angle at t_(k+1) is the thigh extrapolated
    # from t_k over H.
    np.testing.assert_array_equal(result["tau_device_applied"][1:], samples[:-1, 4])
    phi, w, a, j = samples[:-1, 0], samples[:-1, 1], samples[:-1, 2], samples[:-1, 3]
    thigh_end = phi + H * (w + H * (0.5 * a + H * j / 6.0))
    np.testing.assert_allclose(result["shank.phi"][1:] + result["knee.phi"][1:], thigh_end, rtol=0, atol=1e-14)
    got = np.column_stack([result[n] for n in OUTPUTS])
    diff = max_abs_difference(got, reference)
    assert np.all(diff < TOL), diff


def test_fmpy_point_samples_are_not_a_hold(leg_fmu: Path, samples: np.ndarray) -> None:
    """Why the table repeats time rows: fmpy interpolates continuous inputs linearly between rows."""
    md = read_model_description(str(leg_fmu))
    t = np.arange(3) * H
    table = np.array([(t[k], float(k)) for k in range(3)], dtype=[("time", np.float64), ("tau_device", np.float64)])
    values, _ = Input.interpolate(time=0.5 * H, t=table["time"], table=np.stack([table["tau_device"]]))
    assert values[0] == pytest.approx(0.5)  # halfway between rows: a ramp, not a hold
    hold = zero_order_hold_table(leg_fmu, INPUTS, samples[:3], H)
    col = np.stack([hold["thigh.phi"]])
    for k in range(2):  # inside a step the held table keeps u(t_k); at t_k it switches to the new value
        mid, _ = Input.interpolate(time=(k + 0.5) * H, t=hold["time"], table=col)
        at, _ = Input.interpolate(time=(k + 1) * H, t=hold["time"], table=col, after_event=True)
        assert mid[0] == samples[k, 0] and at[0] == samples[k + 1, 0]
    assert samples[1, 0] != samples[0, 0]
    assert md.coSimulation.canInterpolateInputs is False


# ---------------------------------------------------------------- libcosim (libcosimpy)


def integer_mode_copy(fmu: Path, target: Path) -> Path:
    """Leg.fmu with `mode` declared Integer instead of Enumeration (same binary, same value reference).

    libcosim (FMI Library) skips Enumeration variables ("FMI 2.0 Enumeration variable type not
    supported, variable with name mode will be ignored"), so `mode` cannot be set on the original.
    Leg's fmi2SetInteger accepts the value reference as Integer or Enumeration alike.
    """
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                text, n = re.subn(r'<Enumeration declaredType="Leg\.Mode"', "<Integer", data.decode("utf-8"))
                assert n == 1, "the mode declaration changed: update integer_mode_copy"
                data = text.encode("utf-8")
            dst.writestr(item, data)
    return target


def test_libcosim_ignores_enumeration_mode(leg_fmu: Path, samples: np.ndarray) -> None:
    """libcosim cannot set the Enumeration `mode` of the shipped Leg.fmu (why the Integer copy exists)."""
    pytest.importorskip("libcosimpy")
    with pytest.raises(RuntimeError, match="cannot set mode"):
        run_libcosim(leg_fmu, PARAMETERS, INPUTS, samples[:3], OUTPUTS, H)


def test_libcosim_matches_reference_loop(
    leg_fmu: Path, samples: np.ndarray, reference: np.ndarray, tmp_path: Path
) -> None:
    """libcosim stepping the (Integer-mode) Leg.fmu gives the reference outputs within 1e-9."""
    pytest.importorskip("libcosimpy")
    got = run_libcosim(integer_mode_copy(leg_fmu, tmp_path / "Leg.fmu"), PARAMETERS, INPUTS, samples, OUTPUTS, H)
    diff = max_abs_difference(got, reference[1:])
    assert np.all(diff < TOL), diff


# ---------------------------------------------------------------- the orchestrator's master


def test_orchestrator_master_matches_reference_loop(tmp_path: Path, samples: np.ndarray, reference: np.ndarray) -> None:
    """kneecosim's FixedStepMaster, fed the same inputs by a signal source, gives the reference
    outputs within 1e-9 at every communication point (and so fmpy's and libcosim's too)."""
    from orchestrator.master import run_master
    from orchestrator.scenario import load_scenario

    w = 2.0 * math.pi * 0.9
    thigh = {
        name: {"type": "sine", "unit": unit, "amplitude": 0.4, "frequency_hz": 0.9, "derivative": order}
        for order, (name, unit) in enumerate((("phi", "rad"), ("w", "rad/s"), ("a", "rad/s2"), ("j", "rad/s3")))
    }
    scenario = {
        "name": "step_semantics",
        "step_s": H,
        "duration": {"seconds": N_STEPS * H},
        "components": {
            "u": {
                "kind": "signals",
                "outputs": {
                    **{f"thigh_{k}": v for k, v in thigh.items()},
                    "tau": {"type": "square", "unit": "N.m", "high": 8.0, "low": -5.0, "period_s": 0.274},
                },
            },
            "leg": {
                "kind": "fmu",
                "fmu": "Leg",
                "parameters": {"mode": "prosthesis", "init_from_reference": False, "phi_start": 0.3, "w_start": 0.0},
                "inputs": {n: 0.0 for n in ("ref.phi", "ref.w", "ref.a", "ref.j", "ref.tau", "K_h", "B_h", "J_device")},
            },
        },
        "connections": [f"u.thigh_{k} -> leg.thigh.{k}" for k in thigh] + ["u.tau -> leg.tau_device"],
    }
    path = tmp_path / "step_semantics.yaml"
    path.write_text(yaml.safe_dump(scenario))
    result = run_master(load_scenario(path, output_dir=tmp_path / "out"))
    assert result.error is None
    ports, values = result.channels["leg"]
    names = [p.name for p in ports]
    got = values[:, [names.index(n) for n in OUTPUTS]]
    source_ports, source_values = result.channels["u"]
    # the master's signal source reproduces the samples the other masters were given
    column = {p.name: source_values[:, k] for k, p in enumerate(source_ports)}
    np.testing.assert_allclose(column["thigh_phi"], samples[:, 0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(column["thigh_j"], samples[:, 3], rtol=0, atol=1e-12 * 0.4 * w**3)
    np.testing.assert_array_equal(column["tau"], samples[:, 4])
    diff = max_abs_difference(got, reference)
    assert np.all(diff < TOL), diff
