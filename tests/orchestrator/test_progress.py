"""The progress bar of `kneecosim run` (issue 9, section 8): simulated time, rate and estimated end on
stderr when it is a terminal, nothing at all otherwise (logs and pipes stay clean)."""

from __future__ import annotations

import io
import sys
from pathlib import Path

import pytest
from result_folder_support import write_tiny

from orchestrator import cli


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize("compiled", [True, False])
def test_bar_on_a_terminal(
    compiled: bool, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Both loops report to the end: the compiled one per chunk, the Python one every 1000 ticks and last."""
    if not compiled:
        monkeypatch.setattr("orchestrator.core.load", lambda: None)
    scenario = write_tiny(tmp_path / "s", duration={"seconds": 30.5})
    monkeypatch.setattr("orchestrator.run.PROGRESS_DELAY_S", 0.0)
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    assert cli.main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 0
    text = terminal.getvalue()
    assert "30.5/30.5 s sim" in text and "s sim/s" in text and "100%" in text  # to the end, with its rate
    assert "results in" in capsys.readouterr().out


def test_no_bar_when_stderr_is_not_a_terminal(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = write_tiny(tmp_path / "s", duration={"seconds": 30.0})
    monkeypatch.setattr("orchestrator.run.PROGRESS_DELAY_S", 0.0)
    assert cli.main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 0
    assert capsys.readouterr().err == ""
