"""``runs.csv``: one row per run, appended as runs finish, put in index order at the end.

An interrupted sweep keeps every row it finished; :meth:`RunsTable.finished` reads them back so
that ``quadfmu sweep --resume`` runs only the others.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from pathlib import Path

__all__ = ["RunsTable", "write_atomic"]


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to a hidden file beside ``path`` and rename it into place: readers see the old
    file or the new one, never half of it."""
    partial = path.with_name(f".{path.name}.partial")
    with open(partial, "w", encoding="utf-8", newline="") as fh:
        fh.write(text)
    partial.replace(path)


class RunsTable:
    """The table of a sweep, streamed to ``path``.

    Parameters
    ----------
    path : Path
        ``runs.csv``.
    header : sequence of str
        ``index``, the parameters, then the result columns.
    resume : bool
        Keep the rows already in the file (their header must be ``header``); else start afresh.

    Raises
    ------
    ValueError
        With ``resume``, a file whose header is not ``header``.
    """

    def __init__(self, path: Path, header: Sequence[str], resume: bool = False) -> None:
        self.path, self.header = Path(path), list(header)
        self._lines: dict[int, str] = {}
        if resume and self.path.is_file():
            self._lines = self._read()
        self._fh = open(self.path, "w", encoding="utf-8", newline="")
        self._fh.write(self._line(self.header))
        for line in self._lines.values():
            self._fh.write(line)
        self._fh.flush()

    def _read(self) -> dict[int, str]:
        text = self.path.read_text(encoding="utf-8")
        rows = list(csv.reader(io.StringIO(text)))
        if not rows or rows[0] != self.header:
            raise ValueError(f"{self.path}: its columns are not this sweep's ({', '.join(self.header)})")
        lines = {}
        for row in rows[1:]:
            if len(row) == len(self.header) and row[0].isdigit():  # a row cut short by an interruption is run again
                lines[int(row[0])] = self._line(row)
        return lines

    @staticmethod
    def _line(values: Sequence[object]) -> str:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(values)
        return buf.getvalue()

    @property
    def finished(self) -> set[int]:
        """Indices of the runs in the table."""
        return set(self._lines)

    def add(self, index: int, values: Sequence[object]) -> None:
        """Append the row of run ``index`` (``values`` after the index) and flush it to disk."""
        line = self._line([index, *values])
        self._lines[index] = line
        self._fh.write(line)
        self._fh.flush()

    def close(self) -> None:
        """Rewrite the file with its rows in index order (atomically) and close it."""
        if self._fh is None:
            return
        self._fh.close()
        self._fh = None
        write_atomic(self.path, self._text())

    def _text(self) -> str:
        """The whole table, its rows in index order."""
        return self._line(self.header) + "".join(self._lines[i] for i in sorted(self._lines))

    def rows(self) -> list[dict[str, str]]:
        """Every row as text, in index order."""
        return list(csv.DictReader(io.StringIO(self._text())))

    def __enter__(self) -> RunsTable:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
