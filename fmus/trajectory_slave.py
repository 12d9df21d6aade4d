"""Trajectory FMU: the 12 reference signals of the paper's mission or of a waypoint table."""

from __future__ import annotations

from .core.layout import REFERENCE
from .core.params import MissionParams
from .core.trajectory import Mission, WaypointTrajectory
from .slave import ComponentSlave
from .variables import VarSpec, parameter_specs, signal_specs

__all__ = ["QuadTrajectory"]


class QuadTrajectory(ComponentSlave):
    """C2 cubic-spline reference: climb, circle and hover, or rest-to-rest through waypoints."""

    description = ("C2 cubic-spline reference (climb, circle, hover) or a waypoint table, with first "
                   "and second derivatives")

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self._register(
            signal_specs(REFERENCE, "output")
            + parameter_specs(MissionParams, "mission")
            + [VarSpec("waypoints", "String", "parameter",
                       "waypoint table replacing the mission when not empty: one 't x y z psi' row per line "
                       "or between semicolons (s, m, m, m, rad), rest at both ends", start="", group="option")]
        )
        self._o = self.span("output")

    def experiment_stop(self) -> float | None:
        """The waypoint table's last time [s] when it has one (a table baked in at build time)."""
        table = str(self.value("waypoints"))
        return WaypointTrajectory.from_table(table).duration if table.strip() else None

    def _configure(self) -> None:
        table = str(self.value("waypoints"))
        if table.strip():
            self.trajectory = WaypointTrajectory.from_table(table)
        else:
            self.trajectory = Mission(MissionParams(**self.group_values("mission")))

    def _start(self) -> None:
        self._publish(self._time)

    def _advance(self, t: float, h: float) -> None:
        self._publish(t + h)

    def _publish(self, t: float) -> None:
        self._values[self._o[0]:self._o[1]] = self.trajectory.reference(t)
