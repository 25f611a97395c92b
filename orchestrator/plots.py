"""PNG plots of recorded signals; degrees only here, at the edge, when a plot asks for them."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from kneecosim.extension import PlotDecoration, window_mask
from orchestrator.scenario_schema import PlotSpec


def _scaled(spec: PlotSpec, name: str, signals: dict[str, np.ndarray], units: dict[str, str]) -> np.ndarray:
    """A signal in the plot's unit: rad signals become degrees when the plot asks for deg."""
    converted = spec.unit == "deg" and units.get(name) == "rad"
    return signals[name] * (np.degrees(1.0) if converted else 1.0)


class _Windowed(Mapping[str, np.ndarray]):
    """The signals cut to the plot's window, each only when a decoration reads it."""

    def __init__(self, signals: Mapping[str, np.ndarray], window: np.ndarray) -> None:
        self._signals, self._window = signals, window

    def __getitem__(self, name: str) -> np.ndarray:
        return self._signals[name][self._window]

    def __iter__(self) -> Iterator[str]:
        return iter(self._signals)

    def __len__(self) -> int:
        return len(self._signals)


def plot_signals(
    spec: PlotSpec,
    times_s: np.ndarray,
    signals: dict[str, np.ndarray],
    units: dict[str, str],
    path: Path,
    unit_s: Mapping[str, float | None] | None = None,
    decorations: Mapping[str, PlotDecoration] | None = None,
) -> None:
    """Signals against time: one panel (with the difference of two signals below) or several panels, over the
    plot's window (a key named after its duration unit, `unit_s` seconds each) with its decorations drawn."""
    window = np.ones(times_s.size, dtype=bool)
    for unit, per in (unit_s or {}).items():
        if isinstance(getattr(spec, unit, None), tuple) and per is not None:
            window = window_mask(getattr(spec, unit), times_s, per)
    set_keys = {key: d for key, d in (decorations or {}).items() if getattr(spec, key, None) is not None}
    used = {key: (d, getattr(spec, key)) for key, d in set_keys.items()}
    t = times_s[window]
    shown = _Windowed(signals, window)
    two = bool(spec.signals) and len(spec.signals) == 2
    panels = spec.panels or [spec.signals]
    rows = len(panels) + (1 if two else 0)
    fig, axes = plt.subplots(rows, 1, figsize=(9, 2.0 + 2.2 * rows), sharex=True, squeeze=False)
    unit_of = {
        name: "deg" if spec.unit == "deg" and units.get(name) == "rad" else units.get(name, "")
        for name in spec.all_signals
    }
    for ax, panel in zip(axes[:, 0], panels, strict=False):
        for decoration, value in used.values():
            decoration.draw(ax, t, shown, value)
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
    axes[-1, 0].set_xlabel("simulation time [s]" + "".join(d.note for d, _ in used.values()))
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
