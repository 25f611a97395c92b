"""Seed 001's closed loop on the FMUs: the treadmill scenario writes its Table 3 RMSE, the Fig. 18 plot and
a speed sweep with saturation fractions; the FSM runs its phase sequence every stride in the loop."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from kneecosim.gait import shipped_trials
from orchestrator import paths
from orchestrator.cli import main
from orchestrator.master import run_master
from orchestrator.recording import read_run
from orchestrator.scenario import load_scenario

SCENARIO = paths.ROOT / "scenarios" / "prosthesis_treadmill.yaml"
SPEEDS = paths.ROOT / "scenarios" / "sweeps" / "prosthesis_speeds.yaml"


def _cut_windows(metrics: list[dict[str, Any]], strides: int) -> list[dict[str, Any]]:
    """Metrics whose stride windows end at the end of a run of `strides` strides (a window past the run
    is refused at load)."""
    cut = [dict(m) for m in metrics]
    for metric in cut:
        if "strides" in metric:
            metric["strides"] = [metric["strides"][0], min(metric["strides"][1], strides)]
    return cut


def _shortened(file: Path, strides: int) -> list[str]:
    """`--set` texts for a run of `strides` strides: windows cut to the run, no plots (their 7-10 windows
    lie after such a run)."""
    metrics = _cut_windows(yaml.safe_load(file.read_text())["metrics"], strides)
    return [f"duration.strides={strides}", f"metrics={json.dumps(metrics)}", "plots=[]"]


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The shipped scenario as it is (WBDS01 T01, 10 strides)."""
    out = tmp_path_factory.mktemp("treadmill") / "out"
    assert main(["run", str(SCENARIO), "--out", str(out)]) == 0
    return out


def test_writes_the_rmse_table_and_the_fig18_plot(run_folder: Path) -> None:
    rows = list(csv.reader((run_folder / "knee_deg.csv").read_text().splitlines()))
    assert rows[0] == ["phase", "rmse_deg", "rmse_compensated_deg"]
    assert [r[0] for r in rows[1:]] == ["overall", "stance", "swing_flexion", "swing_extension", "offset"]
    metrics = json.loads((run_folder / "summary.json").read_text())["metrics"]
    for phase in ("overall", "stance", "swing_flexion", "swing_extension"):
        assert float(rows[[r[0] for r in rows].index(phase)][1]) == pytest.approx(
            metrics[f"knee_deg_{phase}"], abs=1e-4
        )
    assert (run_folder / "fig18.png").stat().st_size > 10_000
    # regression bounds on the measured 12.2° overall (seed 001: 9.9° at 0.5 m/s): a broken FSM timing or
    # PID gives 20-30° (measured while developing), a perfect tracker 0
    assert 8.0 < metrics["knee_deg_overall"] < 14.0
    assert metrics["knee_deg_overall_compensated"] <= metrics["knee_deg_overall"]
    assert 0.0 <= metrics["pwm_at_limit"] <= 1.0


def test_fsm_cycles_once_per_stride_in_the_closed_loop(run_folder: Path) -> None:
    run = read_run(run_folder / "run.mcap")
    state = np.round(run.signals["fsm.state"]).astype(int)
    changes = "".join(str(v) for v in state[np.r_[True, np.diff(state) != 0]])
    assert changes.startswith("0")
    assert changes[1:].startswith("120" * 9)  # ten strides, the last may end mid-cycle
    assert changes.count("1") in (10, 11)


def test_speed_sweep_tabulates_rmse_and_saturation_against_speed(tmp_path: Path) -> None:
    spec = yaml.safe_load(SPEEDS.read_text())
    base = tmp_path / "treadmill_4_strides.yaml"  # a sweep's `set` holds scalars only: the windows go here
    data = yaml.safe_load(SCENARIO.read_text())
    data["metrics"], data["plots"] = _cut_windows(data["metrics"], 4), []
    base.write_text(yaml.safe_dump(data, sort_keys=False))
    spec["base"] = str(base)
    spec["grid"] = {"gait.trial.trial": ["T01", "T07"], "gait.trial.subject": ["WBDS01"]}
    spec["set"] = {"duration.strides": 4}
    sweep = tmp_path / "speeds.yaml"
    sweep.write_text(yaml.safe_dump(spec, sort_keys=False))
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--workers", "1", "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "sweep.csv").read_text().splitlines()))
    assert [float(r["speed_m_s"]) for r in rows] == [0.49, 1.58]  # from the strides table
    slow, fast = rows
    assert float(fast["pwm_at_full_scale"]) > float(slow["pwm_at_full_scale"])  # faster swings need the full PWM
    assert (out / "sweep.png").is_file()


TRAJECTORY = paths.ROOT / "scenarios" / "prosthesis_treadmill_trajectory.yaml"


@pytest.mark.parametrize(("subject", "trial"), [("WBDS01", "T05"), ("WBDS03", "T05")])
def test_full_trajectory_configuration_beats_the_paper_scheme(tmp_path: Path, subject: str, trial: str) -> None:
    """Same rig, sensors, actuator and trial; the trajectory target with the retuned PID + feedforward must
    cut the overall and the swing-extension RMSE (measured 10 strides: 12.8 -> 6.8° and 15.4 -> 4.1° overall)."""
    results = {}
    for name, scenario in (("paper", SCENARIO), ("trajectory", TRAJECTORY)):
        out = tmp_path / name
        sets = [f"gait.trial.subject={subject}", f"gait.trial.trial={trial}", *_shortened(scenario, 5)]
        assert main(["run", str(scenario), "--out", str(out), *[a for s in sets for a in ("--set", s)]]) == 0
        results[name] = json.loads((out / "summary.json").read_text())["metrics"]
    paper, traj = results["paper"], results["trajectory"]
    assert traj["knee_deg_overall"] < 0.7 * paper["knee_deg_overall"]
    assert traj["knee_deg_swing_extension"] < 0.7 * paper["knee_deg_swing_extension"]


def test_trajectory_pid_gains_are_the_ones_the_loop_analysis_retunes(tmp_path: Path) -> None:
    """The retuned configuration's gains are not hand-picked: they are what `kneecosim analyze` gives for
    the scenario's own plant (default targets), rounded to 5 digits, and Kv is the model's PWM per knee speed: the
    scenario takes it from the Actuator ({from: act.pwm_per_knee_speed}, at its phi_nominal) and the analysis
    linearizes at that same angle, so the two agree to the last bit."""
    from analyses.knee_loop.analyze import AnalysisOptions, analyze
    from orchestrator.scenario import load_scenario

    scenario = load_scenario(TRAJECTORY)
    summary = analyze(scenario, AnalysisOptions(validate=False), tmp_path / "analysis").summary
    params = yaml.safe_load(TRAJECTORY.read_text())["components"]["pid"]["parameters"]
    retuned = summary["pid_retuned"]
    for key in ("Kp", "Ki"):
        assert params[key] == pytest.approx(retuned[key], rel=1e-4)
    assert params["Kd"] == pytest.approx(retuned["Kd"], abs=1e-3)
    assert params["Kv"] == {"from": "act.pwm_per_knee_speed"}  # computed from the FMU, not a copied number
    act = scenario.fmus["act"]
    phi_nominal = float(act.parameters.get("phi_nominal", str(act.variables["phi_nominal"].start)))
    assert summary["operating_point"]["theta0_deg"] == pytest.approx(math.degrees(phi_nominal), rel=1e-12)
    kv = scenario.controllers["pid"].controller.values["Kv"]
    assert kv == pytest.approx(summary["model"]["pwm_per_knee_speed_s_per_rad"], rel=1e-12)
    assert retuned["phase_margin_deg"] >= 60.0 and retuned["gain_margin_db"] >= 10.0


@pytest.mark.parametrize(("subject", "trial"), shipped_trials())
def test_fsm_sequence_in_the_closed_loop_on_every_shipped_trial(subject: str, trial: str) -> None:
    """Through the IMU model (tilt 2-7° off the thigh in walking) and the moving prosthesis: one
    stance -> swing flexion -> swing extension -> stance cycle per stride on every shipped trial."""
    sets = [
        f"gait.trial.subject={subject}",
        f"gait.trial.trial={trial}",
        *_shortened(SCENARIO, 4),
        "recording.select=[fsm]",
    ]
    result = run_master(load_scenario(SCENARIO, sets))
    assert result.error is None
    ports, values = result.channels["fsm"]
    state = np.round(values[:, [p.name for p in ports].index("state")]).astype(int)
    changes = "".join(str(v) for v in state[np.r_[True, np.diff(state) != 0]])
    assert changes in ("0" + "120" * 4, "0" + "120" * 3 + "1", "0" + "120" * 3 + "12"), changes
