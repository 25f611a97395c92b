"""Test support for the result-folder tests: a tiny scenario, a snapshot of a file tree, and a guard
that turns any deletion outside the test's own folder into a failure instead of a disaster."""

from __future__ import annotations

import hashlib
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml

#: One Inertia under a constant torque for 20 ms: the cheapest complete run (log, summary, plot).
TINY_SCENARIO: dict[str, Any] = {
    "name": "tiny",
    "step_s": 0.001,
    "duration": {"seconds": 0.02},
    "components": {
        "body": {
            "kind": "fmu",
            "fmu": "Inertia",
            "parameters": {"J": 1.0},
            "inputs": {"tau": 1.0, "other.phi": 0.0, "other.w": 0.0},
        },
    },
    "connections": [],
}


def write_tiny(folder: Path, file: str = "tiny.yaml", **changes: Any) -> Path:
    """The tiny scenario written into `folder`, with top-level keys changed."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / file
    path.write_text(yaml.safe_dump({**TINY_SCENARIO, **changes}, sort_keys=False), encoding="utf-8")
    return path


def snapshot(root: Path, skip: Path | None = None) -> dict[str, str]:
    """Every file, folder and link under root (relative path -> content hash or kind), minus `skip`."""
    out: dict[str, str] = {}
    for p in sorted(root.rglob("*")):
        if skip is not None and (p == skip or skip in p.parents):
            continue
        rel = str(p.relative_to(root))
        if p.is_symlink():
            out[rel] = "link:" + str(p.readlink())
        elif p.is_dir():
            out[rel] = "dir"
        else:
            out[rel] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def guard_deletions(monkeypatch: pytest.MonkeyPatch, allowed: Path) -> Callable[[], list[str]]:
    """shutil.rmtree refuses (and records) any path outside `allowed`: a regression in the folder
    checks must fail the test, never delete the machine."""
    real = shutil.rmtree
    refused: list[str] = []

    def rmtree(path: Any, *args: Any, **kwargs: Any) -> None:
        target = Path(path).resolve()
        if target != allowed and allowed not in target.parents:
            refused.append(str(target))
            raise AssertionError(f"rmtree outside the test folder: {target}")
        real(path, *args, **kwargs)

    monkeypatch.setattr(shutil, "rmtree", rmtree)
    return lambda: refused
