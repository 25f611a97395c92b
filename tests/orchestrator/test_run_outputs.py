"""No silently wrong output (issue 9, section 5): metrics come from every tick whatever the log keeps,
and `steps`/`steps_done` mean one thing each."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from result_folder_support import write_tiny

from orchestrator import paths
from orchestrator.errors import RunError
from orchestrator.recording import read_run
from orchestrator.run import run_scenario
from orchestrator.scenario import load_scenario

LEG_REPLAY = paths.ROOT / "scenarios" / "leg_replay.yaml"


def test_metrics_do_not_depend_on_the_recording_decimation(tmp_path: Path) -> None:
    full = run_scenario(load_scenario(LEG_REPLAY, ["duration.strides=1"], tmp_path / "full"))
    thinned = ["duration.strides=1", "recording.decimation=1000"]
    thin = run_scenario(load_scenario(LEG_REPLAY, thinned, tmp_path / "thin"))
    assert thin.summary["metrics"] == full.summary["metrics"]
    assert full.summary["metrics"]["knee_rmse_deg"] > 0
    # ... while the log itself is thinned as asked: 1 in 1000 ticks.
    t_full = read_run(tmp_path / "full" / "run.mcap").time("leg")
    t_thin = read_run(tmp_path / "thin" / "run.mcap").time("leg")
    assert len(t_thin) == (len(t_full) - 1) // 1000 + 1


@pytest.mark.parametrize("use_core", [True, False])
def test_steps_and_steps_done(tmp_path: Path, use_core: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    """steps = base steps asked for, steps_done = base steps completed; equal on success for both loops."""
    if not use_core:
        monkeypatch.setattr("orchestrator.core.load", lambda: None)
    scenario = write_tiny(tmp_path / "s")  # 0.02 s at 1 ms
    outcome = run_scenario(load_scenario(scenario, output_dir=tmp_path / "ok"))
    assert outcome.summary["steps"] == outcome.summary["steps_done"] == 20
    assert outcome.summary["duration_s"] == pytest.approx(0.02)
    # A run whose every step the FMU discards (steps longer than 0.1 ms) completed none.
    failing = write_tiny(tmp_path / "s", "fail.yaml")
    text = failing.read_text().replace("J: 1.0", "J: 1.0\n      discard_above_s: 1.0e-4")
    failing.write_text(text)
    with pytest.raises(RunError, match="discarded"):
        run_scenario(load_scenario(failing, output_dir=tmp_path / "bad"))
    summary = json.loads((tmp_path / "bad" / "summary.json").read_text())
    assert summary["status"] == "error" and summary["steps"] == 20 and summary["steps_done"] == 0
