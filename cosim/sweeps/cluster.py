"""A sweep's runs on the workers of a Dask cluster, each run in a long-lived worker process below them.

The first sweep registers a worker plugin (:class:`QuadfmuWorkers`) on the cluster. On each Dask
worker it keeps the systems' archives on disk and idle worker processes
(:class:`~cosim.sweeps.workers.WorkerProcess`), keyed by the archive's SHA-256 digest: a later sweep of
the same system finds it loaded, and one cluster serves several sweeps. The archive's bytes go to
each Dask worker once (scattered), not with every run. A crash or a hang never takes a Dask worker
down: the worker process below it is replaced.
"""

from __future__ import annotations

import contextlib
import tempfile
import threading
from collections.abc import Callable, Iterator
from dataclasses import replace
from pathlib import Path

from distributed import Client, LocalCluster, WorkerPlugin, as_completed, get_worker

from .workers import Job, WorkerProcess

__all__ = ["PLUGIN", "QuadfmuWorkers", "dask_client", "run_dask"]

PLUGIN = "quadfmu-workers"


@contextlib.contextmanager
def dask_client(scheduler: str | None, workers: int) -> Iterator[Client]:
    """A client of the cluster at ``scheduler``, or of a local cluster of ``workers`` processes of one thread."""
    with contextlib.ExitStack() as stack:
        if scheduler:
            yield stack.enter_context(Client(scheduler))
            return
        cluster = stack.enter_context(LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                                   dashboard_address=None))
        yield stack.enter_context(Client(cluster))


class QuadfmuWorkers(WorkerPlugin):
    """A Dask worker plugin: the systems' archives and idle worker processes of one Dask worker."""

    name = PLUGIN

    def setup(self, worker=None) -> None:
        self._archives: dict[str, Path] = {}
        self._idle: list[WorkerProcess] = []
        self._lock = threading.Lock()
        self._dir = Path(tempfile.mkdtemp(prefix="quadfmu-dask-"))

    def teardown(self, worker=None) -> None:
        with self._lock:
            idle, self._idle = self._idle, []
        for p in idle:
            p.close()

    def archive(self, digest: str, data: bytes) -> Path:
        """The system's archive on this worker's disk, written the first time its digest is seen."""
        with self._lock:
            path = self._archives.get(digest)
            if path is None:
                path = self._dir / f"system-{digest[:16]}.ssp"
                path.write_bytes(data)
                self._archives[digest] = path
            return path

    def run(self, job: Job, data: bytes, timeout: float) -> dict:
        """Run ``job`` in an idle worker process of this Dask worker (a new one if none is idle)."""
        job = replace(job, ssp=str(self.archive(job.digest, data)))
        with self._lock:
            proc = self._idle.pop() if self._idle else WorkerProcess("dask worker process")
        try:
            return proc.run(job, timeout)
        finally:
            with self._lock:
                self._idle.append(proc)


def _run_on_dask_worker(job: Job, data: bytes, timeout: float) -> tuple[int, dict]:
    return job.index, get_worker().plugins[PLUGIN].run(job, data, timeout)


def _has_plugin(dask_worker) -> bool:
    return PLUGIN in dask_worker.plugins


def run_dask(client, jobs: list[Job], data: bytes, timeout: float, on_row: Callable[[Job, dict], None]) -> None:
    """Run ``jobs`` on the Dask ``client``'s cluster; ``on_row(job, summary)`` as each ends."""
    present = client.run(_has_plugin)
    if not present or not all(present.values()):  # registering again would drop the loaded systems
        if hasattr(client, "register_plugin"):
            client.register_plugin(QuadfmuWorkers(), name=PLUGIN)
        else:  # distributed before 2023.9
            client.register_worker_plugin(QuadfmuWorkers(), name=PLUGIN)
    shipped = client.scatter(data, broadcast=True, hash=True)
    by_index = {job.index: job for job in jobs}
    futures = [client.submit(_run_on_dask_worker, job, shipped, timeout, pure=False) for job in jobs]
    try:
        for fut in as_completed(futures):
            index, summary = fut.result()
            on_row(by_index[index], summary)
    except BaseException:
        client.cancel(futures)
        raise
