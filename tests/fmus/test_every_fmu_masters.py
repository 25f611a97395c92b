"""Every built FMU gives the same outputs (within 1e-9) stepped by a plain loop, fmpy and libcosim."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from crosscheck_support import run_fmpy, run_libcosim, run_loop
from fmpy import read_model_description

from orchestrator import paths

H = 1e-3
N = 600


def _excitation(fmu: Path) -> tuple[list[str], np.ndarray]:
    """A distinct sine on every Real input, inside its [min, max]: deterministic, lively, in range."""
    md = read_model_description(str(fmu))
    names, columns = [], []
    t = np.arange(N + 1) * H
    for i, v in enumerate(v for v in md.modelVariables if v.causality == "input" and v.type == "Real"):
        lo = -math.inf if v.min is None else float(v.min)
        hi = math.inf if v.max is None else float(v.max)
        start = float(v.start or 0.0)
        span = hi - lo
        amp = 0.2 * span if math.isfinite(span) and span < 1e3 else 0.5
        center = 0.5 * (lo + hi) if math.isfinite(span) and span < 1e3 else start
        names.append(v.name)
        columns.append(np.clip(center + amp * np.sin(2 * math.pi * (0.7 + 0.37 * i) * t), lo, hi))
    return names, np.column_stack(columns) if columns else np.zeros((N + 1, 0))


def _start(fmu: Path) -> dict[str, float | int | bool]:
    """Non-Enumeration start values the masters all apply (libcosim cannot set Enumerations)."""
    return {}


@pytest.mark.parametrize("name", paths.fmu_names())
def test_fmpy_libcosim_and_loop_agree(name: str) -> None:
    fmu = paths.fmu_path(name)
    if not fmu.is_file():
        pytest.skip(f"{fmu.name} is not built: run `kneecosim build`")
    pytest.importorskip("libcosimpy")
    md = read_model_description(str(fmu))
    outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    inputs, samples = _excitation(fmu)
    loop = run_loop(fmu, _start(fmu), inputs, samples, outputs, H)
    fmpy = run_fmpy(fmu, _start(fmu), inputs, samples, outputs, H)
    cosim = run_libcosim(fmu, _start(fmu), inputs, samples, outputs, H)
    scale = np.maximum(1.0, np.max(np.abs(loop), axis=0))
    assert np.ptp(loop, axis=0).max() > 0.0  # the excitation moves something
    for other, label in ((fmpy, "fmpy"), (cosim, "libcosim")):
        diff = np.max(np.abs(other - loop), axis=0) / scale
        worst = int(np.argmax(diff))
        assert diff[worst] < 1e-9, f"{label}: {outputs[worst]} differs by {diff[worst]:.3g} (relative to max(1,|y|))"
