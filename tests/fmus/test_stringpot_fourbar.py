"""The knee-angle string potentiometer reads the brace four-bar the Clutch models (issue 10 section 2, seed 003
III.D, Fig. 6b): Clutch.fmu publishes the frontal pin distance and its least-squares line, Sensors.fmu samples it
and inverts it with that line. Checked against an independent reading of the four-bar (fourbar_support); the
linearization error it gives with no fitting is compared with the paper's 3.3 %."""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from fmu_support import readme_quotes
from fourbar_support import RANGE, pin_distances
from scipy.integrate import simpson

from orchestrator.paths import fmu_path
from plants.fmu import FmuHandle

H = 1e-3
PAPER_ERROR = 0.033  # seed 003 III.D: maximum angular error 3.3 % of the full-scale range
THETA = np.linspace(0.0, RANGE, 2401)
PIN_PARAMS = {  # Sensors parameter <- Clutch calculated parameter (as the scenarios bind them)
    "stringpot.d_min": "fourbar.pin_d_extension",
    "stringpot.d_max": "fourbar.pin_d_flexion",
    "stringpot.fit_offset": "fourbar.pin_fit_offset",
    "stringpot.fit_slope": "fourbar.pin_fit_slope",
}


@pytest.fixture(scope="module")
def curve() -> np.ndarray:
    return pin_distances(THETA)


@pytest.fixture(scope="module")
def clutch_values() -> dict[str, float]:
    for name in ("Clutch", "Sensors"):
        if not fmu_path(name).is_file():
            pytest.skip(f"{name}.fmu is not built: run `kneecosim build` first")
    with FmuHandle(fmu_path("Clutch"), "clutch", unzip_dir=Path(tempfile.mkdtemp())) as h:
        h.initialize(0.0)
        names = [*PIN_PARAMS.values(), "fourbar.pin_linearity_error"]
        return {n: h.get_value(n) for n in names}


def test_clutch_publishes_the_frontal_pin_distance_of_its_four_bar(curve: np.ndarray) -> None:
    """The output at a few tibial-link angles equals the independent geometry (the state starts at knee.phi)."""
    for k in (0, 400, 1200, 2000, 2400):
        with FmuHandle(fmu_path("Clutch"), "clutch", unzip_dir=Path(tempfile.mkdtemp())) as h:
            h.set_values({"knee.phi": float(THETA[k])})
            h.initialize(0.0)
            assert h.get_value("tibia.phi") == THETA[k]
            assert h.get_value("fourbar.pin_distance") == pytest.approx(curve[k], rel=1e-12)


def test_ends_line_and_linearization_error_of_the_four_bar(curve: np.ndarray, clutch_values: dict[str, float]) -> None:
    """Ends at the brace stops, the continuous least-squares line over 0-120 deg and the largest error of its
    inversion; the error comes out near the paper's 3.3 % with nothing fitted."""
    assert clutch_values["fourbar.pin_d_extension"] == pytest.approx(curve[0], rel=1e-12)
    assert clutch_values["fourbar.pin_d_flexion"] == pytest.approx(curve[-1], rel=1e-12)
    mid = RANGE / 2.0
    slope = simpson((THETA - mid) * curve, x=THETA) / (RANGE**3 / 12.0)
    offset = simpson(curve, x=THETA) / RANGE - slope * mid
    assert clutch_values["fourbar.pin_fit_slope"] == pytest.approx(slope, rel=1e-9)
    assert clutch_values["fourbar.pin_fit_offset"] == pytest.approx(offset, rel=1e-9)
    error = np.max(np.abs((curve - offset) / slope - THETA)) / RANGE
    assert clutch_values["fourbar.pin_linearity_error"] == pytest.approx(error, abs=1e-9)
    print(f"frontal pins: {curve[0] * 1e3:.2f} .. {curve[-1] * 1e3:.2f} mm, linearization error {error:.4%}")
    assert np.all(np.diff(curve) > 0.0)  # monotone: the inversion is unique
    assert error == pytest.approx(PAPER_ERROR, abs=0.003)  # within a tenth of the paper's figure (printed above)
    # the Clutch and Sensors READMEs quote the computed pin range and error
    assert readme_quotes("Clutch", f"**{error:.2%} of full scale**".replace("%", " %"))
    fit = f"(`fourbar.pin_fit_slope` = {slope * 1e3:.2f} mm/rad, `fourbar.pin_fit_offset` = {offset * 1e3:.2f} mm)"
    assert readme_quotes("Clutch", fit)
    quoted = f"**{curve[0] * 1e3:.2f} … {curve[-1] * 1e3:.2f} mm over 0–120° and a linearization error of {error:.2%}"
    assert readme_quotes("Sensors", quoted.replace("%", " %"))


@contextmanager
def _sensors(values: dict[str, float], bits: int) -> Iterator[FmuHandle]:
    """Sensors with the string pot parameters bound to the Clutch's values, noise off."""
    with FmuHandle(fmu_path("Sensors"), "sensors") as h:
        h.set_values({p: values[c] for p, c in PIN_PARAMS.items()} | {"stringpot.noise": 0.0, "stringpot.bits": bits})
        h.initialize(0.0)
        yield h


def _sweep(h: FmuHandle, lengths: np.ndarray) -> np.ndarray:
    inp, out = h.buffer(["stringpot.length"]), h.buffer(["stringpot.phi", "stringpot.d"])
    rows = np.empty((lengths.size, 2))
    for k, length in enumerate(lengths):
        inp.values[:] = [length]
        h.push(inp)
        h.do_step(k * H, H)  # read at instant k, published at the end of the step
        rows[k] = h.pull(out)
    return rows


def test_sensors_invert_the_pin_distance_with_the_clutch_line(
    curve: np.ndarray, clutch_values: dict[str, float]
) -> None:
    """24 bits, noise off: stringpot.phi - theta peaks at the four-bar's linearization error."""
    with _sensors(clutch_values, 24) as h:
        phi, d = _sweep(h, curve).T
    span = curve[-1] - curve[0]
    np.testing.assert_allclose(d, curve, atol=span / 2**24)
    error = np.max(np.abs(phi - THETA)) / RANGE
    assert error == pytest.approx(clutch_values["fourbar.pin_linearity_error"], abs=1e-6)


def test_twelve_bits_over_the_brace_stroke(curve: np.ndarray, clutch_values: dict[str, float]) -> None:
    """The spool maps the pin distance at the two stops onto codes 0 .. 4095: levels (d_max - d_min) / 4095."""
    with _sensors(clutch_values, 12) as h:
        lengths = np.linspace(curve[1200], curve[1200] + 1e-3, 3001)
        phi, d = _sweep(h, lengths).T
        lsb = h.get_value("stringpot.lsb")
    assert lsb == pytest.approx((curve[-1] - curve[0]) / 4095, rel=1e-12)
    np.testing.assert_allclose(np.diff(np.unique(d)), lsb, rtol=1e-6)
    np.testing.assert_allclose(np.diff(np.unique(phi)), lsb / clutch_values["fourbar.pin_fit_slope"], rtol=1e-6)
