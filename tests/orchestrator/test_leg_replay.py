"""Acceptance of the default scenario: the human leg replays recorded walking within 1 deg."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from analyses.metrics.rmse import rmse
from kneecosim.gait import lookup_trial, shipped_trials
from orchestrator import paths
from orchestrator.master import RunResult, run_master
from orchestrator.scenario import load_scenario

DEFAULT_SCENARIO = paths.ROOT / "scenarios" / "leg_replay.yaml"

# WBDS02 is not in the dataset authors' subject table, so its height is unknown. The replay does
# not depend on it (the reconstructed load absorbs any mass-property error, see
# test_replay_is_insensitive_to_anthropometry); 1.70 m is an assumption used only to run it.
ASSUMED_HEIGHT_M = 1.70


def _run(subject: str, trial: str, extra: list[str] | None = None) -> RunResult:
    overrides = [f"components.gait.trial.subject={subject}", f"components.gait.trial.trial={trial}"]
    if lookup_trial(subject, trial).height_m is None:
        overrides.append(f"leg.body_height={ASSUMED_HEIGHT_M}")
    result = run_master(load_scenario(DEFAULT_SCENARIO, overrides=overrides + (extra or [])))
    assert result.error is None, result.error
    return result


def _knee(result: RunResult) -> tuple[np.ndarray, np.ndarray]:
    leg_ports, leg = result.channels["leg"]
    gait_ports, gait = result.channels["gait"]
    sim = leg[:, [p.name for p in leg_ports].index("knee.phi")]
    rec = gait[:, [p.name for p in gait_ports].index("knee.phi")]
    return sim, rec


@pytest.mark.parametrize(("subject", "trial"), shipped_trials())
def test_replay_within_one_degree_over_ten_strides(subject: str, trial: str) -> None:
    """K_h, B_h of the scenario: 10 strides at 1 kHz; acceptance is RMSE <= 1 deg (measured ~0.01)."""
    sim, rec = _knee(_run(subject, trial))
    assert math.degrees(rmse(sim, rec)) <= 1.0


@pytest.mark.parametrize(("subject", "trial"), shipped_trials())
def test_pure_feedforward_first_stride(subject: str, trial: str) -> None:
    """K_h = B_h = 0: only the reconstructed load, the reference derivatives and the integration keep
    the knee on the recording. Acceptance: <= 2 deg over the first stride; measured <= 0.01 deg, and
    0.31 deg on WBDS01 T05 when the jerk inputs are left out, so 0.05 deg guards the consistency."""
    result = _run(subject, trial, ["leg.K_h=0", "leg.B_h=0", "duration.strides=1"])
    sim, rec = _knee(result)
    error_deg = math.degrees(rmse(sim, rec))
    assert error_deg <= 2.0
    assert error_deg <= 0.05


def test_jerk_inputs_matter(tmp_path: Path) -> None:
    """Without jerk inputs the held acceleration lags the replay by ~H/2 and the error grows ~30x."""
    extra = ["leg.K_h=0", "leg.B_h=0", "duration.strides=1"]
    with_jerk = math.degrees(rmse(*_knee(_run("WBDS01", "T05", extra))))
    data = yaml.safe_load(DEFAULT_SCENARIO.read_text())
    data["connections"] = [c for c in data["connections"] if not c.endswith((".j", ".j "))]
    data["components"]["leg"]["inputs"].update({"thigh.j": 0.0, "ref.j": 0.0})
    path = tmp_path / "no_jerk.yaml"
    path.write_text(yaml.safe_dump(data))
    no_jerk_result = run_master(load_scenario(path, overrides=extra))
    no_jerk = math.degrees(rmse(*_knee(no_jerk_result)))
    assert with_jerk < 0.05
    assert no_jerk > 10.0 * with_jerk
    assert no_jerk < 2.0  # still within the acceptance bound, but only just consistent to first order


def test_replay_is_insensitive_to_anthropometry() -> None:
    """A 10 % error in height changes the segment but not the replay: the load absorbs it."""
    nominal = math.degrees(rmse(*_knee(_run("WBDS01", "T05"))))
    tall = math.degrees(rmse(*_knee(_run("WBDS01", "T05", ["leg.body_height=1.9"]))))
    assert nominal < 0.05 and tall < 0.05
