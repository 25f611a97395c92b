"""Measurement physics of Sensors.fmu (fmus/Sensors/README.md) against hand-derived values: encoder
quantization, IMU specific force, range and noise from the MPU6050 datasheet, bias random walk, the
complementary tilt filter (fixed point, noise, tracking bound), the string pot's ADC (its curve is the Clutch's
four-bar: test_stringpot_fourbar.py) and the strain-gauge bridge scaling and saturation."""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from fmu_support import built_fmu
from fourbar_support import RANGE, pin_distances

from plants.fmu import FmuError, FmuHandle

H = 1e-3
RATE = 1000.0  # every sensor's default sample rate, Hz
Value = float | int | bool
DEG = math.pi / 180.0
G0 = 9.80665  # standard gravity: the datasheet's g and the default imu.g
# MPU-6000/MPU-6050 Product Specification PS-MPU-6000A-00 rev 3.4, sections 6.1 and 6.2.
GYRO_DENSITY = 0.005 * DEG  # rate noise spectral density, rad/s/sqrt(Hz)
ACC_DENSITY = 400e-6 * G0  # accelerometer noise PSD 400 ug/sqrt(Hz), m/s2/sqrt(Hz)
GYRO_LSB = {0: DEG / 131.0, 1: DEG / 65.5, 2: DEG / 32.8, 3: DEG / 16.4}  # rad/s per LSB per FS_SEL
ACC_LSB = {afs: G0 / (16384.0 / 2**afs) for afs in range(4)}  # m/s2 per LSB per AFS_SEL
# Defaults documented in the README (assumptions with their reasoning there).
R_IMU = 0.35  # imu.thigh_length 0.422625 m (the Leg default 0.245 x 1.725 m) - imu.knee_distance 0.072625 m
TAU = 0.5
BRIDGE_DENSITY = 20e-9  # input-referred, V/sqrt(Hz)
GAIN, V_EX, TAU_FS, V_FS, V_SUPPLY = 1000.0, 6.0, 80.0, 5.0, 6.0  # seed 003 III.D (+ the +-6 V rail)
POT_NOISE = 2e-5
# the spool maps the brace's frontal pin distance at its two stops onto the 12-bit range (seed 003 III.D)
POT_ENDS = pin_distances(np.linspace(0.0, RANGE, 121))[[0, -1]]
POT_LSB = float(POT_ENDS[1] - POT_ENDS[0]) / 4095
QUIET: dict[str, Value] = {
    "encoder.noise": 0.0,
    "imu.gyro_noise_psd": 0.0,
    "imu.acc_noise_psd": 0.0,
    "imu.gyro_bias_rw_psd": 0.0,
    "stringpot.noise": 0.0,
    "bridge.noise_psd": 0.0,
}


@pytest.fixture(scope="module")
def fmu() -> Path:
    """Path of the built Sensors.fmu (skipped with a hint when it is not built)."""
    return built_fmu("Sensors")


@contextmanager
def sensors(fmu: Path, params: Mapping[str, Value]) -> Iterator[FmuHandle]:
    """An initialized Sensors instance with the given parameters and initial inputs."""
    with FmuHandle(fmu, "sensors") as handle:
        handle.set_values(params)
        handle.initialize(0.0)
        yield handle


def sweep(h: FmuHandle, names: Sequence[str], values: np.ndarray, outputs: Sequence[str]) -> np.ndarray:
    """Row k = outputs published one sample after the inputs values[k] were set (H = T = 1 ms)."""
    inp, out = h.buffer(names), h.buffer(outputs)
    rows = np.empty((values.shape[0], len(outputs)))
    for k in range(values.shape[0]):
        inp.values[:] = values[k]
        h.push(inp)
        h.do_step(k * H, H)  # read at instant k, published at k + 1: the end of this step
        rows[k] = h.pull(out)
    return rows


# ---------------------------------------------------------------- 1. encoder


def test_encoder_levels_are_exactly_2pi_over_4096_apart(fmu: Path) -> None:
    """A ramp over -0.5 .. 2.5 rad reads floor(phi/q) q: no code skipped, levels exactly q = 2 pi/4096 apart."""
    q = 2.0 * math.pi / 4096
    ramp = np.linspace(-0.5, 2.5, 20001)
    with sensors(fmu, {**QUIET, "knee.phi": ramp[0]}) as h:
        assert h.get_value("encoder.resolution") == pytest.approx(q, rel=1e-15)
        enc = sweep(h, ["knee.phi"], ramp[:, None], ["encoder.phi"])[:, 0]
    levels = np.unique(enc)
    np.testing.assert_allclose(np.diff(levels), q, rtol=1e-9)
    assert levels.size == math.floor(2.5 / q) - math.floor(-0.5 / q) + 1  # no code skipped
    assert np.all(enc <= ramp + 1e-12) and np.all(enc > ramp - q)  # floor quantization


def test_encoder_wraps_to_a_signed_angle(fmu: Path) -> None:
    """Codes count 0 .. 4095 over a turn; a hyperextended knee (-1 mrad) reads code 4095, i.e. -q."""
    q = 2.0 * math.pi / 4096
    with sensors(fmu, {**QUIET, "knee.phi": -1e-3}) as h:
        assert h.get_value("encoder.count") == 4095
        assert h.get_value("encoder.phi") == pytest.approx(-q, rel=1e-12)
    with sensors(fmu, {**QUIET, "knee.phi": math.pi + 0.5 * q}) as h:  # half a turn: code 2048 = -pi
        assert h.get_value("encoder.count") == 2048
        assert h.get_value("encoder.phi") == pytest.approx(-math.pi, rel=1e-12)


# ---------------------------------------------------------------- 2. IMU


def quantized(x: np.ndarray, lsb: float) -> np.ndarray:
    """The nearest 16-bit code times the LSB, saturating at -32768 .. 32767."""
    return np.clip(np.floor(x / lsb + 0.5), -32768, 32767) * lsb


def test_imu_reads_the_specific_force_of_a_thigh_about_a_fixed_hip(fmu: Path) -> None:
    """gyro = w, acc_x = g cos(phi) + r w^2, acc_y = g sin(phi) + r a (README eq. 3-4), each to its nearest LSB."""
    rng = np.random.default_rng(4)
    kin = rng.uniform([-0.8, -4.0, -30.0], [0.8, 4.0, 30.0], size=(300, 3))
    with sensors(fmu, QUIET) as h:
        out = sweep(h, ["thigh.phi", "thigh.w", "thigh.a"], kin, ["imu.gyro", "imu.acc_x", "imu.acc_y"])
    phi, w, a = kin.T
    np.testing.assert_allclose(out[:, 0], quantized(w, GYRO_LSB[1]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(out[:, 1], quantized(G0 * np.cos(phi) + R_IMU * w**2, ACC_LSB[1]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(out[:, 2], quantized(G0 * np.sin(phi) + R_IMU * a, ACC_LSB[1]), rtol=0, atol=1e-12)


def test_imu_distance_is_the_leg_thigh_minus_the_mounting_distance_above_the_knee(fmu: Path) -> None:
    """A taller wearer (the Leg's thigh 0.5 m, g 9.81) with the IMU 0.1 m above the knee: r = 0.4 m in eq. 4;
    a mounting distance longer than the thigh is refused."""
    params = {**QUIET, "imu.thigh_length": 0.5, "imu.knee_distance": 0.1, "imu.g": 9.81}
    kin = np.array([[0.3, 2.0, 10.0], [-0.2, -3.0, -20.0]])
    with sensors(fmu, params) as h:
        assert h.get_value("imu.r_imu") == pytest.approx(0.4, rel=1e-15)
        out = sweep(h, ["thigh.phi", "thigh.w", "thigh.a"], kin, ["imu.acc_x", "imu.acc_y"])
    phi, w, a = kin.T
    np.testing.assert_allclose(out[:, 0], quantized(9.81 * np.cos(phi) + 0.4 * w**2, ACC_LSB[1]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(out[:, 1], quantized(9.81 * np.sin(phi) + 0.4 * a, ACC_LSB[1]), rtol=0, atol=1e-12)
    with FmuHandle(fmu, "bad") as h:
        h.set_values({"imu.thigh_length": 0.3, "imu.knee_distance": 0.35})
        with pytest.raises(FmuError, match="above the hip"):
            h.initialize(0.0)


@pytest.mark.parametrize("sel", [0, 1, 2, 3])
def test_imu_ranges_saturate_at_the_datasheet_full_scale(fmu: Path, sel: int) -> None:
    """FS_SEL / AFS_SEL = sel clip at 32767 LSB: about 250 * 2^sel deg/s and 2 * 2^sel g."""
    gyro_fs, acc_fs = 250.0 * 2**sel * DEG, 2.0 * 2**sel * G0
    params = {**QUIET, "imu.gyro_fs_sel": sel, "imu.acc_afs_sel": sel}
    kin = np.array([[0.0, 1.2 * gyro_fs, 0.0], [0.0, -1.2 * gyro_fs, 0.0], [0.0, 0.0, 1.2 * acc_fs / R_IMU]])
    with sensors(fmu, params) as h:
        assert h.get_value("imu.gyro_max") == pytest.approx(32767 * GYRO_LSB[sel], rel=1e-12)
        out = sweep(h, ["thigh.phi", "thigh.w", "thigh.a"], kin, ["imu.gyro", "imu.acc_y"])
    assert out[0, 0] == pytest.approx(32767 * GYRO_LSB[sel], rel=1e-12)
    assert out[1, 0] == pytest.approx(-32768 * GYRO_LSB[sel], rel=1e-12)
    assert out[2, 1] == pytest.approx(32767 * ACC_LSB[sel], rel=1e-12)
    assert out[0, 0] == pytest.approx(gyro_fs, rel=0.002) and out[2, 1] == pytest.approx(acc_fs, rel=0.001)


# ---------------------------------------------------------------- noise over 1e5 samples

N_NOISE = 100_000
STILL = {"thigh.phi": 0.3, "thigh.w": 0.4, "knee.phi": 1.0, "crank.tau": 25.0, "stringpot.length": 0.05}
NOISE_OUTPUTS = ("imu.gyro", "imu.acc_x", "imu.acc_y", "imu.tilt", "bridge.v", "stringpot.d")


@pytest.fixture(scope="module")
def still_run(fmu: Path) -> np.ndarray:
    """1e5 samples at 1 kHz (H = T) of constant true inputs, datasheet noise, no bias walk (so no drift)."""
    with sensors(fmu, {"seed": 2024, "imu.gyro_bias_rw_psd": 0.0, **STILL}) as h:
        out = h.buffer(NOISE_OUTPUTS)
        rows = np.empty((N_NOISE, len(NOISE_OUTPUTS)))
        for k in range(N_NOISE):
            h.do_step(k * H, H)
            rows[k] = h.pull(out)
    return rows


def noise_case(name: str) -> tuple[float, float, float]:
    """(true value, white-noise std from the density with the Nyquist bandwidth, LSB) of a still reading."""
    phi, w = STILL["thigh.phi"], STILL["thigh.w"]
    nyquist = math.sqrt(RATE / 2.0)
    return {
        "imu.gyro": (w, GYRO_DENSITY * nyquist, GYRO_LSB[1]),
        "imu.acc_x": (G0 * math.cos(phi) + R_IMU * w**2, ACC_DENSITY * nyquist, ACC_LSB[1]),
        "imu.acc_y": (G0 * math.sin(phi), ACC_DENSITY * nyquist, ACC_LSB[1]),
        "bridge.v": (STILL["crank.tau"] * V_FS / TAU_FS, GAIN * BRIDGE_DENSITY * nyquist, 0.0),
        "stringpot.d": (STILL["stringpot.length"], POT_NOISE, POT_LSB),
    }[name]


@pytest.mark.parametrize("name", ["imu.gyro", "imu.acc_x", "imu.acc_y", "bridge.v", "stringpot.d"])
def test_noise_std_matches_the_spec(still_run: np.ndarray, name: str) -> None:
    """1e5 samples: std = density sqrt(rate/2) (+ LSB^2/12) within 3 %; white, Gaussian, unbiased."""
    x = still_run[:, NOISE_OUTPUTS.index(name)]
    truth, sigma, lsb = noise_case(name)
    expected = math.sqrt(sigma**2 + lsb**2 / 12.0)
    print(f"{name}: std {x.std():.6g}, spec {sigma:.6g}, with quantization {expected:.6g}")
    assert x.std() == pytest.approx(expected, rel=0.03)
    if not math.isnan(truth):
        assert abs(x.mean() - truth) < 5.0 * expected / math.sqrt(x.size) + lsb / 2.0
    z = (x - x.mean()) / x.std()
    assert abs(np.mean(z[1:] * z[:-1])) < 0.02  # white: lag-1 autocorrelation (std 0.003)
    assert abs(np.mean(z**4) - 3.0) < 0.1  # Gaussian: kurtosis (std 0.015)


def test_tilt_noise_at_rest_matches_the_filter_variance(still_run: np.ndarray) -> None:
    """Tilt error std at rest = sqrt((a^2 T^2 s_g^2 + (1-a)^2 s_acc^2/g^2)/(1-a^2)) (README eq. 9) within 15 %."""
    T = 1.0 / RATE
    alpha = TAU / (TAU + T)
    var_g = (GYRO_DENSITY**2 * RATE / 2.0) + GYRO_LSB[1] ** 2 / 12.0
    var_tilt_acc = ((ACC_DENSITY**2 * RATE / 2.0) + ACC_LSB[1] ** 2 / 12.0) / G0**2
    expected = math.sqrt((alpha**2 * T**2 * var_g + (1 - alpha) ** 2 * var_tilt_acc) / (1 - alpha**2))
    # Skip 10 tau: the filter starts from one noisy accelerometer reading.
    tilt = still_run[int(10 * TAU * RATE) :, NOISE_OUTPUTS.index("imu.tilt")]
    # The accelerometer tilt of a moving thigh (w = 0.4 rad/s) is atan2(g sin phi, g cos phi + r w^2).
    phi, w = STILL["thigh.phi"], STILL["thigh.w"]
    tilt_acc_true = math.atan2(G0 * math.sin(phi), G0 * math.cos(phi) + R_IMU * w**2)
    print(f"tilt noise std {tilt.std():.4g} rad, predicted {expected:.4g} rad")
    # ~100 independent filter time constants: the std estimate is good to ~7 %.
    assert tilt.std() == pytest.approx(expected, rel=0.15)
    # Steady state of the filter with a constant rate input: tilt_acc + tau * w (the README's bias rule).
    assert tilt.mean() == pytest.approx(tilt_acc_true + TAU * round(w / GYRO_LSB[1]) * GYRO_LSB[1], abs=3 * expected)


def test_gyro_bias_random_walk_has_the_declared_rate(fmu: Path) -> None:
    """A rate random walk K^2: the bias increments per sample have variance K^2 T, and the gyro reads the bias."""
    K = 0.05  # rad/s/sqrt(s): large, so that one increment (1.6 mrad/s) spans 6 LSB
    params = {**QUIET, "imu.gyro_bias_rw_psd": K**2, "imu.gyro_bias": 0.01}
    with sensors(fmu, params) as h:
        out = h.buffer(["imu.gyro_bias_true", "imu.gyro"])
        rows = np.empty((20000, 2))
        for k in range(rows.shape[0]):
            h.do_step(k * H, H)
            rows[k] = h.pull(out)
    bias, gyro = rows.T
    steps = np.diff(bias)
    assert steps.std() == pytest.approx(K * math.sqrt(1.0 / RATE), rel=0.03)  # std error 0.5 %
    assert abs(steps.mean()) < 5 * K * math.sqrt(1.0 / RATE) / math.sqrt(steps.size)
    assert bias[0] == pytest.approx(0.01, abs=5 * K * math.sqrt(2.0 / RATE))  # starts at imu.gyro_bias
    np.testing.assert_allclose(gyro, quantized(bias, GYRO_LSB[1]), rtol=0, atol=1e-12)


# ---------------------------------------------------------------- complementary filter


@pytest.mark.parametrize("settled", [False, True])
def test_tilt_filter_starts_at_the_accelerometer_or_settled(fmu: Path, settled: bool) -> None:
    """The first sample of a thigh decelerating at heel strike (a = -40 rad/s^2): from the accelerometer the
    filter starts at atan2(g sin phi + r a, g cos phi) = -0.86 rad for a thigh at +0.34 rad (r a = -14 m/s^2);
    settled, it starts at the thigh angle."""
    phi, a = 0.34, -40.0
    params = {**QUIET, "thigh.phi": phi, "thigh.a": a, "imu.tilt_start_settled": settled}
    with sensors(fmu, params) as h:
        tilt, ax, ay = h.pull(h.buffer(["imu.tilt", "imu.acc_x", "imu.acc_y"]))
    if settled:
        assert tilt == pytest.approx(phi, abs=1e-15)
    else:
        assert tilt == pytest.approx(math.atan2(ay, ax), abs=1e-15)
        assert tilt < 0.0 < phi  # the corrupted start the settled option avoids


def test_gyro_bias_step_offsets_the_tilt_by_tau_b(fmu: Path) -> None:
    """At rest a gyro bias b moves the filter's fixed point to tilt_acc + tau b (README eq. 5)."""
    phi, b = 0.2, 0.02
    with sensors(fmu, {**QUIET, "thigh.phi": phi, "imu.fault_bias": b}) as h:
        out = h.buffer(["imu.tilt", "imu.gyro", "imu.acc_x", "imu.acc_y"])
        for k in range(int(20 * TAU * RATE)):  # 20 time constants: e^-20 of the initial gap is left
            h.do_step(k * H, H)
        tilt, gyro, ax, ay = h.pull(out)
    assert gyro == pytest.approx(round(b / GYRO_LSB[1]) * GYRO_LSB[1], abs=1e-15)
    assert tilt == pytest.approx(math.atan2(ay, ax) + TAU * gyro, abs=1e-10)
    assert tilt - phi == pytest.approx(TAU * b, rel=0.01)


@pytest.mark.parametrize("r_imu", [0.0, R_IMU])
def test_tilt_tracks_a_slow_sinusoid_within_the_derived_bound(fmu: Path, r_imu: float) -> None:
    """theta = A sin(W t): after 10 tau, |tilt - theta| stays within the bound of README eq. 10."""
    A, W, T = 0.4, 2.0 * math.pi * 0.25, 1.0 / RATE
    t = np.arange(14000) * H
    kin = np.column_stack([A * np.sin(W * t), A * W * np.cos(W * t), -A * W**2 * np.sin(W * t)])
    placement = {"imu.thigh_length": 0.45, "imu.knee_distance": 0.45 - r_imu}  # r = thigh - knee distance
    with sensors(fmu, {"seed": 9, **placement, "thigh.w": A * W}) as h:
        assert h.get_value("imu.r_imu") == pytest.approx(r_imu, abs=1e-15)
        sigma_e = h.get_value("imu.tilt_sigma")
        tilt = sweep(h, ["thigh.phi", "thigh.w", "thigh.a"], kin, ["imu.tilt"])[:, 0]
    # Independent noise figure, README eq. 9 (white parts only, quantization is bounded separately).
    alpha = TAU / (TAU + T)
    var_noise = (
        alpha**2 * T**2 * GYRO_DENSITY**2 * RATE / 2 + (1 - alpha) ** 2 * ACC_DENSITY**2 * RATE / 2 / G0**2
    ) / (1 - alpha**2)
    assert sigma_e == pytest.approx(math.sqrt(var_noise), rel=0.01)
    a_max, w_max = A * W**2, A * W
    dyn = math.asin((r_imu * math.hypot(a_max, w_max**2) + ACC_LSB[1] / math.sqrt(2.0)) / G0)
    integration = TAU * T * a_max / 2.0  # (tau/T) * |T w_k - integral of w| <= tau T max|a| / 2
    gyro_quant = TAU * GYRO_LSB[1] / 2.0
    bound = dyn + integration + gyro_quant + 5.0 * math.sqrt(var_noise)
    settled = t >= 10 * TAU
    err = np.abs(tilt - kin[:, 0])[settled]
    print(f"r = {r_imu} m: max tilt error {err.max():.4g} rad, bound {bound:.4g} rad")
    assert err.max() <= bound
    if r_imu > 0.0:
        # The dynamic error is r theta''/g through the low-pass 1/(1 + j W tau): amplitude within 10 %.
        predicted = r_imu * a_max / G0 / math.hypot(1.0, W * TAU)
        assert err.max() == pytest.approx(predicted, rel=0.1)


# ---------------------------------------------------------------- 3. string potentiometer


# The curve, its line and the 3.1 % linearization error are the brace four-bar's: test_stringpot_fourbar.py.


def test_stringpot_reads_the_pin_distance_within_half_a_code(fmu: Path) -> None:
    """12 bits over [d_min, d_max]: stringpot.d is the nearest code to stringpot.length, clipped at the ends,
    and stringpot.phi its inversion by the calibration line."""
    with sensors(fmu, QUIET) as h:
        d_min, d_max = h.get_value("stringpot.d_min"), h.get_value("stringpot.d_max")
        a, b, lsb = (h.get_value(n) for n in ("stringpot.fit_offset", "stringpot.fit_slope", "stringpot.lsb"))
        lengths = np.linspace(d_min - 0.005, d_max + 0.005, 2001)
        out = sweep(h, ["stringpot.length"], lengths[:, None], ["stringpot.phi", "stringpot.d"])
    assert lsb == pytest.approx((d_max - d_min) / 4095, rel=1e-12)
    expected = d_min + np.clip(np.round((lengths - d_min) / lsb), 0, 4095) * lsb
    np.testing.assert_allclose(out[:, 1], expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(out[:, 0], (expected - a) / b, rtol=0, atol=1e-9)


# ---------------------------------------------------------------- 4. strain-gauge bridge


def test_bridge_scaling_and_saturation(fmu: Path) -> None:
    """80 N.m gives 5.0 V and -80 gives -5.0 V; the amplifier clips at +-6 V and the +-5 V ADC at its end codes."""
    torques = np.array([80.0, -80.0, 40.0, 90.0, 100.0, -100.0, 0.0])
    with sensors(fmu, QUIET) as h:
        assert h.get_value("bridge.sensitivity") == pytest.approx(V_FS / (GAIN * V_EX * TAU_FS), rel=1e-12)
        v, est = sweep(h, ["crank.tau"], torques[:, None], ["bridge.v", "bridge.tau"]).T
    lsb_nm = 2 * 5.0 / 2**16 / (V_FS / TAU_FS)  # one 16-bit code over +-5 V, in N.m
    assert v[:4] == pytest.approx([5.0, -5.0, 2.5, 90.0 * V_FS / TAU_FS], rel=1e-12)
    assert v[4] == V_SUPPLY and v[5] == -V_SUPPLY and v[6] == 0.0
    assert est[0] == pytest.approx(80.0 - lsb_nm, rel=1e-12)  # +5 V is one code past the top
    assert est[1] == pytest.approx(-80.0, rel=1e-12)
    assert est[3] == est[4] == est[0] and est[5] == est[1]  # ADC clipping
    assert est[2] == pytest.approx(40.0, abs=lsb_nm / 2)


def test_bridge_torque_estimate_is_within_half_a_code(fmu: Path) -> None:
    """Noise off: over -79 .. 79 N.m the ADC estimate errs by at most half a code (1.2e-3 N.m at 16 bits)."""
    torques = np.linspace(-79.0, 79.0, 1001)
    with sensors(fmu, QUIET) as h:
        est = sweep(h, ["crank.tau"], torques[:, None], ["bridge.tau"])[:, 0]
    lsb_nm = 2 * 5.0 / 2**16 / (V_FS / TAU_FS)
    assert np.abs(est - torques).max() <= lsb_nm / 2 * (1 + 1e-9)
