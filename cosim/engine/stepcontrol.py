"""Error-controlled communication steps: step doubling with rollback.

Each macro step from ``t`` is taken twice from the same saved state: once over ``H``, once as two
steps of ``H/2``. The difference of the connected outputs estimates the local error of the two
half steps: with inputs held over a step (zero-order hold), the coupling error of a step grows as
``H²``, so the two half steps err by about half of what the full step does, and the difference of
the two results is about the error of the half steps. In the mixed norm

    err = max_i |y_half_i - y_full_i| / (tol * (1 + |y_half_i|))

``err <= 1`` accepts the half steps (the FMUs keep that state); otherwise every FMU is rolled back
to the saved state (``fmi2SetFMUstate``) and the step is tried again, shorter. The next step is
``H * min(2, max(0.2, 0.9 / sqrt(err)))``.

Time stays integer: ``t = t0 + j*q`` with ``q`` half the smallest step, and every step is an even
number of quanta, so its halves fall on the grid too. A step is shortened to end on the next
output time, so the rows of ``results.csv`` land on the output grid exactly. A step that is already
the smallest is accepted even when ``err > 1`` and counted as forced.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ["StepControl", "StepStats", "error_norm"]


@dataclass(frozen=True)
class StepControl:
    """The step controller's settings, in quanta of ``quantum`` seconds (every count even, >= 2)."""

    tolerance: float
    quantum: float  # [s]
    n_min: int
    n_max: int
    n_start: int

    def next(self, n: int, err: float) -> int:
        """The step [quanta] after a step of ``n`` quanta whose error norm was ``err``."""
        factor = 2.0 if err <= 0.0 else min(2.0, max(0.2, 0.9 / math.sqrt(err)))
        return self.clamp(n * factor)

    def clamp(self, n: float) -> int:
        """``n`` quanta rounded down to an even count within the limits."""
        even = 2 * int(n // 2) if math.isfinite(n) else self.n_max
        return max(self.n_min, min(self.n_max, even))


def error_norm(full: Sequence[float], half: Sequence[float], tolerance: float) -> float:
    """The mixed absolute and relative norm of the difference (see the module docstring)."""
    worst = 0.0
    for a, b in zip(full, half, strict=True):
        e = abs(b - a) / (tolerance * (1.0 + abs(b)))
        if e > worst or e != e:
            worst = e
    return worst


class StepStats:
    """What the summary reports of an error-controlled run."""

    def __init__(self) -> None:
        self.taken = 0
        self.rejected = 0
        self.discarded = 0  # of the rejected: an FMU discarded them
        self.forced = 0
        self.smallest = math.inf
        self.largest = 0.0

    def accept(self, h: float, forced: bool) -> None:
        self.taken += 1
        self.forced += forced
        self.smallest = min(self.smallest, h)
        self.largest = max(self.largest, h)

    def summary(self, control: StepControl) -> dict:
        return {"tolerance": control.tolerance, "steps_taken": self.taken, "steps_rejected": self.rejected,
                "steps_discarded": self.discarded, "steps_forced": self.forced,
                "smallest_step": self.smallest if self.taken else None,
                "largest_step": self.largest if self.taken else None,
                "min_step": control.n_min * control.quantum, "max_step": control.n_max * control.quantum}
