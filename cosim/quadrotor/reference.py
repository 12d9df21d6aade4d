"""The monolithic reference run: plant, controller and trajectory integrated as one ODE.

Two integrators: fixed-step RK4 (time ``t0 + k*h``) and any ``scipy.integrate.solve_ivp``
method with tight tolerances, restarted at every spline knot of the trajectory so that no step
straddles a jump of the reference jerk. Both sample every signal on the grid ``k*h``; the
metrics use every sample, the results file every ``output_interval``.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Iterator, Sequence
from dataclasses import asdict
from itertools import pairwise
from pathlib import Path

import numpy as np

from fmus.core.closed_loop import ClosedLoop
from fmus.core.integrators import IVP_METHODS, rk4_kernel
from fmus.core.layout import PLANT_INPUTS

from ..engine.grid import time_grid
from ..engine.result import Run
from ..errors import COMPLETED, OptionsError, Outcome, RunEnded
from ..observe.progress import Progress
from ..observe.recorder import CsvRecorder
from .mission import MissionObserver
from .mission_kernel import MAX_TILT_DEG

__all__ = ["IVP_METHODS", "run_reference"]


def _rk4(loop: ClosedLoop, z: list[float], n: int, h: float) -> Iterator[tuple[int, list[float], tuple]]:
    rk4_step = rk4_kernel(len(z))
    for k in range(n + 1):
        t = k * h
        dz, sig = loop.evaluate(t, z)
        yield k, z, sig
        if k < n:
            z = rk4_step(loop.derivatives, t, z, h, dz)


def _ivp(loop: ClosedLoop, z0: list[float], n: int, h: float, method: str, rtol: float, atol: float,
         counters: dict) -> Iterator[tuple[int, list[float], tuple]]:
    stop = n * h
    cuts = sorted({0.0, stop, *(t for t in loop.trajectory.knots if 0.0 < t < stop)})

    from scipy.integrate import solve_ivp  # here: the command line lists the methods without importing scipy

    def fun(t: float, z: np.ndarray) -> list[float]:
        return loop.derivatives(t, z.tolist())

    k = 0
    z = np.asarray(z0, dtype=float)
    for a, b in pairwise(cuts):
        last = b == stop
        j_hi = n if last else min(n, math.ceil(b / h - 1e-9) - 1)
        ks = list(range(k, j_hi + 1))
        sol = solve_ivp(fun, (a, b), z, method=method, rtol=rtol, atol=atol, dense_output=True)
        counters["nfev"] += sol.nfev
        if sol.status != 0:
            raise RunEnded(Outcome("failed", f"solve_ivp ({method}) failed on [{a:g}, {b:g}] s: {sol.message}"))
        if ks:
            states = sol.sol(np.array(ks, dtype=float) * h)
            for col, j in enumerate(ks):
                zj = states[:, col].tolist()
                yield j, zj, loop.evaluate(j * h, zj)[1]
            k = ks[-1] + 1
        z = sol.y[:, -1]


def run_reference(
    loop: ClosedLoop,
    out_dir: Path,
    *,
    method: str = "rk4",
    step: float = 1e-3,
    stop: float | None = None,
    output_interval: float = 0.01,
    rtol: float = 1e-10,
    atol: float = 1e-10,
    max_tilt_deg: float = MAX_TILT_DEG,
    progress: bool = False,
    x0: Sequence[float] | None = None,
) -> Run:
    """Integrate the closed loop and write ``results.csv`` and ``summary.json`` into ``out_dir``; the run's
    :class:`~cosim.engine.result.Run` (its summary, with its folder and columns at hand).

    Parameters
    ----------
    loop : ClosedLoop
        The system to integrate.
    out_dir : Path
        Output folder, created if needed.
    method : str
        ``"rk4"`` (fixed step ``step``) or a ``solve_ivp`` method (:data:`IVP_METHODS`).
    step : float
        Integration step for RK4 and sampling interval of the metrics for both [s].
    stop : float, optional
        End time [s]; default the trajectory's duration.
    output_interval : float
        Interval between rows of ``results.csv`` [s], a whole number of steps.
    rtol, atol : float
        Tolerances of ``solve_ivp``.
    max_tilt_deg : float
        A tilt beyond this ends the run with status ``diverged`` [deg].
    progress : bool
        Show a progress bar on standard error.
    x0 : sequence of 12 floats, optional
        Initial plant state; default at rest at the origin.

    Returns
    -------
    dict
        The summary also written to ``summary.json``: ``status`` (``completed``, ``diverged``,
        ``failed`` or ``interrupted``), ``message``, ``t_end``, ``wall_time_s`` and the section
        ``mission``: the metrics of :class:`~cosim.quadrotor.mission.MissionMetrics`, as in co-simulation.
    """
    if method != "rk4" and method not in IVP_METHODS:
        raise OptionsError(f"reference: method = {method!r} is unknown; use rk4 or one of {', '.join(IVP_METHODS)}")
    stop = loop.trajectory.duration if stop is None else stop
    n, every = time_grid(0.0, stop, step, output_interval)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    # the tilt guard, as in co-simulation; the plant's rotor speeds are the controller's, undelayed
    drivers = {f"plant.{n}": (f"controller.{n}", 1.0, 0.0) for n in PLANT_INPUTS.names}
    observer = MissionObserver(loop.signal_names, max_tilt_deg, box=math.inf, drivers=drivers)
    counters = {"nfev": 0}
    z0 = loop.initial_state(x0)
    outcome, t_end = COMPLETED, 0.0
    started = time.perf_counter()
    samples = (_rk4(loop, z0, n, step) if method == "rk4"
               else _ivp(loop, z0, n, step, method, rtol, atol, counters))
    with CsvRecorder(out_dir / "results.csv", loop.signal_names) as rec, \
            Progress(0.0, n * step, "reference", enabled=progress) as bar:
        try:
            for k, z, sig in samples:
                t = k * step
                why = observer.update(t, sig)
                if k % every == 0 or k == n:
                    rec.write(t, sig)
                t_end = t
                bar.update(t)
                if not math.isfinite(sum(z)):
                    bad = [name for name, v in zip(loop.state_names, z, strict=True) if not math.isfinite(v)]
                    raise RunEnded(Outcome("diverged", f"non-finite state at t = {t:.6g} s: {', '.join(bad)}"))
                if why is not None:
                    raise RunEnded(Outcome("diverged", why))
        except RunEnded as exc:
            outcome = exc.outcome
        except ZeroDivisionError as exc:  # the model's own arithmetic, outside any FMU: the run failed there
            outcome = Outcome("failed", f"at t = {t_end + step:.6g} s: {exc}")
        except KeyboardInterrupt:  # pure Python throughout: Python's own handler may interrupt anywhere
            outcome = Outcome("interrupted", f"interrupted after t = {t_end:.6g} s")
    summary = {
        "status": outcome.status,
        "message": outcome.message,
        "method": method,
        "step": step,
        "t_end": t_end,
        "steps": round(t_end / step),
        "mission": observer.summary(),
        "wall_time_s": time.perf_counter() - started,
        "rows": rec.rows,
        "results": "results.csv",
        "parameters": {
            "plant": asdict(loop.plant_params),
            "controller": asdict(loop.controller_params),
            "trajectory": _trajectory_parameters(loop.trajectory),
        },
    }
    if method != "rk4":
        summary.update(rtol=rtol, atol=atol, nfev=counters["nfev"])
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    return Run(summary, out_dir)


def _trajectory_parameters(trajectory: object) -> dict:
    """What the reference flew: the mission's dimensions (``MissionParams``), or a waypoint table as the trajectory
    FMU takes it (``waypoints``)."""
    params = getattr(trajectory, "params", None)
    if params is not None:
        return asdict(params)
    table = getattr(trajectory, "table", None)
    return {"waypoints": table()} if callable(table) else {}
