"""Per-trial subject data and stride time from a strides table, and where the shipped WBDS files live.

A WBDS file is a time-normalized cycle: it needs a stride duration and a body mass from elsewhere, which
``data/gait/fukuchi2018/strides.csv`` provides for every trial shipped in the repository.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from kneecosim.gait.csv_rows import read_csv_rows
from kneecosim.gait.errors import GaitDataError

REPO_ROOT = Path(__file__).resolve().parents[2]
SHIPPED_DIR = REPO_ROOT / "data" / "gait" / "fukuchi2018"
SHIPPED_TABLE = SHIPPED_DIR / "strides.csv"

_REQUIRED = ("subject", "trial", "speed_m_s", "mass_kg", "height_m", "leg_length_m", "stride_s")


@dataclass(frozen=True)
class TrialInfo:
    """One row of a strides table: treadmill speed, subject data and the stride duration to use (SI)."""

    subject: str
    trial: str
    speed_m_s: float
    mass_kg: float
    height_m: float | None
    leg_length_m: float | None
    stride_s: float


def read_strides_table(table_path: Path | str | None = None) -> list[TrialInfo]:
    """All rows of a strides table (default: the shipped one), validated."""
    path = Path(table_path) if table_path is not None else SHIPPED_TABLE
    rows = read_csv_rows(path, _REQUIRED, "a strides table (CSV)")
    return [_parse_row(path, line_no, row) for line_no, row in rows]


def lookup_trial(subject: str, trial: str, table_path: Path | str | None = None) -> TrialInfo:
    """The row for `subject` (e.g. ``"WBDS01"``) and `trial` (e.g. ``"T05"``) of a strides table.

    Height and leg length are properties of the subject, not of the trial: where a row leaves them
    empty they are taken from the subject's other rows (only if those agree), else left None.
    """
    table = read_strides_table(table_path)
    for info in table:
        if info.subject == subject and info.trial == trial:
            same = [i for i in table if i.subject == subject]
            fills = {}
            for attr in ("height_m", "leg_length_m"):
                known = {getattr(i, attr) for i in same if getattr(i, attr) is not None}
                if getattr(info, attr) is None and len(known) == 1:
                    fills[attr] = known.pop()
            return replace(info, **fills) if fills else info
    path = Path(table_path) if table_path is not None else SHIPPED_TABLE
    known = ", ".join(f"{i.subject}/{i.trial}" for i in table)
    raise GaitDataError(f"{path}: no row for subject/trial {subject}/{trial}; the table has: {known}")


def shipped_trials() -> list[tuple[str, str]]:
    """(subject, trial) pairs of the trials shipped in ``data/gait/fukuchi2018``, sorted."""
    return sorted((i.subject, i.trial) for i in read_strides_table(SHIPPED_TABLE))


def trial_paths(subject: str, trial: str) -> tuple[Path, Path]:
    """(ang_path, knt_path) of a shipped trial; raises `GaitDataError` if it is not shipped."""
    lookup_trial(subject, trial)
    stem = f"{subject}walk{trial}"
    paths = (SHIPPED_DIR / f"{stem}ang.txt", SHIPPED_DIR / f"{stem}knt.txt")
    for path in paths:
        if not path.is_file():
            raise GaitDataError(f"{path}: file not found although {SHIPPED_TABLE.name} lists {subject}/{trial}")
    return paths


def _parse_row(path: Path, line_no: int, row: dict[str, str | None]) -> TrialInfo:
    def text(field: str) -> str:
        value = (row.get(field) or "").strip()
        if not value:
            raise GaitDataError(f"{path}: line {line_no}, column {field} is empty; a value is required")
        return value

    def number(field: str) -> float:
        raw = (row.get(field) or "").strip()
        try:
            value = float(raw)
        except ValueError:
            raise GaitDataError(
                f"{path}: line {line_no}, column {field}: {raw!r} is not a number; a positive number is allowed"
            ) from None
        if not math.isfinite(value) or value <= 0.0:
            raise GaitDataError(f"{path}: line {line_no}, column {field}: {raw!r} must be a positive number")
        return value

    def optional_number(field: str) -> float | None:
        return number(field) if (row.get(field) or "").strip() else None

    return TrialInfo(
        subject=text("subject"),
        trial=text("trial"),
        speed_m_s=number("speed_m_s"),
        mass_kg=number("mass_kg"),
        height_m=optional_number("height_m"),
        leg_length_m=optional_number("leg_length_m"),
        stride_s=number("stride_s"),
    )
