"""A scenario's metrics evaluated on the recorded signals. The kinds are registered by plug-ins
(kneecosim.extension.Metric); the engine hands each the full-rate run and collects its summary entries.

Every entry is a finite number, a list, or None, never NaN: a metric that is undefined says why in
`MetricValues.undefined`, so that summary.json stays strict JSON and a reader sees why a number is missing."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RunData:
    """The full-rate run a metric is evaluated on (kneecosim.extension.RunSignals)."""

    times_s: np.ndarray
    signals: Mapping[str, np.ndarray]
    units: Mapping[str, float | None]  # seconds per duration unit in this scenario

    def unit_seconds(self, unit: str) -> float | None:
        return 1.0 if unit == "seconds" else self.units.get(unit)
