"""``quadfmu simulate``: co-simulate a system of FMUs (by default the paper's mission) and plot it."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from ..engine.loops import METHODS, LoopSettings
from ..engine.options import MAX_STEPS
from ..errors import CosimError, SystemCheckError, UsageError
from .animate import animation_arguments, write_animation
from .common import (
    EXIT_RUN_FAILED,
    EXIT_USAGE,
    SYSTEM_PATHS,
    exit_code,
    loaded_system,
    report,
    run_output_arguments,
    system_arguments,
    to_stderr,
)

__all__ = ["add", "run"]


def add(sub: argparse._SubParsersAction) -> None:
    sim = sub.add_parser(
        "simulate", help="co-simulate a system of FMUs (default: the paper's mission)",
        description="Co-simulates an SSP system (an .ssp archive or a .ssd file) or, with no SYSTEM, the "
                    "project's FMUs (plant, controller, trajectory, wind) flying the paper's mission. Writes "
                    "results.csv, summary.json and plots into --out.")
    system_arguments(sim)
    run_output_arguments(sim, Path("results/mission"))
    sim.add_argument("--record", default=None, metavar="COMP.VAR,...",
                     help="variables to record (default: every Real output but the der_* state derivatives)")
    sim.add_argument("--tolerance", type=float, default=None, metavar="TOL",
                     help="error-controlled communication steps: step doubling with rollback keeps the local error "
                          "of the connected outputs under TOL (absolute and relative); --step is the first step")
    sim.add_argument("--min-step", type=float, default=None, metavar="SECONDS",
                     help="smallest step with --tolerance (default --step / 10)")
    sim.add_argument("--max-step", type=float, default=None, metavar="SECONDS",
                     help="largest step with --tolerance (default --output-interval)")
    sim.add_argument("--step-timeout", type=float, default=None, metavar="SECONDS",
                     help="end the run (status timeout) when one FMU step takes longer than this")
    sim.add_argument("--loop-method", default=LoopSettings.method, choices=METHODS,
                     help="how Gauss-Seidel solves algebraic loops at each communication point: Aitken-relaxed "
                          f"fixed point or Newton with a finite-difference Jacobian (default {LoopSettings.method})")
    sim.add_argument("--loop-tolerance", type=float, default=LoopSettings.tolerance, metavar="TOL",
                     help="residual of a solved loop, relative to 1 + abs(value) "
                          f"(default {LoopSettings.tolerance:g})")
    sim.add_argument("--loop-iterations", type=int, default=LoopSettings.iterations, metavar="N",
                     help="the most iterations of one loop solve; beyond, the run fails naming the loop "
                          f"(default {LoopSettings.iterations})")
    sim.add_argument("--max-steps", type=float, default=MAX_STEPS, metavar="N",
                     help=f"refuse a run of more communication steps than this (default {MAX_STEPS:.0e}), with an "
                          "estimate of its time")
    sim.add_argument("--animate", action="store_true", help="also write the flight as a video, "
                     "OUT/flight.mp4 (see quadfmu animate; with --gif a GIF)")
    animation_arguments(sim)
    sim.set_defaults(func=run, paths=SYSTEM_PATHS | {"out": ("folder", "--out")})


def run(args: argparse.Namespace) -> int:
    from ..engine.options import RunOptions
    from ..engine.session import simulate
    from ..quadrotor.checks import PARAMETER_BOUNDS
    from ..quadrotor.mission import MISSION

    record = [r.strip() for r in args.record.split(",") if r.strip()] if args.record else None
    options = RunOptions(stop=args.stop, step=args.step, algorithm=args.algorithm,
                         output_interval=args.output_interval, record=record, observers=(MISSION,),
                         checks=(PARAMETER_BOUNDS,),
                         progress=not args.quiet and sys.stderr.isatty(), step_timeout=args.step_timeout,
                         tolerance=args.tolerance, min_step=args.min_step, max_step=args.max_step,
                         report=to_stderr("simulate"),
                         loops=LoopSettings(args.loop_method, args.loop_tolerance, args.loop_iterations),
                         max_steps=args.max_steps)
    with loaded_system(args) as system:
        try:
            summary = simulate(system, args.out, options)
        except SystemCheckError as exc:
            for p in exc.problems:
                print(f"quadfmu simulate: {p}", file=sys.stderr)
            return EXIT_USAGE
        except (CosimError, ValueError) as exc:
            raise UsageError(str(exc)) from None
    plots: list[Path] = []
    if not args.no_plots and summary.get("rows"):
        from ..quadrotor.plots import plot_run

        plots = plot_run(Path(args.out) / "results.csv", Path(args.out))
    report(summary, Path(args.out), plots)
    if args.animate and summary.get("rows"):
        write_animation(Path(args.out), None, args, "simulate")
    if summary["status"] == "timeout":
        # an FMU is still inside its step in another thread: with everything written, end the process
        # without the interpreter's teardown, which would wait on or run into that FMU
        from ..fmi.archive import EXTRACTIONS

        EXTRACTIONS.remove()
        print(f"quadfmu simulate: error: {summary['message']}", file=sys.stderr)
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(EXIT_RUN_FAILED)
    return exit_code(summary["status"])
