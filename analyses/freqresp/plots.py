"""freqresp.png: per output (and the loop gain) magnitude, phase and coherence at the excited lines, with the
user's model and its error when one is given. Degrees and dB only here, at the edge."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from analyses.freqresp.analysis import FreqResp


def _db(x: np.ndarray) -> np.ndarray:
    return 20.0 * np.log10(np.abs(x))


def _deg(x: np.ndarray) -> np.ndarray:
    return np.degrees(np.unwrap(np.angle(x)))


def plot_bode(result: FreqResp, path: Path) -> None:
    """One column per output (and one for the loop gain): magnitude, phase, coherence; the model dashed."""
    est, inj = result.estimate, result.injection
    source = result.request.model.source if result.request.model is not None else ""
    columns = [(name, f"{name} / {inj.input}", r.frf, r.coherence) for name, r in est.outputs.items()]
    if est.loop is not None and est.coherence_loop is not None:
        title = f"loop gain at {inj.input}: -{result.request.loop} / {inj.input}"
        columns.append(("loop", title, est.loop, est.coherence_loop))
    cols = len(columns)
    fig, axes = plt.subplots(3, cols, figsize=(7 * cols, 9), sharex=True, squeeze=False)
    f_10h = 1.0 / (10.0 * result.step_s)
    f = est.f_hz
    for c, (name, title, frf, coherence) in enumerate(columns):
        ax = axes[:, c]
        ax[0].semilogx(f, _db(frf), "o-", color="C3", markersize=3, label="co-simulation")
        ax[1].semilogx(f, _deg(frf), "o-", color="C3", markersize=3)
        if name in result.model:
            model = result.model[name]
            ax[0].semilogx(f, _db(model), "--", color="C0", label=f"model {source}")
            ax[1].semilogx(f, _deg(model), "--", color="C0")
            err = result.errors[name].within(f_10h)
            if err.f_hz.size:
                s = err.summary()
                title += (
                    f"\nup to 1/(10H): max |error| {s['max_abs_error_db']:.3f} dB, {s['max_abs_error_deg']:.2f} deg"
                )
        ax[2].semilogx(f, coherence, "o-", color="C1", markersize=3)
        ax[0].set_title(title, fontsize=9)
        ax[0].set_ylabel("magnitude [dB]")
        ax[1].set_ylabel("phase [deg]")
        ax[2].set_ylabel("coherence")
        ax[2].set_ylim(min(0.9, float(np.nanmin(coherence)) - 0.01), 1.005)
        ax[2].set_xlabel("frequency [Hz]")
        for a in ax:
            a.axvline(f_10h, color="0.5", linestyle=":", linewidth=0.8)
            a.grid(True, which="both", alpha=0.3)
        ax[0].legend(fontsize=8, loc="best")
    what = result.settings.signal if inj.adder is not None else inj.excitation
    fig.suptitle(f"{inj.scenario.spec.name}: {what} at {inj.input}, {est.periods} periods")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
