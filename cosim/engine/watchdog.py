"""A wall-clock limit on each FMU step: the run goes on in a thread of its own, and is given up on an overrun.

An FMU call cannot be interrupted. When one step takes longer than the limit, the caller gets the
run's summary back (status ``timeout``, naming the component and the time) while the step goes on
in the background; the run's results are closed, and its instances are left alone, kept for the
rest of the process. When the hung step returns, the run's thread stops without another FMI call.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from ..errors import Outcome, RunEnded

__all__ = ["Watchdog"]


class Watchdog:
    """Runs a loop in a thread and gives it up when one timed step overruns ``limit`` [s]."""

    def __init__(self, limit: float) -> None:
        self.limit = limit
        self.verdict: Outcome | None = None  # the timeout, once given up
        self._current: tuple[str, str, float, float] | None = None  # the step under way: component, call, t, began
        self._finished = threading.Event()

    def timed(self, name: str, call: str, advance: Callable[[float, float], None]) -> Callable[[float, float], None]:
        """``advance(t, h)`` of component ``name`` (the FMI function ``call``), watched; after an overrun it
        ends the run's thread."""

        def step(t: float, h: float) -> None:
            self._current = (name, call, t, time.monotonic())
            advance(t, h)
            self._current = None
            if self.verdict is not None:
                raise RunEnded(self.verdict)

        return step

    def run(self, loop: Callable[[], None], give_up: Callable[[Outcome], None]) -> None:
        """Run ``loop`` in a thread; on an overrun, call ``give_up(outcome)`` here and return at once."""
        worker = threading.Thread(target=self._work, args=(loop,), name="quadfmu-run", daemon=True)
        worker.start()
        while not self._finished.wait(min(0.05, self.limit / 4.0)):
            current = self._current
            if current is not None and time.monotonic() - current[3] > self.limit:
                name, call, t, began = current
                self.verdict = Outcome("timeout", f"{name}: {call} from t = {t:.9g} s still running after "
                                                  f"{time.monotonic() - began:.3g} s (step timeout {self.limit:g} s); "
                                                  "the run was given up and the instances were left as they are", name)
                give_up(self.verdict)
                return
        worker.join()

    def _work(self, loop: Callable[[], None]) -> None:
        try:
            loop()
        finally:
            self._finished.set()
