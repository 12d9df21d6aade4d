"""The FMI layer: co-simulation FMUs of FMI 2.0 and 3.0 as components the engine can step.

* :mod:`~cosim.fmi.loader`: :func:`inspect_fmu` checks a file and reads its model description,
  :func:`open_fmu` makes the component of its version;
* :mod:`~cosim.fmi.base`: :class:`FmuComponent`, the version-free life cycle, values and states;
  :mod:`~cosim.fmi.fmi2` and :mod:`~cosim.fmi.fmi3`: the two adapters, side by side;
* :mod:`~cosim.fmi.ports`: batched transfers; :mod:`~cosim.fmi.kinds`: the kinds values move as;
* :mod:`~cosim.fmi.archive`: safe extraction and the process's extraction cache.
"""

from .base import FmuComponent
from .fmi2 import Fmi2Component, LogRouter
from .fmi3 import Fmi3Component
from .kinds import kind, transfer_type, unsupported
from .loader import inspect_fmu, open_fmu

__all__ = ["Fmi2Component", "Fmi3Component", "FmuComponent", "LogRouter", "inspect_fmu", "kind", "open_fmu",
           "transfer_type", "unsupported"]
