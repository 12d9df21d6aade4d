"""Checks of the command line's arguments before any work: paths and times, one clear message each.

A subcommand declares its path arguments in its defaults as ``paths={dest: (kind, flag)}``, the kind
being ``in`` (a file to read), ``file`` (a file to write) or ``folder`` (a folder to write into).
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from pathlib import Path

__all__ = ["check_paths", "check_times", "input_file", "output_file", "output_folder", "with_negative_values"]

_POSITIVE_TIMES = ("step", "stop", "output_interval", "step_timeout", "timeout")


def check_times(args: argparse.Namespace) -> None:
    """The time arguments the command has must be > 0 s (checked before any FMU is built or loaded).

    Raises
    ------
    ValueError
        ``"step = -0.001 s is invalid: expected > 0 s"`` and the like.
    """
    for dest in _POSITIVE_TIMES:
        value = getattr(args, dest, None)
        if value is not None and not value > 0.0:
            raise ValueError(f"{dest.replace('_', ' ')} = {value!r} s is invalid: expected > 0 s")


def check_paths(args: argparse.Namespace) -> None:
    """Every path argument the command declares, checked by its kind (raises ValueError)."""
    check = {"in": input_file, "file": output_file, "folder": output_folder}
    for dest, (kind, flag) in getattr(args, "paths", {}).items():
        value = getattr(args, dest, None)
        for path in value if isinstance(value, list) else [value]:
            if path is not None:
                check[kind](path, flag)


def with_negative_values(argv: Sequence[str]) -> list[str]:
    """``--step -1e-3`` as ``--step=-1e-3``: argparse reads a value like -1e-3 as an unknown option."""
    out: list[str] = []
    for token in argv:
        if out and out[-1].startswith("--") and "=" not in out[-1] and token.startswith("-") and _is_number(token):
            out[-1] = f"{out[-1]}={token}"
        else:
            out.append(token)
    return out


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def output_folder(path: Path, flag: str) -> Path:
    """A folder to write into: created with its parents if missing.

    Raises
    ------
    ValueError
        ``"<flag> <path>: ..."`` when it is a file, cannot be created, or cannot be written.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{flag} {path}: exists and is not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"{flag} {path}: cannot create the folder ({exc.strerror or exc})") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise ValueError(f"{flag} {path}: the folder is not writable")
    return path


def output_file(path: Path, flag: str) -> Path:
    """A file to write: not a folder, its folder created if missing and writable."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{flag} {path}: is a folder, expected a file name")
    output_folder(path.parent, f"{flag} {path}: its folder")
    return path


def input_file(path: Path, flag: str) -> Path:
    """A file to read: it exists, is a file and is readable."""
    path = Path(path)
    if not path.exists():
        raise ValueError(f"{flag} {path}: no such file")
    if not path.is_file():
        raise ValueError(f"{flag} {path}: is not a file")
    if not os.access(path, os.R_OK):
        raise ValueError(f"{flag} {path}: cannot be read")
    return path
