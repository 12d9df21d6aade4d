"""Archives that stay inside themselves: one check and one extraction for FMUs and SSPs.

An entry is refused when its name is absolute (``/x``, ``C:x``), has a ``..`` component, or is
a symbolic link (a zip entry whose mode says link). Paths are compared by their resolved
components (:func:`inside`), never as strings, so ``/tmp/a-b`` is not taken to lie inside
``/tmp/a``.
"""

from __future__ import annotations

import stat
import zipfile
from pathlib import Path, PurePosixPath

__all__ = ["ArchiveError", "inside", "safe_extract", "unsafe_entry"]


class ArchiveError(ValueError):
    """An archive entry that would reach outside the folder it is extracted into."""


def inside(base: Path, target: Path) -> bool:
    """Whether ``target`` lies in ``base``, both resolved (links followed), compared by components."""
    return Path(target).resolve().is_relative_to(Path(base).resolve())


def unsafe_entry(info: zipfile.ZipInfo) -> str | None:
    """Why the entry must not be extracted, or ``None`` when it is safe."""
    name = info.filename.replace("\\", "/")
    parts = PurePosixPath(name).parts
    if name.startswith("/") or (parts and ":" in parts[0]):
        return "an absolute path"
    if ".." in parts:
        return "a path with '..'"
    if stat.S_ISLNK(info.external_attr >> 16):
        return "a symbolic link"
    return None


def safe_extract(archive: Path, dest: Path, what: str) -> None:
    """Extract every entry of ``archive`` into ``dest`` after checking them all.

    Raises
    ------
    ArchiveError
        ``"<what>: refused: the archive entry 'x' is a symbolic link"`` and the like; nothing is
        extracted then.
    zipfile.BadZipFile
        Not a zip archive.
    """
    with zipfile.ZipFile(archive) as zf:
        for info in zf.infolist():
            reason = unsafe_entry(info)
            if reason:
                raise ArchiveError(f"{what}: refused: the archive entry {info.filename!r} is {reason}, "
                                   "outside the extraction folder")
        zf.extractall(dest)
