"""A result folder written atomically: filled as a hidden sibling '.<name>.partial' and renamed into place
when complete (replacing an older one), removed if anything fails, so a crash never leaves half a result.
Used by `kneecosim run` (orchestrator/run.py) and `kneecosim analyze`."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_folder(out: Path) -> Iterator[Path]:
    """Yield the partial folder to write into; on normal exit it becomes `out`."""
    partial = out.parent / f".{out.name}.partial"
    shutil.rmtree(partial, ignore_errors=True)
    partial.mkdir(parents=True)
    try:
        yield partial
        if out.exists():
            shutil.rmtree(out)
        partial.rename(out)
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise
