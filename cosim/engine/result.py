"""What a run gives back: its summary, as ``summary.json`` holds it, with its files and results at hand.

:class:`Run` is the summary itself (a ``dict``: ``run["status"]``, ``run["t_end"]``, the keys of
:class:`~cosim.engine.summary.RunSummary` and the observers' sections, unchanged), and besides:

* ``run.folder``, ``run.results``: the run's folder and its ``results.csv``, as absolute paths;
* ``run.column("plant.z")``, ``run.time``, ``run.columns``, ``run.table()``: the results as numpy arrays by name;
* ``run.<section>``: an observer's section by attribute (``run.mission.max_tilt_deg``);
* ``run.plot()``: the figures the run's observers draw (the mission's are those ``quadfmu simulate`` writes).

The engine names no model: the figures come from the observers that ran, each through an optional
``plots(folder)`` of its :class:`~cosim.observe.protocol.ObserverSpec`.
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..observe.recorder import read_csv

__all__ = ["Run", "Section"]


class Section(dict):
    """An observer's section of a summary, whose keys read as attributes too (``section.max_tilt_deg``)."""

    def __getattr__(self, name: str) -> Any:
        try:
            value = self[name]
        except KeyError:
            raise AttributeError(_missing("section", name, list(self))) from None
        return Section(value) if isinstance(value, dict) else value


def _missing(what: str, name: str, known: Sequence[str]) -> str:
    near = difflib.get_close_matches(name, known, n=3)
    hint = f"; did you mean {' or '.join(near)}?" if near else f"; there are {len(known)}"
    return f"no {what} {name!r}{hint}"


class Run(dict):
    """The summary of one run, with its folder, results and figures (see the module docstring).

    Parameters
    ----------
    summary : dict
        What ``summary.json`` holds.
    folder : Path
        The run's folder (made absolute).
    observers : sequence of ObserverSpec
        The observers of the run, whose ``plots(folder)`` :meth:`plot` calls where they have one.
    """

    def __init__(self, summary: dict, folder: Path, observers: Sequence[Any] = ()) -> None:
        super().__init__(summary)
        self.folder = Path(folder).resolve()
        self.observers = tuple(observers)
        self._table: dict[str, np.ndarray] | None = None

    def __reduce__(self) -> tuple:  # a dict subclass with attributes: pickled as what it is made of
        return type(self), (dict(self), self.folder, self.observers)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):  # Python's own probes (copy, pickle, numpy) and this class's private names
            raise AttributeError(name)
        if isinstance(self.get(name), dict):
            return Section(self[name])
        sections = [k for k, v in self.items() if isinstance(v, dict)]
        raise AttributeError(_missing("section of this run's summary", name, sections)
                             + " (the summary's other values are read as run[key])")

    @property
    def results(self) -> Path:
        """The run's ``results.csv`` [absolute path]."""
        return self.folder / self.get("results", "results.csv")

    @property
    def summary_file(self) -> Path:
        """The run's ``summary.json`` [absolute path]."""
        return self.folder / "summary.json"

    def table(self) -> dict[str, np.ndarray]:
        """Every column of ``results.csv`` by name, as float arrays (a text column reads as NaN), read once."""
        if self._table is None:
            if not self.results.is_file():
                raise FileNotFoundError(f"{self.results}: the run wrote no results ({self.get('status')})")
            names, data = read_csv(self.results)
            self._table = {n: data[:, k] for k, n in enumerate(names)}
        return self._table

    @property
    def columns(self) -> list[str]:
        """The names of the columns of ``results.csv``, ``time`` first."""
        return list(self.table())

    def column(self, name: str) -> np.ndarray:
        """The column ``name`` of ``results.csv`` (``plant.z``) as a float array; ``KeyError`` naming the nearest."""
        table = self.table()
        if name not in table:
            raise KeyError(f"{self.results}: " + _missing("column", name, list(table)))
        return table[name]

    @property
    def time(self) -> np.ndarray:
        """The times of the results' rows [s]."""
        return self.column("time")

    def plot(self, out_dir: Path | None = None) -> list[Path]:
        """Draw the figures of the run's observers into ``out_dir`` (default the run's folder); the files written.

        Raises
        ------
        ValueError
            No observer of the run draws figures (a run without the mission's observer, for example).
        """
        drawers = [spec for spec in self.observers if callable(getattr(spec, "plots", None))]
        if not drawers:
            names = ", ".join(getattr(s, "name", "?") for s in self.observers) or "none"
            raise ValueError(f"no observer of this run draws figures (its observers: {names}); run it with one "
                             "that does, such as cosim.quadrotor.MISSION, or plot run.table() yourself")
        written: list[Path] = []
        for spec in drawers:
            written += spec.plots(self.results, Path(out_dir) if out_dir is not None else self.folder)
        return written
