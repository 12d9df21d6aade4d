"""``quadfmu sweep``: many co-simulations over parameter grids or random samples, in long-lived workers."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from ..engine.grid import SECONDS_PER_STEP, duration
from ..errors import CosimError, UsageError
from .common import EXIT_INTERRUPTED, EXIT_OK, EXIT_RUN_FAILED, SYSTEM_PATHS, exit_code, loaded_system, system_arguments

MAX_RUNS = 1_000_000  # the most runs a sweep plans unless --max-runs says more
MISSION_STEPS = 70_000  # the paper's mission: 70 s at 1 ms, the run the estimate of a refused sweep assumes

__all__ = ["add", "run"]


def add(sub: argparse._SubParsersAction) -> None:
    sw = sub.add_parser(
        "sweep", help="run many co-simulations over parameter grids or random samples",
        description="Runs one full co-simulation per parameter set in long-lived worker processes that "
                    "keep the FMUs loaded, on the local machine or a Dask cluster, and writes runs.csv "
                    "(parameters, status and metrics of each run, appended as runs finish), sweep.json and "
                    "plots into --out. An interrupted sweep keeps its finished runs: --resume continues it.")
    system_arguments(sw)
    sw.add_argument("--param", action="append", default=[], metavar="COMP.PAR=START:STOP:COUNT|A,B,C",
                    help="a grid over a parameter (repeatable; grids multiply)")
    sw.add_argument("--sample", action="append", default=[], metavar="COMP.PAR=DIST:A:B",
                    help="a random parameter: uniform:lo:hi, normal:mean:sd, loguniform:lo:hi (repeatable)")
    sw.add_argument("--runs", type=int, default=1, help="random draws per grid point (with --sample)")
    sw.add_argument("--seed", type=int, default=0, help="seed of the random draws")
    sw.add_argument("--workers", type=int, default=None, help="parallel runs (default: the number of cores)")
    sw.add_argument("--scheduler", default=None, metavar="ADDRESS", help="run on this Dask scheduler")
    sw.add_argument("--dask-local", action="store_true", help="start a local Dask cluster for the sweep")
    sw.add_argument("--timeout", type=float, default=3600.0, help="wall-clock limit of one run [s]")
    sw.add_argument("--keep-results", action="store_true", help="keep each run's results.csv under --out/runs")
    sw.add_argument("--out", type=Path, default=Path("results/sweep"), help="output folder")
    sw.add_argument("--resume", action="store_true",
                    help="continue the sweep in --out: run only the runs runs.csv does not hold yet")
    sw.add_argument("--engine", choices=("fmu", "batch"), default="fmu",
                    help="fmu (default): every run co-simulates the system's FMUs; batch: the default system's "
                         "equations compiled (numba), thousands of vehicles at once, the same table")
    sw.add_argument("--max-runs", type=int, default=MAX_RUNS, metavar="N",
                    help=f"refuse a sweep of more runs than this (default {MAX_RUNS:.0e}), with an estimate of "
                         "its time")
    sw.add_argument("--quiet", action="store_true", help="no progress bar")
    sw.add_argument("--no-plots", action="store_true", help="do not write the PNG plots")
    sw.add_argument("--strict", action="store_true",
                    help="exit 1 when a run did not complete (diverged, failed, refused, ...), after writing the "
                         "table; without it a sweep that ran to its end exits 0 whatever its runs did")
    sw.set_defaults(func=run, paths=SYSTEM_PATHS | {"out": ("folder", "--out")})


def _plan(args: argparse.Namespace) -> tuple[list[dict[str, str]], list[str]]:
    """The settings of every run, and the sampled parameters' names."""
    from ..sweeps.spec import parse_grid, parse_sample, plan

    count = _runs_at_most(args)  # before the grids are made: a count of 1e9 would fill the memory first
    if count is not None and count > args.max_runs:
        seconds = count * MISSION_STEPS * SECONDS_PER_STEP / (args.workers or os.cpu_count() or 1)
        raise UsageError(f"{count:.3g} runs, over the limit of --max-runs {args.max_runs:.3g}: about "
                         f"{duration(seconds)} on the FMU route at the paper's mission's {MISSION_STEPS} steps a run; "
                         "raise --max-runs to run them")
    grid = [parse_grid(p) for p in args.param]
    samples = [parse_sample(s) for s in args.sample]
    if not grid and not samples:
        raise UsageError("nothing to sweep: give --param or --sample")
    if args.runs < 1 or (args.workers is not None and args.workers < 1):
        raise UsageError("--runs and --workers must be at least 1")
    return plan(grid, samples, args.runs, args.seed), [n for n, _, _ in samples]


def _runs_at_most(args: argparse.Namespace) -> int | None:
    """How many runs the sweep plans, read from the arguments' text alone (``None`` where one is malformed: its
    parsing says what is wrong)."""
    count = args.runs if args.sample else 1
    for spec in args.param:
        values = spec.partition("=")[2]
        try:
            count *= int(values.split(":")[2]) if ":" in values else len([v for v in values.split(",") if v.strip()])
        except (ValueError, IndexError):
            return None
    return max(count, 1)


def run(args: argparse.Namespace) -> int:
    from ..sweeps.pool import started_workers

    local = args.engine == "fmu" and not (args.scheduler or args.dask_local)
    count = min(args.workers or os.cpu_count() or 1, _runs_at_most(args) or 1 << 30) if local else 0
    # the local pool's processes import the engine while the sweep is planned and its system loaded and checked
    with started_workers(count) as started:
        try:
            settings, sampled = _plan(args)
        except UsageError:
            raise
        except CosimError as exc:
            raise UsageError(str(exc)) from None
        return _run(args, settings, sampled, started)


def _run(args: argparse.Namespace, settings: list[dict[str, str]], sampled: list[str], started: list) -> int:
    from ..fmi.loader import inspect_fmu
    from ..quadrotor.checks import PARAMETER_BOUNDS
    from ..quadrotor.mission import MISSION
    from ..sweeps.runs import sweep
    from ..system.checks import check_system
    from ..system.ssp import write_ssp

    try:
        if args.engine == "batch":
            given = [flag for flag, value in (("a system file", args.system), ("--fmu", args.fmu),
                                              ("--rate", args.rate), ("--keep-results", args.keep_results))
                     if value]
            if given:
                raise UsageError(f"--engine batch flies the default system alone, without {' or '.join(given)}: "
                                 "use --engine fmu")
        with loaded_system(args) as system:
            stop = args.stop if args.stop is not None else system.stop
            step = args.step if args.step is not None else system.step
            if stop is None or step is None:
                raise UsageError("the system gives no stop time or step; pass --stop and --step")
            # the system must pass before hundreds of runs start; the swept names and the values' types are
            # sweep()'s to check, and each value's range is each run's own, checked by its session
            mds = {n: inspect_fmu(n, c.source) for n, c in system.components.items()}
            errors = [p for p in check_system(system, mds) if p.level == "error"]
            if errors:
                raise UsageError("; ".join(p.text for p in errors))  # the prefix says "error" once
            Path(args.out).mkdir(parents=True, exist_ok=True)
            ssp = write_ssp(system, Path(args.out) / "system.ssp")
            result = sweep(ssp, settings, args.out, stop=stop, step=step, algorithm=args.algorithm,
                           timeout=args.timeout, workers=args.workers, scheduler=args.scheduler,
                           dask_local=args.dask_local, keep_results=args.keep_results,
                           progress=not args.quiet and sys.stderr.isatty(), sampled=sampled, resume=args.resume,
                           engine=args.engine, observers=(MISSION,), checks=(PARAMETER_BOUNDS,),
                           plots=not args.no_plots, pool=started)
    except UsageError:
        raise
    except (CosimError, OSError) as exc:
        raise UsageError(str(exc)) from None
    s = result.summary
    print(f"runs: {s['runs']} ({', '.join(f'{k} {v}' for k, v in sorted(s['statuses'].items()))}) "
          + (f"on {s['execution']} with {s['workers']} workers" if s["engine"] == "fmu" else
             f"on the batch engine with {s['workers']} threads" if s["execution"] == "local" else
             f"on the batch engine on {s['execution']}") + f" in {s['wall_time_s']:.1f} s"
          + (f"; {s['resumed_from']} were done before" if s["resumed_from"] else ""))
    print(f"table: {result.runs}")
    for p in result.plots:
        print(f"plot: {p}")
    if s["status"] == "interrupted":
        print(f"quadfmu sweep: interrupted with {s['runs']} of {s['planned']} runs done; the same command with "
              "--resume runs the others", file=sys.stderr)
        return EXIT_INTERRUPTED
    failed = {status: n for status, n in s["statuses"].items() if exit_code(status) != EXIT_OK}
    if args.strict and failed:
        print(f"quadfmu sweep: {sum(failed.values())} of {s['runs']} runs failed "
              f"({', '.join(f'{k} {v}' for k, v in sorted(failed.items()))}); --strict exits 1", file=sys.stderr)
        return EXIT_RUN_FAILED
    return EXIT_OK
