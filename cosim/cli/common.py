"""What the commands share: exit codes, the arguments that choose a system, loading it, the run report."""

from __future__ import annotations

import argparse
import shutil
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from ..engine.schemes import ALGORITHMS, DEFAULT_ALGORITHM
from ..errors import CosimError, UsageError
from ..system.model import System
from ..system.settings import group_settings
from .waypoints import fly_waypoints, read_waypoints, waypoint_argument

__all__ = ["EXIT_INTERRUPTED", "EXIT_OK", "EXIT_RUN_FAILED", "EXIT_USAGE", "RATE_HELP", "SYSTEM_PATHS", "apply_rates",
           "exit_code", "fmi_argument", "loaded_system", "report", "run_output_arguments", "system_arguments",
           "to_stderr"]

EXIT_OK, EXIT_RUN_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130

RATE_HELP = ("the communication step of one component, a whole multiple of the base step that divides the run "
             "(repeatable; default: the system's, else the base step)")

SYSTEM_PATHS = {"system": ("in", "SYSTEM"), "fmu_dir": ("folder", "--fmu-dir"), "waypoints": ("in", "--waypoints")}
"""The path arguments of :func:`system_arguments`, checked by :func:`cosim.cli.arguments.check_paths`."""


def exit_code(status: str) -> int:
    """The exit code of a run that ended with ``status``: 0 completed or terminated by an FMU, 130
    interrupted, else 1."""
    return {"completed": EXIT_OK, "terminated": EXIT_OK, "interrupted": EXIT_INTERRUPTED}.get(status, EXIT_RUN_FAILED)


def to_stderr(command: str) -> Callable[[str], None]:
    """A reporter that prints ``quadfmu <command>: <line>`` on standard error."""
    return lambda line: print(f"quadfmu {command}: {line}", file=sys.stderr)


def fmi_argument(p: argparse.ArgumentParser) -> None:
    """``--fmi 2|3``: the FMI version of the project's FMUs."""
    p.add_argument("--fmi", type=int, default=2, choices=(2, 3),
                   help="FMI version of the project's FMUs: 2 (pythonfmu, the default) or 3 (pythonfmu3)")


def run_output_arguments(p: argparse.ArgumentParser, out: Path) -> None:
    """Where and how a single run writes its results (shared by reference and simulate)."""
    p.add_argument("--out", type=Path, default=out, help=f"output folder (default {out})")
    p.add_argument("--output-interval", type=float, default=None,
                   help="interval of results rows [s] (default: the system's, else 10 ms or the step if longer)")
    p.add_argument("--no-plots", action="store_true", help="do not write the PNG plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def system_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments that choose and change a system (shared by simulate and sweep)."""
    p.add_argument("system", nargs="?", type=Path,
                   help="an .ssp archive, an .ssd file or one .fmu alone (default: the mission)")
    p.add_argument("--stop", type=float, default=None, help="end time [s] (default: the system's)")
    p.add_argument("--step", type=float, default=None, help="communication step [s] (default: the system's)")
    p.add_argument("--algorithm", default=DEFAULT_ALGORITHM, choices=tuple(ALGORITHMS))
    p.add_argument("--set", action="append", default=[], metavar="COMP.PARAM=VALUE",
                   help="set a parameter (or input start value) of a component (repeatable)")
    p.add_argument("--fmu", action="append", default=[], metavar="COMP=PATH.fmu",
                   help="run this FMU in place of a component (repeatable)")
    p.add_argument("--rate", action="append", default=[], metavar="COMP=SECONDS", help=RATE_HELP)
    p.add_argument("--fmu-dir", type=Path, default=None,
                   help="where the project's FMUs are built and cached (default: a user cache folder)")
    waypoint_argument(p)
    fmi_argument(p)


def apply_rates(system: System, items: Sequence[str]) -> None:
    """``--rate COMP=SECONDS`` into ``system.rates`` (checked against the step when the run starts)."""
    for item in items:
        comp, sep, value = item.partition("=")
        comp = comp.strip()
        if not sep or comp not in system.components:
            raise UsageError(f"--rate {item!r}: expected COMP=SECONDS with COMP one of {', '.join(system.components)}")
        try:
            system.rates[comp] = float(value)
        except ValueError:
            raise UsageError(f"--rate {item!r}: {value.strip()!r} is not a number of seconds") from None


@contextmanager
def loaded_system(args: argparse.Namespace) -> Iterator[System]:
    """The system of :func:`system_arguments`: the mission's or an SSP's, with ``--fmu``, ``--rate``,
    ``--waypoints`` and ``--set`` applied; an archive's extracted folder is removed when the block ends. The
    mission's FMUs carry ``args.python`` where it is set (``quadfmu build --system --bundle-python``).

    Raises
    ------
    UsageError
        A system file that cannot be read, an unknown component, a malformed item.
    """
    from ..quadrotor.build import default_fmus
    from ..quadrotor.system import quadrotor_system
    from ..system.lone import read_system

    extracted = None
    table = read_waypoints(args.waypoints) if getattr(args, "waypoints", None) is not None else None
    try:
        if args.system is None:
            system = quadrotor_system(default_fmus(args.fmu_dir, report=lambda m: print(m, file=sys.stderr),
                                                   fmi=args.fmi, python=getattr(args, "python", None)),
                                      with_parameters=False)
        else:
            system, extracted = read_system(args.system)
        for item in args.fmu:
            comp, sep, path = item.partition("=")
            if not sep or not comp or not path:
                raise UsageError(f"--fmu {item!r}: expected component=PATH.fmu")
            system = system.with_fmu(comp.strip(), Path(path.strip()))
        apply_rates(system, args.rate)
        if table is not None:
            fly_waypoints(system, table, args.set, getattr(args, "stop", None) is not None)
        for comp, values in group_settings(args.set, system.components).items():
            system.components[comp].parameters.update(values)
    except (CosimError, ValueError) as exc:
        if extracted is not None:
            shutil.rmtree(extracted, ignore_errors=True)
        raise UsageError(str(exc)) from None
    try:
        yield system
    finally:
        if extracted is not None:
            shutil.rmtree(extracted, ignore_errors=True)


def report(summary: dict, out: Path, plots: Sequence[Path]) -> None:
    """Print what a run ended with and where its files are."""
    mission = summary.get("mission") or {}
    err = mission.get("max_abs_error") or {}
    print(f"status: {summary['status']}" + (f" ({summary['message']})" if summary["message"] else ""))
    print(f"t_end: {summary['t_end']:g} s   wall time: {summary['wall_time_s']:.2f} s")
    if err:
        print("max |error|: " + "  ".join(f"{k} {v:.4g}" for k, v in err.items() if v is not None))
    if mission.get("max_tilt_deg") is not None:
        print(f"max tilt: {mission['max_tilt_deg']:.3f} deg   clipped samples: {mission['clipped_samples']}")
    print(f"results: {out / 'results.csv'}")
    print(f"summary: {out / 'summary.json'}")
    for p in plots:
        print(f"plot: {p}")
