"""`kneecosim analyze`: the analysis folder of the frequency-response scenario end to end, the treadmill
scenario's PID (12-bit encoder) without validation, and one-line errors for scenarios outside the model."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest
import yaml

from orchestrator import paths
from orchestrator.cli import main
from orchestrator.result_folder import MARKER

FREQRESP = paths.ROOT / "scenarios" / "prosthesis_freqresp.yaml"
TREADMILL = paths.ROOT / "scenarios" / "prosthesis_treadmill.yaml"
ONE_LINE = re.compile(r"^error: [^\n:]+:\d+: [^:\n]+: [^\n]+$")


@pytest.fixture(autouse=True)
def _built() -> None:
    for name in ("Actuator", "Leg", "Sensors"):
        if not paths.fmu_path(name).is_file():
            pytest.skip(f"{name}.fmu is not built: run `kneecosim build` first")


def test_analyze_writes_the_folder_with_margins_and_validation(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """analysis.json + bode/step/freqresp PNGs + the per-line CSV, written atomically (no partial folder);
    the retuned PID meets the targets asked for; the validation is inside the acceptance tolerances."""
    out = tmp_path / "analysis"
    assert main(["analyze", str(FREQRESP), "--out", str(out), "--pm-deg", "55", "--gm-db", "12"]) == 0
    printed = capsys.readouterr().out
    assert "scenario PID" in printed and "retuned PID" in printed and "validation (prosthesis_freqresp" in printed
    assert sorted(p.name for p in out.iterdir()) == [
        MARKER,
        "analysis.json",
        "bode.png",
        "freqresp.csv",
        "freqresp.png",
        "step.png",
    ]
    assert not (tmp_path / ".analysis.partial").exists()
    s = json.loads((out / "analysis.json").read_text())
    given, tuned = s["pid_scenario"], s["pid_retuned"]
    assert (given["Kp"], given["Ki"], given["Kd"]) == (800.0, 200.0, 1.0)
    assert tuned["phase_margin_deg"] >= 55.0 and tuned["gain_margin_db"] >= 12.0
    assert tuned["crossover_hz"] > given["crossover_hz"] and tuned["step_peak_pwm"] <= s["targets"]["pwm_max"]
    assert s["operating_point"]["theta0_deg"] == pytest.approx(30.0)
    v = s["validation"]
    assert v["plant"]["max_abs_error_db"] < 1.0 and v["plant"]["max_abs_error_deg"] < 5.0
    assert v["plant_min_coherence"] > 0.95 and v["plant"]["f_min_hz"] == pytest.approx(0.1)
    rows = (out / "freqresp.csv").read_text().splitlines()
    assert rows[0].startswith("f_hz,plant_db") and len(rows) == 1 + 25


def test_treadmill_pid_and_its_encoder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The treadmill scenario's PID reads the 12-bit encoder (one sample late): one count moves its PWM by
    (Kp + Ki H + Kd / H) 2 pi / 4096 = 2.76 PWM (16.6 with the earlier Kd = 10, which limit-cycled)."""
    out = tmp_path / "a"
    assert main(["analyze", str(TREADMILL), "--out", str(out), "--no-validation", "--theta0-deg", "20"]) == 0
    s = json.loads((out / "analysis.json").read_text())
    assert s["loop"]["measurement_delay_samples"] == 1 and s["loop"]["encoder_bits"] == 12
    assert s["operating_point"]["theta0_deg"] == pytest.approx(20.0)
    assert s["pid_scenario"]["pwm_per_encoder_count"] == pytest.approx((800 + 0.2 + 1_000) * 6.2832 / 4096, rel=1e-4)
    assert s["validation"] is None and not (out / "freqresp.png").exists()


def _variant(tmp_path: Path, edit: dict[str, Any]) -> Path:
    data = yaml.safe_load(FREQRESP.read_text())
    for key, value in edit.items():
        node = data
        *parents, last = key.split(".")
        for part in parents:
            node = node[part]
        if value is None:
            del node[last]
        else:
            node[last] = value
    path = tmp_path / "variant.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.mark.parametrize(
    ("edit", "args", "field", "problem"),
    [
        ({"algorithm": {"kind": "gauss_seidel"}}, [], "algorithm.kind", "jacobi only"),
        ({"components.leg.parameters.mode": "human"}, [], "components.leg", "prosthesis mode"),
        ({}, ["--theta0-deg", "95"], "components.leg", "end stop"),
        ({}, ["--pm-deg", "120"], "--pm-deg", "must lie in (0, 90) deg"),
        (
            {"break_loops_at": ["act.knee.tau -> leg.tau_device", "act.J_reflected -> leg.J_device"]},
            [],
            "break_loops_at",
            "leg.knee.a -> act.knee.a",
        ),
    ],
)
def test_bad_input_gives_one_line_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], edit: dict[str, Any], args: list[str], field: str, problem: str
) -> None:
    path = _variant(tmp_path, edit)
    assert main(["analyze", str(path), "--out", str(tmp_path / "x"), "--no-validation", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert f": {field}: " in err and problem in err, err
    if not field.startswith("--"):
        assert ONE_LINE.match(err), err
    assert not (tmp_path / "x").exists()


def test_a_scenario_without_pid_is_refused(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    square = paths.ROOT / "scenarios" / "prosthesis_pwm_square.yaml"
    assert main(["analyze", str(square), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert ONE_LINE.match(err) and "components: no PID controller" in err, err
