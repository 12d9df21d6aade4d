"""``quadfmu export-ssp``: the default system with its FMUs and parameters as one ``.ssp`` archive."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import OptionsError, UsageError
from .common import EXIT_OK, RATE_HELP, apply_rates, fmi_argument
from .waypoints import fly_waypoints, read_waypoints, waypoint_argument

__all__ = ["add", "run"]


def add(sub: argparse._SubParsersAction) -> None:
    exp = sub.add_parser("export-ssp", help="write the default system with its FMUs as an .ssp archive")
    exp.add_argument("out", type=Path, help="the .ssp file to write")
    exp.add_argument("--fmu-dir", type=Path, default=None, help="where the project's FMUs are built and cached")
    fmi_argument(exp)
    exp.add_argument("--rate", action="append", default=[], metavar="COMP=SECONDS",
                     help=RATE_HELP + "; written as libcosim's osp:StepSizeHint")
    waypoint_argument(exp, "the system flies")
    exp.set_defaults(func=run, paths={"out": ("file", "OUT"), "fmu_dir": ("folder", "--fmu-dir"),
                                      "waypoints": ("in", "--waypoints")})


def run(args: argparse.Namespace) -> int:
    from ..engine.grid import grid_of
    from ..engine.options import RunOptions
    from ..quadrotor.build import default_fmus
    from ..quadrotor.system import quadrotor_system
    from ..system.ssp import write_ssp

    table = read_waypoints(args.waypoints) if args.waypoints is not None else None
    system = quadrotor_system(default_fmus(args.fmu_dir, report=lambda m: print(m, file=sys.stderr), fmi=args.fmi))
    apply_rates(system, args.rate)
    if table is not None:
        fly_waypoints(system, table, (), stop_given=False)
    try:
        grid_of(system, RunOptions())  # rates that cannot run are refused before the file is written
    except OptionsError as exc:
        raise UsageError(str(exc)) from None
    try:
        print(write_ssp(system, args.out))
    except OSError as exc:
        raise UsageError(f"cannot write {args.out}: {exc.strerror or exc}") from None
    return EXIT_OK
