"""The engine's co-simulation algorithms: what one is (:mod:`.base`), the engine's own, and their names.

A co-simulation algorithm is a :class:`Scheme` (``base.py``): the calling order of one macro step, whether
it solves algebraic loops, and what it needs of the FMUs. The engine's own are one module each,
:mod:`.gauss_seidel` and :mod:`.jacobi`, and :data:`ALGORITHMS` is the one place their names are written:
the CLI's ``--algorithm`` choices, :class:`~cosim.engine.options.RunOptions`, the sweeps and the batch engine
take them from here. A new algorithm is a module with a :class:`Scheme` subclass and one entry in
:data:`ALGORITHMS`; a run may also be given a scheme instance of its own (``RunOptions(algorithm=MyScheme())``)
without registering it. How a run steps an algorithm over its grid (fixed steps or step doubling) is
:mod:`cosim.engine.stepping`.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from ...errors import OptionsError
from .base import Entry, MacroStep, Scheme, SingleStep, span
from .gauss_seidel import GaussSeidel
from .jacobi import Jacobi

__all__ = ["ALGORITHMS", "DEFAULT_ALGORITHM", "Entry", "GaussSeidel", "Jacobi", "MacroStep", "Scheme", "SingleStep",
           "scheme_name", "scheme_of", "span"]

ALGORITHMS: Mapping[str, type[Scheme]] = MappingProxyType({cls.name: cls for cls in (GaussSeidel, Jacobi)})
"""The engine's algorithms by name: what ``--algorithm`` offers, and the one place their names are written."""
DEFAULT_ALGORITHM = GaussSeidel.name


def scheme_of(algorithm: str | Scheme) -> Scheme:
    """The scheme a run's ``algorithm`` option names (a name of :data:`ALGORITHMS`, or a scheme itself).

    Raises
    ------
    OptionsError
        An unknown name.
    """
    if isinstance(algorithm, Scheme):
        return algorithm
    cls = ALGORITHMS.get(algorithm)
    if cls is None:
        raise OptionsError(f"algorithm {algorithm!r} is unknown; use {' or '.join(ALGORITHMS)}")
    return cls()


def scheme_name(algorithm: str | Scheme) -> str:
    """The name of a run's ``algorithm`` option (a name, or a scheme's :attr:`Scheme.name`)."""
    return algorithm if isinstance(algorithm, str) else algorithm.name
