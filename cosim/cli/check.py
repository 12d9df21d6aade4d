"""``quadfmu check``: each FMU run once in a fresh host that is not Python, and whether it works there."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import UsageError
from .common import EXIT_OK, EXIT_RUN_FAILED

__all__ = ["add", "run"]


def add(sub: argparse._SubParsersAction) -> None:
    chk = sub.add_parser(
        "check", help="run FMUs once each in a fresh host that is not Python and say whether they work",
        description="Runs each FMU from 0 to --stop in a new process with a clean environment: fmusim when it "
                    "is on the PATH or given with --host, else the project's C host. Prints one line per FMU; "
                    "exit 0 when all work, 1 when one does not.")
    chk.add_argument("fmus", nargs="+", type=Path, metavar="FMU", help="FMU files")
    chk.add_argument("--host", type=Path, default=None, help="the fmusim executable to use")
    chk.add_argument("--stop", type=float, default=1.0, help="end time [s] (default 1)")
    chk.add_argument("--step", type=float, default=0.01, help="communication step [s] (default 0.01)")
    chk.set_defaults(func=run, paths={"fmus": ("in", "FMU"), "host": ("in", "--host")})


def run(args: argparse.Namespace) -> int:
    from builders.native import NativeBuildError

    from ..hosts import check_fmu, find_fmusim

    if not (args.stop > 0 and 0 < args.step <= args.stop):
        raise UsageError(f"--stop {args.stop:g} and --step {args.step:g}: need 0 < step <= stop")
    try:
        fmusim = find_fmusim(args.host)
    except FileNotFoundError as exc:
        raise UsageError(str(exc)) from None
    failed = 0
    for fmu in args.fmus:
        try:
            result = check_fmu(fmu, fmusim, stop=args.stop, step=args.step)
        except NativeBuildError as exc:
            raise UsageError(f"no fmusim on the PATH and the C host cannot be built: {exc}") from None
        except Exception as exc:  # an FMU that cannot even be read is one that does not work
            print(f"{fmu}: does not work: {exc}")
            failed += 1
            continue
        print(result)
        failed += not result.ok
    return EXIT_RUN_FAILED if failed else EXIT_OK
