"""Sample timing, seeded noise and fault modes of Sensors.fmu (fmus/Sensors/README.md): one-sample latency,
zero-order hold at rates different from the communication step, drift-free sample clocks, reproducible noise
streams, and the dropout / stuck / bias faults of every sensor."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu
from fmu_support import built_fmu
from fourbar_support import RANGE, pin_distances

from orchestrator import paths
from plants.fmu import FmuHandle

H = 1e-3
Value = float | int | bool
DEG = math.pi / 180.0
Q_ENCODER = 2.0 * math.pi / 4096  # 12-bit absolute encoder, seed 001 section 2.2.3
GYRO_LSB_FS1 = DEG / 65.5  # MPU6050 section 6.1, FS_SEL = 1 (the default +-500 deg/s)
BRIDGE_V_PER_NM = 5.0 / 80.0  # seed 003 III.D: +-5 V at +-80 N.m
# string pot: the spool maps the brace's frontal pin distance at its two stops onto 12 bits (seed 003 III.D)
POT_ENDS = pin_distances(np.linspace(0.0, RANGE, 121))[[0, -1]]
POT_LSB = float(POT_ENDS[1] - POT_ENDS[0]) / 4095
# Every noise source switched off (the quantizers stay).
QUIET: dict[str, Value] = {
    "encoder.noise": 0.0,
    "imu.gyro_noise_psd": 0.0,
    "imu.acc_noise_psd": 0.0,
    "imu.gyro_bias_rw_psd": 0.0,
    "stringpot.noise": 0.0,
    "bridge.noise_psd": 0.0,
}
ALL_REAL_OUTPUTS = (
    "encoder.phi",
    "imu.gyro",
    "imu.acc_x",
    "imu.acc_y",
    "imu.tilt",
    "imu.gyro_bias_true",
    "stringpot.phi",
    "stringpot.d",
    "bridge.v",
    "bridge.tau",
)


@pytest.fixture(scope="module")
def fmu() -> Path:
    """Path of the built Sensors.fmu (skipped with a hint when it is not built)."""
    return built_fmu("Sensors")


@contextmanager
def sensors(fmu: Path, params: Mapping[str, Value], start: float = 0.0) -> Iterator[FmuHandle]:
    """An initialized Sensors instance with the given parameters and initial inputs."""
    with FmuHandle(fmu, "sensors") as handle:
        handle.set_values(params)
        handle.initialize(start)
        yield handle


def run(
    h: FmuHandle,
    steps: int,
    outputs: Sequence[str],
    inputs: Callable[[int], Mapping[str, Value]] | None = None,
    step: float = H,
) -> np.ndarray:
    """Row k = outputs at communication point k*step; inputs(k) are set at point k before its step."""
    rows = [[h.get_value(n) for n in outputs]]
    for k in range(steps):
        if inputs is not None:
            h.set_values(inputs(k))
        h.do_step(k * step, step)
        rows.append([h.get_value(n) for n in outputs])
    return np.array(rows)


def test_fmu_is_valid() -> None:
    """fmpy's validator accepts the generated model description."""
    path = paths.fmu_path("Sensors")
    if not path.is_file():
        pytest.skip(f"{path} is not built")
    assert validate_fmu(str(path)) == []


def test_no_output_has_direct_feedthrough(fmu: Path) -> None:
    """With a one-sample latency no output depends on an input at the same instant: new inputs leave them unchanged."""
    md = read_model_description(str(fmu))
    for unknown in md.outputs:
        assert unknown.dependencies == [], unknown.variable.name
    with sensors(fmu, QUIET) as h:
        before = [h.get_value(n) for n in ALL_REAL_OUTPUTS]
        h.set_values({"knee.phi": 1.0, "thigh.phi": 0.4, "thigh.w": 2.0, "crank.tau": 30.0})
        assert [h.get_value(n) for n in ALL_REAL_OUTPUTS] == before


# ---------------------------------------------------------------- latency and zero-order hold

STEP_CASES = [
    # (output, input, before, after, expected output after the step)
    ("encoder.phi", "knee.phi", 0.0, 1.0, math.floor(1.0 / Q_ENCODER) * Q_ENCODER),
    ("imu.gyro", "thigh.w", 0.0, 1.0, round(1.0 / GYRO_LSB_FS1) * GYRO_LSB_FS1),
    ("stringpot.d", "stringpot.length", 0.0, 1.0, float(POT_ENDS[1])),  # beyond the stroke: the last ADC code
    ("bridge.v", "crank.tau", 0.0, 40.0, 40.0 * BRIDGE_V_PER_NM),
]


@pytest.mark.parametrize(("output", "name", "before", "after", "expected"), STEP_CASES)
def test_step_input_appears_exactly_one_sample_later(
    fmu: Path, output: str, name: str, before: float, after: float, expected: float
) -> None:
    """An input step set at the 5th sample instant is read there and published at the 6th (1 kHz, H = 1 ms)."""
    with sensors(fmu, {**QUIET, name: before}) as h:
        y0 = h.get_value(output)
        y = run(h, 10, [output], lambda k: {name: before if k < 5 else after})[:, 0]
    assert np.all(y[:6] == y0), y
    assert y[6:] == pytest.approx(expected, rel=1e-12, abs=1e-12)
    assert abs(expected - y0) > 1e-3


def test_imu_at_200_hz_holds_its_output_for_five_1_ms_steps(fmu: Path) -> None:
    """IMU at 200 Hz under H = 1 ms: the output changes only every 5th point, showing the rate read 5 ms earlier."""
    rate_per_step = 0.01  # thigh.w ramps by 0.01 rad/s every 1 ms step
    with sensors(fmu, {**QUIET, "imu.rate": 200.0}) as h:
        gyro = run(h, 60, ["imu.gyro"], lambda k: {"thigh.w": rate_per_step * k})[:, 0]
    changes = np.flatnonzero(np.diff(gyro) != 0.0) + 1
    assert changes.tolist() == list(range(10, 61, 5))  # the point-5 publication repeats the start reading (0)
    for j in range(1, 13):  # point 5j publishes the sample taken at 5(j-1) ms
        w_read = rate_per_step * 5 * (j - 1)
        assert gyro[5 * j] == pytest.approx(round(w_read / GYRO_LSB_FS1) * GYRO_LSB_FS1, abs=1e-15)
        assert np.all(gyro[5 * j : 5 * j + 5] == gyro[5 * j])


def test_samples_inside_long_steps_use_the_extrapolated_knee_angle(fmu: Path) -> None:
    """H = 2.5 ms, 1 kHz: point t shows the reading at instant floor(t/T) - 1, knee.phi extrapolated by w, a."""
    phi0, w, a = 0.2, 3.0, -4.0  # knee.phi = phi0 + w t + a t^2 / 2, with its exact derivatives as inputs
    step = 2.5e-3

    def knee(t: float) -> dict[str, Value]:
        return {"knee.phi": phi0 + w * t + 0.5 * a * t * t, "knee.w": w + a * t, "knee.a": a}

    with sensors(fmu, {**QUIET, **knee(0.0)}) as h:
        enc = run(h, 200, ["encoder.phi"], lambda k: knee(k * step), step=step)[:, 0]
    for n in range(1, enc.size):
        j = math.floor(n * step * 1000.0 + 1e-9)  # last sample instant at or before the point
        t_read = max(j - 1, 0) * 1e-3  # instant 0 publishes the start reading (phi0)
        phi_read = knee(t_read)["knee.phi"] if j >= 1 else phi0
        assert enc[n] == pytest.approx(math.floor(phi_read / Q_ENCODER) * Q_ENCODER, abs=1e-12), n


@pytest.mark.parametrize("rate", [300.0, 1000.0 / 3.0])
def test_sample_clock_does_not_drift_over_10_s(fmu: Path, rate: float) -> None:
    """Rates not dividing 1 kHz, time summed by t += H: every sample of 10 s is taken, each on its instant."""
    with sensors(fmu, {**QUIET, "encoder.rate": rate}) as h:
        out = h.buffer(["encoder.phi"])
        inp = h.buffer(["knee.phi"])
        t, values = 0.0, [float(h.pull(out)[0])]
        for k in range(10000):
            inp.values[0] = Q_ENCODER * (k % 2048 + 0.5)  # a new code every step: each reading names its step
            h.push(inp)
            h.do_step(t, H)
            t += H
            values.append(float(h.pull(out)[0]))
    codes = np.rint(np.array(values) / Q_ENCODER).astype(int)
    # Instants j = 1 .. floor(10 s * rate) publish; the first shows the start code 0 again.
    assert np.count_nonzero(np.diff(codes)) == math.floor(10.0 * rate + 1e-9) - 1
    for n in range(1, codes.size):
        j = math.floor(n * rate / 1000.0 + 1e-9)  # last instant j / rate at or before point n (ms)
        k_read = math.floor((j - 1) * 1000.0 / rate + 1e-9)  # the step [k, k + 1) ms holding instant j - 1
        assert codes[n] == (k_read % 2048 if j >= 1 else 0), n


# ---------------------------------------------------------------- seeded noise

NOISY_OUTPUTS = ("imu.gyro", "imu.acc_x", "imu.acc_y", "imu.tilt", "stringpot.d", "bridge.v")


def noisy_run(fmu: Path, params: Mapping[str, Value], steps: int = 2000) -> np.ndarray:
    """All Real outputs over `steps` points with default noise and moderate constant inputs."""
    inputs = {"knee.phi": 0.7, "thigh.phi": 0.2, "thigh.w": 0.5, "crank.tau": 12.0, "stringpot.length": 0.05}
    with sensors(fmu, {**params, **inputs}) as h:
        out = h.buffer(ALL_REAL_OUTPUTS)
        rows = [h.pull(out).copy()]
        for k in range(steps):
            h.do_step(k * H, H)
            rows.append(h.pull(out).copy())
    return np.array(rows)


def test_same_seed_identical_different_seed_different(fmu: Path) -> None:
    """Equal seeds reproduce every output bit for bit; another seed changes every noisy output."""
    a, b, c = noisy_run(fmu, {"seed": 7}), noisy_run(fmu, {"seed": 7}), noisy_run(fmu, {"seed": 8})
    assert np.array_equal(a, b)
    for name in NOISY_OUTPUTS:
        col = ALL_REAL_OUTPUTS.index(name)
        # The pot's noise is 1.45 LSB: two independent readings share a code with p = 1/(2 sqrt(pi) 1.45) = 0.19.
        assert np.mean(a[:, col] != c[:, col]) > 0.75, name


def test_noise_of_one_sensor_does_not_depend_on_another(fmu: Path) -> None:
    """Each sensor has its own stream: changing the IMU rate leaves the bridge and pot readings unchanged."""
    a, b = noisy_run(fmu, {"seed": 3}), noisy_run(fmu, {"seed": 3, "imu.rate": 250.0})
    for name in ("stringpot.d", "bridge.v", "encoder.phi"):
        col = ALL_REAL_OUTPUTS.index(name)
        assert np.array_equal(a[:, col], b[:, col]), name
    assert not np.array_equal(a[:, ALL_REAL_OUTPUTS.index("imu.gyro")], b[:, ALL_REAL_OUTPUTS.index("imu.gyro")])


def test_fmu_state_restore_replays_the_noise(fmu: Path) -> None:
    """All generator state is in the FMU state: restoring it replays the same noisy samples."""
    with sensors(fmu, {"thigh.phi": 0.1, "crank.tau": 5.0}) as h:
        out = h.buffer(NOISY_OUTPUTS)
        for k in range(100):
            h.do_step(k * H, H)
        state = h.get_state()
        first = []
        for k in range(100, 200):
            h.do_step(k * H, H)
            first.append(h.pull(out).copy())
        h.set_state(state)
        again = []
        for k in range(100, 200):
            h.do_step(k * H, H)
            again.append(h.pull(out).copy())
        h.free_state(state)
    assert np.array_equal(np.array(first), np.array(again))


# ---------------------------------------------------------------- faults

# (sensor, outputs checked, inputs that move the reading every step)
FAULT_CASES: list[tuple[str, tuple[str, ...], Callable[[int], dict[str, Value]]]] = [
    ("encoder", ("encoder.phi",), lambda k: {"knee.phi": 0.3 + 0.01 * k}),
    ("imu", ("imu.gyro", "imu.acc_x", "imu.acc_y", "imu.tilt"), lambda k: {"thigh.phi": 0.2, "thigh.w": 0.1 * k}),
    ("stringpot", ("stringpot.phi", "stringpot.d"), lambda k: {"stringpot.length": 0.03 + 0.001 * k}),
    ("bridge", ("bridge.v", "bridge.tau"), lambda k: {"crank.tau": 1.0 * k}),
]
FAULT_ON, FAULT_OFF, N_FAULT = 10, 20, 30  # the fault input is true at points 10 .. 19


def fault_run(
    fmu: Path, sensor: str, outputs: Sequence[str], moving: Callable[[int], dict[str, Value]], fault: dict[str, Value]
) -> tuple[np.ndarray, np.ndarray]:
    """Outputs and the valid flag with `fault` set at points FAULT_ON .. FAULT_OFF - 1 (default noise, seed 5)."""
    off = {name: (0.0 if isinstance(v, float) else False) for name, v in fault.items()}

    def inputs(k: int) -> dict[str, Value]:
        return {**moving(k), **(fault if FAULT_ON <= k < FAULT_OFF else off)}

    with sensors(fmu, {"seed": 5, **moving(0)}) as h:
        rows = run(h, N_FAULT, [*outputs, f"{sensor}.valid"], inputs)
    return rows[:, :-1], rows[:, -1]


@pytest.mark.parametrize(("sensor", "outputs", "moving"), FAULT_CASES)
def test_dropout_holds_the_last_value_and_clears_valid(
    fmu: Path, sensor: str, outputs: tuple[str, ...], moving: Callable[[int], dict[str, Value]]
) -> None:
    """Readings during a dropout are lost: one sample later outputs hold, valid is false; then nothing differs."""
    ref, ref_valid = fault_run(fmu, sensor, outputs, moving, {})
    y, valid = fault_run(fmu, sensor, outputs, moving, {f"{sensor}.fault_dropout": True})
    lost = np.arange(FAULT_ON + 1, FAULT_OFF + 1)
    assert np.all(ref_valid == 1.0)
    assert np.all(valid[lost] == 0.0) and np.all(np.delete(valid, lost) == 1.0)
    assert np.all(y[lost] == y[FAULT_ON])  # held at the last delivered sample
    assert np.array_equal(np.delete(y, lost, axis=0), np.delete(ref, lost, axis=0))  # noise stream unaffected
    assert np.all(np.diff(ref[FAULT_ON : FAULT_OFF + 2, 0]) != 0.0)  # the reference moved meanwhile


@pytest.mark.parametrize(("sensor", "outputs", "moving"), FAULT_CASES)
def test_stuck_freezes_the_output_and_keeps_valid(
    fmu: Path, sensor: str, outputs: tuple[str, ...], moving: Callable[[int], dict[str, Value]]
) -> None:
    """A stuck sensor repeats its last reading (still valid); fresh readings resume one sample after it clears."""
    ref, _ = fault_run(fmu, sensor, outputs, moving, {})
    y, valid = fault_run(fmu, sensor, outputs, moving, {f"{sensor}.fault_stuck": True})
    frozen = np.arange(FAULT_ON + 1, FAULT_OFF + 1)
    assert np.all(valid == 1.0)
    assert np.all(y[frozen] == y[FAULT_ON])
    assert np.array_equal(y[: FAULT_ON + 1], ref[: FAULT_ON + 1])
    fresh = [i for i, name in enumerate(outputs) if name != "imu.tilt"]  # the frozen filter state re-converges
    assert np.array_equal(y[FAULT_OFF + 1 :, fresh], ref[FAULT_OFF + 1 :, fresh])
    if sensor == "imu":  # same raw data after the fault: the filters' difference decays by alpha per sample
        tilt = outputs.index("imu.tilt")
        gap = y[FAULT_OFF + 1 :, tilt] - ref[FAULT_OFF + 1 :, tilt]
        assert abs(gap[0]) > 1e-3
        np.testing.assert_allclose(gap[1:] / gap[:-1], 0.5 / (0.5 + H), rtol=1e-8)


BIAS_CASES = [
    # (bias input, value b, the true input it is equivalent to, the output, its shift per unit of b, its LSB)
    ("encoder.fault_bias", 0.05, "knee.phi", "encoder.phi", 1.0, Q_ENCODER),
    ("imu.fault_bias", 0.3, "thigh.w", "imu.gyro", 1.0, GYRO_LSB_FS1),
    ("bridge.fault_bias", 7.5, "crank.tau", "bridge.v", BRIDGE_V_PER_NM, 0.0),  # bridge.v is the analog output
]


@pytest.mark.parametrize(("bias_name", "bias", "input_name", "output", "gain", "lsb"), BIAS_CASES)
def test_bias_step_equals_a_shifted_true_input(
    fmu: Path, bias_name: str, bias: float, input_name: str, output: str, gain: float, lsb: float
) -> None:
    """From one sample after the step on, a bias b reads exactly like the true input shifted by b (same noise)."""
    base: dict[str, Value] = {"knee.phi": 0.4, "thigh.phi": 0.1, "thigh.w": 0.2, "crank.tau": 3.0}
    shifted = {**base, input_name: float(base[input_name]) + bias}
    with sensors(fmu, {"seed": 11, **base}) as h:
        y = run(h, N_FAULT, [output], lambda k: {bias_name: bias if k >= FAULT_ON else 0.0})[:, 0]
    with sensors(fmu, {"seed": 11, **base}) as h:
        ref = run(h, N_FAULT, [output], lambda k: shifted if k >= FAULT_ON else base)[:, 0]
    with sensors(fmu, {"seed": 11, **base}) as h:
        plain = run(h, N_FAULT, [output])[:, 0]
    assert np.array_equal(y, ref)
    assert np.array_equal(y[: FAULT_ON + 1], plain[: FAULT_ON + 1])
    shift = y[FAULT_ON + 1 :] - plain[FAULT_ON + 1 :]
    assert np.all(np.abs(shift - bias * gain) <= lsb + 1e-12)


@pytest.mark.parametrize(
    ("bias_name", "bias", "output", "lsb"),
    [
        ("imu.fault_bias_acc_x", 0.5, "imu.acc_x", 9.80665 / 8192),
        ("imu.fault_bias_acc_y", -0.8, "imu.acc_y", 9.80665 / 8192),
        ("stringpot.fault_bias", 0.002, "stringpot.d", POT_LSB),
    ],
)
def test_bias_step_shifts_the_reading_by_the_bias(
    fmu: Path, bias_name: str, bias: float, output: str, lsb: float
) -> None:
    """Accelerometer and pot offsets shift the quantized reading by b (within one LSB) from the next sample on."""
    base = {"knee.phi": 0.8, "thigh.phi": 0.3, "stringpot.length": 0.05}
    with sensors(fmu, {**QUIET, **base}) as h:
        y = run(h, N_FAULT, [output], lambda k: {bias_name: bias if k >= FAULT_ON else 0.0})[:, 0]
    assert np.all(y[: FAULT_ON + 1] == y[0])
    assert np.all(np.abs(y[FAULT_ON + 1 :] - y[0] - bias) <= lsb)
