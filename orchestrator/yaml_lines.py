"""Load YAML and remember the line of every key, so errors can point at the line to fix."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from orchestrator.errors import ScenarioError


def _walk(node: yaml.Node, path: tuple[str, ...], lines: dict[tuple[str, ...], int]) -> None:
    lines.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            child = (*path, str(key.value))
            lines[child] = key.start_mark.line + 1
            _walk(value, child, lines)
    elif isinstance(node, yaml.SequenceNode):
        for k, item in enumerate(node.value):
            _walk(item, (*path, str(k)), lines)


def load_with_lines(text: str) -> tuple[Any, dict[tuple[str, ...], int]]:
    """Parsed document and a map from key path (as strings) to 1-based line number."""
    data = yaml.safe_load(text)
    node = yaml.compose(text)
    lines: dict[tuple[str, ...], int] = {}
    if node is not None:
        _walk(node, (), lines)
    return data, lines


def line_of(lines: dict[tuple[str, ...], int], path: tuple[object, ...]) -> int | None:
    """Line of the deepest existing prefix of a key path. A top-level key (present or missing) belongs to
    the document's mapping; a deeper path none of whose keys is in the file came from `--set`: None, as the
    file has no line for it."""
    key = tuple(str(p) for p in path)
    while key:
        if key in lines:
            return lines[key]
        key = key[:-1]
    return lines.get(()) if len(path) <= 1 else None


def read_text_file(file: Path, what: str) -> str:
    """The UTF-8 text of a scenario or sweep file, or a one-line ScenarioError saying why it cannot be read
    (missing, a folder, not UTF-8, no permission)."""
    if file.is_dir():
        raise ScenarioError(str(file), "(file)", f"is a folder, not a {what} file")
    if not file.is_file():
        raise ScenarioError(str(file), "(file)", f"{what} file does not exist")
    try:
        return file.read_text(encoding="utf-8-sig")  # a byte-order mark is not part of the YAML
    except UnicodeDecodeError as exc:
        raise ScenarioError(str(file), "(file)", f"not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise ScenarioError(str(file), "(file)", f"cannot be read ({exc.strerror})") from None
