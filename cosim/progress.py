"""A progress bar for long runs (tqdm on standard error), updated sparsely to stay off the hot path."""

from __future__ import annotations

from tqdm import tqdm

__all__ = ["Progress"]


class Progress:
    """Progress over ``total`` steps; :meth:`update` takes the current step index.

    Parameters
    ----------
    total : int
        Number of steps.
    label : str
        Text before the bar.
    enabled : bool
        ``False`` makes every call a no-op.
    every : int
        Steps between redraws.
    """

    def __init__(self, total: int, label: str, *, enabled: bool = True, every: int = 500) -> None:
        self._bar = tqdm(total=total, desc=label, unit="step", unit_scale=True,
                         disable=not enabled, leave=False)
        self._every = every
        self._done = 0

    def update(self, k: int) -> None:
        """Report that step ``k`` is done."""
        if k - self._done >= self._every:
            self._bar.update(k - self._done)
            self._done = k

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self._bar.close()
