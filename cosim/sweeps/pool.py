"""Where a sweep's runs execute: a local pool of worker processes (Dask: :mod:`cosim.sweeps.cluster`).

Both hand each run to a long-lived :class:`~cosim.sweeps.workers.WorkerProcess`, which keeps the system
loaded between runs and is replaced when a run kills it, hangs or leaves an instance that cannot
be called again.

* **Local pool**: ``workers`` threads, each driving one worker process; all the processes start at
  once, so their imports overlap.
* **Dask**: :mod:`cosim.sweeps.cluster`.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable

from .workers import Job, WorkerProcess

__all__ = ["run_local"]


def run_local(jobs: list[Job], workers: int, timeout: float, on_row: Callable[[Job, dict], None]) -> int:
    """Run ``jobs`` on ``workers`` processes, calling ``on_row(job, summary)`` (serialised) as each ends.

    Returns the number of worker processes started (replacements included). A KeyboardInterrupt
    (SIGINT, or SIGTERM turned into one by the caller) kills the workers and propagates.
    """
    todo: queue.SimpleQueue[Job] = queue.SimpleQueue()
    for job in jobs:
        todo.put(job)
    procs = [WorkerProcess(f"worker {k + 1}") for k in range(max(1, min(workers, len(jobs))))]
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
        for p in procs:
            p.close()
    if failures:
        raise failures[0]
    return sum(p.started for p in procs)
