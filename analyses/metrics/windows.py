"""Stride windows of the gait metrics: the samples inside one, why a metric over one is undefined, and the
load-time checks that a window holds what a metric needs (every gait phase, a complete stride)."""

from __future__ import annotations

import math

import numpy as np

from kneecosim.extension import LoadChecks, RunSignals, window_mask
from kneecosim.gait.phases import gait_phases
from kneecosim.gait.source import KIND, GaitSource

#: The unit stride windows are in (registered by kneecosim.gait.plugin).
STRIDES = "strides"
_MAX_PHASE_SAMPLES = 200_000  # grid of the load-time phase check (a finer run is thinned to this)

Window = tuple[float, float] | None


def where(strides: Window) -> str:
    """The window as the reasons name it."""
    return "the run" if strides is None else f"window [{strides[0]:g}, {strides[1]:g}] strides"


def window(strides: Window, run: RunSignals) -> tuple[np.ndarray, str | None]:
    """The window's mask over the run, and why values over it are undefined (no gait for a stride window, no
    sample in the window) or None."""
    stride_s = run.unit_seconds(STRIDES)
    times_s = run.times_s
    if strides is not None and stride_s is None:
        return np.zeros(times_s.size, dtype=bool), "a stride window needs a gait reference"
    mask = window_mask(strides, times_s, stride_s or 1.0)
    if not mask.any():
        end = f"{times_s[-1]:g} s" if times_s.size else "0 s"
        return mask, f"no samples in {where(strides)} (the run ends at {end})"
    return mask, None


def check_gait(load: LoadChecks, path: tuple[object, ...], gait: str) -> None:
    """`gait` (the value of the field at `path`) names a gait_reference component of the scenario."""
    gaits = load.sources_of_kind(KIND)
    if gait not in gaits:
        allowed = ", ".join(gaits) or "none in this scenario"
        raise load.fail(path, f"'{gait}' is not a {KIND} component{load.suggest(gait, gaits)}; allowed: {allowed}")


def _phases_missing(load: LoadChecks, gait: GaitSource, strides: tuple[float, float], stride_s: float) -> list[str]:
    """The gait phases of `gait` with no sample of the run's time grid inside a stride window, found with the
    metrics' own phase masks on the reference sampled around the window."""
    h, n_steps = load.step_s, load.n_steps
    lo, hi = strides
    t0, t1 = max(0.0, lo * stride_s - gait.stride_s), min(n_steps * h, hi * stride_s + gait.stride_s)
    k0, k1 = math.floor(t0 / h), math.ceil(t1 / h)
    thin = max(1, math.ceil((k1 - k0 + 1) / _MAX_PHASE_SAMPLES))
    times = np.arange(k0, min(k1, n_steps) + 1, thin) * h
    rows = gait.sample(times)
    signals = {f"{gait.name}.{port.name}": rows[j] for j, port in enumerate(gait.outputs)}
    inside = window_mask(strides, times, stride_s)
    return [p for p, mask in gait_phases(signals, gait.name).items() if not (mask & inside).any()]


def check_phases(load: LoadChecks, at: tuple[object, ...], gait: str, strides: Window) -> None:
    """A window shorter than two strides holds every phase of the gait a per-phase metric reports."""
    source, stride_s = load.sources.get(gait), load.unit_seconds(STRIDES)
    if strides is None or stride_s is None or not isinstance(source, GaitSource):
        return
    lo, hi = strides
    if (hi - lo) * stride_s < 2.0 * source.stride_s:
        missing = _phases_missing(load, source, strides, stride_s)
        if missing:
            shown = f"window [{lo:g}, {hi:g}] strides"
            problem = f"{shown} holds no {' and no '.join(missing)} of gait '{gait}'; widen it to a whole stride"
            raise load.fail((*at, "strides"), problem)


def check_complete_stride(load: LoadChecks, at: tuple[object, ...]) -> None:
    """Per-stride values need a gait reference and a run that holds at least one complete stride."""
    stride_s = load.unit_seconds(STRIDES)
    if stride_s is None:
        raise load.fail((*at, "per_stride"), f"per-stride values need a {KIND} component")
    if math.floor(load.n_steps * load.step_s / stride_s + 1e-9) < 1:
        problem = f"the run ({load.run_text(STRIDES)}) holds no complete stride; {load.lengthen(1, STRIDES)}"
        raise load.fail((*at, "per_stride"), problem)
