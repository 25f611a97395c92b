"""Run folders: MCAP with units read back as arrays, same scenario -> same bytes, failed runs finalized."""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader

from kneecosim.gait.source import GaitSource
from orchestrator.errors import RunError
from orchestrator.inspect_run import describe_run
from orchestrator.recording import read_run
from orchestrator.result_folder import MARKER
from orchestrator.run import run_scenario
from orchestrator.scenario import load_scenario


def _short(base: dict[str, Any]) -> dict[str, Any]:
    data = copy.deepcopy(base)
    data["duration"] = {"strides": 1}
    return data


def test_run_folder_contents_and_reader(
    base_scenario: dict[str, Any], write_scenario: Callable[..., Path], tmp_path: Path
) -> None:
    path = write_scenario(_short(base_scenario))
    outcome = run_scenario(load_scenario(path, output_dir=tmp_path / "out"))
    out = outcome.output_dir
    assert sorted(p.name for p in out.iterdir()) == [
        MARKER,
        "host.json",
        "knee_angle.png",
        "run.mcap",
        "scenario.resolved.yaml",
        "summary.json",
    ]
    assert not list(tmp_path.glob(".*partial"))
    run = read_run(out / "run.mcap")
    steps = math.ceil(1.0633 / 0.001)  # a run of strides covers them completely
    assert run.time("leg").size == steps + 1
    assert run.time("leg")[-1] == pytest.approx(steps * 0.001, abs=1e-12)
    assert run.units["leg.knee.phi"] == "rad" and run.units["gait.knee.tau"] == "N.m"
    summary = json.loads((out / "summary.json").read_text())
    recomputed = math.degrees(float(np.sqrt(np.mean((run["leg.knee.phi"] - run["gait.knee.phi"]) ** 2))))
    assert summary["metrics"]["knee_rmse_deg"] == pytest.approx(recomputed, rel=1e-12)
    assert summary["status"] == "ok"
    with (out / "run.mcap").open("rb") as stream:
        reader = make_reader(stream)
        schemas = {s.name: json.loads(s.data) for s in reader.get_summary().schemas.values()}
    assert schemas["leg"]["properties"]["tau_muscle"]["unit"] == "N.m"
    text = describe_run(out / "run.mcap")
    assert "/leg:" in text and "knee.phi" in text and "metric knee_rmse_deg" in text


def test_same_scenario_same_bytes(
    base_scenario: dict[str, Any], write_scenario: Callable[..., Path], tmp_path: Path
) -> None:
    path = write_scenario(_short(base_scenario))
    a = run_scenario(load_scenario(path, output_dir=tmp_path / "a")).output_dir
    b = run_scenario(load_scenario(path, output_dir=tmp_path / "b")).output_dir
    for name in ("run.mcap", "summary.json", "scenario.resolved.yaml", "knee_angle.png"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def test_decimation(base_scenario: dict[str, Any], write_scenario: Callable[..., Path], tmp_path: Path) -> None:
    data = _short(base_scenario)
    data["recording"] = {"decimation": 10}
    outcome = run_scenario(load_scenario(write_scenario(data), output_dir=tmp_path / "dec"))
    run = read_run(outcome.output_dir / "run.mcap")
    assert run.time("leg").size == 1064 // 10 + 1
    assert np.allclose(np.diff(run.time("leg")), 0.01)


def test_non_finite_signal_stops_with_a_finalized_log(
    base_scenario: dict[str, Any], write_scenario: Callable[..., Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A NaN from a block stops the run naming the signal and time; the log is complete and says why."""
    original = GaitSource.sample

    def poisoned(self: GaitSource, t: np.ndarray) -> np.ndarray:
        values = original(self, t)
        row = [p.name for p in self.outputs].index("knee.phi")
        values[row, t >= 0.5] = np.nan  # knee.phi from t = 0.5 s on
        return values

    monkeypatch.setattr(GaitSource, "sample", poisoned)
    scenario = load_scenario(write_scenario(_short(base_scenario)), output_dir=tmp_path / "bad")
    with pytest.raises(RunError, match=r"gait\.knee\.phi = nan at t = 0\.500000 s"):
        run_scenario(scenario)
    summary = json.loads((tmp_path / "bad" / "summary.json").read_text())
    assert summary["status"] == "error" and "gait.knee.phi" in summary["error"]
    run = read_run(tmp_path / "bad" / "run.mcap")
    assert run.metadata["status"]["status"] == "error"
    assert run.time("leg")[-1] == pytest.approx(0.499, abs=1e-12)


def test_recording_selection(
    base_scenario: dict[str, Any], write_scenario: Callable[..., Path], tmp_path: Path
) -> None:
    """recording.select keeps whole components or single ports; metrics still see every signal."""
    data = _short(base_scenario)
    data["recording"] = {"select": ["gait", "leg.knee.phi"]}
    outcome = run_scenario(load_scenario(write_scenario(data), output_dir=tmp_path / "sel"))
    run = read_run(outcome.output_dir / "run.mcap")
    assert sorted(k for k in run.signals if k.startswith("leg.")) == ["leg.knee.phi"]
    assert "gait.thigh.phi" in run.signals
    assert outcome.summary["metrics"]["knee_rmse_deg"] > 0.0
    data["recording"] = {"select": ["leg.nothing"]}
    with pytest.raises(Exception, match=r"recording\.select\.0: 'leg\.nothing' is neither"):
        load_scenario(write_scenario(data))
