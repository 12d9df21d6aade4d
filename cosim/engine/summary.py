"""What a run reports: :class:`RunSummary`, the one place the keys of ``summary.json`` are written.

The engine's own facts are its fields, in the order ``summary.json`` lists them; the observers of a
run (the mission's, for the quadrotor) add their sections by name (:attr:`RunSummary.sections`),
between the engine's facts about the stepping and those about the files.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["GENERIC_FIELDS", "RunSummary"]

_OPTIONAL = ("step_control", "loops", "step_loop_wall_time_s", "wall_time_s")  # left out when not known


@dataclass
class RunSummary:
    """A run's summary, whichever way it ended (times in s).

    ``status``, ``message``, ``failed_component`` and ``t_end`` are the run's
    :class:`~cosim.errors.Outcome`; ``step`` is the communication step (the first step under step
    control), ``rates`` each component's step, ``steps`` the macro steps taken, ``rows`` the rows
    of ``results``; ``step_control`` and ``loops`` are there when the run had them;
    ``step_loop_wall_time_s`` is the stepping alone, ``wall_time_s`` the whole run with its set-up.
    """

    status: str
    message: str
    failed_component: str | None
    algorithm: str
    step: float
    rates: dict[str, float]
    steps: int
    t_end: float
    step_control: dict | None = None
    loops: dict | None = None
    sections: dict[str, dict] = field(default_factory=dict)  # each observer's, by its name
    step_loop_wall_time_s: float | None = None
    rows: int = 0
    results: str = "results.csv"
    fmus: dict[str, str] = field(default_factory=dict)
    parameters: dict[str, dict[str, Any]] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    wall_time_s: float | None = None

    def as_dict(self) -> dict[str, Any]:
        """The summary as ``summary.json`` holds it: the fields in order, the sections in their place."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name == "sections":
                out.update(value)
            elif value is not None or f.name not in _OPTIONAL:
                out[f.name] = value
        return out

    def write(self, path: Path) -> None:
        """Write the summary as JSON to ``path``."""
        Path(path).write_text(json.dumps(self.as_dict(), indent=2) + "\n", encoding="utf-8")


GENERIC_FIELDS = tuple(f.name for f in dataclasses.fields(RunSummary) if f.name != "sections")
"""What ``summary.json`` holds for any system; an observer's section must not take one of these names."""
