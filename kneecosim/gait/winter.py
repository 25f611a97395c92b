"""Winter's normal-cadence walking ensemble (``data/gait/winter_normal``): hip and knee vs gait phase, SI units.

An independent template source: one published ensemble of people who are not in the Fukuchi trials the
controllers are evaluated on. The CSV keeps OpenSim signs (knee negative = flexion); here, once, the
knee becomes flexion + like the rest of the project. Curves are periodic quintic splines over phase.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import BSpline, make_interp_spline

from kneecosim.gait.csv_rows import read_csv_rows
from kneecosim.gait.errors import GaitDataError
from kneecosim.gait.strides import REPO_ROOT

FloatArray = NDArray[np.float64]

WINTER_DIR = REPO_ROOT / "data" / "gait" / "winter_normal"
WINTER_CSV = WINTER_DIR / "Winter_normal_meanSD_DERIVED.csv"

#: Samples of the ensemble: 0, 2, ..., 98 % of the gait cycle (the 100 % sample is the 0 % one).
N_SAMPLES = 50
#: Recording conditions stated with the data (data/gait/winter_normal/README.md).
STRIDE_S = 1.1396
SPEED_M_S = 1.325
MASS_KG = 56.7
HEIGHT_M = 1.62

CURVES = ("hip", "knee")
_COLUMNS = {
    "hip": ("hip_flexion_r_mean_rad", "hip_flexion_r_sd_rad", 1.0),
    "knee": ("knee_angle_r_mean_rad", "knee_angle_r_sd_rad", -1.0),  # OpenSim knee_angle: negative = flexion
}


@dataclass(frozen=True)
class WinterNormal:
    """The right-side ensemble (arrays read-only, 50 samples at `phase` = 0, 0.02, ..., 0.98).

    hip_rad: OpenSim hip_flexion, thigh relative to pelvis, flexion +. knee_rad: flexion +. *_sd_rad: the
    ensemble's standard deviation. The CSV's left-side columns are these shifted by exactly half a cycle
    (not a second measurement), so only the right side is read.
    """

    phase: FloatArray
    hip_rad: FloatArray
    hip_sd_rad: FloatArray
    knee_rad: FloatArray
    knee_sd_rad: FloatArray
    stride_s: float = STRIDE_S
    speed_m_s: float = SPEED_M_S
    _splines: dict[str, BSpline] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        knots = np.append(self.phase, 1.0)
        splines = {}
        for curve in CURVES:
            values = getattr(self, f"{curve}_rad")
            splines[curve] = make_interp_spline(knots, np.append(values, values[0]), k=5, bc_type="periodic")
        object.__setattr__(self, "_splines", splines)

    def spline(self, curve: str) -> BSpline:
        """Periodic quintic spline of `curve` ('hip' or 'knee') over phase 0..1; evaluate at phase % 1."""
        if curve not in CURVES:
            raise KeyError(f"unknown curve {curve!r}; available: {', '.join(CURVES)}")
        return self._splines[curve]

    def at(self, curve: str, phase: ArrayLike, derivative: int = 0) -> FloatArray:
        """`curve` (rad) or its phase derivative (rad per cycle^derivative) at any phase, wrapped to [0, 1)."""
        p = np.mod(np.asarray(phase, dtype=float), 1.0)
        return np.asarray(self.spline(curve)(p, nu=derivative), dtype=float)


def load_winter_normal(path: Path | str | None = None) -> WinterNormal:
    """Read the Winter ensemble CSV (default: the shipped copy); raises `GaitDataError` on bad input."""
    csv_path = Path(path) if path is not None else WINTER_CSV
    wanted = ["pct_gait_cycle"] + [c for mean, sd, _ in _COLUMNS.values() for c in (mean, sd)]
    rows = read_csv_rows(csv_path, wanted, "the Winter ensemble CSV")
    if len(rows) != N_SAMPLES:
        raise GaitDataError(f"{csv_path}: {len(rows)} data rows; the ensemble has {N_SAMPLES} (0..98 % in 2 % steps)")
    columns = {c: np.array([_number(csv_path, n, row, c) for n, row in rows]) for c in wanted}
    pct = columns["pct_gait_cycle"]
    if not np.allclose(pct, 2.0 * np.arange(N_SAMPLES), rtol=0.0, atol=1e-9):
        raise GaitDataError(f"{csv_path}: column pct_gait_cycle must run 0, 2, ..., 98")
    values = {}
    for curve, (mean, sd, sign) in _COLUMNS.items():
        values[f"{curve}_rad"] = _frozen(sign * columns[mean])
        values[f"{curve}_sd_rad"] = _frozen(columns[sd])
    return WinterNormal(phase=_frozen(pct / 100.0), **values)


@cache
def winter_normal() -> WinterNormal:
    """The shipped ensemble, read once per process (controllers build their templates from it)."""
    return load_winter_normal()


def _number(path: Path, line_no: int, row: dict[str, str | None], column: str) -> float:
    raw = (row.get(column) or "").strip()
    try:
        value = float(raw)
    except ValueError:
        raise GaitDataError(f"{path}: line {line_no}, column {column}: {raw!r} is not a number") from None
    if not math.isfinite(value):
        raise GaitDataError(f"{path}: line {line_no}, column {column}: {raw!r}; only finite numbers are allowed")
    return value


def _frozen(values: FloatArray) -> FloatArray:
    out = np.array(values, dtype=np.float64)
    out.setflags(write=False)
    return out
