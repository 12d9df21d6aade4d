"""``quadfmu reference``: the mission flown by plant, controller and trajectory as one ODE, without FMI."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from fmus.core.closed_loop import ClosedLoop
from fmus.core.fields import with_changes
from fmus.core.integrators import IVP_METHODS
from fmus.core.params import COMPONENT_PARAMETERS, ControllerParams, MissionParams, PlantParams
from fmus.core.trajectory import Mission

from ..errors import CosimError, UsageError
from ..system.settings import group_settings
from .common import exit_code, report, run_output_arguments
from .waypoints import read_waypoints, refuse_trajectory_settings, waypoint_argument

__all__ = ["add", "build_loop", "run"]


def add(sub: argparse._SubParsersAction) -> None:
    ref = sub.add_parser(
        "reference", help="fly the mission with plant, controller and trajectory as one ODE",
        description="Monolithic reference run: writes results.csv, summary.json and plots into --out.")
    ref.add_argument("--method", default="rk4", choices=("rk4", *IVP_METHODS),
                     help="rk4 (fixed step) or a scipy solve_ivp method (default rk4)")
    ref.add_argument("--step", type=float, default=1e-3, help="RK4 step and metric sampling [s]")
    ref.add_argument("--stop", type=float, default=None, help="end time [s] (default: the mission's)")
    ref.add_argument("--set", action="append", default=[], metavar="COMP.PARAM=VALUE",
                     help="set a parameter of plant, controller or trajectory (repeatable)")
    waypoint_argument(ref)
    run_output_arguments(ref, Path("results/reference"))
    ref.set_defaults(func=run, paths={"out": ("folder", "--out"), "waypoints": ("in", "--waypoints")})


def build_loop(settings: Sequence[str], waypoints: Path | None) -> ClosedLoop:
    """The closed loop from the defaults, ``--set`` items and an optional waypoint table.

    Raises
    ------
    UsageError
        An unknown component or parameter, a wind parameter (the reference has no wind), a value out of range, a
        table that cannot be read.
    """
    try:
        groups = group_settings(settings, COMPONENT_PARAMETERS)
        ignored = [f"wind.{name}" for name in groups.get("wind", {})]
        if ignored:  # the continuous-time loop has no wind in it: a setting of it would change nothing
            raise UsageError(f"--set {ignored[0]}: the reference run flies the loop in still air and has no wind to "
                             "set; fly the wind with quadfmu simulate")
        plant = with_changes(PlantParams(), groups["plant"])
        ctrl = with_changes(ControllerParams(), groups["controller"])
        if waypoints is None:
            return ClosedLoop(plant, ctrl, Mission(with_changes(MissionParams(), groups["trajectory"])))
        refuse_trajectory_settings(settings)
        return ClosedLoop(plant, ctrl, read_waypoints(waypoints).trajectory)
    except UsageError:
        raise
    except (CosimError, KeyError, ValueError) as exc:
        raise UsageError(exc.args[0] if exc.args else str(exc)) from None


def run(args: argparse.Namespace) -> int:
    loop = build_loop(args.set, args.waypoints)
    try:
        from ..quadrotor.reference import run_reference

        summary = run_reference(loop, args.out, method=args.method, step=args.step, stop=args.stop,
                                output_interval=args.output_interval or 0.01, progress=not args.quiet)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    plots: list[Path] = []
    if not args.no_plots:
        from ..quadrotor.plots import plot_run

        plots = plot_run(Path(args.out) / "results.csv", Path(args.out))
    report(summary, Path(args.out), plots)
    return exit_code(summary["status"])
