"""Winter's normal-cadence ensemble: shipped bytes, signs and units, periodic interpolation, bad input."""

from __future__ import annotations

import csv
import hashlib
import math
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from kneecosim.gait import GaitDataError
from kneecosim.gait.winter import N_SAMPLES, WINTER_CSV, WINTER_DIR, load_winter_normal, winter_normal


def _raw_column(name: str) -> np.ndarray:
    with WINTER_CSV.open(newline="", encoding="utf-8") as handle:
        return np.array([float(row[name]) for row in csv.DictReader(handle)])


def test_shipped_files_match_the_readme_checksums() -> None:
    readme = (WINTER_DIR / "README.md").read_text(encoding="utf-8")
    rows = re.findall(r"^\| `([^`]+)` \| (\d+) \| ([0-9a-f]{64}) \|$", readme, flags=re.M)
    listed = {name: (int(size), digest) for name, size, digest in rows}
    assert set(listed) == {p.name for p in WINTER_DIR.iterdir() if p.is_file()} - {"README.md"}
    for name, (size, digest) in listed.items():
        data = (WINTER_DIR / name).read_bytes()
        assert len(data) == size and hashlib.sha256(data).hexdigest() == digest, name


def test_signs_units_and_landmarks() -> None:
    w = winter_normal()
    assert w.phase.shape == (N_SAMPLES,) and w.phase[0] == 0.0 and w.phase[-1] == pytest.approx(0.98)
    np.testing.assert_array_equal(w.knee_rad, -_raw_column("knee_angle_r_mean_rad"))  # OpenSim: negative = flexion
    np.testing.assert_array_equal(w.hip_rad, _raw_column("hip_flexion_r_mean_rad"))
    assert np.all(w.knee_sd_rad > 0.0) and not w.knee_rad.flags.writeable
    p = np.linspace(0.0, 1.0, 10001)[:-1]
    knee, hip = w.at("knee", p), w.at("hip", p)
    # The spline's extrema against an independent interpolation of the shipped samples: the vertex of the parabola
    # through the largest (smallest) raw sample and its two neighbours. Both interpolate the same 2 %-spaced
    # samples, so they agree to a small fraction of that spacing and of the curve's local change.
    knee_peak, knee_at = _parabola_vertex(-_raw_column("knee_angle_r_mean_rad"), np.argmax)
    hip_peak, hip_peak_at = _parabola_vertex(_raw_column("hip_flexion_r_mean_rad"), np.argmax)
    hip_low, hip_low_at = _parabola_vertex(_raw_column("hip_flexion_r_mean_rad"), np.argmin)
    assert math.degrees(knee.max() - knee_peak) == pytest.approx(0.0, abs=0.1)
    assert p[knee.argmax()] == pytest.approx(knee_at, abs=1e-3)
    assert p[hip.argmax()] == pytest.approx(hip_peak_at, abs=1e-3)
    assert p[hip.argmin()] == pytest.approx(hip_low_at, abs=1e-3)
    assert math.degrees(hip.min() - hip_low) == pytest.approx(0.0, abs=0.1)
    assert math.degrees(hip.max() - hip_peak) == pytest.approx(0.0, abs=0.1)
    # the landmarks data/gait/winter_normal/README.md quotes are these
    readme = " ".join((WINTER_DIR / "README.md").read_text(encoding="utf-8").split())
    assert f"Swing peak {math.degrees(knee.max()):.1f}° at {100 * p[knee.argmax()]:.0f} %" in readme
    hip_range = f"{math.degrees(hip.min()):.1f}° to +{math.degrees(hip.max()):.1f}°".replace("-", "\u2212")
    assert f"Its range, {hip_range}," in readme
    assert f"maximum at {p[hip.argmax()]:.3f} of the cycle and minimum at {p[hip.argmin()]:.3f}" in readme


def _parabola_vertex(samples: np.ndarray, pick: Callable[[np.ndarray], np.intp]) -> tuple[float, float]:
    """Value and phase of the vertex of the parabola through samples[i-1..i+1], i = pick(samples), on the periodic
    2 % grid of the shipped ensemble."""
    i, n = int(pick(samples)), samples.size
    a, b, c = samples[(i - 1) % n], samples[i], samples[(i + 1) % n]
    d = 0.5 * (a - c) / (a - 2.0 * b + c)
    return float(b - 0.25 * (a - c) * d), float((i + d) / n)


def test_left_columns_are_the_right_ones_half_a_cycle_later() -> None:
    for name in ("hip_flexion", "knee_angle", "ankle_angle"):
        for stat in ("mean", "sd"):
            right, left = _raw_column(f"{name}_r_{stat}_rad"), _raw_column(f"{name}_l_{stat}_rad")
            np.testing.assert_array_equal(np.roll(right, N_SAMPLES // 2), left)


def test_periodic_interpolation() -> None:
    w = winter_normal()
    for curve, samples in (("knee", w.knee_rad), ("hip", w.hip_rad)):
        np.testing.assert_allclose(w.at(curve, w.phase), samples, atol=1e-12)
        p = np.array([-0.3, 0.0, 0.25, 0.999])
        np.testing.assert_allclose(w.at(curve, p), w.at(curve, p + 1.0), atol=1e-12)
        for nu in (1, 2):  # continuous across the 100 % / 0 % seam
            assert w.at(curve, 1.0 - 1e-9, nu) == pytest.approx(w.at(curve, 0.0, nu)[()], abs=1e-4)
        h = 1e-5
        slope = (w.at(curve, p + h) - w.at(curve, p - h)) / (2 * h)
        np.testing.assert_allclose(w.at(curve, p, 1), slope, atol=1e-6)
    with pytest.raises(KeyError, match="ankle"):
        w.spline("ankle")


def test_bad_files_give_one_line_errors(tmp_path: Path) -> None:
    lines = WINTER_CSV.read_text(encoding="utf-8").splitlines()
    short = tmp_path / "short.csv"
    short.write_text("\n".join(lines[:-1]) + "\n")
    with pytest.raises(GaitDataError, match="49 data rows"):
        load_winter_normal(short)
    renamed = tmp_path / "renamed.csv"
    renamed.write_text("\n".join([lines[0].replace("knee_angle_r_mean_rad", "knee"), *lines[1:]]) + "\n")
    with pytest.raises(GaitDataError, match="missing column knee_angle_r_mean_rad"):
        load_winter_normal(renamed)
    broken = tmp_path / "broken.csv"
    fields = lines[3].split(",")
    fields[4] = "nan"
    broken.write_text("\n".join([*lines[:3], ",".join(fields), *lines[4:]]) + "\n")
    with pytest.raises(GaitDataError, match="line 4, column knee_angle_r_mean_rad"):
        load_winter_normal(broken)
    with pytest.raises(GaitDataError, match="file not found"):
        load_winter_normal(tmp_path / "missing.csv")
