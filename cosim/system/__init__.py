"""The system: components, connections and parameters, as an SSP file describes them, and their checks.

* :mod:`~cosim.system.model`: :class:`System`, :class:`Component`, :class:`Connection`;
* :mod:`~cosim.system.ssp`: :func:`read_ssp` and :func:`write_ssp`;
* :mod:`~cosim.system.units`: connector units and the conversion on each connection;
* :mod:`~cosim.system.checks`: every problem of a system before it runs;
* :mod:`~cosim.system.graph`: the order of stepping and initialisation, and algebraic loops;
* :mod:`~cosim.system.settings`: ``comp.param=value`` as the command line writes it.
"""

from .checks import check_system
from .model import Component, Connection, System
from .ssp import read_ssp, write_ssp

__all__ = ["Component", "Connection", "System", "check_system", "read_ssp", "write_ssp"]
