"""Load one side of a WBDS mean gait cycle (Fukuchi et al. 2018 ``*ang.txt`` + ``*knt.txt``) into SI units.

The files hold degrees and per-kilogram kinetics in the authors' sign conventions; everything is turned
into radians, N·m and N with the project's signs here, once, so the rest of the code never sees degrees.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from kneecosim.gait.errors import GaitDataError
from kneecosim.gait.events import MID_STANCE_PHASE, find_toe_off

#: Rows of a WBDS cycle file: Time = 0, 1, ..., 100 % of the gait cycle.
N_CYCLE_ROWS = 101
SIDES = ("R", "L")

_TIME = "Time"
_ANGLE_SUFFIXES = ("PelvisAngleZ", "HipAngleZ", "KneeAngleZ", "AnkleAngleZ", "FootAngleZ")
_KINETIC_SUFFIXES = ("KneeMomentZ", "GRFY", "GRFX")
_VERTICAL_FORCE = "GRFY"
_OTHER_FORCES = ("GRFX",)

#: A missing force run may start after, or end before, a sample still carrying up to this fraction of the
#: cycle's peak vertical force: the last instants of push-off or the first of loading. On the 32 shipped
#: cycle-sides, forces written as NaN from the first sample at or below 10 % of the peak after mid-stance move
#: toe-off by at most 0.019 of the cycle (WBDS03 T01, slow walking), typically by 0.001-0.005.
STANCE_EDGE_FRACTION = 0.1

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class WbdsTrial:
    """One side's mean gait cycle in SI units and project signs (arrays are read-only, 101 samples).

    Angles in rad: hip = thigh relative to pelvis, flexion +; knee flexion +; ankle dorsiflexion +;
    pelvis_tilt = anterior tilt +; thigh = thigh from vertical, + = swung forward (hip-flexion sense);
    foot = foot segment relative to the lab, + = toes up (the file's FootAngleZ, kept for cross-checks).
    knee_moment_Nm: internal knee moment, + = flexion direction (the file's KneeMomentZ is + = extensor).
    grf_vertical_N: + up. grf_fore_aft_N: + forward (propulsive), negative while braking.
    phase runs 0..1 from heel strike to the next heel strike of the same side.
    """

    name: str
    side: str
    mass_kg: float
    stride_s: float
    phase: FloatArray
    hip_rad: FloatArray
    knee_rad: FloatArray
    ankle_rad: FloatArray
    pelvis_tilt_rad: FloatArray
    thigh_rad: FloatArray
    foot_rad: FloatArray
    knee_moment_Nm: FloatArray
    grf_vertical_N: FloatArray
    grf_fore_aft_N: FloatArray
    toe_off_fraction: float
    nan_force_rows: tuple[tuple[str, int], ...] = ()

    @property
    def time_s(self) -> FloatArray:
        """Sample times within one stride, 0..stride_s."""
        return self.phase * self.stride_s


def thigh_from_vertical(hip_rad: FloatArray, pelvis_tilt_rad: FloatArray) -> FloatArray:
    """Thigh angle from vertical (+ = swung forward) from the hip angle and the pelvic tilt.

    Take sagittal rotations as positive in the hip-flexion sense (distal end of the thigh moving forward).
    Visual3D's hip angle is the thigh relative to the pelvis: hip = thigh - pelvis_orientation. Anterior
    pelvic tilt moves the top of the pelvis forward, which is a rotation in the opposite sense, so
    pelvis_orientation = -tilt and hip = thigh + tilt, i.e. thigh = hip - tilt. Check: a vertical thigh
    under a pelvis tilted 15 deg forward reads as 15 deg hip flexion. The foot chain
    thigh - knee + ankle reproduces the file's lab-frame foot angle to within a few degrees.
    """
    return hip_rad - pelvis_tilt_rad


def load_wbds_trial(
    ang_path: Path | str,
    knt_path: Path | str,
    *,
    mass_kg: float,
    stride_s: float,
    side: str = "R",
    name: str | None = None,
    toe_off_threshold_N: float = 20.0,
) -> WbdsTrial:
    """Read a WBDS ``*ang.txt``/``*knt.txt`` pair for one side and convert it to a `WbdsTrial`.

    Columns are found by header name, so column order does not matter. ``mass_kg`` scales the per-kg
    moments and forces; ``stride_s`` is the duration of the cycle. Toe-off is where the vertical force
    first falls to ``toe_off_threshold_N`` after mid-stance. The default, 20 N, is the force-plate
    event threshold the shipped strides table uses for heel strike; 0 N (the force reaching zero) is
    delayed by the few-newton tail some mean cycles keep (WBDS01 T07 left: 0.68 instead of 0.61).

    Missing forces: WBDS files write ``NaN`` ground reaction forces while the foot is off the plate. A run
    of NaN rows in the vertical force is taken as no contact (0 N) when the valid sample on each side of it
    is at most max(``toe_off_threshold_N``, `STANCE_EDGE_FRACTION` x the cycle's peak force), i.e. unloaded
    or at the very edge of stance, or, after the run, is the closing heel strike (Time 100, where the next
    stance begins by the cycle's definition whatever its force). The heel strikes at Time 0 and 100 delimit
    the cycle with the foot on the plate, so they must have a force; no run wraps around the cycle. A NaN
    in another force column is no contact where the vertical force is (NaN taken as no contact, or at or
    below the threshold). Everything else is refused: NaN within stance, in an angle or in the knee moment.
    Raises `GaitDataError` on bad input.
    """
    ang = Path(ang_path)
    knt = Path(knt_path)
    if side not in SIDES:
        raise GaitDataError(f"{ang}: side={side!r} is not allowed; use 'R' or 'L'")
    mass = _positive(mass_kg, "mass_kg", "kilograms", ang)
    stride = _positive(stride_s, "stride_s", "seconds", ang)
    threshold = _positive(toe_off_threshold_N, "toe_off_threshold_N", "newtons", knt, allow_zero=True)

    ang_names = [side + s for s in _ANGLE_SUFFIXES]
    knt_names = [side + s for s in _KINETIC_SUFFIXES]
    ang_cols, ang_lines = _read_cycle_table(ang, ang_names)
    knt_cols, knt_lines = _read_cycle_table(knt, knt_names)
    why = "angles must be finite in every row; only a ground reaction force may be missing (in swing)"
    _require_finite(ang, ang_cols, ang_names, ang_lines, why)
    why = "the knee moment must be finite in every row; only a ground reaction force may be missing (in swing)"
    _require_finite(knt, knt_cols, [side + "KneeMomentZ"], knt_lines, why)
    phase = ang_cols[_TIME] / 100.0

    hip_deg = ang_cols[side + "HipAngleZ"]
    knee_deg = ang_cols[side + "KneeAngleZ"]
    ankle_deg = ang_cols[side + "AnkleAngleZ"]
    pelvis_deg = ang_cols[side + "PelvisAngleZ"]
    foot_deg = ang_cols[side + "FootAngleZ"]
    hip = np.deg2rad(hip_deg)
    pelvis = np.deg2rad(pelvis_deg)

    knee_moment_per_kg = knt_cols[side + "KneeMomentZ"]
    vertical_name = side + _VERTICAL_FORCE
    forces = {name: knt_cols[name] * mass for name in (vertical_name, *(side + s for s in _OTHER_FORCES))}
    forces, nan_rows = _missing_forces_as_no_contact(knt, forces, vertical_name, knt_lines, threshold)
    grf_vertical = forces[vertical_name]

    toe_off = find_toe_off(phase, grf_vertical, threshold=threshold)
    if toe_off is None:
        raise GaitDataError(
            f"{knt}: column {side}GRFY never falls to {threshold:g} N after mid-stance "
            f"(phase >= {MID_STANCE_PHASE}); a walking cycle with a swing phase is required to find toe-off"
        )

    return WbdsTrial(
        name=name if name is not None else _default_name(ang),
        side=side,
        mass_kg=mass,
        stride_s=stride,
        phase=_frozen(phase),
        hip_rad=_frozen(hip),
        knee_rad=_frozen(np.deg2rad(knee_deg)),
        ankle_rad=_frozen(np.deg2rad(ankle_deg)),
        pelvis_tilt_rad=_frozen(pelvis),
        thigh_rad=_frozen(thigh_from_vertical(hip, pelvis)),
        foot_rad=_frozen(np.deg2rad(foot_deg)),
        knee_moment_Nm=_frozen(-knee_moment_per_kg * mass),
        grf_vertical_N=_frozen(grf_vertical),
        grf_fore_aft_N=_frozen(forces[side + "GRFX"]),
        toe_off_fraction=toe_off,
        nan_force_rows=nan_rows,
    )


def _default_name(ang_path: Path) -> str:
    stem = ang_path.stem
    return stem[: -len("ang")] if stem.endswith("ang") and len(stem) > 3 else stem


def _frozen(values: FloatArray) -> FloatArray:
    out = np.array(values, dtype=np.float64)
    out.setflags(write=False)
    return out


def _positive(value: object, field: str, unit: str, path: Path, *, allow_zero: bool = False) -> float:
    number: float | None = None
    if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool):
        number = float(value)
    if number is None or not math.isfinite(number) or number < 0.0 or (number == 0.0 and not allow_zero):
        what = "a non-negative" if allow_zero else "a positive"
        raise GaitDataError(f"{path}: {field} must be {what} finite number of {unit}, got {value!r}")
    return number


def _read_cycle_table(path: Path, columns: Sequence[str]) -> tuple[dict[str, FloatArray], list[int]]:
    """Read the Time column and `columns` of a tab-separated WBDS cycle file, checking every value.

    NaN is kept (the caller decides where it may stand); anything else that is not a finite number is
    refused. A UTF-8 byte-order mark before the header is read as such. Returns the columns and the file
    line number of each data row, for error messages.
    """
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise GaitDataError(f"{path}: file not found; expected a WBDS tab-separated cycle file") from None
    except UnicodeDecodeError:
        raise GaitDataError(f"{path}: not a text file; expected tab-separated ASCII numbers") from None
    except OSError as exc:
        raise GaitDataError(f"{path}: cannot be read ({exc.strerror}); expected a readable file") from None

    numbered = [(n, line) for n, line in enumerate(text.splitlines(), start=1) if line.strip()]
    if not numbered:
        raise GaitDataError(f"{path}: file is empty; expected a header line and {N_CYCLE_ROWS} data rows")
    header = [h.strip() for h in numbered[0][1].split("\t")]
    wanted = [_TIME, *columns]
    missing = [c for c in wanted if c not in header]
    if missing:
        raise GaitDataError(f"{path}: missing column {', '.join(missing)}; the header has: {', '.join(header)}")
    doubled = [c for c in wanted if header.count(c) > 1]
    if doubled:
        raise GaitDataError(f"{path}: column {', '.join(doubled)} appears more than once; column names must be unique")

    rows = numbered[1:]
    if len(rows) != N_CYCLE_ROWS:
        raise GaitDataError(
            f"{path}: {len(rows)} data rows; a WBDS cycle file has exactly {N_CYCLE_ROWS} (Time 0..100)"
        )
    index = {c: header.index(c) for c in wanted}
    values = {c: np.empty(N_CYCLE_ROWS) for c in wanted}
    for r, (line_no, line) in enumerate(rows):
        fields = line.split("\t")
        if len(fields) != len(header):
            raise GaitDataError(
                f"{path}: line {line_no} has {len(fields)} tab-separated fields; the header has {len(header)}"
            )
        for column, j in index.items():
            raw = fields[j].strip()
            try:
                number = float(raw)
            except ValueError:
                raise GaitDataError(
                    f"{path}: column {column}, line {line_no}: {raw!r} is not a number; only numbers are allowed"
                ) from None
            if math.isinf(number):
                raise GaitDataError(
                    f"{path}: column {column}, line {line_no}: {raw!r}; only finite numbers (or NaN for a "
                    "force in swing) are allowed"
                )
            values[column][r] = number

    expected_time = np.arange(N_CYCLE_ROWS, dtype=float)
    if not np.allclose(values[_TIME], expected_time, rtol=0.0, atol=1e-6):
        raise GaitDataError(f"{path}: column {_TIME} must run 0, 1, ..., 100 (% of the gait cycle)")
    values[_TIME] = expected_time
    return values, [line_no for line_no, _ in rows]


def _require_finite(
    path: Path, values: dict[str, FloatArray], columns: Sequence[str], lines: Sequence[int], why: str
) -> None:
    """Refuse NaN in `columns`, naming the file, the column, the rows and `why` NaN cannot stand there."""
    for column in columns:
        bad = np.flatnonzero(np.isnan(values[column]))
        if bad.size:
            raise GaitDataError(f"{path}: column {column} is NaN on {_rows_text(bad, lines)}; {why}")


def _missing_forces_as_no_contact(
    path: Path, forces: dict[str, FloatArray], vertical: str, lines: Sequence[int], threshold: float
) -> tuple[dict[str, FloatArray], tuple[tuple[str, int], ...]]:
    """Forces (N) with NaN rows in swing set to 0 N, and how many rows each column had; the rule is in
    `load_wbds_trial`. Raises `GaitDataError` on a NaN that might be a force in stance."""
    grf = forces[vertical]
    missing = np.isnan(grf)
    if missing.any():
        _check_vertical_runs(path, vertical, grf, missing, lines, threshold)
    no_contact = missing | (grf <= threshold)  # NaN <= x is False: the NaN rows come from `missing`
    out: dict[str, FloatArray] = {}
    counts: list[tuple[str, int]] = []
    for column, values in forces.items():
        nan_rows = np.isnan(values)
        in_contact = np.flatnonzero(nan_rows & ~no_contact)
        if in_contact.size:
            raise GaitDataError(
                f"{path}: column {column} is NaN on {_rows_text(in_contact, lines)}, where {vertical} shows "
                f"contact (above {threshold:g} N); a missing force is taken as 0 N only while the foot is off the plate"
            )
        out[column] = np.where(nan_rows, 0.0, values)
        counts.append((column, int(nan_rows.sum())))
    return out, tuple(counts)


def _check_vertical_runs(
    path: Path, column: str, grf: FloatArray, missing: NDArray[np.bool_], lines: Sequence[int], threshold: float
) -> None:
    """Refuse NaN runs of the vertical force that are not bordered by unloaded samples (or the closing heel strike)."""
    last = N_CYCLE_ROWS - 1
    if missing.all():
        raise GaitDataError(f"{path}: column {column} is NaN on every row; a force-plate cycle needs a vertical force")
    ends = np.array([r for r in (0, last) if missing[r]], dtype=np.intp)
    if ends.size:
        raise GaitDataError(
            f"{path}: column {column} is NaN on {_rows_text(ends, lines)}, a heel strike; the cycle starts and ends "
            "with the foot on the force plate, so the force there must be known"
        )
    peak = float(np.nanmax(grf))
    edge = max(threshold, STANCE_EDGE_FRACTION * peak)
    flips = np.flatnonzero(np.diff(missing.astype(np.int8)))
    for start, stop in zip(flips[::2] + 1, flips[1::2] + 1, strict=True):  # rows start..stop-1 are NaN
        before, after = float(grf[start - 1]), float(grf[stop])
        if before <= edge and (after <= edge or stop == last):
            continue
        raise GaitDataError(
            f"{path}: column {column} is NaN on {_rows_text(np.arange(start, stop), lines)} between samples of "
            f"{before:.1f} N and {after:.1f} N, so possibly in stance; a missing force is taken as no contact (0 N) "
            f"only between samples at or below {edge:.1f} N (the larger of {threshold:g} N and "
            f"{STANCE_EDGE_FRACTION:g} x the {peak:.1f} N peak) or before the closing heel strike"
        )


def _rows_text(rows: NDArray[np.intp], lines: Sequence[int]) -> str:
    """'lines 62-100 (Time 60-98)' for data rows, runs of consecutive rows joined by a dash."""
    spans: list[tuple[int, int]] = []
    for r in (int(x) for x in rows):
        if spans and r == spans[-1][1] + 1:
            spans[-1] = (spans[-1][0], r)
        else:
            spans.append((r, r))

    def join(values: Sequence[tuple[int, int]]) -> str:
        return ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in values)

    word = "line" if len(rows) == 1 else "lines"
    return f"{word} {join([(lines[a], lines[b]) for a, b in spans])} (Time {join(spans)})"
