"""The ``quadfmu`` command line: one module per command, each with ``add(subparsers)`` and ``run(args)``.

Exit codes: 0 when the work completed (or an FMU ended the run, as it may), 1 when a run diverged or
failed, 2 for bad input (refused before anything runs), 130 when interrupted.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from ..errors import UsageError
from . import animate, build, check, export, linearize, params, reference, simulate, sweep
from .arguments import check_paths, check_times, with_negative_values
from .common import EXIT_USAGE

__all__ = ["COMMANDS", "main", "parser"]

COMMANDS = (reference, build, check, simulate, animate, sweep, linearize, export, params)


class _Parser(argparse.ArgumentParser):
    """A parser that takes an option only by its whole name: with argparse's abbreviations,
    ``export-ssp --fmu plant=x.fmu`` was read as ``--fmu-dir plant=x.fmu`` and built FMUs into that folder.
    The commands' parsers are made of this class too (``add_subparsers`` makes them of its parser's)."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)


def parser() -> argparse.ArgumentParser:
    """The parser of every command."""
    top = _Parser(
        prog="quadfmu",
        description="Quadrotor with blade flapping and adaptive backstepping control: runs and FMUs.")
    sub = top.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add(sub)
    return top


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``quadfmu``; returns the exit code (0 ok, 1 run failed or diverged, 2 bad input, 130 interrupted)."""
    args = parser().parse_args(with_negative_values(sys.argv[1:] if argv is None else argv))
    try:
        try:
            check_times(args)
            check_paths(args)
        except ValueError as exc:
            raise UsageError(str(exc)) from None
        return args.func(args)
    except UsageError as exc:
        print(f"quadfmu {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
