"""No debris after an interruption or a failure (issue 9, section 3): SIGINT and SIGTERM mid-run print
one line, exit 130/143 and leave no partial folder, lock or unpacked FMU; a failure while writing the
results leaves nothing either."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
from result_folder_support import write_tiny

from orchestrator import cli
from orchestrator.interrupt import Interrupted


def _wait_for(predicate: object, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate() and time.monotonic() < deadline:  # type: ignore[operator]
        time.sleep(0.02)
    assert predicate(), "the run did not get there in time"  # type: ignore[operator]


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_mid_run_prints_one_line_and_leaves_nothing(signum: int, code: int, tmp_path: Path) -> None:
    scenario = write_tiny(tmp_path / "s", duration={"seconds": 3600.0})  # minutes of stepping: stopped long before
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    out = tmp_path / "res" / "out"
    env = {**os.environ, "TMPDIR": str(tmp)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "orchestrator.cli", "run", str(scenario), "--out", str(out)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        _wait_for(lambda: any(p.name.startswith("kneecosim-") for p in tmp.iterdir()))  # the FMU is unpacked
        time.sleep(0.3)  # and stepping
        assert (tmp_path / "res" / ".out.partial").is_dir()
        proc.send_signal(signum)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == code, stderr
    assert stdout == ""
    assert re.fullmatch(r"interrupted at t = \d+\.\d{3} s; nothing written\n", stderr), stderr
    assert list(tmp.iterdir()) == [], "unpacked FMU left in the temp folder"
    assert not (tmp_path / "res").exists(), "the parent folder the run created is left"


def test_interrupt_in_process_unwinds_and_reports_the_time(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A stop raised from inside the master (as the signal handler does) reaches the CLI with the
    simulation time; the claim and the FMUs are released."""
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    scenario = write_tiny(tmp_path / "s", duration={"seconds": 20.0})
    from orchestrator import master

    def progress_then_stop(self: master.FixedStepMaster, progress: object = None) -> master.RunResult:
        def stop(k: int) -> None:
            if k >= 5000:
                raise Interrupted(signal.SIGINT)

        return real_run(self, stop)

    real_run = master.FixedStepMaster.run
    monkeypatch.setattr(master.FixedStepMaster, "run", progress_then_stop)
    code = cli.main(["run", str(scenario), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 130
    t = float(re.fullmatch(r"interrupted at t = (\S+) s; nothing written\n", err).group(1))  # type: ignore[union-attr]
    assert 5.0 <= t <= 5.0 + 4.096 + 1e-9  # reported at the tick reached (within one compiled chunk)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s", "tmp"] and list(tmp.iterdir()) == []


def test_failure_while_writing_leaves_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    scenario = write_tiny(tmp_path / "s")

    def broken(*args: object, **kwargs: object) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("orchestrator.run.Recorder.close", broken)
    with pytest.raises(OSError, match="No space"):
        cli.main(["run", str(scenario), "--out", str(tmp_path / "new" / "out")])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s", "tmp"] and list(tmp.iterdir()) == []


def test_stop_after_the_results_are_in_place_says_where_they_are(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A signal held off during the final renames arrives once they are done: the results are complete and
    kept, and the line says so instead of 'nothing written'."""
    from orchestrator import result_folder

    real_commit = result_folder.Claim.commit

    def commit_then_stop(self: result_folder.Claim) -> Path:
        real_commit(self)
        raise Interrupted(signal.SIGTERM)

    monkeypatch.setattr(result_folder.Claim, "commit", commit_then_stop)
    out = tmp_path / "out"
    assert cli.main(["run", str(write_tiny(tmp_path / "s")), "--out", str(out)]) == 143
    err = capsys.readouterr().err
    assert err == f"interrupted; the results were already complete: {out}\n"
    assert (out / "summary.json").is_file() and sorted(p.name for p in tmp_path.iterdir()) == ["out", "s"]
