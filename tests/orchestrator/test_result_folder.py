"""A user's files are never deleted or mixed (issue 9, sections 1 and 2): `kneecosim run`/`analyze`/
`sweep` replace a folder only when it is a kneecosim result folder holding nothing else, refuse the
root, home and current folders and anything holding the scenario, refuse before the run starts with
one line, and a second run to a folder being written is refused (or waits)."""

from __future__ import annotations

import os
import tempfile
import threading
import time
from pathlib import Path

import pytest
from result_folder_support import guard_deletions, snapshot, write_tiny

from orchestrator import cli, paths
from orchestrator.errors import KneecosimError
from orchestrator.result_folder import MARKER, FolderBusyError, OutputFolderError, claim, read_marker
from orchestrator.scenario import load_scenario


@pytest.fixture(autouse=True)
def _sandbox(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Temp files (unpacked FMUs) inside the test folder, and no deletion outside it."""
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    guard_deletions(monkeypatch, tmp_path.resolve())
    return tmp


def _run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = cli.main(args)
    out, err = capsys.readouterr()
    return code, out, err


def _one_line_refusal(code: int, err: str) -> str:
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    return lines[0]


# ---- 1. a user's files are never deleted


def test_out_holding_user_files_is_refused_and_kept(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = write_tiny(tmp_path / "s")
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("years of work")
    before = snapshot(tmp_path)
    line = _one_line_refusal(*_run(["run", str(scenario), "--out", str(mine)], capsys)[::2])
    assert "not a kneecosim result folder" in line and str(mine) in line
    assert snapshot(tmp_path) == before


def test_current_folder_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    scenario = write_tiny(tmp_path / "s")
    work = tmp_path / "work"
    work.mkdir()
    (work / "notes.txt").write_text("mine")
    monkeypatch.chdir(work)
    before = snapshot(tmp_path)
    line = _one_line_refusal(*_run(["run", str(scenario), "--out", "."], capsys)[::2])
    assert "current folder" in line
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("where", ["/", "home", "parent_of_cwd", "scenario_folder", "scenario_parent"])
def test_protected_folders_are_refused_even_when_empty_of_user_files(
    where: str, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    scenario = write_tiny(tmp_path / "a" / "s")
    cwd = tmp_path / "c" / "d"
    cwd.mkdir(parents=True)
    monkeypatch.chdir(cwd)
    home = tmp_path / "home"
    home.mkdir()
    monkeypatch.setenv("HOME", str(home))
    out = {
        "/": Path("/"),
        "home": home,
        "parent_of_cwd": tmp_path / "c",
        "scenario_folder": scenario.parent,
        "scenario_parent": scenario.parent.parent,
    }[where]
    before = snapshot(tmp_path)
    line = _one_line_refusal(*_run(["run", str(scenario), "--out", str(out)], capsys)[::2])
    assert f"'{out.resolve()}'" in line
    assert snapshot(tmp_path) == before


def test_scenario_output_dir_that_escapes_is_an_error_at_load(tmp_path: Path) -> None:
    scenario = write_tiny(tmp_path / "p" / "s", output_dir="..")
    with pytest.raises(KneecosimError) as info:
        load_scenario(scenario)
    message = str(info.value)
    assert "output_dir" in message and "outside" in message and "\n" not in message
    # An absolute folder elsewhere, and ~, are refused the same way; inside the scenario's folder is fine.
    for bad in (str(tmp_path / "elsewhere"), "~/x", "sub/../../y"):
        with pytest.raises(KneecosimError, match="output_dir"):
            load_scenario(write_tiny(tmp_path / "p" / "s", output_dir=bad))
    ok = load_scenario(write_tiny(tmp_path / "p" / "s", output_dir="runs/one"))
    assert ok.output_dir == tmp_path / "p" / "s" / "runs" / "one"
    inside_results = load_scenario(write_tiny(tmp_path / "p" / "s", output_dir=str(paths.RESULTS / "x" / "y")))
    assert inside_results.output_dir == paths.RESULTS / "x" / "y"


def test_out_that_is_a_file_or_under_a_file_is_refused_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    scenario = write_tiny(tmp_path / "s")
    data = tmp_path / "data.csv"
    data.write_text("1,2\n")
    started: list[object] = []
    monkeypatch.setattr("orchestrator.run.run_master", lambda *a, **k: started.append(a))
    before = snapshot(tmp_path)
    for out, words in ((data, "is a file"), (data / "sub", "which is a file")):
        line = _one_line_refusal(*_run(["run", str(scenario), "--out", str(out)], capsys)[::2])
        assert words in line
    assert not started, "the run started before the folder was checked"
    assert snapshot(tmp_path) == before


def test_unwritable_folder_is_refused_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """As root (CI), permission bits do not stop writes, so the refusal is checked through os.access:
    it is what the check consults, and a real read-only mount answers it the same way."""
    scenario = write_tiny(tmp_path / "s")
    ro = tmp_path / "ro"
    ro.mkdir()
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda p, mode, **k: False if Path(p) == ro else real_access(p, mode, **k))
    line = _one_line_refusal(*_run(["run", str(scenario), "--out", str(ro / "out")], capsys)[::2])
    assert "not writable" in line
    assert sorted(p.name for p in ro.iterdir()) == []


def test_result_folder_is_replaced_but_not_with_a_users_file_in_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = write_tiny(tmp_path / "s")
    out = tmp_path / "out"
    code, _, err = _run(["run", str(scenario), "--out", str(out)], capsys)
    assert code == 0, err
    own = read_marker(out)
    assert own is not None and "run.mcap" in own and "summary.json" in own
    first = (out / "run.mcap").stat().st_ino
    assert _run(["run", str(scenario), "--out", str(out)], capsys)[0] == 0  # a result folder: replaced
    assert (out / "run.mcap").stat().st_ino != first
    (out / "my_notes.txt").write_text("keep me")
    line = _one_line_refusal(*_run(["run", str(scenario), "--out", str(out)], capsys)[::2])
    assert "my_notes.txt" in line and (out / "my_notes.txt").read_text() == "keep me"


def test_marker_named_like_a_users_file_is_not_enough(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The marker must be kneecosim's: a file of that name with other content does not make a folder ours."""
    scenario = write_tiny(tmp_path / "s")
    out = tmp_path / "out"
    out.mkdir()
    (out / MARKER).write_text("my own file that happens to have this name")
    (out / "data.bin").write_bytes(b"\x00\x01")
    before = snapshot(tmp_path)
    _one_line_refusal(*_run(["run", str(scenario), "--out", str(out)], capsys)[::2])
    assert snapshot(tmp_path) == before


def test_analyze_and_sweep_refuse_the_same_folders(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "a.txt").write_text("x")
    sweep = tmp_path / "sw" / "grid.yaml"
    sweep.parent.mkdir()
    base = write_tiny(sweep.parent)
    sweep.write_text(f"name: grid\nbase: {base.name}\ngrid:\n  body.J: [1.0, 2.0]\n")
    before = snapshot(tmp_path)
    treadmill = paths.ROOT / "scenarios" / "prosthesis_treadmill.yaml"
    line = _one_line_refusal(*_run(["analyze", str(treadmill), "--no-validation", "--out", str(mine)], capsys)[::2])
    assert "not a kneecosim result folder" in line
    line = _one_line_refusal(*_run(["sweep", str(sweep), "--out", str(mine)], capsys)[::2])
    assert "not a kneecosim result folder" in line
    line = _one_line_refusal(*_run(["sweep", str(sweep), "--out", str(sweep.parent)], capsys)[::2])
    assert "input of this run" in line
    assert snapshot(tmp_path) == before


# ---- 2. two runs, one folder


def test_second_claim_is_refused_in_one_line_and_can_wait(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with claim(out, "--out", "run") as first:
        (first.partial / "a.txt").write_text("first")
        with pytest.raises(FolderBusyError) as info, claim(out, "--out", "run"):
            pass
        message = str(info.value)
        assert "\n" not in message and f"pid {os.getpid()}" in message and "--wait" in message
        order: list[str] = []

        def second() -> None:
            with claim(out, "--out", "run", wait=True) as c:
                order.append("second got it")
                (c.partial / "b.txt").write_text("second")
                c.commit()

        thread = threading.Thread(target=second)
        thread.start()
        time.sleep(0.3)
        assert not order, "the waiting run must not start while the first holds the folder"
        first.commit()
        order.append("first done")
    thread.join(10)
    assert order == ["first done", "second got it"]
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "b.txt"]  # one run's files, never a mix
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "tmp"]  # no lock, no partial left


def test_failed_claim_removes_the_parents_it_made(tmp_path: Path) -> None:
    out = tmp_path / "new" / "deep" / "out"
    with pytest.raises(RuntimeError), claim(out, "--out", "run"):
        raise RuntimeError("the run failed before writing")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tmp"]


def test_two_processes_one_folder(tmp_path: Path) -> None:
    """Real processes: the second `kneecosim run` to the folder the first is writing is refused with one
    line, and the folder ends holding the first run's log, scenario and summary together."""
    import json
    import signal
    import subprocess
    import sys

    slow = write_tiny(tmp_path / "s", "slow.yaml", name="slow", duration={"seconds": 60.0})
    fast = write_tiny(tmp_path / "s", "fast.yaml")
    out = tmp_path / "out"
    env = {**os.environ, "TMPDIR": str(tmp_path / "tmp")}
    cmd = [sys.executable, "-m", "orchestrator.cli", "run"]
    first = subprocess.Popen([*cmd, str(slow), "--out", str(out)], env=env, stderr=subprocess.PIPE, text=True)
    try:
        lock = tmp_path / ".out.lock"
        deadline = time.monotonic() + 60
        while not (tmp_path / ".out.partial").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert lock.exists()
        first.send_signal(signal.SIGSTOP)  # hold the first run mid-way, however fast this machine is
        try:
            second = subprocess.run([*cmd, str(fast), "--out", str(out)], env=env, capture_output=True, text=True)
        finally:
            first.send_signal(signal.SIGCONT)
        assert second.returncode == 2
        assert second.stderr.count("\n") == 1 and "being written by another kneecosim run" in second.stderr
        assert second.stdout == ""
        assert first.wait(120) == 0, first.stderr.read() if first.stderr else ""
    finally:
        first.kill()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"] == "slow" and "name: slow" in (out / "scenario.resolved.yaml").read_text()
    assert not lock.exists() and not (tmp_path / ".out.partial").exists()


def test_refusals_name_the_option_or_the_field(tmp_path: Path) -> None:
    """--out refusals say --out; a scenario's output_dir refusal names the file, line and field."""
    mine = tmp_path / "s" / "runs"
    mine.mkdir(parents=True)
    (mine / "x.txt").write_text("x")
    scenario = write_tiny(tmp_path / "s", output_dir="runs")
    from orchestrator.run import run_scenario

    with pytest.raises(OutputFolderError) as info:
        run_scenario(load_scenario(scenario))
    assert str(info.value).startswith(f"{scenario}:") and "output_dir" in str(info.value)
    with pytest.raises(OutputFolderError, match=r"^--out: "):
        run_scenario(load_scenario(scenario, output_dir=mine))


def test_read_only_file_system_is_refused_before_the_run(tmp_path: Path) -> None:
    """A real read-only mount (root ignores permission bits, not a read-only file system), made in a
    private mount namespace so nothing outside this test sees it."""
    import shutil as sh
    import subprocess
    import sys

    if sh.which("unshare") is None:
        pytest.skip("unshare is not available")
    scenario = write_tiny(tmp_path / "s")
    ro = tmp_path / "ro"
    ro.mkdir()
    script = (
        f"mount -t tmpfs -o ro,size=1m tmpfs {ro} || exit 77; "
        f"exec {sys.executable} -m orchestrator.cli run {scenario} --out {ro / 'out'}"
    )
    proc = subprocess.run(["unshare", "-m", "sh", "-c", script], capture_output=True, text=True, cwd=paths.ROOT)
    if proc.returncode == 77 or "Operation not permitted" in proc.stderr:
        pytest.skip(f"cannot mount a read-only file system here: {proc.stderr.strip()}")
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and "not writable" in proc.stderr, proc.stderr
    assert proc.stdout == ""


def test_a_users_file_named_like_the_lock_is_kept(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`.<name>.lock` beside the output is kneecosim's only when it holds what kneecosim writes there (a
    pid); anything else is refused and left as it was. A stale lock of a killed run (a pid) is reused."""
    scenario = write_tiny(tmp_path / "s")
    lock = tmp_path / ".out.lock"
    lock.write_text("my notes about the lock-in amplifier\n")
    before = snapshot(tmp_path)
    line = _one_line_refusal(*_run(["run", str(scenario), "--out", str(tmp_path / "out")], capsys)[::2])
    assert "not a kneecosim lock file" in line
    assert snapshot(tmp_path) == before
    lock.write_text("12345\n")  # left by a run killed with SIGKILL
    assert _run(["run", str(scenario), "--out", str(tmp_path / "out")], capsys)[0] == 0
    assert not lock.exists() and (tmp_path / "out" / "summary.json").is_file()
