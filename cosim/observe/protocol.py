"""What the engine asks of an observer: a run's watched samples in, a verdict and a summary section out.

The engine (:mod:`cosim.engine`) names no signal of any model. It hands every sample of the outputs
it watches (every Real output, whatever ``record`` writes to ``results.csv``) to the run's
observers, in this order: the results recorder, the non-finite guard, the observers of
:attr:`cosim.engine.options.RunOptions.observers`, the progress bar. Each may end the run: by
returning why it must end as diverged, or by raising :class:`~cosim.errors.RunEnded` with an
outcome of its own.

A model's observers come through :attr:`~cosim.engine.options.RunOptions.observers` as
:class:`ObserverSpec` entries, asked once per run, with the names of the watched outputs and what
drives each connected input, for the observer of that run (or ``None`` when the system does not
carry the signals it needs). Its :meth:`Observer.summary` becomes the section
``summary.json[spec.name]``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple, Protocol

__all__ = ["Metric", "Observer", "ObserverSpec", "metrics_of"]


class Metric(NamedTuple):
    """A value of an observer's section that a sweep tabulates: a column of ``runs.csv`` and, with a
    label, a plot against each swept parameter."""

    name: str  # the column
    keys: tuple[str, ...]  # where it is in the observer's section: section[keys[0]][keys[1]]...
    label: str = ""  # the plots' axis label; empty: not plotted
    scale: float = 1.0  # the plots' unit over the section's

    def value(self, section: Any) -> Any:
        """The metric in an observer's ``section`` of a summary, or ``None`` where it is absent."""
        for key in self.keys:
            if not isinstance(section, dict):
                return None
            section = section.get(key)
        return section


def metrics_of(spec: Any) -> tuple[Metric, ...]:
    """What an :class:`ObserverSpec` declares a sweep should tabulate (``spec.metrics``; none if it has none)."""
    return tuple(getattr(spec, "metrics", ()))


class Observer(Protocol):
    """One run's observer."""

    def update(self, t: float, row: Sequence[float]) -> str | None:
        """Account for the sample at ``t`` [s]; why the run must end as diverged, or ``None``."""

    def summary(self) -> dict:
        """The observer's section of ``summary.json`` (JSON-ready values)."""


class ObserverSpec(Protocol):
    """How to make an observer for a run: immutable, shareable between runs and processes."""

    name: str  # the key of the observer's section in summary.json
    # optionally, metrics: Sequence[Metric], the values of the section that a sweep tabulates (metrics_of)
    # optionally, plots(results: Path, out_dir: Path) -> list[Path]: the figures of a run's results.csv, which
    # cosim.engine.result.Run.plot draws

    def attach(self, columns: Sequence[str], drivers: Mapping[str, tuple[str, float, float]]) -> Observer | None:
        """The observer of a run whose samples carry ``columns`` (``comp.var``), or ``None``.

        ``drivers`` maps each connected Real scalar input (``comp.var``) to the column that drives it and the
        connection's ``(factor, offset)``: the input's value is ``factor * column + offset``. An observer reads an
        input's value from the sample this way (the engine watches outputs only)."""
