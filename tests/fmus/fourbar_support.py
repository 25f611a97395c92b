"""An independent reading of the brace four-bar (seed 003 Table II, fmus/Clutch/README.md eq. 1) for the tests:
the tibial pivot C is found by root finding on the angle of the crossed link A-C, the branch by the crossing of
the links A-C and B-D, and the frontal pin distance |C - B| follows (README eq. 13). Nothing here is taken from
the Clutch's C code."""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

# seed 003 Table II (mm and deg), as read in fmus/Clutch/README.md "Transmission"
L1, L2, L3, L4 = 44.5e-3, 51.6e-3, 40.9e-3, 47.2e-3
PITCH_FEMORAL, PITCH_TIBIAL = math.radians(-27.5), math.radians(-19.5)
RANGE = math.radians(120.0)  # brace stops 0-120 deg (seed 003 Fig. 2 D)
B = L1 * np.exp(1j * PITCH_FEMORAL)  # femoral pivots: A at the origin, B


def _segments_cross(p1: complex, p2: complex, q1: complex, q2: complex) -> bool:
    def side(a: complex, b: complex, c: complex) -> float:
        return ((b - a).conjugate() * (c - a)).imag

    return side(p1, p2, q1) * side(p1, p2, q2) < 0.0 and side(q1, q2, p1) * side(q1, q2, p2) < 0.0


def _roots(theta: float) -> list[complex]:
    """Both assemblies (C) at knee angle theta (the tibial link D->C points at pitch_tibial - theta)."""
    w = L3 * np.exp(1j * (PITCH_TIBIAL - theta))

    def residual(phi: float) -> float:  # C = L2 e^{i phi}, D = C - w must lie at L4 from B
        return abs(L2 * np.exp(1j * phi) - w - B) - L4

    grid = np.linspace(-math.pi, math.pi, 721)
    values = [residual(p) for p in grid]
    return [
        L2 * np.exp(1j * brentq(residual, grid[k], grid[k + 1], xtol=1e-15))
        for k in range(len(grid) - 1)
        if values[k] * values[k + 1] < 0.0
    ]


def pin_distances(thetas: np.ndarray) -> np.ndarray:
    """|C - B| along increasing knee angles from 0: at extension the crossed assembly (links A-C and B-D cross)
    with the tibial link distal to the femoral link A-B, then the assembly continuous with it (the root nearest
    to the previous C)."""
    assert thetas[0] == 0.0 and np.all(np.diff(thetas) > 0.0) and np.max(np.diff(thetas)) < 0.02
    w0 = L3 * np.exp(1j * PITCH_TIBIAL)

    def distal(p: complex) -> bool:  # on the side of the line A-B that points down the leg (-y)
        return (B.conjugate() * p).imag * (B.conjugate() * -1j).imag > 0.0

    (c,) = [r for r in _roots(0.0) if _segments_cross(0j, r, B, r - w0) and distal(r) and distal(r - w0)]
    out = np.empty(len(thetas))
    for k, theta in enumerate(thetas):
        c = min(_roots(float(theta)), key=lambda r: abs(r - c))
        out[k] = abs(c - B)
    return out
