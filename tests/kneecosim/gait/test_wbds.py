"""Tests of the WBDS loader: units, sign conventions, the thigh-angle derivation, toe-off and bad input."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from gait_support import expect_gait_error

from kneecosim.gait import (
    WbdsTrial,
    find_toe_off,
    load_shipped_trial,
    load_wbds_trial,
    trial_paths,
)

# First data row of WBDS01walkT01 (right side), read by eye from the files.
_ROW0_ANG = {
    "RPelvisAngleZ": 15.0165,
    "RHipAngleZ": 34.6059,
    "RKneeAngleZ": 7.84149,
    "RAnkleAngleZ": -0.888355,
}
_ROW0_KNT = {"RKneeMomentZ": -0.119217, "RGRFY": 1.15689, "RGRFX": 0.191049}
_MASS_WBDS01 = 74.3


def _load(ang: Path, knt: Path, *, mass_kg: object = 70.0, stride_s: float = 1.0, side: str = "R") -> WbdsTrial:
    return load_wbds_trial(ang, knt, mass_kg=mass_kg, stride_s=stride_s, side=side)  # type: ignore[arg-type]


def _copy_pair(tmp_path: Path, subject: str = "WBDS01", trial: str = "T05") -> tuple[Path, Path]:
    ang, knt = trial_paths(subject, trial)
    return Path(shutil.copy(ang, tmp_path / "mineang.txt")), Path(shutil.copy(knt, tmp_path / "mineknt.txt"))


def _rewrite(path: Path, edit: object) -> None:
    lines = path.read_text().splitlines()
    assert callable(edit)
    path.write_text("\n".join(edit(lines)) + "\n")


def test_units_and_conversion_of_first_row() -> None:
    tr = load_shipped_trial("WBDS01", "T01", "R")
    assert tr.name == "WBDS01walkT01"
    assert tr.phase.shape == (101,)
    assert tr.phase[0] == 0.0 and tr.phase[-1] == 1.0
    assert np.allclose(np.diff(tr.phase), 0.01)
    assert tr.knee_rad[0] == pytest.approx(math.radians(_ROW0_ANG["RKneeAngleZ"]), abs=1e-12)
    assert tr.hip_rad[0] == pytest.approx(math.radians(_ROW0_ANG["RHipAngleZ"]), abs=1e-12)
    assert tr.pelvis_tilt_rad[0] == pytest.approx(math.radians(_ROW0_ANG["RPelvisAngleZ"]), abs=1e-12)
    assert tr.ankle_rad[0] == pytest.approx(math.radians(_ROW0_ANG["RAnkleAngleZ"]), abs=1e-12)
    expected_thigh = math.radians(_ROW0_ANG["RHipAngleZ"] - _ROW0_ANG["RPelvisAngleZ"])
    assert tr.thigh_rad[0] == pytest.approx(expected_thigh, abs=1e-12)
    # The file's knee moment is + = extensor, per kg: the project's is + = flexion, in N·m.
    assert tr.knee_moment_Nm[0] == pytest.approx(-_ROW0_KNT["RKneeMomentZ"] * _MASS_WBDS01, rel=1e-12)
    assert tr.grf_vertical_N[0] == pytest.approx(_ROW0_KNT["RGRFY"] * _MASS_WBDS01, rel=1e-12)
    assert tr.grf_fore_aft_N[0] == pytest.approx(_ROW0_KNT["RGRFX"] * _MASS_WBDS01, rel=1e-12)
    assert tr.time_s[-1] == pytest.approx(tr.stride_s)


def test_trial_is_immutable() -> None:
    tr = load_shipped_trial("WBDS03", "T05")
    with pytest.raises(ValueError):
        tr.knee_rad[3] = 0.0
    with pytest.raises(AttributeError):
        tr.mass_kg = 1.0  # type: ignore[misc]


def test_left_side_reads_left_columns() -> None:
    right = load_shipped_trial("WBDS02", "T03", "R")
    left = load_shipped_trial("WBDS02", "T03", "L")
    assert left.side == "L"
    assert not np.allclose(left.knee_rad, right.knee_rad)
    ang, _ = trial_paths("WBDS02", "T03")
    header = ang.read_text().splitlines()[0].split("\t")
    row50 = ang.read_text().splitlines()[51].split("\t")
    assert left.knee_rad[50] == pytest.approx(math.radians(float(row50[header.index("LKneeAngleZ")])))


def test_columns_are_found_by_name_not_position(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)

    def reverse_columns(lines: list[str]) -> list[str]:
        return ["\t".join(line.split("\t")[::-1]) for line in lines]

    _rewrite(ang, reverse_columns)
    _rewrite(knt, reverse_columns)
    shuffled = load_wbds_trial(ang, knt, mass_kg=74.3, stride_s=1.0633)
    shipped = load_shipped_trial("WBDS01", "T05")
    for field in ("knee_rad", "thigh_rad", "knee_moment_Nm", "grf_vertical_N", "foot_rad"):
        assert np.array_equal(getattr(shuffled, field), getattr(shipped, field)), field


def test_users_own_trial_from_a_copy(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)
    mine = load_wbds_trial(ang, knt, mass_kg=80.0, stride_s=1.1, side="L")
    shipped = load_shipped_trial("WBDS01", "T05", "L")
    assert mine.name == "mine"
    assert mine.stride_s == 1.1 and mine.mass_kg == 80.0
    assert np.allclose(mine.knee_moment_Nm, shipped.knee_moment_Nm * 80.0 / 74.3)
    assert np.array_equal(mine.knee_rad, shipped.knee_rad)
    named = load_wbds_trial(str(ang), str(knt), mass_kg=80.0, stride_s=1.1, name="session 3")
    assert named.name == "session 3"


def test_thigh_derivation_matches_the_independent_foot_angle_chain(shipped_sides: list[WbdsTrial]) -> None:
    """thigh - knee + ankle (the foot in the lab, toes-up +) must reproduce the file's FootAngleZ.

    The mean |difference| over the cycle stays below 3.5 deg on every trial and side (it is largest near heel
    strike, where the foot is inclined and out-of-plane rotation matters), and the same chain with the pelvis
    sign reversed (thigh = hip + tilt) is at least 3 times further off on every one, so the bound separates the
    two derivations; `pytest -s` prints both ranges.
    """
    discrepancies = []
    for tr in shipped_sides:
        chain = tr.thigh_rad - tr.knee_rad + tr.ankle_rad
        mad_deg = float(np.degrees(np.mean(np.abs(chain - tr.foot_rad))))
        wrong = tr.hip_rad + tr.pelvis_tilt_rad - tr.knee_rad + tr.ankle_rad
        wrong_mad_deg = float(np.degrees(np.mean(np.abs(wrong - tr.foot_rad))))
        assert mad_deg < 3.5, (tr.name, tr.side, mad_deg)
        assert wrong_mad_deg > 3.0 * mad_deg, (tr.name, tr.side, wrong_mad_deg)
        discrepancies.append((mad_deg, wrong_mad_deg))
    right, wrong = np.array(discrepancies).T
    print(f"\nfoot-angle chain: mean |difference| {right.min():.2f}-{right.max():.2f} deg (mean {right.mean():.2f}); "
          f"with the pelvis sign reversed {wrong.min():.1f}-{wrong.max():.1f} deg")  # fmt: skip
    assert float(np.mean(right)) < 1.5


def test_toe_off_fractions(shipped_sides: list[WbdsTrial]) -> None:
    """Toe-off where the force falls through 20 N (default): within 0.58-0.78 of the cycle on every trial side,
    within 0.58-0.61 at the fastest speed on the right (`pytest -s` prints the range per speed)."""
    for speed in ("T01", "T03", "T05", "T07"):
        fractions = [tr.toe_off_fraction for tr in shipped_sides if tr.name.endswith(speed)]
        print(f"\ntoe-off at {speed}: {min(fractions):.3f}-{max(fractions):.3f}", end="")
    for tr in shipped_sides:
        assert 0.58 <= tr.toe_off_fraction <= 0.78, (tr.name, tr.side, tr.toe_off_fraction)
        i = int(np.searchsorted(tr.phase, tr.toe_off_fraction))
        assert np.all(tr.grf_vertical_N[i:-1] <= 20.0)  # no load in swing (the 100 % sample is heel strike)
        assert np.all(tr.grf_vertical_N[: i - 1] > 20.0)
    fastest_right = [tr for tr in shipped_sides if tr.name.endswith("T07") and tr.side == "R"]
    assert len(fastest_right) == 4
    for tr in fastest_right:
        assert 0.58 <= tr.toe_off_fraction <= 0.61, tr.name


def test_toe_off_threshold_skips_a_small_force_tail(tmp_path: Path) -> None:
    """WBDS01 T07 left keeps a small force on the plate after toe-off: at a 0 N threshold toe-off reads 0.68 of
    the cycle, at 20 N it is 0.60-0.62 (the asserted values)."""
    ang, knt = trial_paths("WBDS01", "T07")
    at_zero = load_wbds_trial(ang, knt, mass_kg=74.3, stride_s=0.9511, side="L", toe_off_threshold_N=0.0)
    at_20n = load_wbds_trial(ang, knt, mass_kg=74.3, stride_s=0.9511, side="L", toe_off_threshold_N=20.0)
    assert at_zero.toe_off_fraction == pytest.approx(0.68)
    assert 0.60 < at_20n.toe_off_fraction < 0.62


def test_find_toe_off_interpolates_between_samples() -> None:
    phase = np.linspace(0.0, 1.0, 11)
    grf = np.array([5.0, 700, 600, 650, 500, 300, 100, -100, 0, 0, 5.0])
    assert find_toe_off(phase, grf) == pytest.approx(0.65)
    assert find_toe_off(phase, grf, threshold=200.0) == pytest.approx(0.55)
    # A zero right at heel strike is ignored (search starts at mid-stance); no crossing at all -> None.
    assert find_toe_off(phase, np.full(11, 500.0)) is None
    assert find_toe_off(phase, np.r_[0.0, np.full(10, 500.0)]) is None


def test_knee_flexion_peaks_in_swing(shipped_sides: list[WbdsTrial]) -> None:
    """Peak knee flexion after toe-off, 45-70 deg on every trial side and 55-70 deg at the two faster speeds
    (`pytest -s` prints the measured ranges)."""
    peaks = [(math.degrees(float(tr.knee_rad.max())), float(tr.phase[np.argmax(tr.knee_rad)])) for tr in shipped_sides]
    deg, at = np.array(peaks).T
    print(f"\npeak knee flexion {deg.min():.1f}-{deg.max():.1f} deg at {at.min():.2f}-{at.max():.2f} of the cycle")
    for tr in shipped_sides:
        peak_deg = math.degrees(float(tr.knee_rad.max()))
        peak_phase = float(tr.phase[np.argmax(tr.knee_rad)])
        assert peak_phase > tr.toe_off_fraction, tr.name
        assert 45.0 <= peak_deg <= 70.0, (tr.name, tr.side, peak_deg)
        if tr.name.endswith(("T05", "T07")):
            assert 55.0 <= peak_deg <= 70.0, (tr.name, tr.side, peak_deg)


def test_knee_moment_sign_early_stance_extensor_late_swing_flexor(shipped_sides: list[WbdsTrial]) -> None:
    """Flexion + convention: an extensor moment (early stance) is negative, a flexor one (late swing) +.

    Late swing: every trial has a flexion moment above 0.07 N·m/kg after 80 %. Early stance (5-25 %): at
    T05/T07 at least 3 of the 4 subjects on each side dip below -0.05 N·m/kg (WBDS02's right knee has no
    early-stance extensor moment at those speeds). `pytest -s` prints the measured figures.
    """
    early_extensor = {}
    for tr in shipped_sides:
        per_kg = tr.knee_moment_Nm / tr.mass_kg
        late_swing = per_kg[tr.phase >= 0.8]
        early = per_kg[(tr.phase >= 0.05) & (tr.phase <= 0.25)]
        figures = f"late-swing peak {late_swing.max():+.3f}, early-stance min {early.min():+.3f} N·m/kg"
        print(f"\n{tr.name} {tr.side}: {figures}", end="")
        assert late_swing.max() > 0.07, (tr.name, tr.side)
        early_extensor[(tr.name, tr.side)] = bool(early.min() < -0.05)
    for speed in ("T05", "T07"):
        for side in ("R", "L"):
            hits = [v for (name, s), v in early_extensor.items() if name.endswith(speed) and s == side]
            assert len(hits) == 4
            assert sum(hits) >= 3, (speed, side, hits)


def test_ground_reaction_force_signs(shipped_sides: list[WbdsTrial]) -> None:
    """Vertical + up (peak 0.9-1.35 body weights); fore-aft braking (negative) early, propulsion late."""
    for tr in shipped_sides:
        per_kg_x = tr.grf_fore_aft_N / tr.mass_kg
        assert per_kg_x[tr.phase < 0.2].min() < -0.15, tr.name
        assert per_kg_x[(tr.phase > 0.4) & (tr.phase < 0.6)].max() > 0.3, tr.name
        peak_bw = tr.grf_vertical_N.max() / (tr.mass_kg * 9.81)
        assert 0.9 < peak_bw < 1.35, (tr.name, peak_bw)
        assert tr.grf_vertical_N.min() >= 0.0


def test_thigh_angle_range(shipped_sides: list[WbdsTrial]) -> None:
    """Thigh from vertical: forward 15-27 deg near heel strike, back 8-24 deg in terminal stance (the asserted
    bounds)."""
    for tr in shipped_sides:
        assert 15.0 < math.degrees(float(tr.thigh_rad.max())) < 27.0, tr.name
        assert -24.0 < math.degrees(float(tr.thigh_rad.min())) < -8.0, tr.name
        # The hip angle is offset by the anterior pelvic tilt and so differs from the thigh angle.
        assert float(np.mean(tr.hip_rad - tr.thigh_rad)) > math.radians(3.0), tr.name


# --- bad input --------------------------------------------------------------------------------------


def test_missing_file(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)
    missing = tmp_path / "nothere_ang.txt"
    expect_gait_error(lambda: _load(missing, knt), str(missing), "not found")
    missing_knt = tmp_path / "nothere_knt.txt"
    expect_gait_error(lambda: _load(ang, missing_knt), str(missing_knt))


def test_missing_column(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)

    def drop_knee(lines: list[str]) -> list[str]:
        j = lines[0].split("\t").index("RKneeAngleZ")
        return ["\t".join(f for i, f in enumerate(line.split("\t")) if i != j) for line in lines]

    _rewrite(ang, drop_knee)
    expect_gait_error(lambda: _load(ang, knt), str(ang), "RKneeAngleZ", "missing column")
    # The left side does not need that column.
    assert load_wbds_trial(ang, knt, mass_kg=70, stride_s=1, side="L").side == "L"


def test_wrong_row_count(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)
    _rewrite(knt, lambda lines: lines[:-1])
    expect_gait_error(lambda: _load(ang, knt), str(knt), "100 data rows", "101")


def test_non_numeric_value(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)

    def spoil(lines: list[str]) -> list[str]:
        j = lines[0].split("\t").index("RGRFY")
        fields = lines[10].split("\t")
        fields[j] = "n/a"
        return [*lines[:10], "\t".join(fields), *lines[11:]]

    _rewrite(knt, spoil)
    expect_gait_error(lambda: _load(ang, knt), str(knt), "RGRFY", "line 11", "not a number")


def test_time_column_must_be_percent_of_cycle(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)

    def fractions(lines: list[str]) -> list[str]:
        return [lines[0]] + [f"{i / 100}\t" + ln.split("\t", 1)[1] for i, ln in enumerate(lines[1:])]

    _rewrite(ang, fractions)
    expect_gait_error(lambda: _load(ang, knt), str(ang), "Time", "0, 1, ..., 100")


@pytest.mark.parametrize("mass", [0.0, -70.0, float("nan"), float("inf"), "70", None, True])
def test_bad_mass(tmp_path: Path, mass: object) -> None:
    ang, knt = _copy_pair(tmp_path)
    expect_gait_error(lambda: _load(ang, knt, mass_kg=mass), str(ang), "mass_kg", "positive")


@pytest.mark.parametrize("stride", [0.0, -1.0, float("nan")])
def test_bad_stride(tmp_path: Path, stride: float) -> None:
    ang, knt = _copy_pair(tmp_path)
    expect_gait_error(lambda: _load(ang, knt, stride_s=stride), str(ang), "stride_s", "positive")


@pytest.mark.parametrize("side", ["X", "r", "", "Right"])
def test_bad_side(tmp_path: Path, side: str) -> None:
    ang, knt = _copy_pair(tmp_path)
    expect_gait_error(lambda: _load(ang, knt, side=side), str(ang), "side", "'R' or 'L'")


def test_force_that_never_reaches_zero(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)

    def constant_force(lines: list[str]) -> list[str]:
        j = lines[0].split("\t").index("RGRFY")
        out = [lines[0]]
        for line in lines[1:]:
            fields = line.split("\t")
            fields[j] = "9.81"
            out.append("\t".join(fields))
        return out

    _rewrite(knt, constant_force)
    expect_gait_error(lambda: _load(ang, knt), str(knt), "RGRFY", "toe-off")


def test_not_a_text_file(tmp_path: Path) -> None:
    ang, knt = _copy_pair(tmp_path)
    ang.write_bytes(b"\xff\xfe\x00\x01" * 50)
    expect_gait_error(lambda: _load(ang, knt), str(ang), "not a text file")
