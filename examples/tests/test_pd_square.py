"""The lab's regressions: its PD controller on kneecosim's Inertia FMU, pinned by goldens in goldens/."""

from __future__ import annotations

from orchestrator.testing import MatchGolden, RunScenario

SCENARIO = "../scenarios/pd_square.yaml"  # paths are relative to this file's folder
CONTROLLERS = ["../lab_controllers"]  # where `class: pd:PdPosition` is found (as `--controllers`)


def test_square_response_is_pinned_exactly(kneecosim_run: RunScenario, assert_matches_golden: MatchGolden) -> None:
    """Same scenario, same seed, same bytes: the response and the metrics bit for bit (rtol = atol = 0)."""
    run = kneecosim_run(SCENARIO, controllers=CONTROLLERS)
    assert run.ok, run.error
    assert run.units["body.phi"] == "rad"
    assert_matches_golden(run, signals=["body.phi", "pd.tau"], metrics=["tracking_rmse", "tau_at_limit"])


def test_stiffer_loop_rejects_a_disturbance(kneecosim_run: RunScenario, assert_matches_golden: MatchGolden) -> None:
    """A stiffer loop under a seeded multisine disturbance torque, within a tolerance that survives another
    compiler or CPU; and what the lab cares about stated outright."""
    run = kneecosim_run(
        SCENARIO,
        set=["pd.kp=60", "pd.kd=3", "dist.outputs.tau.amplitude=0.05", "seed=11"],
        controllers=CONTROLLERS,
    )
    assert run.ok, run.error
    assert run.metrics["tracking_rmse"] < 0.1  # rad
    assert_matches_golden(run, signals=["body.phi", "dist.tau"], metrics=["tracking_rmse"], rtol=1e-9, atol=1e-12)
