"""Plant, controller and trajectory as one continuous-time system (the monolithic reference).

The closed-loop state is the plant state followed by the controller state. The controller's
rotor-speed outputs drive the plant without delay or hold, so this is the continuous-time
system that a co-simulation approximates.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

from . import controller, plant
from .layout import CONTROLLER_OUTPUTS, CONTROLLER_STATE, PLANT_OUTPUTS, PLANT_STATE, REFERENCE
from .params import ControllerParams, PlantParams

__all__ = ["ClosedLoop", "Trajectory"]

NP = len(PLANT_STATE)


class Trajectory(Protocol):
    """What the closed loop needs of a reference: its signals, its duration and its knots."""

    duration: float
    knots: list[float]

    def reference(self, t: float) -> tuple[float, ...]: ...


class ClosedLoop:
    """The closed loop ``dz/dt = F(t, z)`` with ``z = [plant state, controller state]``.

    Parameters
    ----------
    plant_params : PlantParams
    controller_params : ControllerParams
    trajectory : Trajectory
        Anything with ``reference(t)``, ``duration`` and ``knots`` (a
        :class:`~fmus.core.trajectory.Mission` or :class:`~fmus.core.trajectory.WaypointTrajectory`).
    """

    signal_names: tuple[str, ...] = (
        tuple(f"plant.{n}" for n in PLANT_STATE.names)
        + tuple(f"plant.{n}" for n in PLANT_OUTPUTS.names)
        + tuple(f"trajectory.{n}" for n in REFERENCE.names)
        + tuple(f"controller.{n}" for n in CONTROLLER_OUTPUTS.names)
    )
    state_names: tuple[str, ...] = (tuple(f"plant.{n}" for n in PLANT_STATE.names)
                                    + tuple(f"controller.{n}" for n in CONTROLLER_STATE.names))

    def __init__(self, plant_params: PlantParams, controller_params: ControllerParams,
                 trajectory: Trajectory) -> None:
        self.plant_params = plant_params
        self.controller_params = controller_params
        self.trajectory = trajectory
        self._plant = plant.bind(plant_params)
        self._controller = controller.bind(controller_params)

    def initial_state(self, x0: Sequence[float] | None = None) -> list[float]:
        """Closed-loop state at t = 0: the plant at ``x0`` (default at rest at the origin), controller at rest."""
        xp = [0.0] * NP if x0 is None else [float(v) for v in x0]
        if len(xp) != NP:
            raise ValueError(f"closed loop: initial plant state needs {NP} values, got {len(xp)}")
        return xp + controller.initial_state()

    def derivatives(self, t: float, z: Sequence[float]) -> list[float]:
        """``dz/dt`` at time ``t`` [s]."""
        xp = z[:NP]
        ref = self.trajectory.reference(t)
        dxc, y = self._controller(tuple(xp) + ref)(t, z[NP:], True)
        return [*self._plant(y[:4])(t, xp), *dxc]

    def evaluate(self, t: float, z: Sequence[float]) -> tuple[list[float], tuple[float, ...]]:
        """``dz/dt`` and every logged signal (in the order of :attr:`signal_names`) at ``t``."""
        xp = tuple(z[:NP])
        ref = self.trajectory.reference(t)
        dxc, y = self._controller(xp + ref)(t, z[NP:], True)
        omega = y[:4]
        dz = [*self._plant(omega)(t, xp), *dxc]
        return dz, xp + plant.outputs(t, xp, omega, self.plant_params) + ref + y
