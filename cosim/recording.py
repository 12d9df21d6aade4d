"""Streaming results to disk, and reading them back.

Rows are written and flushed as the run proceeds, so an interrupted or failed run keeps
everything computed up to its last step.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from operator import itemgetter
from pathlib import Path
from typing import IO

import numpy as np

__all__ = ["CsvRecorder", "picker", "read_csv"]


def picker(indices: Sequence[int]) -> Callable[[Sequence[float]], tuple[float, ...]]:
    """``f(s) -> tuple(s[i] for i in indices)``, at C speed for any number of indices."""
    if len(indices) > 1:
        return itemgetter(*indices)
    if len(indices) == 1:
        i = indices[0]
        return lambda s: (s[i],)
    return lambda s: ()


class CsvRecorder:
    """Write ``time`` then one column per signal, one row per call, flushing regularly.

    Parameters
    ----------
    path : Path
        File to write (replaced if it exists).
    columns : sequence of str
        Signal names, written after ``time``.
    flush_every : int
        Rows between flushes to disk.
    """

    def __init__(self, path: Path, columns: Sequence[str], flush_every: int = 200) -> None:
        self.path = Path(path)
        self.columns = tuple(columns)
        self.rows = 0
        self._flush_every = flush_every
        self._fh: IO[str] | None = open(self.path, "w", encoding="utf-8", newline="\n")
        self._fh.write(",".join(("time", *self.columns)) + "\n")
        self._fh.flush()
        self._format = ",".join(["%.9g"] + ["%.12g"] * len(self.columns)) + "\n"  # one format call per row

    def write(self, t: float, values: Sequence[float]) -> None:
        """Append the row for time ``t`` [s]."""
        if self._fh is None:
            raise ValueError(f"recorder for {self.path} is closed")
        try:
            line = self._format % (t, *values)
        except TypeError:
            raise ValueError(f"recorder for {self.path}: a row of {len(values)} values for "
                             f"{len(self.columns)} columns, or a value that is not a number") from None
        self._fh.write(line)
        self.rows += 1
        if self.rows % self._flush_every == 0:
            self._fh.flush()

    def close(self) -> None:
        """Flush and close the file (idempotent)."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def __enter__(self) -> CsvRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    """Read a results file: ``(column names, 2-D float array)``, ``time`` first."""
    with open(path, encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return header, data
