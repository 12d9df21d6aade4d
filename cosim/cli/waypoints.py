"""``--waypoints FILE``: a table of ``t x y z psi`` rows flown instead of the paper's mission.

The commands read the file, check it as the trajectory FMU will read it (the row that is wrong is
named, exit 2), and hand it to the trajectory's ``waypoints`` parameter in its compact form,
``t,x,y,z,psi;...`` (:meth:`~fmus.core.trajectory.WaypointTrajectory.table`: one line, no spaces, the
numbers exact), so that a system run, swept, exported as SSP or built into one FMU carries the table
itself, through any tool's text fields. Without ``--stop`` the run ends at the table's last time.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from fmus.core.trajectory import WaypointTrajectory

from ..errors import UsageError
from ..system.model import System

__all__ = ["TRAJECTORY", "Waypoints", "fly_waypoints", "read_waypoints", "refuse_trajectory_settings",
           "waypoint_argument"]

TRAJECTORY = "trajectory"
"""The component that flies the table, and the parameter that holds it: ``trajectory.waypoints``."""
_PARAMETER = "waypoints"


def waypoint_argument(p: argparse.ArgumentParser, what: str = "fly") -> None:
    """``--waypoints FILE``, with ``what`` saying what the command does with it."""
    p.add_argument("--waypoints", type=Path, default=None, metavar="FILE",
                   help=f"{what} a table of 't x y z psi' rows (s, m, m, m, rad) instead of the mission: the "
                        "trajectory's waypoints parameter; the run ends at its last time unless --stop says")


@dataclass(frozen=True)
class Waypoints:
    """A waypoint table read from a file: the trajectory it makes, and its compact text, as the FMU takes it."""

    trajectory: WaypointTrajectory

    @property
    def text(self) -> str:
        """The table in its compact form (:meth:`~fmus.core.trajectory.WaypointTrajectory.table`)."""
        return self.trajectory.table()

    @property
    def end(self) -> float:
        """The table's last time [s]."""
        return self.trajectory.duration


def read_waypoints(path: Path) -> Waypoints:
    """The table in ``path``, checked.

    Raises
    ------
    UsageError
        A file that cannot be read, or a table the trajectory refuses (naming the row).
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        why = getattr(exc, "strerror", None) or str(exc)
        raise UsageError(f"--waypoints {path}: cannot read the file ({why})") from None
    try:
        return Waypoints(WaypointTrajectory.from_table(text))
    except ValueError as exc:
        raise UsageError(f"--waypoints {path}: {exc}") from None


def refuse_trajectory_settings(settings: Sequence[str]) -> None:
    """``--set trajectory.*`` items do not mix with ``--waypoints``, whose table replaces the mission.

    Raises
    ------
    UsageError
        Naming the first such item.
    """
    overlap = [s for s in settings if s.partition("=")[0].strip().startswith(f"{TRAJECTORY}.")]
    if overlap:
        raise UsageError(f"--waypoints replaces the mission: --set {overlap[0]} does not apply with it")


def fly_waypoints(system: System, table: Waypoints, settings: Sequence[str], stop_given: bool) -> None:
    """Give ``system``'s trajectory the table, and the table's end as the stop time unless ``stop_given``.

    Raises
    ------
    UsageError
        A system without a ``trajectory`` component, or ``--set trajectory.*`` items, which a table replaces.
    """
    if TRAJECTORY not in system.components:
        raise UsageError(f"--waypoints: the system has no component named {TRAJECTORY!r} to fly the table "
                         f"(it has {', '.join(system.components)})")
    refuse_trajectory_settings(settings)
    system.components[TRAJECTORY].parameters[_PARAMETER] = table.text
    if not stop_given:
        system.stop = table.end
