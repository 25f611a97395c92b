"""The plot decoration `shade_stance: <gait>`: grey spans where a gait reference is in stance (heel strike to
toe-off) on every panel, as seed 001 Fig. 18 shades them."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any

import numpy as np
from pydantic import Field

from analyses.metrics.windows import check_gait
from kneecosim.extension import NAME, LoadChecks, PlotDecoration


def _check(gait: str, load: LoadChecks, path: tuple[object, ...]) -> None:
    check_gait(load, path, gait)


def _draw(ax: Any, times_s: np.ndarray, signals: Mapping[str, np.ndarray], gait: str) -> None:
    stance = signals[f"{gait}.stance"] > 0.5
    edges = np.flatnonzero(np.diff(np.r_[0, stance.astype(np.int8), 0]))
    for start, stop in zip(edges[::2], edges[1::2], strict=True):
        ax.axvspan(times_s[start], times_s[stop - 1], color="0.85", alpha=0.5, linewidth=0)


SHADE_STANCE = PlotDecoration(
    annotation=Annotated[str, Field(pattern=NAME)],
    check=_check,
    draw=_draw,
    note="; grey: reference stance",
)
