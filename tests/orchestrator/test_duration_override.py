"""`--set duration.seconds=...` on a scenario whose length is in strides replaces it, and back (issue 10,
section 3): a run has one length, so setting one of the two keys drops the other."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from orchestrator import paths
from orchestrator.errors import ScenarioError
from orchestrator.scenario import apply_overrides, load_scenario

LEG_REPLAY = paths.ROOT / "scenarios" / "leg_replay.yaml"  # duration: {strides: 10}


@pytest.mark.parametrize(
    ("duration", "override", "expected"),
    [
        ({"strides": 10}, "duration.seconds=5", {"seconds": 5}),
        ({"seconds": 2.0}, "duration.strides=3", {"strides": 3}),
        ({"seconds": 2.0}, "duration.seconds=4", {"seconds": 4}),
        ({"seconds": 2.0, "strides": None}, "duration.strides=3", {"strides": 3}),  # a resolved file's form
    ],
)
def test_one_duration_key_replaces_the_other(duration: dict[str, Any], override: str, expected: dict[str, Any]) -> None:
    data = {"name": "x", "duration": duration}
    assert apply_overrides(data, [override])["duration"] == expected
    assert data["duration"] == duration  # the input is not changed


def test_the_last_of_two_duration_overrides_wins() -> None:
    data = {"duration": {"strides": 10}}
    assert apply_overrides(data, ["duration.seconds=5", "duration.strides=3"])["duration"] == {"strides": 3}


def test_seconds_on_a_strides_scenario() -> None:
    scenario = load_scenario(LEG_REPLAY, ["duration.seconds=5"])
    assert scenario.spec.duration.seconds == 5.0 and scenario.spec.duration.strides is None
    assert scenario.n_steps == 5000


def test_strides_on_a_seconds_scenario(base_scenario: dict[str, Any], write_scenario: Callable[..., Path]) -> None:
    data = dict(base_scenario, duration={"seconds": 2.0})
    scenario = load_scenario(write_scenario(data), ["duration.strides=3"])
    assert scenario.spec.duration.strides == 3.0 and scenario.spec.duration.seconds is None
    stride_s = scenario.sources["gait"].stride_s
    assert scenario.n_steps == math.ceil(3 * stride_s / scenario.spec.step_s - 1e-9)


def test_strides_still_need_a_gait_reference() -> None:
    """Replacing seconds by strides where no gait reference gives the stride is the usual one-line error."""
    with pytest.raises(ScenarioError, match=r"duration\.strides: needs a gait_reference component"):
        load_scenario(paths.ROOT / "scenarios" / "prosthesis_pwm_square.yaml", ["duration.strides=3"])
