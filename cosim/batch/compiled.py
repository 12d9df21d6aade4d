"""The model core's kernels compiled by numba: the very functions of :mod:`fmus.core`, not a copy.

Each kernel of ``fmus.core.plant.KERNELS``, ``controller.KERNELS``, ``trajectory.KERNELS`` and ``wind.KERNELS`` (and
the rotation and the mixer they call), and the mission's (:mod:`cosim.quadrotor.mission_kernel`), is
compiled in nopython mode. A kernel calls others through
its module's globals; the compiled one is given a copy of those globals in which every callee is its
compiled version and every record class (:func:`fmus.core.records.record`) its named-tuple twin, so
the code object, and with it every operation in its order, is the core's.

Compiled code is cached on disk (numba's ``cache=True``) in a folder named after the core's sources
and the numba version (:func:`cache_folder`): an edit of any core module compiles afresh, as the
cache of a caller would otherwise keep a callee's old code. Floating point follows IEEE 754 without
fast-math contraction, so the compiled kernels return the same bits as the Python ones
(tests/test_batch.py).
"""

from __future__ import annotations

import hashlib
import os
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numba

from fmus.core import controller, layout, mixer, plant, records, rotation, trajectory, wind

from ..quadrotor import mission_kernel

__all__ = ["JIT", "cache_folder", "compiled_kernels"]

JIT: dict[str, Any] = {"cache": True, "error_model": "numpy", "fastmath": False}
"""numba's options for every compiled function of the batch engine: IEEE arithmetic, NaN for 0/0."""

_SOURCES = (layout, records, rotation, mixer, plant, controller, trajectory, wind, mission_kernel)


def cache_folder() -> Path:
    """Where compiled code is kept: ``$QUADFMU_CACHE`` or ``~/.cache/quadrotor-fmi``, then a folder per
    digest of the core's sources, of this module and :mod:`cosim.batch.kernel`, and of the numba version."""
    digest = hashlib.sha256(numba.__version__.encode())
    here = Path(__file__).resolve().parent
    for path in [Path(m.__file__) for m in _SOURCES] + [here / "compiled.py", here / "kernel.py"]:
        digest.update(path.read_bytes())
    root = Path(os.environ.get("QUADFMU_CACHE") or Path.home() / ".cache" / "quadrotor-fmi")
    return root / f"numba-{digest.hexdigest()[:16]}"


def _compile(func: Callable, done: dict[Callable, Any]) -> Any:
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
    return numba.njit(inline="always", **JIT)(clone)


def compiled_kernels() -> types.SimpleNamespace:
    """Every kernel of the core, compiled, by ``<module>_<name>`` (``plant_rates``, ``controller_hold``...)."""
    numba.config.CACHE_DIR = str(cache_folder())
    done: dict[Callable, Any] = {}  # the core's function -> its compiled version; callees come first
    out: dict[str, Any] = {}
    chains = (("rotation", (rotation.trig, rotation.matrix, rotation.rotation, rotation.body_velocity,
                            rotation.cos_tilt)),
              ("mixer", (mixer.controls, mixer.speeds_sq)), ("plant", plant.KERNELS),
              ("controller", controller.KERNELS), ("trajectory", trajectory.KERNELS), ("wind", wind.KERNELS),
              ("mission", mission_kernel.KERNELS))
    for module, kernels in chains:
        for func in kernels:
            done[func] = out[f"{module}_{func.__name__}"] = _compile(func, done)
    return types.SimpleNamespace(**out)
