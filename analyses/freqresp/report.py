"""The files of a `kneecosim freqresp` folder: freqresp.csv (one row per line) and freqresp.json (settings,
seed, lines, summary). Degrees and dB only here, at the edge."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from analyses.freqresp.analysis import FreqResp
from orchestrator.sources import multisine_lines


def db(x: np.ndarray) -> np.ndarray:
    return 20.0 * np.log10(np.abs(x))


def deg(x: np.ndarray) -> np.ndarray:
    return np.degrees(np.angle(x))


def columns(result: FreqResp) -> dict[str, np.ndarray]:
    """The CSV's columns: f_hz; per output <out>_db, <out>_deg, <out>_coherence (gamma² of the injected input
    and the output), and with a model <out>_model_db/_deg, <out>_error_db/_deg; loop_db, loop_deg,
    loop_coherence with a loop gain."""
    est = result.estimate
    cols: dict[str, np.ndarray] = {"f_hz": est.f_hz}
    for name, r in est.outputs.items():
        cols |= {f"{name}_db": db(r.frf), f"{name}_deg": deg(r.frf), f"{name}_coherence": r.coherence}
        if name in result.model:
            model, err = result.model[name], result.errors[name]
            cols |= {f"{name}_model_db": db(model), f"{name}_model_deg": deg(model)}
            cols |= {f"{name}_error_db": err.error_db, f"{name}_error_deg": err.error_deg}
    if est.loop is not None and est.coherence_loop is not None:
        cols |= {"loop_db": db(est.loop), "loop_deg": deg(est.loop), "loop_coherence": est.coherence_loop}
    return cols


def write_csv(result: FreqResp, path: Path) -> None:
    cols = columns(result)
    with path.open("w", newline="", encoding="utf-8") as fh:
        out = csv.writer(fh)
        out.writerow(list(cols))
        for j in range(result.estimate.f_hz.size):
            out.writerow([f"{c[j]:.9g}" for c in cols.values()])


def summary(result: FreqResp) -> dict[str, Any]:
    """Settings, seed, lines and per output the band's smallest coherence and (with a model) largest errors.
    With --excitation the settings are the scenario's multisine's."""
    inj, s, est = result.injection, result.settings, result.estimate
    spec = inj.lines
    H = result.step_s
    f_10h = 1.0 / (10.0 * H)
    keep = est.f_hz <= f_10h * (1 + 1e-12)
    lines: list[dict[str, Any]] = [
        {"k": int(k), "f_hz": float(f)} for k, f in zip(spec.harmonics(), est.f_hz, strict=True)
    ]
    if inj.phases is not None:  # the multisine: amplitude and phase (per realization) of each line
        _, amplitudes = multisine_lines(spec)
        for j, line in enumerate(lines):
            line["amplitude"] = float(amplitudes[j])
            line["phase_rad"] = [float(p) for p in inj.phases[:, j]]
    outputs: dict[str, Any] = {}
    for name, r in est.outputs.items():
        entry: dict[str, Any] = {
            "min_coherence": float(r.coherence.min()),
            "min_coherence_excitation": float(r.coherence_excitation.min()),
        }
        if name in result.errors:
            err = result.errors[name]
            entry["model"] = err.summary()
            if keep.any():
                entry["model_up_to_1_over_10H"] = err.within(f_10h).summary()
        outputs[name] = entry
    out: dict[str, Any] = {
        "scenario": str(inj.scenario.file),
        "input": inj.input,
        "driver": inj.driver,
        "constant": inj.constant,
        "excitation": inj.excitation,
        "injected": inj.adder is not None,  # False: the scenario's own multisine (--excitation)
        "outputs": outputs,
        "estimator": "H = S_d,y / S_d,u per line (the excitation d as instrument, u the signal at the input)",
        "signal": s.signal,
        "settings": {
            "amplitude": s.amplitude,
            "period_s": spec.period_s,
            "f_min_hz": spec.f_min_hz,
            "f_max_hz": spec.f_max_hz,
            "lines_per_decade": spec.lines_per_decade,
            "periods": s.periods,
            "settle_periods": s.settle_periods,
            "realizations": spec.realizations,
            "step_s": H,
            # the scenario's own length with --excitation
            "duration_s": s.duration_s() if inj.adder is not None else inj.scenario.n_steps * H,
        },
        "seed": inj.scenario.spec.seed,
        "excitation_seed": inj.excitation_seed,
        "periods_used": est.periods,
        "lines": lines,
        "overrides": list(inj.overrides),
        "model": None if result.request.model is None else result.request.model.source,
        "loop": None,
    }
    if est.loop is not None and est.coherence_loop is not None:
        out["loop"] = {
            "signal": result.request.loop,
            "estimator": "L = -S_d,c / S_d,u (c the loop's return to the injected input)",
            "min_coherence": float(est.coherence_loop.min()),
        }
    return out


def _finite(value: Any) -> Any:
    """JSON-ready: nan as null, infinities as "inf"/"-inf"."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    return value


def write_json(result: FreqResp, path: Path) -> None:
    text = json.dumps(_finite(summary(result)), indent=2, sort_keys=True, allow_nan=False) + "\n"
    path.write_text(text, encoding="utf-8")
