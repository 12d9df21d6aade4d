"""Streaming results to disk, and reading them back.

Rows are written and flushed as the run proceeds, so an interrupted or failed run keeps
everything computed up to its last step. :class:`CsvRecorder` writes a file; :class:`ResultsRecorder`
is the engine's observer that feeds it: a row on every output time, and, when the run ends between
two of them, the last sample too.

Each column is written as its kind says (:data:`FORMATS`): a Real with 12 significant digits, an
Integer (and an enumeration) as its integer, a Boolean as 0 or 1, a String as quoted CSV text
(quotes doubled), a Binary as hex.
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Sequence
from operator import itemgetter
from pathlib import Path
from typing import IO

import numpy as np

__all__ = ["FORMATS", "CsvRecorder", "ResultsRecorder", "picker", "quote", "read_columns", "read_csv"]

FORMATS = {"Real": "%.12g", "Integer": "%d", "Boolean": "%d", "String": "%s", "Binary": "%s"}
"""How each kind of value is written."""


def quote(text: str) -> str:
    """``text`` as one CSV field: in double quotes, each quote doubled."""
    return '"' + str(text).replace('"', '""') + '"'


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
    kinds : sequence of str, optional
        The kind of each column (:data:`FORMATS`); default all Real.
    flush_every : int
        Rows between flushes to disk.
    """

    def __init__(self, path: Path, columns: Sequence[str], kinds: Sequence[str] | None = None,
                 flush_every: int = 200) -> None:
        self.path = Path(path)
        self.columns = tuple(columns)
        kinds = list(kinds) if kinds is not None else ["Real"] * len(self.columns)
        self.rows = 0
        self._flush_every = flush_every
        self._fh: IO[str] | None = open(self.path, "w", encoding="utf-8", newline="\n")
        # a name with a comma (an element of a 2-D array, c.A[1,2]) is quoted, as CSV wants
        self._fh.write(",".join(quote(c) if "," in c or '"' in c else c for c in ("time", *self.columns)) + "\n")
        self._fh.flush()
        self._format = ",".join(["%.9g"] + [FORMATS[k] for k in kinds]) + "\n"  # one format call per row
        self._text = [i for i, k in enumerate(kinds) if k == "String"]

    def write(self, t: float, values: Sequence[float]) -> None:
        """Append the row for time ``t`` [s]."""
        if self._fh is None:
            raise ValueError(f"recorder for {self.path} is closed")
        if self._text:
            values = list(values)
            for i in self._text:
                values[i] = quote(values[i])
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
    reached. :meth:`final` writes the row of a run that ended off the grid, at the time it reached.

    Parameters
    ----------
    path : Path
        The file to write.
    columns, kinds : sequence of str
        The columns to write, in order, and their kinds (:data:`FORMATS`).
    pick : callable or None
        ``pick(row, others)``: a sample's values for the columns; ``None`` when they are ``row``.
    others : callable or None
        The values besides the watched row (of other types), read with every sample.
    start, quantum : float
        The run's grid [s].
    every, n : int
        Grid points between rows, and the last grid point.
    """

    def __init__(self, path: Path, columns: Sequence[str], kinds: Sequence[str],
                 pick: Callable[[Sequence[float], Sequence], Sequence] | None, others: Callable[[], list] | None,
                 start: float, quantum: float, every: int, n: int) -> None:
        self._pick, self._others = pick, others
        self._start, self._quantum, self._every, self._n = start, quantum, every, n
        self._pending: tuple[float, Sequence[float], list] | None = None
        self._csv = CsvRecorder(path, columns, kinds)

    @property
    def rows(self) -> int:
        """Rows written so far."""
        return self._csv.rows

    def _write(self, t: float, row: Sequence[float], others: list) -> None:
        self._csv.write(t, row if self._pick is None else self._pick(row, others))

    def _other_values(self) -> list:
        return self._others() if self._others is not None else []

    def update(self, t: float, row: Sequence[float]) -> None:
        """Write the sample at ``t`` [s] when it is on the output grid; else hold it."""
        others = self._other_values()
        k = round((t - self._start) / self._quantum)  # t is start + k*quantum exactly
        if k % self._every == 0 or k == self._n:
            self._write(t, row, others)
            self._pending = None
        else:
            self._pending = (t, row, others)

    def final(self, t: float, row: Sequence[float]) -> None:
        """Write the last row at ``t`` [s], a time off the grid where the run ended, in place of a held one."""
        self._pending = None
        self._write(t, row, self._other_values())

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
    """Read a results file: ``(column names, 2-D float array)``, ``time`` first.

    A text column (a String, a Binary's hex) reads as NaN, so that the others keep their places;
    :func:`read_columns` gives every column as it was written.
    """
    with open(path, encoding="utf-8") as fh:
        header = next(csv.reader(fh))
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError:  # a text column
        columns = read_columns(path)
        data = np.column_stack([c.astype(float) if c.dtype.kind in "fiu" else np.full(len(c), np.nan)
                                for c in columns.values()])
    return header, data


def read_float_columns(path: Path) -> dict[str, np.ndarray]:
    """:func:`read_csv` as one float array per column name (a text column reads as NaN)."""
    names, data = read_csv(path)
    return dict(zip(names, data.T, strict=True))


def read_columns(path: Path) -> dict[str, np.ndarray]:
    """Read a results file column by column: floats, integers (a column of integers only) or text."""
    with open(path, encoding="utf-8", newline="") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], rows[1:]
    out = {}
    for i, name in enumerate(header):
        cells = [r[i] for r in body]
        out[name] = _column(cells)
    return out


def _column(cells: list[str]) -> np.ndarray:
    try:
        ints = [int(c) for c in cells]
    except ValueError:
        pass
    else:
        for dtype in (np.int64, np.uint64):  # a UInt64 beyond the signed range; else Python integers
            try:
                return np.array(ints, dtype=dtype)
            except OverflowError:
                continue
        return np.array(ints, dtype=object)
    try:
        return np.array([float(c) for c in cells], dtype=float)
    except ValueError:
        return np.array(cells, dtype=object)
