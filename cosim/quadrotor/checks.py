"""The project's own components: their parameter values checked against the parameter classes, before
anything loads.

A model description can say ``min="0"`` but not "greater than 0": the plant's mass of 0 kg passes
it, and only fails when the FMU initialises. For an FMU that this project built (its
``generationTool`` and model identifier say so), :data:`PARAMETER_BOUNDS` checks every parameter
value the system sets against the parameter dataclass's own bounds (:mod:`fmus.core.params`), strict
ones included, with the class's own message, and the trajectory's waypoint table as its FMU will read
it (the row that is wrong is named). The command line passes it to every run
(:attr:`cosim.engine.options.RunOptions.checks`), so a bad value is refused before any FMU loads.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from fmus.core.fields import field_names, with_changes
from fmus.core.params import COMPONENT_PARAMETERS
from fmus.core.trajectory import WaypointTrajectory

from ..errors import Problem
from ..system.model import System

__all__ = ["PARAMETER_BOUNDS", "ParameterBounds"]

_MODELS = {"QuadPlant": "plant", "QuadController": "controller", "QuadTrajectory": "trajectory", "QuadWind": "wind"}
_TOOL = "quadrotor-fmi"
_DEFAULTS = {model: cls() for model, cls in COMPONENT_PARAMETERS.items()}  # frozen: one instance serves every check
_TEXTS = {("trajectory", "waypoints"): WaypointTrajectory.from_table}
"""The String parameters of the project's FMUs read as tables when not blank: how each FMU reads them."""


def project_component(md: Any) -> str | None:
    """``plant``, ``controller`` or ``trajectory`` for an FMU this project built, else ``None``."""
    if not str(getattr(md, "generationTool", "") or "").startswith(_TOOL):
        return None
    return _MODELS.get(getattr(md.coSimulation, "modelIdentifier", ""))


@dataclass(frozen=True)
class ParameterBounds:
    """A check for :attr:`~cosim.engine.options.RunOptions.checks`: ``check(system, mds)`` -> problems."""

    name: str = "parameter bounds"

    def __call__(self, system: System, mds: dict[str, Any]) -> list[Problem]:
        problems = []
        for name, comp in system.components.items():
            model = project_component(mds[name]) if name in mds else None
            if model is None:
                continue
            cls = COMPONENT_PARAMETERS[model]
            fields = field_names(cls)
            for pname, value in comp.parameters.items():
                read = _TEXTS.get((model, pname))
                if pname not in fields and (read is None or not str(value).strip()):
                    continue
                try:
                    if read is None:
                        with_changes(_DEFAULTS[model], {pname: value})
                    else:
                        read(str(value))
                except (KeyError, ValueError) as exc:
                    problems.append(Problem("error", name, pname, exc.args[0] if exc.args else str(exc)))
        return problems


PARAMETER_BOUNDS = ParameterBounds()
