"""How a run advances over its grid: the two ways of stepping a co-simulation algorithm.

A co-simulation algorithm is a :class:`~cosim.engine.schemes.Scheme` (:mod:`cosim.engine.schemes`): it owns
its calling order, says whether it solves algebraic loops and what it needs of the FMUs. A :class:`Stepping`
steps the components from grid point 0 to the grid's last with the scheme's
macro step, calling ``accept(k)`` after each macro step with the grid points passed so far;
``accept`` samples the outputs (observers may end the run there) and checks for an interruption.
It knows nothing of observers, files or signals.

* :class:`FixedStep`: every base step ``t0 + k*h`` in turn (any rates);
* :class:`StepDoubling`: error-controlled steps with rollback (:mod:`cosim.engine.stepcontrol`); a
  step that an FMU discards (it could not complete it) is rolled back and tried shorter too. It
  needs every FMU to save and restore its state (:meth:`StepDoubling.refusals`).

:func:`stepping_class` picks the one a grid asks for, :func:`stepping_for` makes it; :func:`refusals` is
what a session checks before a run.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol

from ..errors import FmiError, OptionsError
from .grid import Grid
from .schemes import Entry, Scheme, span
from .stepcontrol import StepControl, StepStats, error_norm

__all__ = ["FixedStep", "Outputs", "Stateful", "StepDoubling", "Stepping", "refusals", "stepping_class",
           "stepping_for"]

class Stepping(Protocol):
    """Advances a run over its grid."""

    def run(self, accept: Callable[[int], None]) -> None:
        """Step to the grid's last point, calling ``accept(k)`` after each macro step (``k`` grid points passed)."""

    def steps(self) -> int:
        """Macro steps taken so far."""

    def report(self) -> dict:
        """The algorithm's sections of the run's summary (none, or ``step_control``)."""

    @staticmethod
    def refusals(comps: Mapping[str, Any]) -> list[str]:
        """Why the instantiated components ``comps`` cannot be stepped this way (checked before the run)."""


class Stateful(Protocol):
    """A component whose state can be saved and put back (FMI's get, set and free FMU state)."""

    def get_state(self) -> Any: ...

    def set_state(self, state: Any) -> None: ...

    def free_state(self, state: Any) -> None: ...


class Outputs(Protocol):
    """The outputs of a run's components as the plan holds them."""

    def snapshot(self) -> list[bytes]: ...

    def restore(self, snapshot: list[bytes]) -> None: ...

    def connected(self) -> list[float]: ...


class FixedStep:
    """Fixed steps: ``step(k, t)`` for every base step ``k`` of the grid.

    Parameters
    ----------
    grid : Grid
    step : callable
        ``step(k, t)``: the macro step from grid point ``k`` at ``t`` [s] (:func:`macro_step`).
    """

    def __init__(self, grid: Grid, step: Callable[[int, float], None]) -> None:
        self.grid, self._step = grid, step
        self._done = 0

    @staticmethod
    def refusals(comps: Mapping[str, Any]) -> list[str]:
        return []

    def run(self, accept: Callable[[int], None]) -> None:
        g, step = self.grid, self._step
        for k in range(g.n):
            step(k, g.start + k * g.step)
            self._done = k + 1
            accept(k + 1)

    def steps(self) -> int:
        return self._done

    def report(self) -> dict:
        return {}


class StepDoubling:
    """Step doubling with rollback, in quanta ``grid.step`` of time (see :mod:`cosim.engine.stepcontrol`).

    Each step is taken over ``H`` and again as two halves from the same saved states; the
    difference of the connected outputs decides whether the halves are kept or every component is
    rolled back and the step tried shorter. A step is cut to end on the next output time.

    Parameters
    ----------
    grid : Grid
        With ``control`` set.
    step : callable
        ``step(t, h)``: every component over ``h`` from ``t`` [s] (:func:`single_rate`).
    components : sequence of Stateful
        Every component of the run, to save and put back.
    outputs : Outputs
        The plan's output buffers.
    """

    def __init__(self, grid: Grid, step: Callable[[float, float], None], components: Sequence[Stateful],
                 outputs: Outputs) -> None:
        if grid.control is None:
            raise OptionsError("step doubling needs a grid with step control (a tolerance)")
        self.grid, self.control = grid, grid.control
        self._step, self._comps, self._outputs = step, list(components), outputs
        self.stats = StepStats()

    @staticmethod
    def refusals(comps: Mapping[str, Any]) -> list[str]:
        """Every FMU must save and restore its state, to be rolled back."""
        stateless = [f"{n} ({c.path})" for n, c in comps.items() if not c.md.coSimulation.canGetAndSetFMUstate]
        if not stateless:
            return []
        return ["error-controlled steps roll FMUs back, which needs canGetAndSetFMUstate (canGetAndSetFMUState "
                f"in FMI 3.0); these FMUs cannot save their state: {', '.join(stateless)}"]

    def run(self, accept: Callable[[int], None]) -> None:
        g, c, step = self.grid, self.control, self._step
        q, n, j = g.step, c.n_start, 0
        while j < g.n:
            m = min(n, g.every - j % g.every, g.n - j)  # end on the next output time
            t = g.start + j * q
            m, err = self._attempt(step, c, t, j, m)
            self.stats.accept(m * q, forced=err > 1.0)
            n = c.next(m, err)
            j += m
            accept(j)

    def _attempt(self, step: Callable[[float, float], None], c: StepControl, t: float, j: int,
                 m: int) -> tuple[int, float]:
        """Take the step of ``m`` quanta from grid point ``j``, shorter until it is accepted: ``(m, err)``."""
        q = self.grid.step
        saved, outputs = [comp.get_state() for comp in self._comps], self._outputs.snapshot()
        try:
            while True:
                try:
                    g = self.grid
                    step(t, span(g.start, q, j, m))
                    full = self._outputs.connected()
                    self._roll_back(saved, outputs)
                    half = m // 2
                    step(t, span(g.start, q, j, half))
                    step(g.time(j + half), span(g.start, q, j + half, m - half))
                except FmiError as exc:  # an FMU could not complete the step: try it shorter, down to the least
                    if exc.status != "discard" or m <= c.n_min:
                        raise
                    self.stats.rejected += 1
                    self.stats.discarded += 1
                    self._roll_back(saved, outputs)
                    m = c.clamp(m / 2)
                    continue
                err = error_norm(full, self._outputs.connected(), c.tolerance)
                if err <= 1.0 or m <= c.n_min:
                    return m, err
                self.stats.rejected += 1
                self._roll_back(saved, outputs)
                m = min(m - 2, c.next(m, err))
        finally:
            for comp, state in zip(self._comps, saved, strict=True):
                comp.free_state(state)

    def _roll_back(self, saved: list, outputs: list[bytes]) -> None:
        for comp, state in zip(self._comps, saved, strict=True):
            comp.set_state(state)
        self._outputs.restore(outputs)

    def steps(self) -> int:
        return self.stats.taken

    def report(self) -> dict:
        return {"step_control": self.stats.summary(self.control)}


def stepping_class(grid: Grid) -> type[FixedStep] | type[StepDoubling]:
    """How ``grid`` is stepped: :class:`StepDoubling` when it has step control, else :class:`FixedStep`."""
    return StepDoubling if grid.control is not None else FixedStep


def refusals(scheme: Scheme, grid: Grid, comps: Mapping[str, Any]) -> list[str]:
    """Why ``comps`` cannot run under ``scheme`` on ``grid``: what the scheme and the stepping need of the FMUs."""
    return scheme.refusals(comps) + stepping_class(grid).refusals(comps)


def stepping_for(grid: Grid, scheme: Scheme, entries: list[Entry], components: Sequence[Stateful],
                 outputs: Outputs) -> Stepping:
    """The stepping of ``entries`` (in ``scheme``'s calling order) over ``grid``."""
    if grid.control is not None:
        return StepDoubling(grid, scheme.single_rate(entries), components, outputs)
    return FixedStep(grid, scheme.macro_step(entries, grid.step, grid.start))
