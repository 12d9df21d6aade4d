"""A lock between processes on one machine, on every system: a file locked by PyPI's filelock (``flock`` on POSIX,
``msvcrt.locking`` on Windows), freed by the system when its holder dies."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from filelock import FileLock

__all__ = ["exclusive"]


@contextmanager
def exclusive(path: Path) -> Iterator[None]:
    """The block run by one holder of the lock file ``path`` at a time, across processes and threads (each
    call opens the file anew)."""
    with FileLock(str(path), thread_local=False):
        yield
