"""The co-simulation master: fixed-step Gauss-Seidel or Jacobi over FMI 2.0 co-simulation FMUs.

Call order (one communication step, time ``t = t0 + k*h`` with an integer ``k``):

* **Gauss-Seidel**: components in :func:`~cosim.checks.step_order` (a component after the sources
  of its direct-feedthrough inputs); each one gets its inputs from the newest outputs, steps, and
  its outputs are read at once. With the default system: trajectory, plant, controller.
* **Jacobi**: every component gets its inputs from the outputs at ``t``, every component steps,
  then every output is read: the fixed-step algorithm of libcosim.

Initialisation sets the system's parameter values, enters initialisation mode, propagates each
connection in dependency order (so the outputs at ``t0`` are consistent), and leaves it.

A run ends ``completed``, ``diverged`` (non-finite value, tilt or position beyond the limits),
``discarded`` or ``error`` (an FMU's status, naming it and the time), ``interrupted``, or
``timeout`` (one step ran past ``step_timeout``: the process is ended, see :class:`_Watchdog`);
the rows computed so far are on disk in every case, and every FMU instance is freed.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import sys
import threading
import time
from collections.abc import Callable
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .checks import Problem, check_system, coerce_value, init_order, step_order
from .fmu import FmiError, FmuComponent, FmuLoadError, LogRouter
from .progress import Progress
from .recording import CsvRecorder, MissionMetrics
from .system import System
from .timegrid import time_grid

__all__ = ["ALGORITHMS", "FmuLoadError", "RunOptions", "SystemCheckError", "simulate"]

ALGORITHMS = ("gauss-seidel", "jacobi")


class SystemCheckError(Exception):
    """The system cannot run: its problems, each naming the component and the variable."""

    def __init__(self, problems: list[Problem]) -> None:
        self.problems = problems
        super().__init__("; ".join(str(p) for p in problems))


@dataclass
class RunOptions:
    """How to run a system (times in s)."""

    stop: float | None = None
    step: float | None = None
    algorithm: str = "gauss-seidel"
    output_interval: float = 0.01
    record: list[str] | None = None  # comp.var names; default every Real output but der_*
    max_tilt_deg: float = 80.0
    box: float = 1000.0  # half-width of the allowed region around the origin [m]
    progress: bool = False
    step_timeout: float | None = None  # wall-clock limit of one fmi2DoStep [s]


class _Stop(Exception):  # noqa: N818  (an outcome, not an error)
    def __init__(self, status: str, message: str, component: str | None = None) -> None:
        super().__init__(message)
        self.status, self.component = status, component


class _Signals:
    """SIGINT and SIGTERM only raise a flag, checked between steps.

    A KeyboardInterrupt raised by Python's default handler could land inside an FMU's own
    Python code (pythonfmu runs it in this interpreter) and fail that FMU fatally; the flag keeps
    the interruption between steps.
    """

    def __init__(self) -> None:
        self.caught: int | None = None
        self._previous: dict[int, Any] = {}

    def _handler(self, signum, frame) -> None:
        self.caught = signum

    @contextmanager
    def installed(self):
        try:
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._previous[sig] = signal.signal(sig, self._handler)
        except ValueError:  # not the main thread: leave the handlers alone
            pass
        try:
            yield self
        finally:
            for sig, handler in self._previous.items():
                signal.signal(sig, handler)


class _Plan:
    """Preallocated ports and the transfers between them."""

    def __init__(self, system: System, comps: dict[str, FmuComponent], record: list[str] | None) -> None:
        self.comps = comps
        recorded: dict[str, list[str]] = {n: [] for n in comps}
        if record is None:  # every Real output but the state derivatives of the linearisation convention
            for n, c in comps.items():
                recorded[n] = [v.name for v in c.md.modelVariables
                               if v.causality == "output" and v.type == "Real" and not v.name.startswith("der_")]
        else:
            for name in record:
                comp, _, var = name.partition(".")
                if comp not in comps or var not in comps[comp].variables:
                    raise SystemCheckError([Problem("error", comp, var, "cannot record: no such variable")])
                if comps[comp].variables[var].type != "Real":
                    raise SystemCheckError([Problem("error", comp, var, "cannot record: not a Real variable")])
                recorded[comp].append(var)
        outputs = {n: list(v) for n, v in recorded.items()}
        inputs: dict[str, list[str]] = {n: [] for n in comps}
        real = [c for c in system.connections if comps[c.src].variables[c.src_var].type == "Real"]
        for c in real:
            if c.src_var not in outputs[c.src]:
                outputs[c.src].append(c.src_var)
            inputs[c.dst].append(c.dst_var)
        for n, names in inputs.items():  # in value-reference order: a slave can take them as one slice
            names.sort(key=lambda v, comp=comps[n]: comp.variables[v].valueReference)
        self.out = {n: comps[n].port(outputs[n], "Real", "get") for n in comps}
        self.inp = {n: comps[n].port(inputs[n], "Real", "set") for n in comps}
        transfers: dict[str, list[tuple[int, str, int]]] = {n: [] for n in comps}
        for c in real:
            transfers[c.dst].append((inputs[c.dst].index(c.dst_var), c.src, outputs[c.src].index(c.src_var)))
        self.copies = {n: self._runs(n, sorted(t)) for n, t in transfers.items()}
        self.columns = [f"{n}.{v}" for n in comps for v in recorded[n]]
        # the recorded outputs come first in each port: a row is the head of every port
        self._heads = [self.out[n].view[:len(recorded[n])] for n in comps if recorded[n]]

    def _runs(self, name: str, transfers: list[tuple[int, str, int]]) -> list[tuple[memoryview, memoryview]]:
        """Group ``name``'s transfers into runs of consecutive inputs fed by consecutive outputs.

        Each run is a pair of memoryviews (destination, source): one slice assignment copies it.
        """
        runs: list[list] = []
        for i, src, j in transfers:
            last = runs[-1] if runs else None
            if last is not None and last[1] == src and last[0] + last[3] == i and last[2] + last[3] == j:
                last[3] += 1
            else:
                runs.append([i, src, j, 1])
        dst = self.inp[name].view
        return [(dst[i:i + n], self.out[src].view[j:j + n]) for i, src, j, n in runs]

    def puller(self, name: str) -> Callable[[], None]:
        """``pull()``: copy the connected outputs into ``name``'s input buffer and set them."""
        copies, send = self.copies[name], self.inp[name].set

        def pull() -> None:
            for dst, src in copies:
                dst[:] = src
            send()

        return pull

    def row(self) -> list[float]:
        """The recorded values, in the order of :attr:`columns`."""
        out: list[float] = []
        for head in self._heads:
            out += head.tolist()
        return out


def simulate(system: System, out_dir: Path, options: RunOptions | None = None) -> dict:
    """Run ``system`` and write ``results.csv`` and ``summary.json`` into ``out_dir``.

    Raises
    ------
    FmuLoadError
        An FMU file that cannot be used (before anything runs).
    SystemCheckError
        Problems found by the checks (before anything runs); warnings are returned in the summary.
    ValueError
        A step or stop time that does not fit.
    """
    options = options or RunOptions()
    if options.algorithm not in ALGORITHMS:
        raise ValueError(f"algorithm {options.algorithm!r} is unknown; use {' or '.join(ALGORITHMS)}")
    start = system.start
    stop = options.stop if options.stop is not None else system.stop
    step = options.step if options.step is not None else system.step
    if stop is None or step is None:
        raise ValueError("the system gives no stop time or step; pass them")
    n, every = time_grid(start, stop, step, options.output_interval)
    if options.step_timeout is not None and not options.step_timeout > 0.0:
        raise ValueError(f"step timeout {options.step_timeout!r} s is invalid: expected > 0 s")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    with ExitStack() as stack:
        comps: dict[str, FmuComponent] = {}
        for name, comp in system.components.items():
            comps[name] = FmuComponent(name, comp.source)
        mds = {name: c.md for name, c in comps.items()}
        problems = check_system(system, mds)
        errors = [p for p in problems if p.level == "error"]
        if errors:
            raise SystemCheckError(errors)
        warnings = [str(p) for p in problems if p.level == "warning"]
        order = step_order(system, mds)
        router = LogRouter()
        stack.callback(router.release)
        for c in comps.values():
            stack.callback(c.close)
            c.instantiate(router)
        summary = _run(system, comps, order, mds, options, out_dir, start, step, n, every, stack, started)
    summary["warnings"] = warnings
    summary["wall_time_s"] = time.perf_counter() - started
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    return summary


def _initialise(system: System, comps: dict[str, FmuComponent], mds, start: float, stop: float) -> None:
    for name, comp in system.components.items():
        for pname, value in comp.parameters.items():
            comps[name].set_value(pname, coerce_value(comps[name].variables[pname], value))
    for c in comps.values():
        c.setup(start, stop)
    for conn in init_order(system, mds):
        comps[conn.dst].set_value(conn.dst_var, comps[conn.src].get_value(conn.src_var))
    for c in comps.values():
        c.exit_initialization()


class _Last:
    """The newest completed sample, so that a failure can still write it."""

    def __init__(self) -> None:
        self.t: float | None = None
        self.row: list[float] = []
        self.written = True


class _Run:
    """One run's state: what the summary reports, whichever way the run ends."""

    def __init__(self, system: System, comps: dict[str, FmuComponent], options: RunOptions, out_dir: Path,
                 start: float, step: float) -> None:
        self.system, self.comps, self.options, self.out_dir = system, comps, options, out_dir
        self.start, self.step = start, step
        self.status, self.message, self.failed = "completed", "", None
        self.k_done = 0
        self.plan: _Plan | None = None
        self.rec: CsvRecorder | None = None
        self.metrics: MissionMetrics | None = None
        self.last = _Last()
        self.loop_started: float | None = None
        self.loop_ended: float | None = None

    def keep_last_sample(self) -> None:
        if self.rec is not None and not self.last.written:
            self.rec.write(self.last.t, self.last.row)
            self.last.written = True

    def summary(self) -> dict:
        out = {"status": self.status, "message": self.message, "failed_component": self.failed,
               "algorithm": self.options.algorithm, "step": self.step, "steps": self.k_done,
               "t_end": self.start + self.k_done * self.step}
        if self.metrics is not None:
            out.update(self.metrics.summary())
        if self.loop_started is not None:
            end = self.loop_ended if self.loop_ended is not None else time.perf_counter()
            out["step_loop_wall_time_s"] = end - self.loop_started  # stepping alone, without setup
        out["rows"] = self.rec.rows if self.rec is not None else 0
        out["results"] = "results.csv"
        out["fmus"] = {name: str(c.path) for name, c in self.comps.items()}
        out["parameters"] = {name: dict(c.parameters) for name, c in self.system.components.items()}
        return out


class _Watchdog(threading.Thread):
    """Ends the process when one ``fmi2DoStep`` runs longer than ``limit`` seconds.

    A call into an FMU cannot be interrupted; so that a hung FMU does not hang the run forever,
    this thread keeps the results (newest sample, ``summary.json`` with status ``timeout``),
    removes the extraction folders and exits the process with status 1.
    """

    def __init__(self, run: _Run, limit: float, started: float) -> None:
        super().__init__(name="quadfmu-step-watchdog", daemon=True)
        self.run_state, self.limit, self.started = run, limit, started
        self.current: tuple[str, float, float] | None = None
        self.stopped = threading.Event()

    def run(self) -> None:
        while not self.stopped.wait(min(0.05, self.limit / 4.0)):
            current = self.current
            if current is not None and time.monotonic() - current[2] > self.limit:
                self._expire(*current)

    def _expire(self, name: str, t: float, began: float) -> None:
        r = self.run_state
        r.status, r.failed = "timeout", name
        r.message = (f"{name}: fmi2DoStep from t = {t:.9g} s still running after {time.monotonic() - began:.3g} s "
                     f"(--step-timeout {self.limit:g} s); the process was ended")
        try:
            r.keep_last_sample()
            if r.rec is not None:
                r.rec.close()
            summary = r.summary()
            summary["wall_time_s"] = time.perf_counter() - self.started
            (r.out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
            for c in r.comps.values():
                c.remove_files()
            if r.system.extracted is not None:
                shutil.rmtree(r.system.extracted, ignore_errors=True)
            print(f"quadfmu simulate: error: {r.message}", file=sys.stderr, flush=True)
        finally:
            os._exit(1)


def _run(system, comps, order, mds, options, out_dir, start, step, n, every, stack, started) -> dict:
    r = _Run(system, comps, options, out_dir, start, step)
    signals = _Signals()
    watchdog = None
    if options.step_timeout is not None:
        watchdog = _Watchdog(r, options.step_timeout, started)
        watchdog.start()
        stack.callback(watchdog.stopped.set)

    def stepper(name: str) -> Callable[[float, float], None]:
        advance = comps[name].do_step
        if watchdog is None:
            return advance

        def timed(t: float, h: float) -> None:
            watchdog.current = (name, t, time.monotonic())
            advance(t, h)
            watchdog.current = None

        return timed

    try:
        with signals.installed():
            try:
                _initialise(system, comps, mds, start, start + n * step)
                plan = r.plan = _Plan(system, comps, options.record)
                rec = r.rec = stack.enter_context(CsvRecorder(out_dir / "results.csv", plan.columns))
                metrics = r.metrics = MissionMetrics(plan.columns)
                for port in plan.out.values():
                    port.get()
                _sample(plan, metrics, rec, r.last, start, options, record=True)
                bar = stack.enter_context(Progress(n, "simulate", enabled=options.progress))
                jacobi = options.algorithm == "jacobi"
                sequence = [(plan.puller(name), stepper(name), plan.out[name].get)
                            for name in (list(comps) if jacobi else order)]
                r.loop_started = time.perf_counter()
                for k in range(n):
                    t = start + k * step
                    if jacobi:
                        for pull, _, _ in sequence:
                            pull()
                        for _, advance, _ in sequence:
                            advance(t, step)
                        for _, _, get in sequence:
                            get()
                    else:
                        for pull, advance, get in sequence:
                            pull()
                            advance(t, step)
                            get()
                    r.k_done = k + 1
                    _sample(plan, metrics, rec, r.last, start + r.k_done * step, options,
                            record=r.k_done % every == 0 or r.k_done == n)
                    bar.update(r.k_done)
                    if signals.caught is not None:
                        raise KeyboardInterrupt
                r.loop_ended = time.perf_counter()
            except FmiError as exc:
                r.status = "discarded" if exc.status == "discard" else "error"
                r.message, r.failed = str(exc), exc.component
            except _Stop as exc:
                r.status, r.message, r.failed = exc.status, str(exc), exc.component
            except KeyboardInterrupt:
                r.status = "interrupted"
                name = signal.Signals(signals.caught).name if signals.caught else "SIGINT"
                r.message = f"interrupted by {name} after t = {start + r.k_done * step:.9g} s"
    finally:
        r.keep_last_sample()
    return r.summary()


def _sample(plan: _Plan, metrics: MissionMetrics, rec: CsvRecorder, last: _Last, t: float,
            options: RunOptions, record: bool) -> None:
    """Account for the sample at ``t``: metrics, the results file, the divergence guard."""
    row = plan.row()
    metrics.update(t, row)
    last.t, last.row, last.written = t, row, record
    if record:
        rec.write(t, row)
    if not math.isfinite(sum(row)):
        bad = [c for c, v in zip(plan.columns, row, strict=True) if not math.isfinite(v)]
        raise _Stop("diverged", f"non-finite value at t = {t:.9g} s: {', '.join(bad[:6])}", bad[0].split(".")[0])
    tilt = metrics.tilt_beyond(options.max_tilt_deg)
    if tilt is not None:
        raise _Stop("diverged", f"tilt {tilt:.3g} deg beyond {options.max_tilt_deg:g} deg at t = {t:.9g} s")
    distance = metrics.distance(row)
    if distance is not None and distance > options.box:
        raise _Stop("diverged", f"position {distance:.4g} m from the origin beyond {options.box:g} m "
                                f"at t = {t:.9g} s")


