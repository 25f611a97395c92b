"""Reading the project's small CSV tables with errors that name the file, the column and what was expected."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

from kneecosim.gait.errors import GaitDataError


def read_csv_rows(path: Path, required: Sequence[str], what: str) -> list[tuple[int, dict[str, str]]]:
    """(line number, row) of every data row; `required` columns must be in the header, `what` names the
    table in error messages (e.g. "a strides table (CSV)"). A UTF-8 byte-order mark (spreadsheet exports
    write one) is dropped, so that it does not become part of the first column's name."""
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:
            reader = csv.DictReader(handle)
            header = reader.fieldnames or []
            missing = [c for c in required if c not in header]
            if missing:
                raise GaitDataError(f"{path}: missing column {', '.join(missing)}; required: {', '.join(required)}")
            return [(reader.line_num, row) for row in reader]
    except FileNotFoundError:
        raise GaitDataError(f"{path}: file not found; expected {what}") from None
    except UnicodeDecodeError:
        raise GaitDataError(f"{path}: not a text file; expected {what}") from None
    except OSError as exc:
        raise GaitDataError(f"{path}: cannot be read ({exc.strerror}); expected {what}") from None
