"""The time grid of a run: a whole number of communication steps, and rows every whole number of steps."""

from __future__ import annotations

__all__ = ["time_grid"]


def time_grid(start: float, stop: float, step: float, interval: float) -> tuple[int, int]:
    """The number of steps from ``start`` to ``stop`` and the number of steps between output rows.

    Times are ``start + k*step`` with an integer ``k``; both counts are checked to 1e-9 relative.

    Raises
    ------
    ValueError
        A step that is not positive, a stop time or an output interval that is not a whole
        number of steps; the message gives the values in s.
    """
    if not step > 0.0:
        raise ValueError(f"step = {step!r} s is invalid: expected > 0 s")
    n = round((stop - start) / step)
    if n < 1 or abs(start + n * step - stop) > 1e-9 * max(1.0, abs(stop)):
        raise ValueError(f"stop = {stop!r} s is not a whole number of steps of {step!r} s from {start!r} s")
    every = round(interval / step)
    if every < 1 or abs(every * step - interval) > 1e-9 * interval:
        raise ValueError(f"output interval {interval!r} s is not a whole number of steps of {step!r} s")
    return n, every
