"""What a sweep calls: fly a list of vehicles with the batch engine and get each one's summary."""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np

from ..engine.schemes import GaussSeidel
from ..quadrotor.checks import project_component
from ..quadrotor.mission import tilt_bound
from ..quadrotor.mission_kernel import BOX, MAX_TILT_DEG
from ..quadrotor.system import COMPONENTS, default_system
from ..system.model import System
from .fleet import Fleet, supports

__all__ = ["GRAB", "TABLE_BYTES", "default_threads", "fly_vehicles", "refusals", "unsupported"]

GRAB = 4
"""Vehicles a thread takes at a time from the chunk in flight: a thread that finishes its vehicles, or
that the machine runs faster, takes more (a fixed split would wait for the slowest thread)."""

TABLE_BYTES = 256 * 2**20
"""The largest table of reference signals shared by the vehicles [bytes]: the reference of each distinct
mission at every grid point is computed once when it fits, else in each vehicle's loop."""


def default_threads() -> int:
    """The threads a batch runs on unless told: numba's ``NUMBA_NUM_THREADS`` (the cores this process may use,
    unless the variable says fewer)."""
    import numba

    return max(1, numba.config.NUMBA_NUM_THREADS)


def _shared(kernel: Callable, n: int, threads: int, *args: Any) -> None:
    """``kernel(lo, hi, *args)`` over ``0 <= lo < hi <= n`` in spans of :data:`GRAB`, on ``threads`` threads
    that take the next span when they finish one. The kernels release the GIL, so the threads run at once."""
    spans = iter(range(0, n, GRAB))
    lock = threading.Lock()

    def work() -> None:
        while True:
            with lock:
                lo = next(spans, None)
            if lo is None:
                return
            kernel(lo, min(lo + GRAB, n), *args)

    count = max(1, min(threads, -(-n // GRAB)))
    if count == 1:
        work()
        return
    with ThreadPoolExecutor(count, thread_name_prefix="quadfmu-batch") as pool:
        for done in [pool.submit(work) for _ in range(count)]:
            done.result()


def unsupported(names: Sequence[str]) -> list[str]:
    """The ``comp.param`` names among ``names`` that the batch engine cannot set."""
    return [n for n in names if not supports(n)]


def refusals(system: System, mds: Mapping[str, Any], names: Sequence[str],
             algorithm: str = GaussSeidel.name) -> list[str]:
    """Why the batch engine cannot fly ``system`` with the parameters ``names`` varied (empty: it can).

    The batch engine flies the default system alone: this project's plant, controller, trajectory and wind
    FMUs (FMI 2.0) connected as :func:`~cosim.quadrotor.system.default_system` connects them, every
    component at the base step, under Gauss-Seidel. Every parameter the system or the sweep sets must be one
    of :func:`~cosim.batch.fleet.supports`.
    """
    why = []
    models = {n: project_component(md) for n, md in mds.items()}
    if sorted(models.items()) != sorted((n, n) for n in COMPONENTS):
        found = ", ".join(f"{n} ({m or 'not one of this project'})" for n, m in sorted(models.items()))
        why.append(f"the batch engine flies this project's plant, controller, trajectory and wind FMUs only; this "
                   f"system has {found}")
    else:
        default = {(c.src, c.src_var, c.dst, c.dst_var)
                   for c in default_system(dict.fromkeys(COMPONENTS, "")).connections}
        given = {(c.src, c.src_var, c.dst, c.dst_var) for c in system.connections}
        if given != default or any(c.transform not in (None, (1.0, 0.0)) for c in system.connections):
            why.append("the batch engine flies the default system's connections only; this system connects "
                       "its components otherwise")
    versions = sorted({str(getattr(md, "fmiVersion", "")) for md in mds.values()} - {"2.0"})
    if versions:
        why.append(f"the batch engine writes what the FMU route writes with FMI 2.0 FMUs (its messages name "
                   f"fmi2DoStep); this system has FMI {', '.join(versions)} ones: drop --fmi 3")
    if system.rates:
        why.append(f"the batch engine steps every component at the base step; this system has rates "
                   f"({', '.join(f'{n}={r:g} s' for n, r in sorted(system.rates.items()))})")
    if algorithm != GaussSeidel.name:  # the scheme of cosim.batch.kernel's loop
        why.append(f"the batch engine runs {GaussSeidel.name} only, not {algorithm}")
    fixed = [f"{n}.{p}" for n, comp in sorted(system.components.items()) for p in comp.parameters]
    bad = unsupported(sorted(set(names) | set(fixed)))
    if bad:
        why.append(f"the batch engine cannot set {', '.join(bad)}")
    return [f"{w}: use --engine fmu" for w in why]


def fly_vehicles(vehicles: Sequence[Mapping[str, object]], start: float, step: float, steps: int,
                 max_tilt_deg: float = MAX_TILT_DEG, box: float = BOX, threads: int | None = None,
                 notify: Callable[[str], object] | None = None) -> list[dict]:
    """Fly ``vehicles`` from ``start`` over ``steps`` communication steps of ``step`` [s]; their summaries.

    Parameters
    ----------
    vehicles : sequence of mapping
        ``{"comp.param": value}`` per vehicle: every value it flies with (the system's and the run's).
    start, step : float
        Start time and communication step [s].
    steps : int
        Number of steps.
    max_tilt_deg, box : float
        The mission's guards: the tilt [deg] and the half-width of the box [m] beyond which a run diverges.
    threads : int, optional
        Threads to fly on (default :func:`default_threads`).
    notify : callable, optional
        Told when the kernels compile before they fly (the first run of a version; :func:`compiling`).

    Raises
    ------
    ValueError
        A vehicle whose values the parameter classes refuse.
    """
    from .compiled import compiling
    from .fleet import summaries
    from .kernel import DETAIL, METRICS, N_REF, ROW, fly, reference_tables

    fleet = Fleet.of(vehicles, step)
    n = len(vehicles)
    status, kend = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
    detail, metrics, rows = np.zeros((n, len(DETAIL))), np.zeros((n, len(METRICS))), np.zeros((n, ROW))
    if n:
        threads = default_threads() if threads is None else threads
        bound = tilt_bound(max_tilt_deg)
        f = fleet
        missions, tix = f.missions()
        fits = len(missions) * (steps + 1) * N_REF * 8 <= TABLE_BYTES
        m = [a[missions] for a in (f.geo, f.cb, f.ccf, f.cl, f.ab, f.acf, f.al, f.wb, f.wcf, f.wl)]
        table = np.empty((len(missions), steps + 1, N_REF) if fits else (0, 1, N_REF))
        grid = (float(start), float(step))

        def loop(table: np.ndarray) -> tuple:
            return (f.pc, f.cc, f.wc, f.geo, f.cb, f.ccf, f.cl, f.ab, f.acf, f.al, f.wb, f.wcf, f.wl, table, tix,
                    f.xp0, f.xc0, f.nsp, f.nsc, *grid, int(steps), bound, float(max_tilt_deg), float(box), status, kend,
                    detail, metrics, rows)

        with compiling(notify):  # an empty span compiles each entry point for these types, and flies nothing
            reference_tables(0, 0, *m, *grid, table)
            fly(0, 0, *loop(table))
        if fits:
            _shared(reference_tables, len(missions), threads, *m, *grid, table)
            if not np.isfinite(table).all():  # the loop computes it and finds where
                table = np.empty((0, 1, N_REF))
        _shared(fly, n, threads, *loop(table))
    return summaries(status, kend, detail, metrics, rows, start, step, max_tilt_deg, box)
