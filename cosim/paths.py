"""Checks of the command line's path arguments, before any work: one clear message per bad path."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["input_file", "output_file", "output_folder"]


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
