"""PNG plots of recorded signals; degrees only here, at the edge, when a plot asks for them."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from orchestrator.scenario_schema import PlotSpec


def _scaled(spec: PlotSpec, name: str, signals: dict[str, np.ndarray], units: dict[str, str]) -> np.ndarray:
    """A signal in the plot's unit: rad signals become degrees when the plot asks for deg."""
    converted = spec.unit == "deg" and units.get(name) == "rad"
    return signals[name] * (np.degrees(1.0) if converted else 1.0)


def _shade_stance(ax: plt.Axes, times_s: np.ndarray, stance: np.ndarray) -> None:
    """Grey spans where the gait reference is in stance (heel strike to toe-off)."""
    edges = np.flatnonzero(np.diff(np.r_[0, stance.astype(np.int8), 0]))
    for start, stop in zip(edges[::2], edges[1::2], strict=True):
        ax.axvspan(times_s[start], times_s[stop - 1], color="0.85", alpha=0.5, linewidth=0)


def plot_signals(
    spec: PlotSpec,
    times_s: np.ndarray,
    signals: dict[str, np.ndarray],
    units: dict[str, str],
    path: Path,
    stride_s: float | None = None,
) -> None:
    """Signals against time: one panel (with the difference of two signals below) or several panels."""
    window = np.ones(times_s.size, dtype=bool)
    if spec.strides is not None and stride_s is not None:
        lo, hi = spec.strides
        window = (times_s >= lo * stride_s - 1e-12) & (times_s <= hi * stride_s + 1e-12)
    t = times_s[window]
    two = bool(spec.signals) and len(spec.signals) == 2
    panels = spec.panels or [spec.signals]
    rows = len(panels) + (1 if two else 0)
    fig, axes = plt.subplots(rows, 1, figsize=(9, 2.0 + 2.2 * rows), sharex=True, squeeze=False)
    unit_of = {
        name: "deg" if spec.unit == "deg" and units.get(name) == "rad" else units.get(name, "")
        for name in spec.all_signals
    }
    for ax, panel in zip(axes[:, 0], panels, strict=False):
        if spec.shade_stance is not None:
            _shade_stance(ax, t, signals[f"{spec.shade_stance}.stance"][window] > 0.5)
        for name in panel:
            ax.plot(t, _scaled(spec, name, signals, units)[window], label=name, linewidth=1.0)
        ax.set_ylabel(f"[{unit_of[panel[0]]}]")
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0, 0].set_title(spec.title or spec.name)
    if two:
        a, b = spec.signals
        err = _scaled(spec, a, signals, units)[window] - _scaled(spec, b, signals, units)[window]
        axes[-1, 0].plot(t, err, color="tab:red", linewidth=0.8)
        axes[-1, 0].set_ylabel(f"{a.split('.')[0]} − {b.split('.')[0]} [{unit_of[a]}]")
        axes[-1, 0].grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("simulation time [s]" + ("; grey: reference stance" if spec.shade_stance else ""))
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
