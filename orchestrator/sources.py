"""Signal sources of a scenario: the recorded gait reference and test signals, as blocks with
unit-carrying ports that the master samples as functions of time."""

from __future__ import annotations

import math

import numpy as np

from kneecosim.component import Port, TimeSource
from kneecosim.gait import GaitReference
from orchestrator.scenario_schema import (
    ConstantSignal,
    MultisineSignal,
    PulseSignal,
    SignalSourceConfig,
    SineSignal,
    SquareSignal,
)

GAIT_PORTS: tuple[Port, ...] = (
    Port("thigh.phi", "rad", "Thigh angle from vertical, + forward"),
    Port("thigh.w", "rad/s", "Thigh angular velocity"),
    Port("thigh.a", "rad/s2", "Thigh angular acceleration"),
    Port("thigh.j", "rad/s3", "Thigh angular jerk"),
    Port("knee.phi", "rad", "Recorded knee angle, + flexion"),
    Port("knee.w", "rad/s", "Recorded knee angular velocity"),
    Port("knee.a", "rad/s2", "Recorded knee angular acceleration"),
    Port("knee.j", "rad/s3", "Recorded knee angular jerk"),
    Port("knee.tau", "N.m", "Recorded inverse-dynamics knee moment, + flexion"),
    Port("hip.phi", "rad", "Recorded hip angle (thigh relative to pelvis), + flexion"),
    Port("phase", "1", "Gait phase, 0 = heel strike, 1 = next heel strike"),
    Port("stride", "1", "Stride index since the start of the run"),
    Port("stance", "1", "1 in stance (before toe-off), 0 in swing"),
)
#: GaitReference.sample keys of the ports whose key is not the port name with "_" for "." (thigh.phi: thigh_phi)
_KEYS = {"stride": "stride_index"}


class GaitSource(TimeSource):
    """Recorded mean cycle repeated periodically (kneecosim.gait.GaitReference) as a source block."""

    outputs = GAIT_PORTS

    def __init__(
        self, name: str, reference: GaitReference, height_m: float | None = None, speed_m_s: float | None = None
    ) -> None:
        self.name = name
        self.reference = reference
        self.mass_kg = reference.trial.mass_kg
        self.height_m = height_m
        self.speed_m_s = speed_m_s  # treadmill speed, when the trial's table gives it
        self.stride_s = reference.stride_s

    def sample(self, t: np.ndarray) -> np.ndarray:
        values = self.reference.sample(t)
        keys = (_KEYS.get(p.name, p.name.replace(".", "_")) for p in GAIT_PORTS)
        return np.vstack([np.asarray(values[key], dtype=np.float64) for key in keys])


def multisine_lines(spec: MultisineSignal) -> tuple[np.ndarray, np.ndarray]:
    """Harmonic numbers k (frequency k / period_s) and amplitudes of a multisine's excited lines."""
    k = np.asarray(spec.harmonics(), dtype=np.int64)
    f = k / spec.period_s
    return k, spec.amplitude * (f / spec.f_min_hz) ** (spec.slope_db_per_decade / 20.0)


def multisine_phases(spec: MultisineSignal, seed: int) -> np.ndarray:
    """Phases (realizations x lines), uniform on [0, 2 pi) from a seeded generator: the same seed, the same signal."""
    rng = np.random.default_rng(seed)
    return rng.uniform(0.0, 2.0 * math.pi, size=(spec.realizations, len(spec.harmonics())))


def _sample_multisine(spec: MultisineSignal, phases: np.ndarray, t: np.ndarray) -> np.ndarray:
    k, amplitude = multisine_lines(spec)
    cycles = t / spec.period_s
    realization = (np.floor(cycles / spec.periods_per_realization + 1e-9).astype(np.int64)) % spec.realizations
    out = np.full(t.shape, spec.offset, dtype=np.float64)
    for j in range(k.size):
        # phase from the fractional cycle count: exactly periodic however long the run
        out += amplitude[j] * np.sin(2.0 * math.pi * np.mod(k[j] * cycles, 1.0) + phases[realization, j])
    return out


Spec = SineSignal | SquareSignal | PulseSignal | ConstantSignal | MultisineSignal


def _sample_signal(spec: Spec, t: np.ndarray, phases: np.ndarray | None = None) -> np.ndarray:
    if isinstance(spec, SineSignal):
        w = 2.0 * math.pi * spec.frequency_hz
        # d^n/dt^n sin(wt + p) = w^n sin(wt + p + n*pi/2)
        wave = spec.amplitude * w**spec.derivative * np.sin(w * t + spec.phase_rad + spec.derivative * math.pi / 2)
        return wave + (spec.offset if spec.derivative == 0 else 0.0)
    if isinstance(spec, SquareSignal):
        return np.where(np.floor(t / (0.5 * spec.period_s)) % 2 == 0, spec.high, spec.low)
    if isinstance(spec, PulseSignal):
        # on at t >= start (within a tick's rounding), off at t >= start + width
        eps = 1e-9 * max(1.0, spec.start_s + spec.width_s)
        on = (t >= spec.start_s - eps) & (t < spec.start_s + spec.width_s - eps)
        return np.where(on, spec.value, spec.base)
    if isinstance(spec, MultisineSignal):
        assert phases is not None
        return _sample_multisine(spec, phases, t)
    return np.full(t.shape, spec.value)


class SignalSource(TimeSource):
    """Sine (with exact derivatives), square, pulse, constant and multisine test signals; `seed` (the
    component's, derived from the scenario seed) draws the multisine phases, output by output."""

    def __init__(self, name: str, config: SignalSourceConfig, seed: int = 0) -> None:
        self.name = name
        self.config = config
        self.seed = seed
        self.outputs = tuple(Port(key, spec.unit, spec.type) for key, spec in config.outputs.items())
        self.phases = {
            key: multisine_phases(spec, seed + j)
            for j, (key, spec) in enumerate(config.outputs.items())
            if isinstance(spec, MultisineSignal)
        }

    def sample(self, t: np.ndarray) -> np.ndarray:
        return np.vstack([_sample_signal(spec, t, self.phases.get(key)) for key, spec in self.config.outputs.items()])
