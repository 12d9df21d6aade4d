"""The model core's kernels compiled by numba: the very functions of :mod:`fmus.core`, not a copy.

Each kernel of ``fmus.core.plant.KERNELS``, ``controller.KERNELS``, ``trajectory.KERNELS`` and ``wind.KERNELS`` (and
the rotation and the mixer they call), and the mission's (:mod:`cosim.quadrotor.mission_kernel`), is
compiled in nopython mode. A kernel calls others through
its module's globals; the compiled one is given a copy of those globals in which every callee is its
compiled version and every record class (:func:`fmus.core.records.record`) its named-tuple twin, so
the code object, and with it every operation in its order, is the core's.

Each kernel is its own numba function, inlined by LLVM into its callers (``forceinline``, :data:`INNER`),
not by numba: numba's own inlining copies a callee's IR into every call site before typing, and took 80 s
to compile the flight loop where LLVM takes a few. The kernels have no Python wrappers, which cost as much
again to compile; :func:`compiled_kernels` gives them for tests that call a kernel from Python.

Compiled code is cached on disk (numba's ``cache=True``) in a folder named after the core's sources
and the numba version (:func:`cache_folder`): an edit of any core module compiles afresh, as the
cache of a caller would otherwise keep a callee's old code; an upgrade that leaves them alone keeps it.
Inside that folder the files do not depend on where the sources are (:class:`KernelLocator`), so a second
clone, a new virtual environment or an install at another prefix finds the code compiled by the first.
Floating point follows IEEE 754 without fast-math contraction, so the compiled kernels return the same
bits as the Python ones (tests/test_batch.py).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import time
import types
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numba
from numba.core import caching

from fmus.core import controller, layout, mixer, plant, records, rotation, trajectory, wind

from .._filelock import exclusive
from ..quadrotor import mission_kernel

__all__ = ["INNER", "JIT", "KernelLocator", "cache_folder", "compiled_kernels", "compiling", "jit"]

JIT: dict[str, Any] = {"cache": True, "error_model": "numpy", "fastmath": False}
"""numba's options for every compiled function of the batch engine: IEEE arithmetic, NaN for 0/0."""

INNER: dict[str, Any] = {**JIT, "forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True}
"""The options of a function that only compiled code calls: inlined by LLVM wherever it is called, and
no wrappers for Python or C (which the entry points alone need)."""

_SOURCES = (layout, records, rotation, mixer, plant, controller, trajectory, wind, mission_kernel)


def cache_folder() -> Path:
    """Where compiled code is kept: ``$QUADFMU_CACHE`` or ``~/.cache/quadrotor-fmi``, then a folder per
    digest of the core's sources, of this module and :mod:`cosim.batch.kernel`, and of the numba version."""
    digest = hashlib.sha256(numba.__version__.encode())
    here = Path(__file__).resolve().parent
    for path in [Path(m.__file__) for m in _SOURCES] + [here / "compiled.py", here / "kernel.py"]:
        digest.update(path.read_bytes())
    return _root() / f"numba-{digest.hexdigest()[:16]}"


def _root() -> Path:
    return Path(os.environ.get("QUADFMU_CACHE") or Path.home() / ".cache" / "quadrotor-fmi")


_LAST = "batch-compile.json"
"""The file, in the cache's root, that keeps how long the last compile took on this machine."""


@contextmanager
def compiling(notify: Callable[[str], object] | None) -> Iterator[None]:
    """Around the entry points' first calls: when this version's kernels are not in the cache yet, say so
    through ``notify`` with how long the last compile took on this machine, and keep how long this one takes.

    A version is marked compiled once its entry points have compiled (``compiled.json`` in its folder).
    One process at a time compiles a version (a lock in its folder, where the system has ``fcntl``): the
    others, a Dask cluster's workers or two sweeps started together, wait and then load what it wrote."""
    folder = cache_folder()
    mark = folder / "compiled.json"
    if mark.is_file():
        yield
        return
    if notify is not None:
        try:
            last = json.loads((_root() / _LAST).read_text())["seconds"]
            took = f"the last compile on this machine took {last:.0f} s"
        except (OSError, ValueError, KeyError, TypeError):
            took = "about 15 s on a 2-core machine"
        notify(f"compiling the batch engine's kernels, once for this version ({took})")
    folder.mkdir(parents=True, exist_ok=True)
    with exclusive(folder / "compile.lock"):
        if mark.is_file():  # compiled by another process while this one waited: loaded from the cache
            yield
            return
        started = time.perf_counter()
        yield
        record = {"seconds": round(time.perf_counter() - started, 2), "numba": numba.__version__,
                  "folder": folder.name, "when": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        for path in (mark, _root() / _LAST):
            path.write_text(json.dumps(record) + "\n", encoding="utf-8")


class KernelLocator(caching.UserProvidedCacheLocator):
    """numba's locator of a function's cache under ``numba.config.CACHE_DIR``, less the sources' place on disk.

    numba names the folder of a source file's cache by a digest of the file's absolute folder, so the same
    sources at another path would compile again. The folder here is :func:`cache_folder`'s, named by the
    sources themselves, and its subfolder the source's package (``core``, ``batch``, ``quadrotor``), whose file
    names do not clash. numba still keys each entry by the function's bytecode and checks the file's contents.
    """

    def __init__(self, py_func: Callable, py_file: str) -> None:
        super().__init__(py_func, py_file)
        self._cache_path = os.path.join(numba.config.CACHE_DIR, Path(py_file).parent.name)


@contextmanager
def _cached_in(folder: Path) -> Iterator[None]:
    """numba's cache set to ``folder`` and :class:`KernelLocator` for the functions decorated in the block only.

    Raises OSError, naming the folder and ``QUADFMU_CACHE``, where ``folder`` cannot be written (numba would
    refuse each function with no locator)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError as exc:
        raise OSError(f"the batch engine's compile cache {folder} cannot be written ({exc.strerror or exc}); "
                      "set QUADFMU_CACHE to a folder that can be") from None
    saved = numba.config.CACHE_DIR, numba.config.CACHE_LOCATOR_CLASSES
    numba.config.CACHE_DIR = str(folder)
    numba.config.CACHE_LOCATOR_CLASSES = f"{__name__}.{KernelLocator.__name__}"
    try:
        yield
    finally:
        numba.config.CACHE_DIR, numba.config.CACHE_LOCATOR_CLASSES = saved


def jit(**options: Any) -> Callable[[Callable], Any]:
    """``numba.njit(**options)``, cached in :func:`cache_folder` by :class:`KernelLocator` (the flight loop's)."""
    def decorate(func: Callable) -> Any:
        with _cached_in(cache_folder()):
            return numba.njit(**options)(func)
    return decorate


def _compile(func: Callable, done: dict[Callable, Any], options: dict[str, Any]) -> Any:
    """``func`` compiled, each global it calls that is a kernel compiled already (a key of ``done``, by
    identity) replaced by its compiled version, and each record class it builds by the record's twin."""
    scope = dict(func.__globals__)
    for name in func.__code__.co_names:
        callee = scope.get(name)
        if isinstance(callee, type) and hasattr(callee, "compiled"):
            scope[name] = callee.compiled
        elif callable(callee) and callee in done:
            scope[name] = done[callee]
    clone = types.FunctionType(func.__code__, scope, func.__name__, func.__defaults__, func.__closure__)
    clone.__module__, clone.__qualname__, clone.__doc__ = func.__module__, func.__qualname__, func.__doc__
    return numba.njit(**options)(clone)


def compiled_kernels(callable_from_python: bool = False) -> types.SimpleNamespace:
    """Every kernel of the core, compiled, by ``<module>_<name>`` (``plant_rates``, ``controller_hold``...).

    The flight loop's kernels (:data:`INNER`) can be called from compiled code only. With
    ``callable_from_python`` they are compiled apart, with wrappers, into their own cache folder, for tests.
    """
    folder = cache_folder()
    with _cached_in(folder / "python" if callable_from_python else folder):
        return _compiled(JIT if callable_from_python else INNER)


def _compiled(options: dict[str, Any]) -> types.SimpleNamespace:
    done: dict[Callable, Any] = {}  # the core's function -> its compiled version; callees come first
    out: dict[str, Any] = {}
    chains = (("rotation", (rotation.trig, rotation.matrix, rotation.rotation, rotation.body_velocity,
                            rotation.cos_tilt)),
              ("mixer", (mixer.controls, mixer.speeds_sq)), ("plant", plant.KERNELS),
              ("controller", controller.KERNELS), ("trajectory", trajectory.KERNELS), ("wind", wind.KERNELS),
              ("mission", mission_kernel.KERNELS))
    for module, kernels in chains:
        for func in kernels:
            done[func] = out[f"{module}_{func.__name__}"] = _compile(func, done, options)
    return types.SimpleNamespace(**out)
