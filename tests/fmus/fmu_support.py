"""Shared by the FMU tests: the path of a built FMU, or a skip that says how to build it; start values from a spec;
whether an FMU's README quotes a figure a test computed."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from orchestrator.paths import FMU_SOURCES, fmu_path


def built_fmu(name: str) -> Path:
    """fmus/dist/<name>.fmu; `make test` builds every FMU first, a bare pytest run may not have."""
    path = fmu_path(name)
    if not path.is_file():
        pytest.skip(f"{path} is not built: run `kneecosim build` (or `make fmus`) first")
    return path


def spec_start(model: str, name: str) -> float:
    """Start value of a variable in fmus/<model>/variables.yaml, the one place it is written: tests take their
    expected values (and parametrize) from the spec instead of repeating the number."""
    spec = yaml.safe_load((FMU_SOURCES / model / "variables.yaml").read_text(encoding="utf-8"))
    starts = {entry["name"]: entry.get("start") for entry in spec["variables"]}
    return float(starts[name])


def readme_quotes(model: str, text: str) -> bool:
    """Whether fmus/<model>/README.md contains text, so that a figure the README quotes is the one a test computes
    (a '-' before a digit is written as the README's minus sign; line breaks and runs of spaces count as one)."""
    wanted = " ".join(re.sub(r"-(?=\d)", "\u2212", text).split())
    return wanted in " ".join((FMU_SOURCES / model / "README.md").read_text(encoding="utf-8").split())
