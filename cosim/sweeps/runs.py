"""Parameter sweeps and Monte Carlo over co-simulations, on a local process pool or a Dask cluster.

A sweep is a list of runs, each a set of ``component.parameter`` values (:mod:`cosim.sweeps.spec`).
Every run is a full co-simulation in a long-lived worker process that keeps the system's FMUs
loaded between runs (:mod:`cosim.sweeps.workers`, :mod:`cosim.sweeps.pool`); a run that fails,
hangs past the timeout or kills its worker is recorded with its status and message and never
stops the sweep.

The system is exported once as a self-contained ``.ssp`` whose bytes depend on the system alone;
its digest keys the loaded system in the workers. ``runs.csv`` holds, per run in index order,
the parameter values, the status, the message and the mission metrics, and is the same whichever
way the runs were executed. It is appended as runs finish (:mod:`cosim.sweeps.table`), so an
interrupted sweep keeps what it finished and ``resume=True`` runs only the rest.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import signal
import threading
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._children import stop_signals
from ..engine.schemes import DEFAULT_ALGORITHM
from ..errors import MissingExtra, SweepError
from ..observe.progress import RunProgress
from ..observe.protocol import ObserverSpec, metrics_of
from ..observe.recorder import read_columns
from .table import RunsTable, write_atomic
from .workers import Job, WorkerProcess

__all__ = ["COLUMNS", "ENGINES", "SweepResult", "columns", "result_values", "sweep"]

ENGINES = ("fmu", "batch")
"""How a sweep's runs are flown: the system's FMUs, or the batch engine (:mod:`cosim.batch`)."""

COLUMNS = ("status", "message", "t_end")
"""The columns of ``runs.csv`` after the index and the parameters for any system; the observers' metrics follow."""


def columns(observers: Sequence[ObserverSpec] = ()) -> tuple[str, ...]:
    """The columns of ``runs.csv`` after the index and the parameters: :data:`COLUMNS`, then the metrics that
    the ``observers`` declare (:func:`~cosim.observe.protocol.metrics_of`)."""
    return COLUMNS + tuple(m.name for spec in observers for m in metrics_of(spec))


def result_values(summary: dict, observers: Sequence[ObserverSpec] = ()) -> list[object]:
    """The :func:`columns` of a run's row from its summary (text as written to ``runs.csv``)."""
    values = [summary.get("status"), summary.get("message", ""), summary.get("t_end")]
    values += [m.value(summary.get(spec.name)) for spec in observers for m in metrics_of(spec)]
    return ["" if v is None else (repr(v) if isinstance(v, float) else v) for v in values]


@dataclass
class SweepResult:
    """What a sweep wrote: ``runs.csv``, the sweep's summary and its plots."""

    runs: Path
    summary: dict
    plots: list[Path]

    def table(self) -> dict[str, np.ndarray]:
        """The columns of ``runs.csv`` by name: numbers as numbers (an integer column as integers), text as
        text (``status``, ``message``); one entry per run, in the runs' order."""
        return read_columns(self.runs)


def _refuse_what_no_run_takes(ssp: Path, settings: Sequence[dict[str, str]]) -> None:
    """Raise :class:`SweepError` for a swept name the system has no settable variable of, and for a value that is
    not of its variable's type (``plant.m=0.7..1.0``): ``quadfmu sweep``'s checks, which each run's own would
    otherwise turn into refused rows. A value of the right type outside a range is each run's to refuse."""
    import shutil

    from ..fmi.loader import inspect_fmu
    from ..system.checks import parse_value, setting_problems
    from ..system.ssp import read_ssp

    system, extracted = read_ssp(ssp)
    try:
        mds = {n: inspect_fmu(n, c.source) for n, c in system.components.items()}
        names = sorted({n for s in settings for n in s})
        problems = [p.text for p in setting_problems(system, mds, names) if p.level == "error"]
        if not problems:
            variables = {n: {v.name: v for v in md.modelVariables} for n, md in mds.items()}
            for name in names:
                comp, _, par = name.partition(".")
                for value in dict.fromkeys(s[name] for s in settings if name in s):
                    try:
                        parse_value(variables[comp][par], value)
                    except ValueError as exc:
                        problems.append(f"{name}: {exc}")
                        break
    finally:
        if extracted is not None:
            shutil.rmtree(extracted, ignore_errors=True)
    if problems:
        raise SweepError("; ".join(problems))


@contextlib.contextmanager
def _sigterm_interrupts():
    """SIGTERM (and on Windows Ctrl-Break) ends the sweep as Ctrl-C does (the workers are stopped, the table kept)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    others = [sig for sig in stop_signals() if sig != signal.SIGINT]  # SIGTERM, and Ctrl-Break's SIGBREAK
    previous = {sig: signal.signal(sig, interrupt) for sig in others}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _resume_check(path: Path, spec: dict) -> None:
    try:
        earlier = json.loads(path.read_text(encoding="utf-8"))["spec"]
    except (OSError, ValueError, KeyError, TypeError):
        raise SweepError(f"--resume: {path.parent} holds no sweep to resume (no readable sweep.json)") from None
    differ = [k for k in spec if earlier.get(k) != spec[k]]
    if differ:
        raise SweepError(f"--resume: the sweep in {path.parent} was planned with another {', '.join(differ)}; "
                         "give the same system and options, or another --out")


def _write_json(path: Path, data: dict) -> None:
    write_atomic(path, json.dumps(data, indent=2) + "\n")


def sweep(ssp: Path, settings: list[dict[str, str]], out_dir: Path, *, stop: float, step: float,
          algorithm: str = DEFAULT_ALGORITHM, timeout: float = 3600.0, workers: int | None = None,
          scheduler: str | None = None, dask_local: bool = False, keep_results: bool = False,
          progress: bool = False, sampled: Iterable[str] = (), resume: bool = False,
          engine: str = "fmu", observers: Sequence[ObserverSpec] = (), checks: Sequence = (), plots: bool = True,
          pool: Sequence[WorkerProcess] = ()) -> SweepResult:
    """Run the sweep and write ``runs.csv``, ``sweep.json`` and, unless ``plots`` is false, the plots into ``out_dir``.

    ``observers`` watch every run (as :attr:`~cosim.engine.options.RunOptions.observers`); the metrics
    they declare are the table's columns after the run's status, message and end, and are plotted
    against the parameters. ``checks`` are more checks of each run's system before it runs
    (:attr:`~cosim.engine.options.RunOptions.checks`). For the quadrotor, ``quadfmu sweep`` passes the
    mission's observer and its parameter classes' bounds.

    ``engine`` is ``fmu`` (every run a co-simulation of the system's FMUs in a worker process, on the processes
    ``pool`` already started where given: :func:`~cosim.sweeps.pool.started_workers`) or
    ``batch`` (the default system's equations compiled, many vehicles at once: :mod:`cosim.sweeps.batch_runs`);
    both write the same table.

    With ``resume``, the runs already in ``out_dir/runs.csv`` are kept and not run again; the
    sweep must be the one planned there (same system, plan, stop, step and algorithm).
    ``summary["status"]`` is ``interrupted`` when SIGINT or SIGTERM ended it early.

    Raises
    ------
    SweepError
        A parameter the system does not have (with the nearest names) or a value not of its type, a sweep that
        cannot resume, Dask missing,
        an unknown engine, or a system the batch engine cannot fly; before any run, as ``quadfmu sweep`` exits 2.
    """
    if engine not in ENGINES:
        raise SweepError(f"engine {engine!r} is unknown; use {' or '.join(ENGINES)}")
    names = sorted({n for s in settings for n in s})
    _refuse_what_no_run_takes(Path(ssp), settings)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    data = Path(ssp).read_bytes()
    digest = hashlib.sha256(data).hexdigest()
    spec = {"system_digest": digest, "stop": stop, "step": step, "algorithm": algorithm, "parameters": names,
            "sampled": sorted(sampled), "plan": settings}
    state = out_dir / "sweep.json"
    if resume:
        _resume_check(state, spec)
    batch = None
    if engine == "batch":  # what it cannot fly is refused before anything is written
        from .batch_runs import check_batch

        batch = check_batch(ssp, names, algorithm, stop, step, observers)
    workers = workers or os.cpu_count() or 1
    execution = "dask-local" if dask_local else ("dask" if scheduler else ("pool" if engine == "fmu" else "local"))
    try:
        table = RunsTable(out_dir / "runs.csv", ["index", *names, *columns(observers)], resume=resume)
    except ValueError as exc:
        raise SweepError(f"--resume: {exc}") from None
    skipped = len(table.finished)
    _write_json(state, {"spec": spec, "status": "running", "engine": engine, "execution": execution,
                        "workers": workers})
    jobs = [Job(i, str(ssp), digest, s, stop, step, algorithm,
                keep=str(out_dir / "runs" / f"run-{i:05d}") if keep_results else None,
                observers=tuple(observers), checks=tuple(checks))
            for i, s in enumerate(settings) if i not in table.finished]
    status, processes, chunks = "completed", None, None
    pids: set[int] = set()
    loads = 0
    started = time.perf_counter()
    with table, RunProgress(len(settings), skipped, enabled=progress) as bar, _sigterm_interrupts():
        def on_row(job: Job, summary: dict) -> None:
            nonlocal loads
            table.add(job.index, [job.settings.get(n, "") for n in names] + result_values(summary, observers))
            bar.update(failed=summary.get("status") != "completed")
            worker = summary.get("worker") or {}
            pids.add(worker.get("pid"))
            loads += bool(worker.get("loaded_system"))

        try:
            if batch is not None:
                from .batch_runs import run_batch

                chunks = run_batch(batch, jobs, on_row, workers=workers, scheduler=scheduler, dask_local=dask_local,
                                   notify=bar.note)
            elif execution == "pool":
                from .pool import run_local

                processes = run_local(jobs, workers, timeout, on_row, list(pool))
            else:
                _on_dask(jobs, data, timeout, on_row, scheduler, workers)
        except KeyboardInterrupt:
            status = "interrupted"
    wall = time.perf_counter() - started
    rows = table.rows()
    statuses: dict[str, int] = {}
    for r in rows:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    summary = {"spec": spec, "status": status, "runs": len(rows), "planned": len(settings), "resumed_from": skipped,
               "statuses": statuses, "parameters": names, "sampled": sorted(sampled), "stop": stop, "step": step,
               "algorithm": algorithm, "engine": engine, "execution": execution, "workers": workers,
               "wall_time_s": wall,
               # the worker processes started (pool), those that answered, and how many runs loaded the system
               "worker_processes": processes, "answering_processes": len(pids - {None}), "system_loads": loads}
    if engine == "batch":
        summary["chunks"] = chunks  # the vehicles flown together, in one call of the compiled loop
    _write_json(state, summary)
    if not plots:
        return SweepResult(table.path, summary, [])
    from .plots import plot_sweep

    drawn = plot_sweep(rows, names, set(sampled), out_dir, [m for spec in observers for m in metrics_of(spec)])
    return SweepResult(table.path, summary, drawn)


def _on_dask(jobs: list[Job], data: bytes, timeout: float, on_row, scheduler: str | None, workers: int) -> None:
    try:
        from .cluster import dask_client, run_dask
    except ImportError:
        raise MissingExtra("sweeps on Dask", "dask") from None
    with dask_client(scheduler, workers) as client:
        run_dask(client, jobs, data, timeout, on_row)
