"""One run of a loaded system, over FMI 2.0 and 3.0 co-simulation FMUs alike.

A run initialises its components (:mod:`cosim.engine.wiring`), builds its transfer plan
(:mod:`cosim.engine.plan`) and its observers (:mod:`cosim.observe`), and steps its co-simulation
algorithm's calling order (Gauss-Seidel, Jacobi or another :class:`~cosim.engine.schemes.Scheme`) with a
:mod:`~cosim.engine.stepping`: fixed steps on the grid
``t = t0 + k*h`` with every component at the base step or each at its own rate, or error-controlled
steps with rollback. After each macro step the outputs are sampled: ``results.csv``, the
non-finite guard, the options' observers, the progress bar.

A run ends with an :class:`~cosim.errors.Outcome`: ``completed``; ``diverged`` (a non-finite
output, or an observer's guard such as the mission's tilt and box); ``discarded`` or ``error`` (an
FMU's status, naming it and the time); ``terminated`` (an FMU asked to end the simulation: the last
row is at the time it reached, with its outputs there); ``interrupted``; or
``timeout`` (one step ran past ``step_timeout``: the caller gets the summary back and the hung
instance is left alone, see :mod:`cosim.engine.watchdog`). The rows computed so far are on disk in
every case, the last sample included.
"""

from __future__ import annotations

import time
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import COMPLETED, FmiError, Outcome, RunEnded
from ..observe.guard import FiniteGuard
from ..observe.progress import Progress
from ..observe.protocol import Observer
from ..observe.recorder import ResultsRecorder
from ..system.model import System
from .grid import Grid
from .loops import LoopSolver
from .options import RunOptions
from .plan import Plan
from .schemes import Entry, Scheme, scheme_of
from .signals import Signals
from .stepping import Stepping, stepping_for
from .summary import RunSummary
from .watchdog import Watchdog
from .wiring import Wiring, initialise

__all__ = ["Execution", "LoopState"]


@dataclass
class LoopState:
    """Where a run's loop stands."""

    k: int = 0  # grid points passed: base steps, or quanta with a tolerance
    started: float | None = None  # wall-clock time the stepping began and ended [s, perf_counter]
    ended: float | None = None


class Execution:
    """One run as it executes: its components, plan, observers and stepping, and the summary it reports whichever
    way it ends (what a caller gets back is :class:`cosim.engine.result.Run`).

    Parameters
    ----------
    system : System
        With the run's parameter values.
    comps : dict
        The instantiated components by name.
    options : RunOptions
    out_dir : Path
        Where ``results.csv`` goes.
    grid : Grid
        From :func:`~cosim.engine.grid.grid_of`.
    wiring : Wiring
        From :meth:`~cosim.engine.wiring.Wiring.of`.
    """

    def __init__(self, system: System, comps: dict[str, Any], options: RunOptions, out_dir: Path, grid: Grid,
                 wiring: Wiring) -> None:
        self.system, self.comps, self.options, self.out_dir = system, comps, options, Path(out_dir)
        self.grid, self.wiring = grid, wiring
        self.scheme: Scheme = scheme_of(options.algorithm)
        self.outcome: Outcome = COMPLETED
        self.state = LoopState()
        self.plan: Plan | None = None
        self.stepping: Stepping | None = None
        self.recorder: ResultsRecorder | None = None
        self.observers: list[tuple[str, Observer]] = []  # the options' observers, by the name of their section
        self.loops: list[LoopSolver] = []  # the algebraic loops solved at each communication point
        self.initial_loops: list[dict] = []  # and how those of initialisation were solved
        self.watchdog = Watchdog(options.step_timeout) if options.step_timeout is not None else None
        self._stack = ExitStack()  # the open results and progress bar

    @property
    def abandoned(self) -> bool:
        """Whether the run was given up while a step hung (its instances must not be called again)."""
        return self.watchdog is not None and self.watchdog.verdict is not None

    def execute(self) -> RunSummary:
        """Run to the end (with a step timeout, in a thread of its own) and return the summary."""
        signals = Signals()
        with signals.installed():
            if self.watchdog is None:
                self._loop(signals)
            else:
                self.watchdog.run(lambda: self._loop(signals), self._give_up)
        return self.summary()

    def _give_up(self, outcome: Outcome) -> None:
        """A step hangs: keep the results, and leave every instance as it is."""
        self.outcome = outcome
        self._stack.close()
        for c in self.comps.values():
            c.abandon()  # no FMI call into a process that one of them is still inside

    def _loop(self, signals: Signals) -> None:
        g = self.grid
        with self._stack:
            try:
                settings = self.options.loops.check()
                self.initial_loops = initialise(self.system, self.comps, self.wiring, g.start, g.stop, settings)
                plan = self.plan = Plan(self.system, self.comps, self.options.record, self.wiring.scales)
                if self.scheme.solves_loops:
                    order = self.wiring.order
                    self.loops = [LoopSolver(loop, sorted(loop.components, key=order.index), plan.links,
                                             {n: plan.inp[n]["Real"].transfer for n in loop.components},
                                             {n: plan.out[n]["Real"].transfer for n in loop.components}, settings,
                                             [plan.getter(n) for n in loop.components if plan.reads_more(n)])
                                  for loop in self.wiring.loops]
                observers = self._observers(plan)
                for name in self.comps:
                    plan.getter(name)()
                sample = self._sampler(plan, observers)
                sample(g.start)
                for comp in self.comps.values():  # a controlled run sets states back: the FMUs must keep them
                    comp.no_set_prior = g.control is None
                self.stepping = stepping_for(g, self.scheme, self._entries(plan), list(self.comps.values()), plan)

                state, start, step = self.state, g.start, g.step

                def accept(k: int) -> None:  # after every macro step: on the hot path
                    state.k = k
                    t = start + k * step
                    sample(t)
                    if signals.caught is not None:
                        signals.check(t)

                self.state.started = time.perf_counter()
                self.stepping.run(accept)
                self.state.ended = time.perf_counter()
            except (RunEnded, FmiError) as exc:
                if not self.abandoned:
                    self.outcome = exc.outcome
                    if self.outcome.time is not None:
                        self._final_row(self.outcome)

    def _final_row(self, outcome: Outcome) -> None:
        """The row of a run that ended off its grid, at the time it reached: the outputs of the component
        that ended it as they are there, the others' as last read."""
        if self.plan is None or self.recorder is None:
            return
        try:
            if outcome.component in self.comps:
                self.plan.getter(outcome.component)()
        except FmiError:
            return  # the held sample stays the last row
        self.recorder.final(outcome.time, self.plan.row())

    def _observers(self, plan: Plan) -> list[Observer]:
        """The run's observers in calling order: results, the guard, the options' observers, progress (if shown)."""
        g = self.grid
        self.recorder = self._stack.enter_context(ResultsRecorder(
            self.out_dir / "results.csv", plan.recorded_columns, plan.recorded_kinds, plan.pick,
            plan.others if plan.other_columns else None, g.start, g.step, g.every, g.n))
        attached = ((spec.name, spec.attach(plan.columns, plan.drivers)) for spec in self.options.observers)
        self.observers = [(name, obs) for name, obs in attached if obs is not None]
        observers = [self.recorder, FiniteGuard(plan.columns), *(obs for _, obs in self.observers)]
        if self.options.progress:
            observers.append(self._stack.enter_context(Progress(g.start, g.stop, "simulate")))
        return observers

    @staticmethod
    def _sampler(plan: Plan, observers: list[Observer]):
        """``sample(t)``: the watched outputs at ``t`` [s] to every observer; one may end the run."""
        def sample(t: float) -> None:
            row = plan.row()
            for observer in observers:
                why = observer.update(t, row)
                if why is not None:
                    raise RunEnded(Outcome("diverged", why))

        return sample

    def _entries(self, plan: Plan) -> list[Entry]:
        """Each component's part in a macro step, in calling order; the last member of a loop settles it."""
        names = self.scheme.order(list(self.comps), self.wiring.order)
        settles = {max(solver.loop.components, key=names.index): solver.settle for solver in self.loops}
        entries = []
        for name in names:
            comp = self.comps[name]
            advance = comp.do_step
            if self.watchdog is not None:
                advance = self.watchdog.timed(name, f"{getattr(comp, 'FMI', 'fmi')}DoStep", advance)
            entries.append(Entry(plan.puller(name), advance, plan.getter(name), self.grid.rates.get(name, 1),
                                 settles.get(name)))
        return entries

    def summary(self) -> RunSummary:
        """What the run reports, whichever way it ended (without the session's warnings, notes and wall time)."""
        g, o, alg, state = self.grid, self.outcome, self.stepping, self.state
        report = dict(alg.report()) if alg is not None else {}  # step_control, or sections of its own
        wall = None
        if state.started is not None:
            wall = (state.ended if state.ended is not None else time.perf_counter()) - state.started
        return RunSummary(
            status=o.status, message=o.message, failed_component=o.component, algorithm=self.scheme.name,
            step=g.step if g.control is None else g.control.n_start * g.step,
            rates={} if g.control else {name: g.step * g.rates.get(name, 1) for name in self.comps},
            steps=alg.steps() if alg is not None else state.k,
            t_end=o.time if o.time is not None else g.time(state.k),
            step_control=report.pop("step_control", None),
            loops=({"initialisation": self.initial_loops, "steps": [s.summary() for s in self.loops]}
                   if self.loops or self.initial_loops else None),
            sections=report | {name: observer.summary() for name, observer in self.observers},
            step_loop_wall_time_s=wall,  # stepping alone, without setup
            rows=self.recorder.rows if self.recorder is not None else 0,
            fmus={name: str(c.path) for name, c in self.comps.items()},
            parameters={name: dict(c.parameters) for name, c in self.system.components.items()})
