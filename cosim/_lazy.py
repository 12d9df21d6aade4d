"""Names a package exports from its modules, imported on first use (PEP 562), and names a module kept for what
moved elsewhere.

``import cosim`` then costs nothing: the command line's ``params`` and the sweep workers import
only the modules they use.
"""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["exports", "moved"]


def exports(package: str, names: Mapping[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for ``package``, giving each of ``names`` from its module.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    names : mapping
        Exported name -> the module that defines it, relative to ``package`` (``"engine.session"``).
    """

    def getattr_(name: str) -> Any:
        module = names.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(f"{package}.{module}"), name)

    def dir_() -> list[str]:
        return sorted(names)

    return getattr_, dir_


def moved(module: str, names: Mapping[str, str]) -> Callable[[str], Any]:
    """``__getattr__`` for the deprecated ``module``, whose ``names`` live elsewhere now: each gives the object at its
    new place (``"cosim.engine.stepping.Stepping"``) with a :class:`DeprecationWarning` naming that place."""

    def getattr_(name: str) -> Any:
        where = names.get(name)
        if where is None:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        home, _, new = where.rpartition(".")
        warnings.warn(f"{module}.{name} is deprecated: use {where}", DeprecationWarning, stacklevel=2)
        return getattr(importlib.import_module(home), new)

    return getattr_
