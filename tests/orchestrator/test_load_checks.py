"""Checks made when a scenario loads (issue 9): stride windows against the run's length, what a value of an
FMU variable must be, and 'did you mean' for every unknown name; each a one-line ScenarioError from
load_scenario itself, before any FMU is instantiated."""

from __future__ import annotations

import copy
import io
import json
from collections.abc import Callable
from contextlib import redirect_stderr
from pathlib import Path
from typing import Any, NoReturn
from unittest import mock

import numpy as np
import pytest
import yaml

import orchestrator.run
from kneecosim.component import Port
from kneecosim.gait.source import GAIT_PORTS
from orchestrator import paths
from orchestrator.cli import main
from orchestrator.errors import ScenarioError, did_you_mean
from orchestrator.master import RunResult
from orchestrator.scenario import load_scenario

TREADMILL = paths.ROOT / "scenarios" / "prosthesis_treadmill.yaml"


def _error(path: Path, overrides: list[str] | None = None) -> ScenarioError:
    """The ScenarioError load_scenario raises: one line, naming the file."""
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, overrides=overrides)
    assert "\n" not in str(info.value) and str(info.value).startswith(str(path))
    return info.value


@pytest.fixture
def treadmill() -> dict[str, Any]:
    return yaml.safe_load(TREADMILL.read_text())


# --- stride windows against the run ------------------------------------------------------------------


def test_one_stride_run_fails_at_load_not_after_the_simulation() -> None:
    """`--set duration.strides=1` on prosthesis_treadmill (metrics over strides 2-10): refused by
    load_scenario with the window's field and line; through the CLI the run is never reached."""
    err = _error(TREADMILL, ["duration.strides=1"])
    assert err.field == "metrics.1.strides"
    assert err.problem.startswith("window [2, 10] strides ends after the run (1 stride = ")
    assert err.problem.endswith("; set duration.strides to 10 or more")
    assert err.line is not None and "strides: [2, 10]" in TREADMILL.read_text().splitlines()[err.line - 1]

    def refuse(*args: object, **kwargs: object) -> NoReturn:
        raise AssertionError("the run started")

    stderr = io.StringIO()
    with mock.patch.object(orchestrator.run, "run_scenario", refuse), redirect_stderr(stderr):
        code = main(["run", str(TREADMILL), "--set", "duration.strides=1", "--out", "/nonexistent/never-written"])
    assert code == 2 and stderr.getvalue().count("\n") == 1 and "metrics.1.strides" in stderr.getvalue()


def test_three_strides_name_the_window_and_the_run_length() -> None:
    """Strides 2-10 asked of a 3-stride run: the error names the window and the run, in strides and s."""
    err = _error(TREADMILL, ["duration.strides=3"])
    stride_s = load_scenario(TREADMILL).sources["gait"].stride_s
    assert err.field == "metrics.1.strides"
    assert f"window [2, 10] strides ends after the run (3 strides = {3 * stride_s:.4g} s)" in err.problem
    assert "set duration.strides to 10 or more" in err.problem


def test_plot_window_and_a_run_in_seconds(treadmill: dict[str, Any], write_scenario: Callable[..., Path]) -> None:
    """The 7-10 plots of a 5-stride run are refused (no empty plot); a run given in seconds is told the
    seconds it needs. A window ending exactly at the run's end loads."""
    data = copy.deepcopy(treadmill)
    for metric in data["metrics"]:
        metric.pop("strides", None)
    path = write_scenario(data)
    err = _error(path, ["duration.strides=5"])
    assert err.field == "plots.0.strides" and "window [7, 10] strides ends after the run (5 strides" in err.problem
    err = _error(path, ["duration={seconds: 5}"])
    stride_s = load_scenario(path).sources["gait"].stride_s
    assert f"(5 s = {5 / stride_s:.3g} strides); set duration.seconds to " in err.problem
    needed = float(err.problem.rsplit("to ", 1)[1].split()[0])
    assert needed >= 10 * stride_s
    load_scenario(path, [f"duration={{seconds: {needed}}}"])  # the suggested length is enough
    load_scenario(TREADMILL)  # 10 strides, windows ending at 10


def test_phase_window_without_swing_or_stance(treadmill: dict[str, Any], write_scenario: Callable[..., Path]) -> None:
    """A gait-phase metric over a window inside stance, or inside swing, would have empty phases."""
    data = copy.deepcopy(treadmill)
    data["metrics"][1]["strides"] = [2.1, 2.3]  # WBDS01 T01 toe-off near 64 %: stance only
    err = _error(write_scenario(data))
    assert err.field == "metrics.1.strides"
    assert "window [2.1, 2.3] strides holds no swing_flexion and no swing_extension of gait 'gait'" in err.problem
    data["metrics"][1]["strides"] = [2, 10]
    data["metrics"][2]["strides"] = [2.7, 2.9]  # a saturation metric with gait: swing only
    err = _error(write_scenario(data))
    assert err.field == "metrics.2.strides" and "holds no stance of gait 'gait'" in err.problem


def test_per_stride_needs_a_complete_stride(base_scenario: dict[str, Any], write_scenario: Callable[..., Path]) -> None:
    """A per-stride metric of a run shorter than one stride would be an empty list."""
    data = copy.deepcopy(base_scenario)
    data["metrics"] = [m for m in data["metrics"] if "strides" not in m]
    err = _error(write_scenario(data), ["duration.strides=0.5"])
    assert err.field == "metrics.0.per_stride"
    assert "holds no complete stride; set duration.strides to 1 or more" in err.problem


# --- what a value must be ----------------------------------------------------------------------------


def test_wrong_type_names_the_fmu_type_unit_and_range() -> None:
    """`--set leg.K_h=abc`: not pydantic's 'valid boolean' but the variable's type, unit and range; the
    same for Integer, Boolean and Enumeration variables."""
    cases = {
        "leg.K_h=abc": "'abc' is not a number: K_h is a Real input in N.m/rad (allowed [0, 10000])",
        "sensors.encoder.bits=abc": "'abc' is not an integer: encoder.bits is an Integer parameter (allowed [8, 20])",
        "sensors.encoder.fault_dropout=maybe": "'maybe' is not a boolean: encoder.fault_dropout is a Boolean input; "
        "allowed: true, false",
        "leg.mode=humna": "'humna' is not an item (did you mean human?): mode is an Enumeration parameter; "
        "allowed: human, prosthesis",
    }
    for override, problem in cases.items():
        assert _error(TREADMILL, [override]).problem == problem


def test_a_value_that_is_no_scalar_says_what_is_allowed() -> None:
    """A list where a parameter or input value belongs: one message listing what a value may be."""
    err = _error(TREADMILL, ["leg.body_mass=[1]"])
    assert err.field == "components.leg.parameters.body_mass" and err.problem.startswith("must be a number, true/false")
    err = _error(TREADMILL, ["leg.K_h=[1]"])
    assert err.field == "components.leg.inputs.K_h" and "boolean" not in err.problem


# --- did you mean --------------------------------------------------------------------------------------


def test_did_you_mean_helper() -> None:
    assert did_you_mean("metircs", ["name", "metrics", "plots"]) == " (did you mean metrics?)"
    assert did_you_mean("LEG", ["Leg", "Actuator"]) == " (did you mean Leg?)"
    assert did_you_mean("zzz", ["name"]) == "" and did_you_mean("name", ["name"]) == ""


def test_misspelt_parameter_and_top_level_key(
    base_scenario: dict[str, Any], write_scenario: Callable[..., Path]
) -> None:
    path = write_scenario(base_scenario)
    err = _error(path, ["leg.K_hh=1"])
    assert err.field == "components.leg.parameters.K_hh" and "did you mean K_h (an input)?" in err.problem
    data = copy.deepcopy(base_scenario)
    data["metircs"] = data.pop("metrics")
    err = _error(write_scenario(data))
    assert err.field == "metircs" and err.problem.startswith("unknown key (did you mean metrics?); allowed: name,")
    data = copy.deepcopy(base_scenario)
    data["components"]["leg"]["paramters"] = data["components"]["leg"].pop("parameters")
    err = _error(write_scenario(data))
    assert err.problem == "unknown key (did you mean parameters?); allowed: kind, fmu, parameters, inputs, period_s"
    # A misspelt key given with --set is not in the file: no line of the file is named for it.
    err = _error(write_scenario(base_scenario), ["recording.decimatoin=3"])
    assert err.line is None and "did you mean decimation?" in err.problem


def test_misspelt_names_in_connections_metrics_and_fmus(
    base_scenario: dict[str, Any], write_scenario: Callable[..., Path]
) -> None:
    def problem(edit: Callable[[dict[str, Any]], None]) -> str:
        data = copy.deepcopy(base_scenario)
        edit(data)
        return _error(write_scenario(data)).problem

    first = base_scenario["connections"][0]  # gait.thigh.phi -> leg.thigh.phi
    assert "unknown component 'gaitt' (did you mean gait?)" in problem(
        lambda d: d["connections"].__setitem__(0, first.replace("gait.", "gaitt.", 1))
    )
    assert "'leg' has no input 'thigh.ph' (did you mean thigh.phi" in problem(
        lambda d: d["connections"].__setitem__(0, first.removesuffix("i"))
    )
    assert "unknown signal 'leg.knee.ph' (did you mean leg.knee.phi" in problem(
        lambda d: d["metrics"][0].__setitem__("signal", "leg.knee.ph")
    )
    assert "unknown FMU 'leg' (did you mean Leg?)" in problem(
        lambda d: d["components"]["leg"].__setitem__("fmu", "leg")
    )
    assert "unknown kind 'fmuu' (did you mean fmu?)" in problem(
        lambda d: d["components"]["leg"].__setitem__("kind", "fmuu")
    )


# --- summary.json with undefined metrics ---------------------------------------------------------------


def test_summary_stores_undefined_metrics_with_reasons_and_no_nan() -> None:
    """A run whose recorded knee holds a NaN (hand-made result): the metric is null in summary.json's
    `metrics`, its reason under `metrics_undefined`, and the summary is strict JSON."""
    scenario = load_scenario(paths.ROOT / "scenarios" / "leg_replay.yaml", ["duration.strides=2"])
    times = np.arange(scenario.n_steps + 1) * scenario.spec.step_s
    gait = scenario.sources["gait"]
    knee = gait.sample(times)[[p.name for p in GAIT_PORTS].index("knee.phi")]
    leg = knee.copy()
    leg[10] = np.nan
    channels = {"gait": (GAIT_PORTS, gait.sample(times).T), "leg": ((Port("knee.phi", "rad"),), leg[:, None])}
    result = RunResult(times, channels, {}, scenario.n_steps, None)
    summary = orchestrator.run._summary(scenario, result)
    json.dumps(summary, allow_nan=False)
    assert summary["metrics"]["knee_rmse_deg"] is None
    assert "not finite" in summary["metrics_undefined"]["knee_rmse_deg"]
    assert summary["metrics"]["knee_rmse_deg_per_stride"][0] is None
    assert summary["metrics"]["knee_rmse_deg_per_stride"][1] == pytest.approx(0.0)
    assert set(summary["metrics_undefined"]) == {
        "knee_rmse_deg",
        "knee_rmse_deg_per_stride",
        "knee_rmse_first_stride_deg",
    }


def test_scenario_and_sweep_files_that_cannot_be_read(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Siblings of the gait file's byte-order mark: scenario and sweep files with a mark load; a folder, or
    bytes that are not UTF-8, give one line (a sweep file's used to end in a UnicodeDecodeError)."""
    marked = tmp_path / "marked.yaml"
    marked.write_bytes(b"\xef\xbb\xbf" + (paths.ROOT / "scenarios" / "leg_replay.yaml").read_bytes())
    assert load_scenario(marked).spec.name == "leg_replay"
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"\xff\xfe name: x")
    folder = tmp_path / "folder.yaml"
    folder.mkdir()
    for command in ("run", "sweep"):
        for file, words in ((binary, "not UTF-8 text"), (folder, "is a folder")):
            assert main([command, str(file)]) == 2
            err = capsys.readouterr().err
            assert err.count("\n") == 1 and words in err and str(file) in err, err
