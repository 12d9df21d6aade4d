"""Streaming results to disk, and reading them back.

Rows are written and flushed as the run proceeds, so an interrupted or failed run keeps
everything computed up to its last step. :class:`CsvRecorder` writes a file; :class:`ResultsRecorder`
is the engine's observer that feeds it: a row on every output time, and, when the run ends between
two of them, the last sample too.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from operator import itemgetter
from pathlib import Path
from typing import IO

import numpy as np

__all__ = ["CsvRecorder", "ResultsRecorder", "picker", "read_csv"]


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

    @property
    def open(self) -> bool:
        """Whether rows can still be written."""
        return self._fh is not None

    def close(self) -> None:
        """Flush and close the file (idempotent)."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def __enter__(self) -> CsvRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class ResultsRecorder:
    """``results.csv`` of a run, as an observer of its samples.

    The engine gives every sample at ``t = start + k*quantum`` with an integer ``k``; a row is
    written when ``k`` is a multiple of ``every`` or the last grid point ``n``. The newest sample
    between two rows is held, and written by :meth:`close`: a run that ends early keeps the time it
    reached.

    Parameters
    ----------
    path : Path
        The file to write.
    columns : sequence of str
        The names of the values of each sample.
    recorded : sequence of str
        The columns to write, in order (a subset of ``columns``).
    start, quantum : float
        The run's grid [s].
    every, n : int
        Grid points between rows, and the last grid point.
    """

    def __init__(self, path: Path, columns: Sequence[str], recorded: Sequence[str], start: float, quantum: float,
                 every: int, n: int) -> None:
        index = {c: i for i, c in enumerate(columns)}
        picks = [index[c] for c in recorded]
        self._pick = None if picks == list(range(len(columns))) else picker(picks)
        self._start, self._quantum, self._every, self._n = start, quantum, every, n
        self._pending: tuple[float, Sequence[float]] | None = None
        self._csv = CsvRecorder(path, recorded)

    @property
    def rows(self) -> int:
        """Rows written so far."""
        return self._csv.rows

    def _write(self, t: float, row: Sequence[float]) -> None:
        self._csv.write(t, row if self._pick is None else self._pick(row))

    def update(self, t: float, row: Sequence[float]) -> None:
        """Write the sample at ``t`` [s] when it is on the output grid; else hold it."""
        k = round((t - self._start) / self._quantum)  # t is start + k*quantum exactly
        if k % self._every == 0 or k == self._n:
            self._write(t, row)
            self._pending = None
        else:
            self._pending = (t, row)

    def close(self) -> None:
        """Write the held sample, if any, and close the file (idempotent)."""
        if self._pending is not None and self._csv.open:
            self._write(*self._pending)
        self._pending = None
        self._csv.close()

    def summary(self) -> dict:
        """Nothing: the run reports the rows written."""
        return {}

    def __enter__(self) -> ResultsRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    """Read a results file: ``(column names, 2-D float array)``, ``time`` first."""
    with open(path, encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return header, data
