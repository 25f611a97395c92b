"""Stride windows of metrics and plots checked against the run when a scenario loads: inside the run,
holding samples, holding every gait phase a per-phase metric needs, so that no metric is computed over an
empty or shorter window than its label says after the whole simulation."""

from __future__ import annotations

import math

import numpy as np

from orchestrator.errors import Checker
from orchestrator.metrics import gait_phases, window_mask
from orchestrator.scenario_schema import ScenarioFile
from orchestrator.sources import GaitSource, SignalSource

_MAX_PHASE_SAMPLES = 200_000  # grid of the load-time phase check (a finer run is thinned to this)


def _phases_missing(
    gait: GaitSource, window: tuple[float, float], stride_s: float, h: float, n_steps: int
) -> list[str]:
    """The gait phases of `gait` with no sample of the run's time grid inside a stride window (strides of
    `stride_s`), found with the metrics' own phase masks on the reference sampled around the window."""
    lo, hi = window
    t0, t1 = max(0.0, lo * stride_s - gait.stride_s), min(n_steps * h, hi * stride_s + gait.stride_s)
    k0, k1 = math.floor(t0 / h), math.ceil(t1 / h)
    thin = max(1, math.ceil((k1 - k0 + 1) / _MAX_PHASE_SAMPLES))
    times = np.arange(k0, min(k1, n_steps) + 1, thin) * h
    rows = gait.sample(times)
    signals = {f"{gait.name}.{port.name}": rows[j] for j, port in enumerate(gait.outputs)}
    inside = window_mask(window, times, stride_s)
    return [p for p, mask in gait_phases(signals, gait.name).items() if not (mask & inside).any()]


def check_windows(
    chk: Checker, spec: ScenarioFile, sources: dict[str, GaitSource | SignalSource], n_steps: int
) -> None:
    """Every metric's and plot's stride window lies inside the run and holds samples, a per-phase metric's
    window every gait phase, a per-stride metric's run a complete stride: checked when the scenario loads,
    so that no metric comes out empty, or over fewer strides than its label says, after the whole run."""
    gaits = [s for s in sources.values() if isinstance(s, GaitSource)]
    for k, metric in enumerate(spec.metrics):
        if getattr(metric, "per_stride", False) and not gaits:
            raise chk.fail(("metrics", k, "per_stride"), "per-stride values need a gait_reference component")
    if not gaits:
        return  # a stride window without a gait reference is refused with the signals above
    h, stride_s = spec.step_s, gaits[0].stride_s
    end_s = n_steps * h
    if spec.duration.strides is not None:
        run = f"{spec.duration.strides:g} stride{'' if spec.duration.strides == 1 else 's'} = {end_s:.4g} s"
    else:
        run = f"{end_s:.4g} s = {end_s / stride_s:.3g} strides"

    def longer(strides: float) -> str:
        if spec.duration.strides is not None:
            return f"set duration.strides to {strides:g} or more"
        return f"set duration.seconds to {math.ceil(strides * stride_s * 1000.0) / 1000.0:g} or more"

    windows: list[tuple[tuple[object, ...], tuple[float, float] | None, str | None]] = [
        (("metrics", k), m.strides, getattr(m, "gait", None)) for k, m in enumerate(spec.metrics)
    ]
    windows += [(("plots", k), p.strides, None) for k, p in enumerate(spec.plots)]
    for where, window, gait in windows:
        if window is None:
            continue
        lo, hi = window
        shown = f"window [{lo:g}, {hi:g}] strides"
        if hi * stride_s / h > n_steps + 1e-9:  # the tolerance of n_steps: a run of `hi` strides is enough
            raise chk.fail((*where, "strides"), f"{shown} ends after the run ({run}); {longer(hi)}")
        if (hi - lo) * stride_s < 2.0 * h:
            first, last = max(0, math.floor(lo * stride_s / h) - 1), min(n_steps, math.ceil(hi * stride_s / h) + 1)
            if not window_mask(window, np.arange(first, last + 1) * h, stride_s).any():
                raise chk.fail((*where, "strides"), f"{shown} holds no sample of the run's {h:g} s steps; widen it")
        source = sources.get(gait) if gait is not None else None
        if isinstance(source, GaitSource) and (hi - lo) * stride_s < 2.0 * source.stride_s:
            missing = _phases_missing(source, window, stride_s, h, n_steps)
            if missing:
                problem = f"{shown} holds no {' and no '.join(missing)} of gait '{gait}'; widen it to a whole stride"
                raise chk.fail((*where, "strides"), problem)
    n_complete = math.floor(end_s / stride_s + 1e-9)
    for k, metric in enumerate(spec.metrics):
        if getattr(metric, "per_stride", False) and n_complete < 1:
            raise chk.fail(("metrics", k, "per_stride"), f"the run ({run}) holds no complete stride; {longer(1)}")
