"""A user's WBDS files as the public data set writes them, with NaN ground reaction forces while the foot
is off the plate, run through every shipped scenario that replays a gait reference: the run completes and
gives the metrics of the same run on the untouched files, and summary.json counts the no-contact rows."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from kneecosim.gait import lookup_trial, trial_paths
from orchestrator import paths
from orchestrator.run import run_scenario
from orchestrator.scenario import load_scenario

SUBJECT, TRIAL = "WBDS01", "T05"
CONTACT_N = 20.0  # the toe-off threshold of kneecosim.gait.load_wbds_trial
#: Scenario -> strides to run: enough for each scenario's stride windows once they are cut to the run.
SCENARIOS = {
    "leg_replay": 2,
    "perturbator_walk": 2,
    "prosthesis_treadmill": 3,
    "prosthesis_treadmill_trajectory": 3,
}


def _blank_swing_forces(knt: Path, mass_kg: float) -> dict[str, int]:
    """Write NaN into each side's GRF columns on the rows where its vertical force is below CONTACT_N."""
    lines = knt.read_text().splitlines(keepends=True)
    header = lines[0].rstrip("\r\n").split("\t")
    blanked = {"R": 0, "L": 0}
    for i, line in enumerate(lines[1:], start=1):
        body = line.rstrip("\r\n")
        fields = body.split("\t")
        for side in blanked:
            if float(fields[header.index(side + "GRFY")]) * mass_kg < CONTACT_N:
                for axis in "XYZ":
                    fields[header.index(f"{side}GRF{axis}")] = "NaN"
                blanked[side] += 1
        lines[i] = "\t".join(fields) + line[len(body) :]
    knt.write_text("".join(lines))
    return blanked


@pytest.fixture(scope="module")
def trial_files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The shipped WBDS01 T05 pair copied twice: untouched, and with its swing forces blanked."""
    root = tmp_path_factory.mktemp("real_data")
    info = lookup_trial(SUBJECT, TRIAL)
    folders = {"untouched": root / "untouched", "blanked": root / "blanked"}
    for folder in folders.values():
        folder.mkdir()
        for shipped in trial_paths(SUBJECT, TRIAL):
            shutil.copy(shipped, folder / shipped.name)
    blanked = _blank_swing_forces(folders["blanked"] / f"{SUBJECT}walk{TRIAL}knt.txt", info.mass_kg)
    assert blanked == {"R": 39, "L": 38}  # rows 61-99 on the right: the whole swing and the last of push-off
    return {"info": info, "folders": folders, "blanked_rows": blanked}


def _cut_windows(items: list[dict[str, Any]], strides: int) -> list[dict[str, Any]]:
    """Metrics or plots with their stride windows cut to a run of `strides` strides."""
    out = []
    for item in items:
        item = dict(item)
        if "strides" in item:
            lo, hi = item["strides"]
            item["strides"] = [min(lo, strides - 1), min(hi, strides)]
        out.append(item)
    return out


def _run(scenario: str, files: dict[str, Any], which: str, out: Path, plots: bool) -> dict[str, Any]:
    info, folder = files["info"], files["folders"][which]
    trial = {
        "ang": str(folder / f"{SUBJECT}walk{TRIAL}ang.txt"),
        "knt": str(folder / f"{SUBJECT}walk{TRIAL}knt.txt"),
        "mass_kg": info.mass_kg,
        "stride_s": info.stride_s,
        "height_m": info.height_m,
        "speed_m_s": info.speed_m_s,
        "side": "R",
    }
    file = paths.ROOT / "scenarios" / f"{scenario}.yaml"
    raw = yaml.safe_load(file.read_text())
    strides = SCENARIOS[scenario]
    overrides = [
        f"gait.trial={json.dumps(trial)}",
        f"duration.strides={strides}",
        f"metrics={json.dumps(_cut_windows(raw.get('metrics', []), strides))}",
        # plots only on the blanked run (the stance shading reads its toe-off); they cost ~1.7 s a run
        f"plots={json.dumps(_cut_windows(raw.get('plots', []), strides) if plots else [])}",
    ]
    outcome = run_scenario(load_scenario(file, overrides=overrides, output_dir=out))
    summary: dict[str, Any] = json.loads((outcome.output_dir / "summary.json").read_text())
    assert summary["status"] == "ok"
    return summary


@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_nan_swing_forces_run_like_the_untouched_files(
    scenario: str, trial_files: dict[str, Any], tmp_path: Path
) -> None:
    """Measured: the simulated signals do not use the forces, so every metric over whole strides is
    bit-identical. Toe-off is not: with the 12.6 N sample after the last loaded one (51.9 N at 60 %) now
    0 N, the 20 N crossing moves from 0.6081 to 0.6061 of the cycle (2 ms), which moves the stance/swing
    boundaries of the per-phase metrics: up to 0.15 deg of knee RMSE and 0.006 of saturation fraction."""
    untouched = _run(scenario, trial_files, "untouched", tmp_path / "untouched", plots=False)
    blanked = _run(scenario, trial_files, "blanked", tmp_path / "blanked", plots=True)

    gait_u, gait_b = untouched["gait"]["gait"], blanked["gait"]["gait"]
    rows = trial_files["blanked_rows"]["R"]
    assert gait_b["nan_force_rows_as_no_contact"] == {"RGRFY": rows, "RGRFX": rows}
    assert gait_u["nan_force_rows_as_no_contact"] == {"RGRFY": 0, "RGRFX": 0}
    assert gait_b["toe_off_fraction"] == pytest.approx(gait_u["toe_off_fraction"], abs=0.0025)
    assert gait_b["closure_mismatch"] == gait_u["closure_mismatch"]

    metrics_u, metrics_b = untouched["metrics"], blanked["metrics"]
    assert metrics_u.keys() == metrics_b.keys() and metrics_u
    for key, value in metrics_u.items():
        if any(phase in key for phase in ("stance", "swing")):
            tolerance = 0.25 if key.startswith("knee") else 0.01  # deg of RMSE, or a fraction of the time
            assert metrics_b[key] == pytest.approx(value, abs=tolerance), key
        else:
            assert metrics_b[key] == value, key
    assert any(np.isfinite(v) for v in metrics_b.values() if isinstance(v, float))
