"""Names a package exports from its modules, imported on first use (PEP 562).

``import cosim`` then costs nothing: the command line's ``params`` and the sweep workers import
only the modules they use.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["exports"]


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
