"""Progress bars on standard error (tqdm): a run's simulated time, and a sweep's runs.

Both are redrawn sparsely, to stay off the hot path.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from tqdm import tqdm

__all__ = ["Progress", "RunProgress"]


class Progress:
    """Progress over simulated time from ``start`` to ``stop`` [s], redrawn every 0.2 % of it.

    It is an observer of a run's samples (:meth:`update` takes the sample's time), and the
    monolithic reference run calls it the same way.

    Parameters
    ----------
    start, stop : float
        The run's span [s].
    label : str
        Text before the bar.
    enabled : bool
        ``False`` makes every call a no-op.
    """

    def __init__(self, start: float, stop: float, label: str, *, enabled: bool = True) -> None:
        span = max(stop - start, 0.0)
        self._bar = tqdm(total=span, desc=label, unit="s", disable=not enabled, leave=False,
                         bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} s [{elapsed}<{remaining}]")
        self._start, self._every = start, span / 500.0
        self._done = 0.0
        self._next = self._every

    def update(self, t: float, row: Sequence[float] = ()) -> None:
        """Report that the run has reached ``t`` [s]."""
        done = t - self._start
        if done >= self._next:
            self._bar.update(done - self._done)
            self._done, self._next = done, done + self._every

    def summary(self) -> dict:
        """Nothing: the bar reports on standard error only."""
        return {}

    def close(self) -> None:
        """Take the bar off the terminal (idempotent)."""
        self._bar.close()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class RunProgress:
    """Progress over the runs of a sweep: runs done and failed, runs per second and the time left.

    Parameters
    ----------
    total : int
        Runs in the sweep.
    done : int
        Runs already done (a resumed sweep).
    enabled : bool
        ``False`` makes every call a no-op.
    """

    def __init__(self, total: int, done: int = 0, *, enabled: bool = True) -> None:
        self._bar = tqdm(total=total, initial=done, desc="sweep", unit="run", disable=not enabled, leave=True,
                         dynamic_ncols=True)
        self.failed = 0

    def update(self, failed: bool) -> None:
        """One more run done; ``failed`` when it did not complete."""
        if failed:
            self.failed += 1
            self._bar.set_postfix(failed=self.failed, refresh=False)
        self._bar.update(1)

    def note(self, message: str) -> None:
        """A line on standard error above the bar (shown when the bar is not)."""
        tqdm.write(message, file=sys.stderr)

    def __enter__(self) -> RunProgress:
        return self

    def __exit__(self, *exc: object) -> None:
        self._bar.close()
