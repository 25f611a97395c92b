"""kneecosim sweep: same bytes as one run per point, exact reproduce commands, clean errors, failures kept."""

from __future__ import annotations

import csv
import itertools
import json
import os
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from orchestrator import paths
from orchestrator.cli import main
from orchestrator.result_folder import MARKER, read_marker
from orchestrator.run import run_scenario
from orchestrator.scenario import load_scenario
from orchestrator.sweep_schema import SweepFile, SweepLoader, expand, value_text

BASE = paths.ROOT / "scenarios" / "leg_replay.yaml"
K_H = [10, 30, 100, 300]
B_H = [0.5, 2]
COMPARED = ("run.mcap", "summary.json")


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _write(folder: Path, data: dict[str, Any] | str, name: str = "sweep.yaml") -> Path:
    path = folder / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    return path


def _rows(csv_bytes: bytes) -> list[dict[str, str]]:
    return list(csv.DictReader(csv_bytes.decode().splitlines()))


@pytest.fixture(scope="module")
def grid_sweep(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, bytes]]:
    """The 8-point K_h x B_h sweep on 2 local worker processes: its folder and its bytes right after."""
    folder = tmp_path_factory.mktemp("grid")
    sweep = {
        "name": "leg_grid",
        "base": str(BASE),
        "set": {"duration.strides": 1},
        "grid": {"leg.K_h": K_H, "leg.B_h": B_H},
    }
    out = folder / "out"
    assert main(["sweep", str(_write(folder, sweep)), "--workers", "2", "--out", str(out)]) == 0
    return out, _tree(out)


def _grid_ids() -> list[tuple[str, int, float]]:
    """Point ids the grid must produce: file order, last key fastest."""
    return [(f"p{i:03d}_leg.K_h={k}_leg.B_h={b}", k, b) for i, (k, b) in enumerate(itertools.product(K_H, B_H))]


def test_sweep_matches_sequential_runs(grid_sweep: tuple[Path, dict[str, bytes]], tmp_path: Path) -> None:
    out_dir, swept = grid_sweep
    folders = sorted({name.split("/")[0] for name in swept if "/" in name})
    assert folders == [pid for pid, _, _ in _grid_ids()]
    for pid, k, b in _grid_ids():
        overrides = ["duration.strides=1", f"leg.K_h={k}", f"leg.B_h={b}"]
        seq_dir = run_scenario(load_scenario(BASE, overrides, tmp_path / pid)).output_dir
        seq = _tree(seq_dir)
        assert set(seq) | {"command.txt"} == {n.split("/", 1)[1] for n in swept if n.startswith(pid + "/")}
        for name in seq:  # run.mcap, summary.json, plot, resolved scenario, host
            if name == MARKER:  # the sweep's copy also lists command.txt as kneecosim's
                assert read_marker(out_dir / pid) == sorted([*read_marker(seq_dir), "command.txt"])  # type: ignore[misc]
                continue
            assert swept[f"{pid}/{name}"] == seq[name], f"{pid}/{name} differs from a sequential run"


def test_reproduce_commands_give_identical_bytes(grid_sweep: tuple[Path, dict[str, bytes]]) -> None:
    out, swept = grid_sweep
    for k, (pid, _, _) in enumerate(_grid_ids()):
        command = (out / pid / "command.txt").read_text().strip()
        words = shlex.split(command)
        assert words[:2] == ["kneecosim", "run"] and words[-2:] == ["--out", str(out / pid)]
        for name in COMPARED:
            (out / pid / name).unlink()
        if k == 0:  # once through a real shell, as a user would paste it
            env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
            subprocess.run(command, shell=True, check=True, env=env, capture_output=True)
        else:
            assert main(words[1:]) == 0
        for name in COMPARED:
            assert (out / pid / name).read_bytes() == swept[f"{pid}/{name}"], f"{command} changed {name}"


def test_table_rows_and_columns(grid_sweep: tuple[Path, dict[str, bytes]]) -> None:
    _, swept = grid_sweep
    text = swept["sweep.csv"].decode()
    header = text.splitlines()[0]
    assert header == "point,leg.K_h,leg.B_h,status,knee_rmse_deg,knee_rmse_first_stride_deg,error"
    rows = _rows(swept["sweep.csv"])
    assert [(r["point"], r["leg.K_h"], r["leg.B_h"]) for r in rows] == [(p, str(k), str(b)) for p, k, b in _grid_ids()]
    for row in rows:
        assert row["status"] == "ok" and row["error"] == ""
        summary = json.loads(swept[f"{row['point']}/summary.json"])
        assert float(row["knee_rmse_deg"]) == summary["metrics"]["knee_rmse_deg"]
    by_stiffness = [float(r["knee_rmse_deg"]) for r in rows if r["leg.B_h"] == "2"]
    assert by_stiffness == sorted(by_stiffness, reverse=True)  # a stiffer knee stays closer to the recording
    assert swept["sweep.png"].startswith(b"\x89PNG") and "name: leg_grid" in swept["sweep.yaml"].decode()


def test_failed_point_is_recorded_and_output_does_not_depend_on_workers(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    points = [{"leg.K_h": 10}, {"leg.tau_device": 1.0e300}, {"leg.K_h": 300, "leg.B_h": 5}]
    spec = {"name": "with_failure", "base": str(BASE), "set": {"duration.strides": 1}, "points": points}
    sweep = _write(tmp_path, spec)
    out = tmp_path / "out"
    scratch = tmp_path / "tmp"  # the temp folder of this process and of the workers it starts
    scratch.mkdir()
    monkeypatch.setenv("TMPDIR", str(scratch))
    monkeypatch.setattr(tempfile, "tempdir", None)
    trees = []
    for workers in ("1", "2"):
        assert main(["sweep", str(sweep), "--workers", workers, "--out", str(out)]) == 1
        trees.append(_tree(out))
        assert list(scratch.iterdir()) == [], "the sweep left files in the temp folder (Dask scratch, FMUs)"
    assert trees[0] == trees[1]
    rows = _rows(trees[0]["sweep.csv"])
    ids = ["p000_leg.K_h=10", "p001_leg.tau_device=1.0e+300", "p002_leg.K_h=300_leg.B_h=5"]
    assert [r["point"] for r in rows] == ids
    assert [r["status"] for r in rows] == ["ok", "error", "ok"]
    assert "not finite" in rows[1]["error"] and rows[1]["knee_rmse_deg"] == ""
    assert f"log and summary in {out / ids[1]})" in rows[1]["error"]  # where they are, not where they were made
    assert rows[0]["leg.tau_device"] == "" and rows[1]["leg.tau_device"] == "1.0e+300"
    assert float(rows[2]["knee_rmse_deg"]) < float(rows[0]["knee_rmse_deg"])
    assert json.loads((out / ids[1] / "summary.json").read_text())["status"] == "error"
    assert (out / ids[1] / "command.txt").read_text().startswith(f"kneecosim run {BASE} --set duration.strides=1")
    assert "2/3 points ok" in capsys.readouterr().out


GOOD = {"name": "s", "base": str(BASE), "set": {"duration.strides": 1}}
HEAD = f"name: s\nbase: {BASE}\nset: {{duration.strides: 1}}\n"  # lines 1-3 of every bad file below


@pytest.mark.parametrize(
    ("text", "line", "field", "fragment"),
    [
        (
            HEAD + "grid: {leg.K_h: [1]}\ngird: 3\n",
            5,
            "gird",
            "unknown key (did you mean grid?); allowed: name, description, base,",
        ),
        ("name: s\nbase: missing.yaml\npoints: [{}]\n", 2, "base", "missing.yaml' does not exist"),
        ("name: s\ngrid: {leg.K_h: [1]}\n", 1, "base", "Field required"),
        (
            HEAD + "grid:\n  leg.K_h: [1, 2]\n  leg.B_h:\n    - 1\n    - -3\n",
            8,
            "grid.leg.B_h[1]",
            "point p001_leg.K_h=1_leg.B_h=-3 does not load: ",
        ),
        (HEAD + "points:\n  - {leg.K_h: 1}\n  - {leg.K_h: null}\n", 6, "points[1].leg.K_h", "must be a number"),
        (HEAD + "grid:\n  duration.strides: [1, 2]\n", 5, "grid.duration.strides[0]", "either fixed (set) or swept"),
        (HEAD + "points: [{}]\nmetrics: [knee_rms]\n", 5, "metrics[0]", "(did you mean knee_rmse_deg"),
        (HEAD, 1, "(top level)", "exactly one of grid"),
        (f"name: s\nbase: {BASE}\nset: {{leg.K_h: -5}}\npoints: [{{}}]\n", 3, "set.leg.K_h", "not load with it"),
    ],
    ids=[
        "unknown-key",
        "missing-base",
        "no-base",
        "out-of-range",
        "not-scalar",
        "set-and-swept",
        "metric",
        "no-points",
        "bad-set",
    ],
)
def test_bad_sweep_file_is_one_line_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, line: int, field: str, fragment: str
) -> None:
    sweep = _write(tmp_path, text)
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"error: {sweep}:{line}: {field}: "), err
    assert fragment in err
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["sweep.yaml"]


def test_out_of_range_names_the_base_scenario_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sweep = _write(tmp_path, {**GOOD, "points": [{"leg.B_h": 501}]})
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"{BASE}:" in err and "components.leg.inputs.B_h: 501.0 must lie in [0, 500]" in err


def test_refuses_to_replace_a_folder_that_is_not_a_sweep(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sweep = _write(tmp_path, {**GOOD, "points": [{}]})
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "notes.txt").write_text("keep me")
    assert main(["sweep", str(sweep), "--out", str(precious)]) == 2
    assert "not a kneecosim result folder" in capsys.readouterr().err
    assert [p.name for p in precious.iterdir()] == ["notes.txt"]


def test_grid_order_and_point_names() -> None:
    spec = SweepFile.model_validate(
        {"name": "s", "base": "b.yaml", "grid": {"a.x": [1, 2], "b": ["u v", True], "c[0]": [0.5]}}
    )
    names = [p.point_id for p in expand(spec)]
    assert names == [
        "p000_a.x=1_b=u-v_c-0-=0.5",
        "p001_a.x=1_b=true_c-0-=0.5",
        "p002_a.x=2_b=u-v_c-0-=0.5",
        "p003_a.x=2_b=true_c-0-=0.5",
    ]
    assert expand(spec)[1].overrides() == ["a.x=1", "b=true", "c[0]=0.5"]


def test_sweep_values_read_exponents_as_floats() -> None:
    data = yaml.load("grid: {step_s: [5e-4, 1.0e-3, '1e5', 1e5]}", Loader=SweepLoader)
    assert data["grid"]["step_s"] == [0.0005, 0.001, "1e5", 100000.0]


@given(
    st.one_of(
        st.booleans(),
        st.integers(),
        st.floats(allow_nan=False, allow_infinity=False),
        st.text(st.characters(min_codepoint=32, max_codepoint=126), min_size=1).filter(str.strip),
    )
)
def test_override_text_reads_back_as_the_same_value(value: bool | int | float | str) -> None:
    back = yaml.safe_load(value_text(value))
    assert back == value and type(back) is type(value)
