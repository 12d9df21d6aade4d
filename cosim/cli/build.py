"""``quadfmu build``: the project's co-simulation FMUs, FMI 2.0 or 3.0, validated."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import UsageError
from .common import EXIT_OK, EXIT_RUN_FAILED, fmi_argument

__all__ = ["add", "run"]


def add(sub: argparse._SubParsersAction) -> None:
    build = sub.add_parser(
        "build", help="build the co-simulation FMUs (plant, controller, trajectory), FMI 2.0 or 3.0",
        description="Builds each named component (default all) into DIR/<name>.fmu for Linux x86-64 and "
                    "validates it with fmpy; prints each path.")
    build.add_argument("names", nargs="*", metavar="NAME", help="plant, controller or trajectory")
    fmi_argument(build)
    build.add_argument("--out", type=Path, default=Path("build/fmus"), help="output folder (default build/fmus)")
    build.set_defaults(func=run, paths={"out": ("folder", "--out")})


def run(args: argparse.Namespace) -> int:
    from builders.fmu import COMPONENTS, BuildError, build_all, runtime_needs

    unknown = [n for n in args.names if n not in COMPONENTS]
    if unknown:
        raise UsageError(f"unknown component {unknown[0]!r}; known: {', '.join(COMPONENTS)}")
    try:
        for path in build_all(args.names, args.out, fmi=args.fmi):
            print(path)
    except BuildError as exc:
        print(f"quadfmu build: error: {exc}", file=sys.stderr)
        return EXIT_RUN_FAILED
    print(runtime_needs(args.names))
    return EXIT_OK
