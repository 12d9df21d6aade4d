"""The system: components, connections and parameters, as an SSP file describes them, and their checks.

* :mod:`~cosim.system.model`: :class:`System`, :class:`Component`, :class:`Connection`;
* :mod:`~cosim.system.ssp`: :func:`read_ssp` and :func:`write_ssp`;
* :mod:`~cosim.system.lone`: :func:`read_system`, which also takes an FMU file alone;
* :mod:`~cosim.system.units`: connector units and the conversion on each connection;
* :mod:`~cosim.system.checks`: every problem of a system before it runs;
* :mod:`~cosim.system.graph`: the order of stepping and initialisation, and algebraic loops;
* :mod:`~cosim.system.settings`: ``comp.param=value`` as the command line writes it.
"""

from .._lazy import exports

_EXPORTS = {"check_system": "checks", "Component": "model", "Connection": "model", "System": "model",
            "read_ssp": "ssp", "read_system": "lone", "write_ssp": "ssp"}
__all__ = sorted(_EXPORTS)  # imported on first use

__getattr__, __dir__ = exports(__name__, _EXPORTS)
