"""Archives that stay inside themselves, and one extraction per FMU file per process.

An entry is refused when its name is absolute (``/x``, ``C:x``), has a ``..`` component, or is
a symbolic link (a zip entry whose mode says link). Paths are compared by their resolved
components (:func:`inside`), never as strings, so ``/tmp/a-b`` is not taken to lie inside
``/tmp/a``.

:class:`ExtractionCache` keeps each FMU extracted once per process, keyed by the SHA-256 digest of
its bytes. A binary that runs Python code (pythonfmu's) cannot be unloaded: every fresh extraction
of it, at a new path, would map one more copy for the rest of the process. With the cache, the
hundredth session of a file loads the binary from the same path as the first, which the dynamic
loader maps once. The process is the cache's natural scope, so :data:`EXTRACTIONS` is the one
cache of the process; its folder is removed when the process exits.
"""

from __future__ import annotations

import atexit
import hashlib
import os
import shutil
import stat
import tempfile
import threading
import zipfile
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from ..errors import ArchiveError

__all__ = ["EXTRACTIONS", "ExtractionCache", "Lease", "file_digest", "inside", "safe_extract", "unsafe_entry"]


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


def file_digest(path: Path) -> str:
    """SHA-256 of a file's bytes, as hex."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


@dataclass(frozen=True)
class Lease:
    """An extraction folder held by one FMU instance; give it back with :meth:`ExtractionCache.release`."""

    folder: Path
    digest: str
    slot: int


class ExtractionCache:
    """FMU files extracted once per process, by digest, into folders that live as long as the cache.

    Instances of one FMU share its folder (slot 0), as FMI allows unless the FMU declares
    ``canBeInstantiatedOnlyOncePerProcess``: an *exclusive* lease then takes a slot no live
    instance holds, a folder (and so a loaded binary) of its own; slots are reused once released.

    Parameters
    ----------
    root : Path, optional
        Where the folders go; default a new temporary folder, made on first use and removed at exit.
    """

    def __init__(self, root: Path | None = None) -> None:
        self._root = root
        self._lock = threading.Lock()
        self._digests: dict[tuple, str] = {}  # (path, device, inode, size, mtime) -> digest
        self._folders: dict[tuple[str, int], Path] = {}  # (digest, slot) -> extracted folder
        self._held: dict[tuple[str, int], int] = {}  # (digest, slot) -> live leases

    @property
    def root(self) -> Path:
        """The folder that holds every extraction (made on first use)."""
        if self._root is None:
            self._root = Path(tempfile.mkdtemp(prefix="quadfmu-fmus-"))
            atexit.register(self.remove)
        self._root.mkdir(parents=True, exist_ok=True)
        return self._root

    def remove(self) -> None:
        """Remove every extracted folder (the process is ending: binaries already loaded stay mapped)."""
        with self._lock:
            if self._root is not None:
                shutil.rmtree(self._root, ignore_errors=True)
            self._folders.clear()
            self._held.clear()

    def digest(self, path: Path) -> str:
        """The file's digest, computed once per version of the file (its inode, size and time)."""
        st = os.stat(path)
        key = (str(Path(path).resolve()), st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns)
        found = self._digests.get(key)
        if found is None:
            found = self._digests[key] = file_digest(path)
        return found

    def lease(self, path: Path, what: str, exclusive: bool = False) -> Lease:
        """The extracted folder of the FMU file ``path``, extracting it the first time.

        Raises
        ------
        ArchiveError, zipfile.BadZipFile
            As :func:`safe_extract`; nothing is left behind then.
        """
        digest = self.digest(path)
        with self._lock:
            slot = 0
            while exclusive and self._held.get((digest, slot), 0):
                slot += 1
            key = (digest, slot)
            folder = self._folders.get(key)
            if folder is None or not folder.is_dir():
                folder = self.root / (digest[:16] + (f"-{slot}" if slot else ""))
                partial = folder.with_name(folder.name + ".partial")
                shutil.rmtree(partial, ignore_errors=True)
                try:
                    safe_extract(path, partial, what)
                except BaseException:
                    shutil.rmtree(partial, ignore_errors=True)
                    raise
                shutil.rmtree(folder, ignore_errors=True)
                partial.rename(folder)
                self._folders[key] = folder
            self._held[key] = self._held.get(key, 0) + 1
            return Lease(folder, digest, slot)

    def release(self, lease: Lease) -> None:
        """Give a lease back; the folder stays for the next instance of the same file."""
        with self._lock:
            key = (lease.digest, lease.slot)
            self._held[key] = max(0, self._held.get(key, 0) - 1)

    def extractions(self) -> int:
        """How many folders the cache has extracted (one per file and slot)."""
        return len(self._folders)


EXTRACTIONS = ExtractionCache()
"""The process's extraction cache (see the module docstring)."""
