"""The three periods of a gait reference's stride that per-phase results are reported over (seed 001 Fig. 3b)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

PHASES = ("stance", "swing_flexion", "swing_extension")


def gait_phases(signals: Mapping[str, np.ndarray], gait: str) -> dict[str, np.ndarray]:
    """Masks of the reference trial's phases from the recorded signals of gait source `gait`: stance = heel
    strike to toe-off (the trial's force-plate event), swing flexion = toe-off to the recorded knee's largest
    flexion in that swing, swing extension = from there to the next heel strike."""
    stance = signals[f"{gait}.stance"] > 0.5
    stride = np.round(signals[f"{gait}.stride"]).astype(np.int64)
    knee = signals[f"{gait}.knee.phi"]
    flexion = np.zeros(stance.size, dtype=bool)
    swing = ~stance
    for k in np.unique(stride[swing]):
        idx = np.flatnonzero(swing & (stride == k))
        peak = idx[np.argmax(knee[idx])]
        flexion[idx[idx <= peak]] = True
    return {"stance": stance, "swing_flexion": flexion, "swing_extension": swing & ~flexion}
