"""Tests of the WBDS loader on files as the public data set writes them: a UTF-8 byte-order mark before the
header, and NaN ground reaction forces while the foot is off the force plate."""

from __future__ import annotations

import dataclasses
import shutil
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pytest
from gait_support import expect_gait_error

from kneecosim.gait import (
    SHIPPED_TABLE,
    WbdsTrial,
    load_shipped_trial,
    load_wbds_trial,
    read_strides_table,
    trial_paths,
)
from kneecosim.gait.winter import WINTER_CSV, load_winter_normal

_BOM = b"\xef\xbb\xbf"
_MASS_WBDS01 = 74.3
_STRIDE_WBDS01_T05 = 1.0633


def _copy_pair(tmp_path: Path, subject: str = "WBDS01", trial: str = "T05") -> tuple[Path, Path]:
    ang, knt = trial_paths(subject, trial)
    return Path(shutil.copy(ang, tmp_path / "mineang.txt")), Path(shutil.copy(knt, tmp_path / "mineknt.txt"))


def _load(ang: Path, knt: Path, side: str = "R") -> WbdsTrial:
    return load_wbds_trial(ang, knt, mass_kg=_MASS_WBDS01, stride_s=_STRIDE_WBDS01_T05, side=side, name="WBDS01walkT05")


def _write_nan(path: Path, column: str, rows: Iterable[int]) -> None:
    """Replace the value of `column` on data rows `rows` (0 = Time 0) by NaN, keeping the file otherwise as is."""
    lines = path.read_text().splitlines()
    j = lines[0].split("\t").index(column)
    for r in rows:
        fields = lines[1 + r].split("\t")
        fields[j] = "NaN"
        lines[1 + r] = "\t".join(fields)
    path.write_text("\n".join(lines) + "\n")


def _column(path: Path, column: str) -> np.ndarray:
    lines = path.read_text().splitlines()
    j = lines[0].split("\t").index(column)
    return np.array([float(line.split("\t")[j]) for line in lines[1:]])


def _assert_same_trial(a: WbdsTrial, b: WbdsTrial, skip: Iterable[str] = ()) -> None:
    for field in dataclasses.fields(WbdsTrial):
        if field.name in skip:
            continue
        x, y = getattr(a, field.name), getattr(b, field.name)
        if isinstance(x, np.ndarray):
            assert np.array_equal(x, y), field.name
        else:
            assert x == y, field.name




# --- byte-order mark --------------------------------------------------------------------------------


def test_trial_with_a_byte_order_mark_equals_the_shipped_trial(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)
    for path in (ang, knt):
        path.write_bytes(_BOM + path.read_bytes())
    for side in ("R", "L"):
        _assert_same_trial(_load(ang, knt, side), load_shipped_trial("WBDS01", "T05", side), skip=("name",))


def test_strides_table_and_winter_ensemble_with_a_byte_order_mark(tmp_path: Path) -> None:
    table = tmp_path / "strides.csv"
    table.write_bytes(_BOM + SHIPPED_TABLE.read_bytes())
    assert read_strides_table(table) == read_strides_table()
    winter = tmp_path / "winter.csv"
    winter.write_bytes(_BOM + WINTER_CSV.read_bytes())
    mine, shipped = load_winter_normal(winter), load_winter_normal()
    for name in ("phase", "hip_rad", "hip_sd_rad", "knee_rad", "knee_sd_rad"):
        assert np.array_equal(getattr(mine, name), getattr(shipped, name)), name


# --- NaN forces in swing ------------------------------------------------------------------------------


def test_nan_forces_in_swing_are_no_contact(tmp_path: Path) -> None:
    """The rows where the shipped force is exactly 0 N (all strides off the plate) written as NaN: same trial."""
    ang, knt = _copy_pair(tmp_path)
    swing = np.flatnonzero(_column(knt, "RGRFY") == 0.0)
    assert swing.size == 38 and swing[0] > 60 and swing[-1] == 99
    _write_nan(knt, "RGRFY", swing)
    _write_nan(knt, "RGRFX", swing)
    mine, shipped = _load(ang, knt), load_shipped_trial("WBDS01", "T05", "R")
    assert mine.nan_force_rows == (("RGRFY", 38), ("RGRFX", 38))
    assert np.all(mine.grf_vertical_N[swing] == 0.0)
    _assert_same_trial(mine, shipped, skip=("name", "nan_force_rows", "grf_fore_aft_N"))
    # the fore-aft force of the shipped file is a few mN/kg, not 0, on some of those rows
    assert np.allclose(mine.grf_fore_aft_N, shipped.grf_fore_aft_N, rtol=0.0, atol=0.5)
    assert shipped.nan_force_rows == (("RGRFY", 0), ("RGRFX", 0))


def test_nan_below_the_contact_threshold_moves_toe_off_by_less_than_one_sample(tmp_path: Path) -> None:
    """Every row under 20 N blanked: the run starts next to a 51.9 N push-off sample (under 10 % of the peak)."""
    ang, knt = _copy_pair(tmp_path)
    below = np.flatnonzero(_column(knt, "RGRFY") * _MASS_WBDS01 < 20.0)
    _write_nan(knt, "RGRFY", below)
    _write_nan(knt, "RGRFX", below)
    mine, shipped = _load(ang, knt), load_shipped_trial("WBDS01", "T05", "R")
    assert mine.nan_force_rows == (("RGRFY", below.size), ("RGRFX", below.size))
    assert abs(mine.toe_off_fraction - shipped.toe_off_fraction) < 0.01
    assert np.array_equal(mine.knee_moment_Nm, shipped.knee_moment_Nm)


def test_short_nan_run_between_unloaded_samples(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)
    _write_nan(knt, "RGRFY", range(75, 80))
    trial = _load(ang, knt)
    assert trial.nan_force_rows == (("RGRFY", 5), ("RGRFX", 0))
    assert trial.toe_off_fraction == load_shipped_trial("WBDS01", "T05").toe_off_fraction


def test_other_sides_forces_are_not_read(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)
    _write_nan(knt, "LGRFY", range(20, 25))
    assert _load(ang, knt, "R").nan_force_rows == (("RGRFY", 0), ("RGRFX", 0))
    expect_gait_error(lambda: _load(ang, knt, "L"), str(knt), "LGRFY", "lines 22-26", "Time 20-24")


# --- NaN that would change the result ---------------------------------------------------------------


def test_nan_force_run_in_stance_is_refused(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)
    _write_nan(knt, "RGRFY", range(20, 26))
    expect_gait_error(
        lambda: _load(ang, knt), str(knt), "column RGRFY", "lines 22-27", "(Time 20-25)", "possibly in stance"
    )


def test_nan_from_late_stance_to_heel_strike_is_refused(tmp_path: Path) -> None:
    """A run ending at the closing heel strike still needs an unloaded sample before it (here 714 N at 50 %)."""
    ang, knt = _copy_pair(tmp_path)
    _write_nan(knt, "RGRFY", range(51, 100))
    expect_gait_error(lambda: _load(ang, knt), str(knt), "RGRFY", "lines 53-101", "Time 51-99")


def test_nan_at_heel_strike_is_refused(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)
    _write_nan(knt, "RGRFY", range(62, 101))
    expect_gait_error(lambda: _load(ang, knt), str(knt), "RGRFY", "line 102 (Time 100)", "heel strike")


def test_fore_aft_nan_where_the_vertical_force_is_loaded_is_refused(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)
    _write_nan(knt, "RGRFX", [40, 41, 70])
    expect_gait_error(
        lambda: _load(ang, knt), str(knt), "column RGRFX", "lines 42-43 (Time 40-41)", "RGRFY shows contact"
    )


def test_all_nan_force_column_is_refused(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)
    _write_nan(knt, "RGRFY", range(101))
    expect_gait_error(lambda: _load(ang, knt), str(knt), "column RGRFY", "every row")


@pytest.mark.parametrize("column", ["RKneeAngleZ", "RHipAngleZ", "RPelvisAngleZ"])
def test_nan_angle_is_refused(tmp_path: Path, column: str) -> None:
    """Even in swing: the angles drive the simulation in every row."""
    ang, knt = _copy_pair(tmp_path)
    _write_nan(ang, column, [70, 71, 72, 90])
    expect_gait_error(
        lambda: _load(ang, knt), str(ang), f"column {column}", "lines 72-74, 92 (Time 70-72, 90)", "angles"
    )


def test_nan_knee_moment_is_refused(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)
    _write_nan(knt, "RKneeMomentZ", [80])
    expect_gait_error(lambda: _load(ang, knt), str(knt), "column RKneeMomentZ", "line 82 (Time 80)", "knee moment")


def test_infinite_force_is_still_refused(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)
    lines = knt.read_text().splitlines()
    j = lines[0].split("\t").index("RGRFY")
    fields = lines[81].split("\t")
    fields[j] = "inf"
    lines[81] = "\t".join(fields)
    knt.write_text("\n".join(lines) + "\n")
    expect_gait_error(lambda: _load(ang, knt), str(knt), "RGRFY", "line 82", "finite")
