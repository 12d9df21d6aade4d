"""Co-simulation of FMI 2.0 and 3.0 co-simulation FMUs, and the quadrotor application built on it.

The engine's public API, importable from here::

    from cosim import Session, simulate, RunOptions, System, Component, Connection, read_ssp, write_ssp

The rooms, from the bottom up (each imports only from the rooms below it):

* :mod:`cosim.errors`: every error, on one base class, and how a run ends (:class:`Outcome`);
* :mod:`cosim.fmi`: FMU files and the components of FMI 2.0 and 3.0;
* :mod:`cosim.system`: systems, SSP files, units, checks, the dependency graph;
* :mod:`cosim.observe`: observers of a run (results, the non-finite guard, progress);
* :mod:`cosim.engine`: runs and sessions;
* :mod:`cosim.hosts`: running FMUs in hosts that are not Python (fmusim, the project's C host);
* :mod:`cosim.quadrotor`: the paper's application (its FMUs, system, mission observer, reference
  run, plots, linearisation), which the engine never imports;
* :mod:`cosim.sweeps`: parameter sweeps in long-lived worker processes;
* :mod:`cosim.cli`: the ``quadfmu`` command line, one module per command.
"""

from ._lazy import exports

_EXPORTS = {
    "Session": "engine.session", "simulate": "engine.session", "POLICIES": "engine.session", "Run": "engine.result",
    "RunOptions": "engine.options", "ALGORITHMS": "engine.options", "GENERIC_FIELDS": "engine.options",
    "System": "system.model", "Component": "system.model", "Connection": "system.model",
    "read_ssp": "system.ssp", "write_ssp": "system.ssp", "check_system": "system.checks",
    "open_fmu": "fmi.loader", "inspect_fmu": "fmi.loader",
    "Observer": "observe.protocol", "ObserverSpec": "observe.protocol", "read_csv": "observe.recorder",
    "CosimError": "errors", "FmiError": "errors", "FmuLoadError": "errors", "OptionsError": "errors",
    "Outcome": "errors", "Problem": "errors", "RunEnded": "errors", "SessionError": "errors", "SspError": "errors",
    "SystemCheckError": "errors",
}
__getattr__, __dir__ = exports(__name__, _EXPORTS)
__all__ = sorted(_EXPORTS)
