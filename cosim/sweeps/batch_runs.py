"""A sweep's runs on the batch engine (:mod:`cosim.batch`): chunks of vehicles, here or on Dask workers.

Each run's parameter values are checked as the FMU route checks them (the model descriptions'
types and ranges, the parameter classes' bounds): a run they refuse is ``refused`` with the same
message, and is not flown. The others are flown in chunks, in index order; ``on_row`` gets each
run's summary as its chunk ends, so the table and the progress bar move chunk by chunk and an
interrupted sweep keeps every chunk it finished.

* **Here**: chunks of :data:`CHUNK` vehicles, each flown by all the cores (numba's threads; ``workers``
  sets how many).
* **Dask** (``scheduler`` or ``dask_local``): the vehicles split into one chunk per Dask worker, each
  flown there; a worker compiles the engine on its first chunk, or loads it from its cache.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..engine.grid import time_grid
from ..errors import MissingExtra, OptionsError, SweepError
from ..system.model import Component, System
from .workers import Job

__all__ = ["CHUNK", "BatchSweep", "check_batch", "plan_vehicles", "run_batch"]

CHUNK = 256
"""Vehicles per chunk on the local machine."""


@dataclass(frozen=True)
class BatchSweep:
    """A sweep the batch engine can fly: its system, the components' model descriptions and its grid [s]."""

    system: System
    mds: Mapping[str, Any]
    start: float
    step: float
    steps: int
    max_tilt_deg: float  # the mission's guards, as its observer has them
    box: float


def check_batch(ssp: Path, names: Sequence[str], algorithm: str, stop: float, step: float,
                observers: Sequence[Any] = ()) -> BatchSweep:
    """Check, before anything is written, that the batch engine can fly this sweep.

    The batch loop computes the mission's observer (:class:`~cosim.quadrotor.mission.MissionGuards`) and
    no other: ``observers`` must be that one, whose guards it then applies.

    Raises
    ------
    SweepError
        numba missing, a stop time that is not a whole number of steps, other observers, or a system or
        parameter the batch engine cannot fly (the message says why and points to ``--engine fmu``).
    """
    from ..quadrotor.mission import MissionGuards

    try:
        import numba  # noqa: F401  (the batch extra; cosim.batch imports it)
    except ImportError:
        raise MissingExtra("sweeps on the batch engine", "batch") from None
    from ..batch.engine import refusals
    from ..fmi.loader import inspect_fmu
    from ..system.ssp import read_ssp

    system, extracted = read_ssp(Path(ssp))
    try:  # the model descriptions are all the checks and the plan read of the FMUs
        mds = {n: inspect_fmu(n, c.source) for n, c in system.components.items()}
    finally:
        if extracted is not None:
            shutil.rmtree(extracted, ignore_errors=True)
    try:
        steps, _ = time_grid(system.start, stop, step, step)
    except OptionsError as exc:
        raise SweepError(str(exc)) from None
    why = refusals(system, mds, names, algorithm)
    if why:
        raise SweepError("; ".join(why))
    if len(observers) != 1 or not isinstance(observers[0], MissionGuards):
        raise SweepError("the batch engine computes the mission's observer (MissionGuards) and no other, "
                         f"not {[getattr(o, 'name', o) for o in observers]}: use --engine fmu")
    return BatchSweep(system, mds, system.start, step, steps, observers[0].max_tilt_deg, observers[0].box)


def plan_vehicles(batch: BatchSweep, jobs: Sequence[Job]) -> tuple[list[tuple[Job, dict]], dict[int, dict]]:
    """The vehicles of ``jobs`` (each with every value it flies with) and the summaries of the refused runs."""
    system, mds = batch.system, batch.mds
    flown, refused = [], {}
    checked: dict[tuple, tuple[list, list]] = {}
    for job in jobs:
        own = {n: dict(c.parameters) for n, c in system.components.items()}  # as System.with_parameters
        for name, value in job.settings.items():
            comp, _, par = name.partition(".")
            own[comp][par] = value
        problems: tuple[list, list] = ([], [])
        values = {}
        for name, parameters in own.items():
            for par, value in parameters.items():
                for found, more in zip(problems, _setting_problems(system, mds, name, par, value, checked),
                                       strict=True):
                    found += more
                values[f"{name}.{par}"] = value
        errors = [p for p in problems[0] + problems[1] if p.level == "error"]
        if errors:
            refused[job.index] = {"status": "refused", "message": "; ".join(str(p) for p in errors)}
        else:
            flown.append((job, values))
    return flown, refused


def _setting_problems(system: System, mds: Mapping[str, Any], comp: str, par: str, value: object,
                      checked: dict[tuple, tuple[list, list]]) -> tuple[list, list]:
    """The problems of one parameter value, as a run's checks find them (model description, then the
    parameter class's bounds), each value checked once: they depend on it alone."""
    from ..quadrotor.checks import PARAMETER_BOUNDS
    from ..system.checks import parameter_problems

    key = (comp, par, type(value).__name__, repr(value))
    found = checked.get(key)
    if found is None:
        alone = System(system.name, {comp: Component(comp, system.components[comp].source, {par: value})}, [])
        found = checked[key] = (parameter_problems(alone, mds), PARAMETER_BOUNDS(alone, mds))
    return found


def _chunks(items: list, size: int) -> list[list]:
    return [items[i:i + size] for i in range(0, len(items), size)]


def run_batch(batch: BatchSweep, jobs: Sequence[Job], on_row: Callable[[Job, dict], None], *,
              workers: int | None = None, scheduler: str | None = None, dask_local: bool = False,
              notify: Callable[[str], object] | None = None) -> int:
    """Fly ``jobs`` on the batch engine, calling ``on_row(job, summary)`` for each; the number of chunks.

    ``notify`` is told when the kernels compile here (on Dask, each worker compiles by itself).

    Raises
    ------
    SweepError
        Dask missing.
    """
    start, step, steps, guards = batch.start, batch.step, batch.steps, (batch.max_tilt_deg, batch.box)
    flown, refused = plan_vehicles(batch, jobs)
    for job in jobs:
        if job.index in refused:
            on_row(job, refused[job.index])
    if scheduler or dask_local:
        return _on_dask(flown, start, step, steps, guards, on_row, scheduler, workers)
    from ..batch.engine import fly_vehicles

    chunks = _chunks(flown, CHUNK)
    for chunk in chunks:
        for (job, _), summary in zip(chunk, fly_vehicles([v for _, v in chunk], start, step, steps, *guards,
                                                         threads=workers or None, notify=notify), strict=True):
            on_row(job, summary)
    return len(chunks)


def _fly_chunk(vehicles: list[dict], start: float, step: float, steps: int,
               guards: tuple[float, float]) -> list[dict]:
    """On a Dask worker: its chunk, on as many threads as the worker has."""
    from distributed import get_worker

    from ..batch.engine import fly_vehicles

    worker = get_worker()
    threads = getattr(getattr(worker, "state", worker), "nthreads", 1) or 1
    return fly_vehicles(vehicles, start, step, steps, *guards, threads=max(1, threads))


def _on_dask(flown: list[tuple[Job, dict]], start: float, step: float, steps: int, guards: tuple[float, float],
             on_row, scheduler: str | None, workers: int | None) -> int:
    try:
        from distributed import as_completed

        from .cluster import dask_client
    except ImportError:
        raise MissingExtra("sweeps on Dask", "dask") from None
    with dask_client(scheduler, workers or 2) as client:
        count = max(1, len(client.scheduler_info()["workers"]))
        chunks = _chunks(flown, max(1, math.ceil(len(flown) / count))) if flown else []
        futures = {client.submit(_fly_chunk, [v for _, v in c], start, step, steps, guards, pure=False): c
                   for c in chunks}
        try:
            for fut in as_completed(futures):
                for (job, _), summary in zip(futures[fut], fut.result(), strict=True):
                    on_row(job, summary)
        except BaseException:
            client.cancel(list(futures))
            raise
        return len(chunks)
