"""User-facing errors: one line that names the file, the field, the bad value and what is allowed."""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable, Mapping
from typing import Protocol

_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


def one_line(text: str) -> str:
    """User text made safe for a one-line message: control characters (newlines too) escaped."""
    return _CONTROL.sub(
        lambda m: {"\n": "\\n", "\r": "\\r", "\t": "\\t"}.get(m.group(), f"\\x{ord(m.group()):02x}"), text
    )


def did_you_mean(name: str, allowed: Iterable[str], notes: Mapping[str, str] | None = None) -> str:
    """' (did you mean X?)' naming the allowed name closest to a misspelt one (case ignored; others only
    when as close), or '' when none is close; `notes` adds words after a suggestion, e.g. {'K_h': 'an
    input'}. One helper so that every unknown-name error suggests the same way."""
    by_folded: dict[str, str] = {}
    for option in allowed:
        by_folded.setdefault(option.casefold(), option)
    if not name or name in by_folded.values():
        return ""
    matches = difflib.get_close_matches(name.casefold(), list(by_folded), n=3, cutoff=0.6)
    if not matches:
        return ""
    score = [difflib.SequenceMatcher(None, name.casefold(), m).ratio() for m in matches]
    matches = [m for m, r in zip(matches, score, strict=True) if r >= score[0] - 0.05]  # as close as the best
    shown = [by_folded[m] + (f" ({notes[by_folded[m]]})" if notes and by_folded[m] in notes else "") for m in matches]
    listed = shown[0] if len(shown) == 1 else ", ".join(shown[:-1]) + " or " + shown[-1]
    return f" (did you mean {listed}?)"


class KneecosimError(Exception):
    """An error the user can fix; the CLI prints its message alone, without a traceback."""


class ScenarioError(KneecosimError):
    """A scenario that cannot run: bad YAML, unknown field, value out of range, missing file."""

    def __init__(self, file: str, field: str, problem: str, line: int | None = None) -> None:
        where = f"{file}:{line}" if line is not None else file
        field = one_line(field) or "(top level)"
        problem = one_line(problem)
        super().__init__(f"{one_line(where)}: {field}: {problem}")
        self.file = file
        self.field = field
        self.problem = problem
        self.line = line


class RunError(KneecosimError):
    """A run that started and then failed (FMU error, non-finite signal); results say so."""


class Checker(Protocol):
    """Makes the one-line error of a field (a key path) of the file being loaded, with its line."""

    def fail(self, path: tuple[object, ...], problem: str) -> ScenarioError: ...
