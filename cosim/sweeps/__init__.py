"""Parameter sweeps and Monte Carlo: many runs of one system in long-lived worker processes.

* :mod:`~cosim.sweeps.spec`: grids, random samples and the plan of runs;
* :mod:`~cosim.sweeps.runs`: :func:`sweep`, ``runs.csv``'s columns and ``sweep.json``;
* :mod:`~cosim.sweeps.workers`: the worker processes; :mod:`~cosim.sweeps.pool` and
  :mod:`~cosim.sweeps.cluster`: where they run (locally, or on Dask);
* :mod:`~cosim.sweeps.table`: ``runs.csv``, appended as runs finish; :mod:`~cosim.sweeps.plots`.
"""

from .._lazy import exports

_EXPORTS = {"parse_grid": "spec", "parse_sample": "spec", "plan": "spec", "COLUMNS": "runs",
            "SweepResult": "runs", "columns": "runs", "result_values": "runs", "sweep": "runs", "Job": "workers",
            "WorkerProcess": "workers"}
__getattr__, __dir__ = exports(__name__, _EXPORTS)
__all__ = sorted(_EXPORTS)
