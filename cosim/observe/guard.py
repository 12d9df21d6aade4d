"""The engine's guard on every watched output: a value that is not finite ends the run as diverged."""

from __future__ import annotations

import math
from collections.abc import Sequence

from ..errors import Outcome, RunEnded

__all__ = ["FiniteGuard", "non_finite_message"]


def non_finite_message(t: float, bad: list[str]) -> str:
    """Why a run diverged at ``t`` [s]: the outputs ``bad`` (``comp.var``, in sample order) are not finite."""
    return f"non-finite value at t = {t:.9g} s: {', '.join(bad[:6])}"


class FiniteGuard:
    """An observer that ends the run at the first sample with a NaN or an infinity, naming the outputs.

    Parameters
    ----------
    columns : sequence of str
        The ``comp.var`` names of the values of each sample, in order.
    """

    def __init__(self, columns: Sequence[str]) -> None:
        self.columns = tuple(columns)

    def update(self, t: float, row: Sequence[float]) -> None:
        """Raise :class:`~cosim.errors.RunEnded` (``diverged``) when a value of ``row`` is not finite."""
        if math.isfinite(sum(row)):  # one C loop: the common case
            return
        bad = [c for c, v in zip(self.columns, row, strict=True) if not math.isfinite(v)]
        if bad:  # else the sum overflowed on finite values
            raise RunEnded(Outcome("diverged", non_finite_message(t, bad),
                                   bad[0].split(".")[0]))

    def summary(self) -> dict:
        """Nothing: the guard reports through the run's outcome."""
        return {}
