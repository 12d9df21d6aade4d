"""The paper's quadrotor on the engine: its FMUs, its system, its mission observer, its reference run,
its plots and its linearisation. The engine never imports this room.

* :mod:`~cosim.quadrotor.build`: the project's FMUs, one per component, built on demand into a cache;
* :mod:`~cosim.quadrotor.system`: the default system (trajectory -> controller <-> plant) and its parameters;
* :mod:`~cosim.quadrotor.mission`: the mission's metrics and guards, an observer of any run;
* :mod:`~cosim.quadrotor.reference`: the monolithic continuous-time reference run;
* :mod:`~cosim.quadrotor.plots`: the plots of a run;
* :mod:`~cosim.quadrotor.linear`: python-control models, trim, linearisation, margins (an FMU's
  linearisation through its interface is :mod:`cosim.analysis.fmu_linear`).
"""

from .._lazy import exports

_EXPORTS = {
    "cache_dir": "build", "default_fmus": "build",
    "COMPONENTS": "system", "default_parameters": "system", "default_system": "system", "quadrotor_system": "system",
    "MISSION": "mission", "MissionGuards": "mission", "MissionMetrics": "mission", "MissionObserver": "mission",
    "IVP_METHODS": "reference", "run_reference": "reference",
    "plot_run": "plots",
}
__getattr__, __dir__ = exports(__name__, _EXPORTS)
__all__ = sorted(_EXPORTS)
