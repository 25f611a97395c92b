"""A knee trajectory over the gait cycle as a fast periodic table, with seed 001's Eq. 1 applied to its swing.

Eq. 1 sets the swing-flexion peak, A_knee = CA_knee × Hip_pp. Here it scales only the swing excursion
above the template's mid-stance minimum, from that minimum to the end of the cycle:
K_g(φ) = K(φ) + (g - 1)·max(K(φ) - K_floor, 0), with g chosen so that the peak becomes A_knee. Stance
is left as recorded (seed 001 section 2.1.1: its variations come from loading), and the curve stays
continuous for any g. Lookups are linear on a uniform grid (pure Python, per tick).
"""

from __future__ import annotations

import numpy as np

from kneecosim.gait.winter import WinterNormal, winter_normal

#: Grid points per cycle. With 2000 the linear-interpolation error of Winter's knee is below 1e-5 rad.
GRID = 2000
#: The mid-stance minimum is searched for in this phase window (Winter's lies at 0.40).
MID_STANCE = (0.25, 0.55)


class KneeTemplate:
    """Knee angle (rad, flexion +) and its phase derivative (rad per cycle) at any phase, for a swing gain g."""

    def __init__(self, values: np.ndarray, slopes: np.ndarray) -> None:
        if values.shape != (GRID,) or slopes.shape != (GRID,):
            raise ValueError(f"values and slopes must hold {GRID} samples over one cycle")
        self._values = [float(v) for v in values] + [float(values[0])]
        self._slopes = [float(v) for v in slopes] + [float(slopes[0])]
        grid = np.arange(GRID) / GRID
        window = (grid >= MID_STANCE[0]) & (grid <= MID_STANCE[1])
        i_floor = int(np.flatnonzero(window)[np.argmin(values[window])])
        self.swing_start = float(grid[i_floor])  # phase of the mid-stance minimum
        self.floor = float(values[i_floor])  # rad, K_floor
        i_peak = int(np.argmax(values))
        self.peak = float(values[i_peak])  # rad, swing peak of the template
        self.peak_phase = float(grid[i_peak])

    @classmethod
    def from_winter(cls, ensemble: WinterNormal | None = None) -> KneeTemplate:
        """Winter's normal-cadence knee (the shipped ensemble unless one is given)."""
        source = ensemble if ensemble is not None else winter_normal()
        grid = np.arange(GRID) / GRID
        return cls(source.at("knee", grid), source.at("knee", grid, derivative=1))

    def gain_for_peak(self, peak: float) -> float:
        """Swing gain g that makes the swing peak `peak` rad (Eq. 1's A_knee)."""
        return (peak - self.floor) / (self.peak - self.floor)

    def in_swing(self, phase: float) -> bool:
        """True where the gain acts: from the mid-stance minimum to the end of the cycle."""
        return phase % 1.0 >= self.swing_start

    def value(self, phase: float, gain: float = 1.0) -> float:
        """K_g(phase), rad."""
        p = phase % 1.0
        base = self._lookup(self._values, p)
        if p >= self.swing_start and base > self.floor:
            return base + (gain - 1.0) * (base - self.floor)
        return base

    def slope(self, phase: float, gain: float = 1.0) -> float:
        """dK_g/dphase, rad per cycle (times the phase rate in 1/s it is the knee's rate)."""
        p = phase % 1.0
        base = self._lookup(self._slopes, p)
        if p >= self.swing_start and self._lookup(self._values, p) > self.floor:
            return gain * base
        return base

    @staticmethod
    def _lookup(table: list[float], p: float) -> float:
        x = p * GRID
        i = min(int(x), GRID - 1)
        f = x - i
        return table[i] + f * (table[i + 1] - table[i])
