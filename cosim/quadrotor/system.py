"""The paper's closed loop as a system: trajectory -> controller <-> plant <- wind, on the mission's experiment."""

from __future__ import annotations

from pathlib import Path

from fmus.core.fields import describe
from fmus.core.layout import PLANT_INPUTS, PLANT_STATE, REFERENCE, WIND
from fmus.core.params import COMPONENT_PARAMETERS, MISSION_EXPERIMENT

from ..system.model import Component, Connection, System

__all__ = ["COMPONENTS", "default_parameters", "default_system", "quadrotor_system"]

COMPONENTS = ("trajectory", "wind", "plant", "controller")
"""The components of the default system, in its order."""


def default_system(fmus: dict[str, Path]) -> System:
    """The quadrotor loop: trajectory -> controller <-> plant <- wind, on the paper's mission, in still air.

    Parameters
    ----------
    fmus : dict
        Paths of ``plant``, ``controller``, ``trajectory`` and ``wind`` FMUs.
    """
    connections = [Connection("trajectory", n, "controller", n) for n in REFERENCE.names]
    connections += [Connection("plant", n, "controller", n) for n in PLANT_STATE.names]
    connections += [Connection("controller", n, "plant", n) for n in PLANT_INPUTS.names]
    connections += [Connection("wind", n, "plant", n) for n in WIND.names]
    comps = {n: Component(n, Path(fmus[n])) for n in COMPONENTS}
    e = MISSION_EXPERIMENT
    return System("quadrotor", comps, connections, start=e.start, stop=e.stop, step=e.step)


def default_parameters(component: str) -> dict[str, object]:
    """The paper's parameter values of one of the project's components, by FMU variable name."""
    return {name: meta["default"] for name, meta in describe(COMPONENT_PARAMETERS[component]).items()}


def quadrotor_system(fmus: dict[str, Path], with_parameters: bool = True) -> System:
    """The default system on ``fmus``, with the paper's parameters bound explicitly."""
    system = default_system(fmus)
    if with_parameters:
        for name, comp in system.components.items():
            comp.parameters.update(default_parameters(name))
    return system
