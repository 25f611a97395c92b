"""Generated check of issue 9's promise: for random choices of `--out` or a scenario's `output_dir` among
existing folders with files, empty folders, result folders, the current and home folders, parents, files
and paths under files, no byte outside the result folder changes, nothing is left beside it, and every
refusal is one line."""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from result_folder_support import guard_deletions, snapshot, write_tiny

from orchestrator import cli
from orchestrator.result_folder import read_marker

#: Paths relative to the world root (the current folder is world/cwd, the scenario's is world/proj/scen).
_EXISTING = [
    ".",
    "cwd",
    "home",
    "proj",
    "proj/scen",
    "users",
    "users/a",
    "users/empty",
    "users/file.bin",
    "res",
    "res/old",
    "res/old_with_note",
    "link_to_a",
]
_SUFFIXES = ["", "/new", "/new/deeper", "/..", "/../new", "/sub/.."]


def _world(root: Path, result_template: Path) -> None:
    """A small file system with a person's files in it."""
    for rel, text in {
        "proj/scen/data.txt": "measured",
        "users/a/file.txt": "years of work",
        "users/file.bin": "\x00\x01",
        "cwd/notes.md": "todo",
        "home/.bashrc": "alias",
    }.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    (root / "users" / "empty").mkdir()
    (root / "tmp").mkdir()
    shutil.copytree(result_template, root / "res" / "old")
    shutil.copytree(result_template, root / "res" / "old_with_note")
    (root / "res" / "old_with_note" / "note.txt").write_text("mine")
    (root / "link_to_a").symlink_to(root / "users" / "a")


@pytest.fixture(scope="module")
def result_template(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real kneecosim result folder, made once."""
    base = tmp_path_factory.mktemp("template")
    scenario = write_tiny(base / "s")
    assert cli.main(["run", str(scenario), "--out", str(base / "result")]) == 0
    return base / "result"


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture], derandomize=True
)
@given(
    target=st.sampled_from(_EXISTING),
    suffix=st.sampled_from(_SUFFIXES),
    absolute=st.booleans(),
    via_scenario=st.booleans(),
)
def test_no_byte_outside_the_result_folder_changes(
    target: str,
    suffix: str,
    absolute: bool,
    via_scenario: bool,
    result_template: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp).resolve() / "world"
        _world(root, result_template)
        cwd, scen = root / "cwd", root / "proj" / "scen"
        path_text = str(root / target) + suffix if absolute else os.path.relpath(root / target, cwd) + suffix
        if via_scenario:  # output_dir is relative to the scenario's folder
            if not absolute:
                path_text = os.path.relpath(root / target, scen) + suffix
            scenario = write_tiny(scen, "run.yaml", output_dir=path_text)
            args = ["run", str(scenario)]
        else:
            scenario = write_tiny(scen, "run.yaml")
            args = ["run", str(scenario), "--out", path_text]
        resolved = (scen if via_scenario and not absolute else cwd).joinpath(path_text).resolve()
        with monkeypatch.context() as m:
            m.chdir(cwd)
            m.setenv("HOME", str(root / "home"))
            m.setattr(tempfile, "tempdir", str(root / "tmp"))
            guard_deletions(m, root)
            before = snapshot(root, skip=resolved)
            before_all = snapshot(root)
            with contextlib.suppress(SystemExit):
                code = cli.main(args)
            out, err = capsys.readouterr()
        if code == 0:
            after = snapshot(root, skip=resolved)
            made = {k for k in set(after) - set(before) if (root / k) in resolved.parents}  # parents it needed
            assert all(after[k] == "dir" for k in made)
            assert {k: v for k, v in after.items() if k not in made} == before, f"{args}: files outside changed"
            own = read_marker(resolved)
            assert own is not None and "summary.json" in own
        else:
            assert code == 2, err
            lines = err.splitlines()
            assert len(lines) == 1 and lines[0].startswith("error: "), f"{args}: {err!r}"
            assert out == ""
            assert snapshot(root) == before_all, f"{args}: a refused run changed files"
