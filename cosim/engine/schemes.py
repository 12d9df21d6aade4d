"""The engine's co-simulation algorithms by name: the one place their names are written.

The CLI's ``--algorithm`` choices, :class:`~cosim.engine.options.RunOptions`, the sweeps and the
batch engine take the names from here. A new algorithm is a module with a
:class:`~cosim.engine.schedule.Scheme` subclass and one entry in :data:`ALGORITHMS`; a run may also be
given a scheme instance of its own (``RunOptions(algorithm=MyScheme())``) without registering it.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from ..errors import OptionsError
from .gauss_seidel import GaussSeidel
from .jacobi import Jacobi
from .schedule import Scheme

__all__ = ["ALGORITHMS", "DEFAULT_ALGORITHM", "scheme_name", "scheme_of"]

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
    """The name of a run's ``algorithm`` option (a name, or a scheme's :attr:`~cosim.engine.schedule.Scheme.name`)."""
    return algorithm if isinstance(algorithm, str) else algorithm.name
