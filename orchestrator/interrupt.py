"""Ctrl-C and SIGTERM as one exception that unwinds every context manager, so a stopped run removes
what it made (partial folder, lock, unpacked FMUs) and the CLI prints one line instead of a traceback."""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

#: Exit codes of a process stopped by a signal, as shells report them (128 + signal number).
EXIT_CODES = {signal.SIGINT: 130, signal.SIGTERM: 143}


class Interrupted(KeyboardInterrupt):
    """The user (SIGINT) or the system (SIGTERM) stopped the process. `t_s` is the simulation time the
    master had reached, when one was running; `written` is where results were put if the stop came after
    they were complete."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum
        self.t_s: float | None = None
        self.written: str | None = None

    @property
    def exit_code(self) -> int:
        return EXIT_CODES.get(signal.Signals(self.signum), 128 + self.signum)

    def message(self) -> str:
        """The one line the CLI prints."""
        where = "" if self.t_s is None else f" at t = {self.t_s:.3f} s"
        if self.written is not None:
            return f"interrupted{where}; the results were already complete: {self.written}"
        return f"interrupted{where}; nothing written"


def _raise(signum: int, frame: FrameType | None) -> None:
    raise Interrupted(signum)


@contextmanager
def signals_raise() -> Iterator[None]:
    """While inside, SIGINT and SIGTERM raise Interrupted in the main thread (elsewhere: no change)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _raise) for s in EXIT_CODES}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
