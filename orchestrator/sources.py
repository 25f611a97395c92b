"""The engine's test-signal source: sines, squares, pulses, constants and multisines as a block with
unit-carrying ports that the master samples as a function of time."""

from __future__ import annotations

import math

import numpy as np

from kneecosim.component import Port, TimeSource
from orchestrator.scenario_schema import (
    ConstantSignal,
    MultisineSignal,
    PulseSignal,
    SignalSourceConfig,
    SineSignal,
    SquareSignal,
)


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
