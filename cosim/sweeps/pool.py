"""Where a sweep's runs execute: a local pool of worker processes (Dask: :mod:`cosim.sweeps.cluster`).

Both hand each run to a long-lived :class:`~cosim.sweeps.workers.WorkerProcess`, which keeps the system
loaded between runs and is replaced when a run kills it, hangs or leaves an instance that cannot
be called again.

* **Local pool**: ``workers`` threads, each driving one worker process; all the processes start at
  once, so their imports overlap. :func:`started_workers` starts them before the sweep is planned
  and checked (``quadfmu sweep`` does), so that their imports overlap that too.
* **Dask**: :mod:`cosim.sweeps.cluster`.
"""

from __future__ import annotations

import contextlib
import queue
import threading
from collections.abc import Callable, Iterator

from .workers import Job, WorkerProcess, close_all

__all__ = ["run_local", "started_workers"]


@contextlib.contextmanager
def started_workers(count: int) -> Iterator[list[WorkerProcess]]:
    """``count`` worker processes, started now and closed when the block ends (for :func:`run_local`)."""
    procs = [WorkerProcess(f"worker {k + 1}") for k in range(count)]
    try:
        for p in procs:
            p.start()
        yield procs
    finally:
        close_all(procs)


def run_local(jobs: list[Job], workers: int, timeout: float, on_row: Callable[[Job, dict], None],
              started: list[WorkerProcess] | None = None) -> int:
    """Run ``jobs`` on ``workers`` processes, calling ``on_row(job, summary)`` (serialised) as each ends.

    ``started`` are processes already started (:func:`started_workers`): as many of them as there are jobs,
    up to ``workers``, run the jobs; new ones are started if there are none.
    Returns the number of worker processes started (replacements included). A KeyboardInterrupt
    (SIGINT, or SIGTERM turned into one by the caller) kills the workers and propagates.
    """
    todo: queue.SimpleQueue[Job] = queue.SimpleQueue()
    for job in jobs:
        todo.put(job)
    count = max(1, min(workers, len(jobs)))
    procs = (started or [])[:count] or [WorkerProcess(f"worker {k + 1}") for k in range(count)]
    for p in procs:
        p.start()
    lock = threading.Lock()
    stop = threading.Event()
    failures: list[BaseException] = []

    def drive(proc: WorkerProcess) -> None:
        try:
            while not stop.is_set():
                try:
                    job = todo.get_nowait()
                except queue.Empty:
                    return
                summary = proc.run(job, timeout)
                if stop.is_set():
                    return
                with lock:
                    on_row(job, summary)
        except BaseException as exc:  # an error in on_row (a full disk...): end the sweep with it
            failures.append(exc)
            stop.set()

    threads = [threading.Thread(target=drive, args=(p,), name=p.label, daemon=True) for p in procs]
    for t in threads:
        t.start()
    try:
        for t in threads:
            while t.is_alive():
                t.join(0.2)
    except BaseException:
        stop.set()
        for p in procs:
            p.kill()
        raise
    finally:
        close_all(procs)
    if failures:
        raise failures[0]
    return sum(p.started for p in procs)
