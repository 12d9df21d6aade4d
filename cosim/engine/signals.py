"""SIGINT and SIGTERM (and on Windows Ctrl-Break's SIGBREAK) during a run: a flag, checked between steps."""

from __future__ import annotations

import signal
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from .._children import stop_signals
from ..errors import Outcome, RunEnded

__all__ = ["Signals"]


class Signals:
    """SIGINT and SIGTERM only raise a flag while :meth:`installed`; :meth:`check` ends the run.

    A KeyboardInterrupt raised by Python's default handler could land inside an FMU's own Python
    code (pythonfmu runs it in this interpreter) and fail that FMU fatally; the flag keeps the
    interruption between steps. Off the main thread the handlers are left alone.
    """

    def __init__(self) -> None:
        self.caught: int | None = None
        self._previous: dict[int, Any] = {}

    def _handler(self, signum, frame) -> None:
        self.caught = signum

    @contextmanager
    def installed(self) -> Iterator[Signals]:
        """Catch the stop signals (:func:`cosim._children.stop_signals`) for the duration of the block."""
        try:
            for sig in stop_signals():
                self._previous[sig] = signal.signal(sig, self._handler)
        except ValueError:  # not the main thread
            pass
        try:
            yield self
        finally:
            for sig, handler in self._previous.items():
                signal.signal(sig, handler)
            self._previous.clear()

    def check(self, t: float) -> None:
        """Raise :class:`~cosim.errors.RunEnded` (``interrupted``) when a signal came before ``t`` [s]."""
        if self.caught is not None:
            raise RunEnded(Outcome("interrupted", f"interrupted by {signal.Signals(self.caught).name} after "
                                                  f"t = {t:.9g} s"))
