"""The time grid of a run: ``t = start + k*step`` for integer ``k``, with every option about time checked.

A run of fixed steps has ``n`` base steps and a row every ``every`` steps; a component with a
rate of its own steps every ``rates[name]`` base steps. An error-controlled run counts in quanta of
half its smallest step (:mod:`cosim.engine.stepcontrol`), so that every step and its halves land
on the grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import OptionsError
from ..system.model import System
from .options import RunOptions
from .stepcontrol import StepControl

__all__ = ["DEFAULT_INTERVAL", "SECONDS_PER_STEP", "Grid", "duration", "grid_of", "output_interval", "time_grid"]

DEFAULT_INTERVAL = 0.01
"""Rows every 10 ms [s] when neither the options nor the system say otherwise (or every step, if longer)."""
SECONDS_PER_STEP = 1.3e-4
"""Wall time of one communication step of the paper's loop on the FMU route [s]: 9.4 s for its 70,000 steps
(measured 2026-12-25 on the 2-core machine, `quadfmu simulate`); the estimate a refused run quotes."""


@dataclass(frozen=True)
class Grid:
    """The run's time grid: ``t = start + k*step`` for ``k = 0..n``, a row every ``every`` steps."""

    start: float
    step: float
    n: int
    every: int
    rates: dict[str, int] = field(default_factory=dict)  # component -> base steps per step of its own
    control: StepControl | None = None  # error-controlled steps: ``step`` is then the quantum of time

    def time(self, k: int) -> float:
        """The time of grid point ``k`` [s]: ``start + k*step``, never accumulated."""
        return self.start + k * self.step

    @property
    def stop(self) -> float:
        """The time of the last grid point [s]."""
        return self.start + self.n * self.step


def time_grid(start: float, stop: float, step: float, interval: float) -> tuple[int, int]:
    """The number of steps from ``start`` to ``stop`` and the number of steps between output rows.

    Times are ``start + k*step`` with an integer ``k``; both counts are checked to 1e-9 relative.

    Raises
    ------
    OptionsError
        A step that is not positive, a stop time or an output interval that is not a whole
        number of steps; the message gives the values in s.
    """
    if not step > 0.0:
        raise OptionsError(f"step = {step!r} s is invalid: expected > 0 s")
    n = round((stop - start) / step)
    if n < 1 or abs(start + n * step - stop) > 1e-9 * max(1.0, abs(stop)):
        raise OptionsError(f"stop = {stop!r} s is not a whole number of steps of {step!r} s from {start!r} s")
    every = round(interval / step)
    if every < 1 or abs(every * step - interval) > 1e-9 * interval:
        raise OptionsError(f"output interval {interval!r} s is not a whole number of steps of {step!r} s")
    return n, every


def output_interval(system: System, options: RunOptions, step: float) -> float:
    """The interval of the rows [s]: the options', else the system's, else :data:`DEFAULT_INTERVAL` made a
    whole number of ``step`` (rounded up: never finer than 10 ms, nor than one step)."""
    if options.output_interval is not None:
        return options.output_interval
    if system.output_interval is not None:
        return system.output_interval
    if not step > 0.0:
        return DEFAULT_INTERVAL  # time_grid refuses the step itself
    return max(1, math.ceil(DEFAULT_INTERVAL / step - 1e-9)) * step


def grid_of(system: System, options: RunOptions) -> Grid:
    """The time grid of a run of ``system``, with every option checked.

    The options' own values are checked by :meth:`~cosim.engine.options.RunOptions.check`, which the
    session calls first.

    Raises
    ------
    OptionsError
        A step or stop time that does not fit the system, rates or step control that cannot run.
    """
    stop = options.stop if options.stop is not None else system.stop
    step = options.step if options.step is not None else system.step
    if stop is None or step is None:
        missing = [(what, flag) for what, flag, v in (("stop time", "stop", stop), ("step", "step", step)) if v is None]
        raise OptionsError(f"system {system.name!r} gives no {' or '.join(w for w, _ in missing)}; pass "
                           + " and ".join(f"--{f} (RunOptions.{f})" for _, f in missing))
    if options.tolerance is not None:
        grid = _controlled_grid(system, options, stop, step)
        _refuse_endless(grid.n // 2, 2.0 * grid.step, stop, options.max_steps, "at most ")  # at the minimum step
        return grid
    n, every = time_grid(system.start, stop, step, output_interval(system, options, step))
    _refuse_endless(n, step, stop, options.max_steps)
    rates = _decimations(system, {**system.rates, **(options.rates or {})}, step, n)
    return Grid(system.start, step, n, every, rates)


def duration(seconds: float) -> str:
    """``seconds`` as a person reads a long time: ``40 s``, ``2.5 hours``, ``81 days``, ``3e+04 years``."""
    for unit, length in (("years", 365.25 * 86400.0), ("days", 86400.0), ("hours", 3600.0), ("minutes", 60.0)):
        if seconds >= 2.0 * length:
            return f"{seconds / length:.3g} {unit}"
    return f"{seconds:.3g} s"


def _refuse_endless(n: int, step: float, stop: float, limit: float, bound: str = "") -> None:
    """A run of ``n`` steps over ``limit`` is refused, with the estimate of its time (``bound``: "at most ")."""
    if n > limit:
        raise OptionsError(f"stop = {stop!r} s at a step of {step!r} s is {bound}{n:.3g} steps, over the limit of "
                           f"{limit:.3g}: about {duration(n * SECONDS_PER_STEP)} at the paper's loop's "
                           f"{SECONDS_PER_STEP * 1e3:.2g} ms a step; raise the limit with --max-steps "
                           "(RunOptions.max_steps) to run it")


def _controlled_grid(system: System, options: RunOptions, stop: float, step: float) -> Grid:
    """The grid of an error-controlled run: quanta of half the smallest step (:mod:`cosim.engine.stepcontrol`)."""
    tol = options.tolerance
    if not (isinstance(tol, int | float) and math.isfinite(tol) and tol > 0.0):
        raise OptionsError(f"tolerance {tol!r} is invalid: expected a number > 0")
    if options.rates or system.rates:
        raise OptionsError("error-controlled steps (a tolerance) and per-component rates cannot be combined")
    min_step = options.min_step if options.min_step is not None else step / 10.0
    interval = output_interval(system, options, min_step)
    max_step = options.max_step if options.max_step is not None else interval
    for label, value in (("minimum step", min_step), ("maximum step", max_step)):
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
            raise OptionsError(f"{label} {value!r} s is invalid: expected > 0 s")
    if not min_step <= step <= max_step:
        raise OptionsError(f"the first step {step!r} s must lie between the minimum step {min_step!r} s and the "
                           f"maximum step {max_step!r} s")
    whole = (f"with a tolerance, the run and the output interval ({interval!r} s) must be whole "
             f"numbers of minimum steps ({min_step!r} s)")
    try:
        n, every = time_grid(system.start, stop, min_step / 2.0, interval)
    except OptionsError:
        raise OptionsError(whole) from None
    if n % 2 or every % 2:
        raise OptionsError(whole)
    n_max = 2 * int(max_step / min_step + 1e-9)
    control = StepControl(float(tol), min_step / 2.0, 2, n_max, 2 * int(step / min_step + 1e-9))
    return Grid(system.start, min_step / 2.0, n, every, control=control)


def _decimations(system: System, rates: dict[str, float], step: float, n: int) -> dict[str, int]:
    """Each component's step as a whole number of base steps (1 when not given)."""
    out = {}
    for name, rate in rates.items():
        if name not in system.components:
            raise OptionsError(f"rate of {name}: no such component; components: {', '.join(system.components)}")
        if not (isinstance(rate, int | float) and math.isfinite(rate) and rate > 0.0):
            raise OptionsError(f"{name}: communication step {rate!r} s is invalid: expected > 0 s")
        m = round(rate / step)
        if m < 1 or abs(m * step - rate) > 1e-9 * rate:
            raise OptionsError(f"{name}: communication step {rate!r} s is not a whole multiple of the base step "
                               f"{step!r} s")
        if n % m:
            raise OptionsError(f"{name}: communication step {rate!r} s does not divide the run's "
                               f"{n * step:.9g} s ({n} base steps of {step!r} s)")
        out[name] = m
    return out
