"""Result folders that never touch a user's files, never mix two runs and leave nothing behind.

A run (or analysis, or sweep) claims its output folder before it starts: the path is checked (never `/`,
the home or current folder, a folder holding the scenario, a file, a path under a file, a folder
holding anything kneecosim did not write), a lock `.<name>.lock` is taken beside it so a second run to
the same folder is refused (or waits), and results are written into a hidden sibling
`.<name>.partial`. Only when the results are complete does the partial folder replace the old
result folder, in two renames under the lock. Every file and folder the claim created (parents, lock,
partial) is removed on every exit path. A result folder is recognized by MARKER, a file listing the
entries kneecosim wrote there; a folder is replaced only when it holds nothing else (as `git clean`
keeps untracked files, a note a user dropped into a result folder stops the replacement).
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import shutil
import signal
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from orchestrator import paths
from orchestrator.errors import KneecosimError, one_line
from orchestrator.interrupt import Interrupted

MARKER = ".kneecosim-result"
_MARKER_TOOL = "kneecosim"


class OutputFolderError(KneecosimError):
    """An output folder that may not be written: the message names the option or field and the path."""

    def __init__(self, origin: str, path: Path, problem: str) -> None:
        super().__init__(f"{one_line(origin)}: '{one_line(str(path))}' {one_line(problem)}")
        self.origin = origin
        self.path = path
        self.problem = problem


# ---- what a result folder is


def read_marker(folder: Path) -> list[str] | None:
    """The entries kneecosim recorded as its own in `folder`, or None when it is no result folder."""
    try:
        data = json.loads((folder / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("tool") != _MARKER_TOOL or not isinstance(data.get("entries"), list):
        return None
    return [str(e) for e in data["entries"]]


def write_marker(folder: Path, kind: str) -> None:
    """Record every entry now in `folder` as written by kneecosim (called when the folder is complete)."""
    entries = sorted(p.name for p in folder.iterdir() if p.name != MARKER)
    text = json.dumps({"tool": _MARKER_TOOL, "kind": kind, "entries": entries}, indent=1) + "\n"
    (folder / MARKER).write_text(text, encoding="utf-8")


def foreign_entries(folder: Path) -> list[str] | None:
    """Entries of a result folder that kneecosim did not write (None: not a result folder at all)."""
    own = read_marker(folder)
    if own is None:
        return None
    return sorted(p.name for p in folder.iterdir() if p.name != MARKER and p.name not in own)


# ---- checks before anything is written


def _contains(folder: Path, path: Path) -> bool:
    """Whether `path` is `folder` or lies inside it (both resolved)."""
    return path == folder or folder in path.parents


def _protected(extra: Sequence[Path]) -> list[tuple[Path, str]]:
    """Folders a result folder may never be, nor contain: with why, for the message."""
    out = [(Path("/"), "is the root folder"), (Path.cwd().resolve(), "is or contains the current folder")]
    with contextlib.suppress(RuntimeError):
        out.append((Path.home().resolve(), "is or contains the home folder"))
    out.append((paths.ROOT.resolve(), "is or contains the kneecosim project"))
    for p in extra:
        out.append((Path(p).resolve(), f"is or contains '{p}', an input of this run"))
    return out


def check_output_folder(out: Path, origin: str, protected: Sequence[Path] = ()) -> Path:
    """The resolved output folder, or OutputFolderError saying why it may not be written. `protected`
    are the run's own input files (scenario, sweep file): no folder holding them may be replaced."""
    try:
        target = Path(out).expanduser().resolve()
    except (OSError, RuntimeError) as exc:
        raise OutputFolderError(origin, Path(out), f"cannot be resolved ({exc})") from None
    for folder, why in _protected(protected):
        if _contains(target, folder):
            raise OutputFolderError(origin, target, f"{why}; choose a new folder for the results")
    existing = target
    while not existing.exists() and not existing.is_symlink():
        existing = existing.parent
    if existing != target:
        if not existing.is_dir():
            raise OutputFolderError(origin, target, f"lies under '{existing}', which is a file, not a folder")
        _check_writable(origin, target, existing)
        return target
    if not target.is_dir():
        raise OutputFolderError(origin, target, "is a file, not a folder; choose a folder for the results")
    _check_writable(origin, target, target.parent)
    if any(target.iterdir()):
        foreign = foreign_entries(target)
        if foreign is None:
            raise OutputFolderError(
                origin, target, f"holds files and is not a kneecosim result folder (no {MARKER}); choose another folder"
            )
        if foreign:
            shown = ", ".join(foreign[:3]) + (", ..." if len(foreign) > 3 else "")
            raise OutputFolderError(
                origin, target, f"is a result folder that also holds files kneecosim did not write ({shown}); "
                "move them away or choose another folder"
            )
    return target


def _check_writable(origin: str, target: Path, folder: Path) -> None:
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputFolderError(origin, target, f"cannot be written: '{folder}' is not writable")


def check_inside(out: Path, allowed: Sequence[Path]) -> bool:
    """Whether a scenario's output_dir lies strictly inside one of the allowed folders (results/, the
    scenario's own folder); `..` that escapes them is refused by the caller."""
    target = Path(os.path.normpath(Path(out).expanduser().absolute()))
    return any(Path(os.path.normpath(a.absolute())) in target.parents for a in allowed)


# ---- claiming, locking, committing


class FolderBusyError(KneecosimError):
    """Another kneecosim process holds the folder's lock."""


@dataclass
class Claim:
    """An output folder owned by this process: results go into `partial`, `commit()` puts them in place."""

    target: Path
    origin: str
    kind: str
    protected: tuple[Path, ...]
    partial: Path = field(init=False)
    committed: Path | None = None
    _created: list[Path] = field(default_factory=list)
    _lock_fd: int | None = None
    _lock_path: Path | None = None
    _partial_made: bool = False

    def __post_init__(self) -> None:
        self.partial = self.target.parent / f".{self.target.name}.partial"

    # The steps of `claim`, each undone by `release`.
    def make_parents(self) -> None:
        missing = []
        p = self.target.parent
        while not p.exists():
            missing.append(p)
            p = p.parent
        for folder in reversed(missing):
            try:
                folder.mkdir()
            except OSError as exc:
                raise OutputFolderError(self.origin, self.target, f"cannot be created ({exc.strerror})") from None
            self._created.append(folder)

    def lock(self, wait: bool) -> None:
        path = self.target.parent / f".{self.target.name}.lock"
        if not _is_lock_file(path):
            raise OutputFolderError(
                self.origin, self.target, f"cannot be written: '{path}' exists and is not a kneecosim lock file"
            )
        while True:
            try:
                fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
            except OSError as exc:
                raise OutputFolderError(
                    self.origin, self.target, f"cannot be written: lock file '{path}': {exc.strerror}"
                ) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
            except BlockingIOError:
                holder = _read_holder(fd)
                os.close(fd)
                raise FolderBusyError(
                    f"{one_line(self.origin)}: '{one_line(str(self.target))}' is being written by another kneecosim "
                    f"run{holder}; wait for it (--wait) or choose another folder"
                ) from None
            except BaseException:
                os.close(fd)
                raise
            # The holder before us unlinks the lock file when it is done: if the file we locked is no
            # longer the one at `path`, lock the new one instead.
            try:
                same = os.stat(path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._lock_fd, self._lock_path = fd, path

    def start_partial(self) -> None:
        """A fresh partial folder; a stale one (a run killed with SIGKILL) is removed only when it is
        recognizably kneecosim's: empty or holding a marker."""
        if self.partial.exists() or self.partial.is_symlink():
            if self.partial.is_dir() and not self.partial.is_symlink():
                names = {p.name for p in self.partial.iterdir()}
                if names and ".kneecosim-partial" not in names:
                    raise OutputFolderError(
                        self.origin, self.target, f"cannot be written: '{self.partial}' exists and is not kneecosim's"
                    )
                shutil.rmtree(self.partial)
            else:
                raise OutputFolderError(
                    self.origin, self.target, f"cannot be written: '{self.partial}' exists and is not kneecosim's"
                )
        try:
            self.partial.mkdir()
        except OSError as exc:
            raise OutputFolderError(self.origin, self.target, f"cannot be written ({exc.strerror})") from None
        self._partial_made = True
        (self.partial / ".kneecosim-partial").write_text(f"{os.getpid()}\n", encoding="utf-8")

    def commit(self) -> Path:
        """Put the complete results in place (signals held off for the two renames); returns where they
        went. A target that gained foreign files during the run is kept, and the results go beside it."""
        (self.partial / ".kneecosim-partial").unlink()
        write_marker(self.partial, self.kind)
        mask = {signal.SIGINT, signal.SIGTERM}
        old_mask = signal.pthread_sigmask(signal.SIG_BLOCK, mask)
        try:
            final = self.target
            if self.target.exists() or self.target.is_symlink():
                try:
                    check_output_folder(self.target, self.origin, self.protected)
                except OutputFolderError:
                    final = _free_sibling(self.target)
            if final.exists():
                old = self.target.parent / f".{self.target.name}.old"
                if old.exists() and read_marker(old) is None:
                    raise OutputFolderError(self.origin, self.target, f"cannot be replaced: '{old}' is in the way")
                shutil.rmtree(old, ignore_errors=True)
                final.rename(old)
                self.partial.rename(final)
                shutil.rmtree(old, ignore_errors=True)
            else:
                self.partial.rename(final)
            self.committed = final
            self._created.clear()  # the parents now hold results
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)
        return final

    def release(self) -> None:
        """Undo whatever of the claim is left: partial folder, lock, parents created for it."""
        if self._partial_made and self.committed is None:
            shutil.rmtree(self.partial, ignore_errors=True)
        self._partial_made = False
        if self._lock_fd is not None:
            assert self._lock_path is not None
            with contextlib.suppress(OSError):
                os.unlink(self._lock_path)
            os.close(self._lock_fd)
            self._lock_fd = None
        for folder in reversed(self._created):
            with contextlib.suppress(OSError):
                folder.rmdir()  # only when still empty
        self._created.clear()


def _is_lock_file(path: Path) -> bool:
    """Absent, or what `Claim.lock` writes (empty or one pid line, a regular file): a file of that name with
    anything else is a user's, never truncated or removed."""
    if not path.exists() and not path.is_symlink():
        return True
    if path.is_symlink() or not path.is_file():
        return False
    try:
        text = path.read_bytes()[:64].decode("ascii")
    except (OSError, UnicodeDecodeError):
        return False
    return text.strip() == "" or (text.strip().isdigit() and text.count("\n") <= 1)


def _read_holder(fd: int) -> str:
    try:
        pid = os.pread(fd, 32, 0).decode().strip()
    except OSError:
        return ""
    return f" (pid {pid})" if pid.isdigit() else ""


def _free_sibling(target: Path) -> Path:
    for n in range(1, 10000):
        candidate = target.with_name(f"{target.name}-{n}")
        if not candidate.exists():
            return candidate
    raise OSError(errno.EEXIST, f"no free name beside {target}")


@contextmanager
def claim(
    out: Path, origin: str, kind: str, protected: Sequence[Path] = (), wait: bool = False
) -> Iterator[Claim]:
    """Check `out`, lock it and yield a Claim whose `partial` folder receives the results; the caller
    calls `commit()` when they are complete. Everything the claim made is removed on every exit."""
    target = check_output_folder(out, origin, protected)
    c = Claim(target, origin, kind, tuple(Path(p) for p in protected))
    try:
        c.make_parents()
        c.lock(wait)
        check_output_folder(target, origin, protected)  # again, now that the folder is ours
        c.start_partial()
        yield c
    except Interrupted as exc:  # a stop that came once the results were in place: say where they are
        if c.committed is not None:
            exc.written = str(c.committed)
        raise
    finally:
        c.release()
