"""The batch engine: thousands of vehicles of the default system at once, compiled, equal run by run to the FMU route.

* :mod:`~cosim.batch.compiled`: the model core's kernels compiled by numba (the core's own functions);
* :mod:`~cosim.batch.kernel`: the flight loop of a chunk of vehicles, in parallel;
* :mod:`~cosim.batch.fleet`: vehicles' parameters as arrays, and the kernel's results as the FMU route's summaries;
* :mod:`~cosim.batch.engine`: :func:`fly_vehicles`, what a sweep calls, and the checks of what the engine supports.
"""

from .._lazy import exports

_EXPORTS = {"fly_vehicles": "engine", "unsupported": "engine", "supports": "fleet", "Fleet": "fleet"}
__getattr__, __dir__ = exports(__name__, _EXPORTS)
__all__ = sorted(_EXPORTS)
