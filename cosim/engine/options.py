"""How to run a system: :class:`RunOptions`, and the names the engine gives to what a run reports."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..errors import OptionsError
from ..observe.protocol import ObserverSpec
from .loops import LoopSettings
from .schemes import ALGORITHMS, DEFAULT_ALGORITHM, Scheme, scheme_of
from .summary import GENERIC_FIELDS

__all__ = ["ALGORITHMS", "GENERIC_FIELDS", "MAX_STEPS", "RunOptions"]

MAX_STEPS = 1e9
"""The most communication steps a run takes unless told otherwise (RunOptions.max_steps, --max-steps): the
paper's loop needs 70,000; a billion would run for days on the FMU route (grid.SECONDS_PER_STEP)."""



@dataclass
class RunOptions:
    """How to run a system (times in s)."""

    stop: float | None = None
    step: float | None = None
    algorithm: str | Scheme = DEFAULT_ALGORITHM  # a name of ALGORITHMS (cosim.engine.schemes), or a Scheme
    output_interval: float | None = None  # default: the system's, else 10 ms or the step if larger (whole steps)
    record: list[str] | None = None  # comp.var names; default every Real output but der_*
    observers: Sequence[ObserverSpec] = ()  # e.g. (cosim.quadrotor.MISSION,): each adds its section to the summary
    progress: bool = False
    step_timeout: float | None = None  # wall-clock limit of one FMU step [s]
    rates: dict[str, float] | None = None  # component -> its communication step [s], over the system's rates
    tolerance: float | None = None  # error-controlled steps (cosim.engine.stepcontrol); step is then the first step
    min_step: float | None = None  # smallest step with a tolerance [s] (default step / 10)
    max_step: float | None = None  # largest step with a tolerance [s] (default the output interval)
    report: Callable[[str], None] | None = None  # told each warning and note of the checks, before the first step
    checks: Sequence[Callable[[Any, dict], list]] = ()  # more checks of the system before it runs: -> Problems
    loops: LoopSettings = field(default_factory=LoopSettings)  # how algebraic loops are solved (cosim.engine.loops)
    max_steps: float = MAX_STEPS  # a run of more communication steps is refused before it starts

    def check(self) -> RunOptions:
        """The options, checked on their own (:func:`~cosim.engine.grid.grid_of` checks them against the system).

        Raises
        ------
        OptionsError
            An unknown algorithm, observers whose names clash, a step timeout that is not > 0, bad loop settings.
        """
        scheme_of(self.algorithm)
        names = [spec.name for spec in self.observers]
        if len(set(names)) != len(names) or set(GENERIC_FIELDS) & set(names):
            raise OptionsError(f"observer names {names} must differ from each other and from the summary's own fields")
        if self.step_timeout is not None and not self.step_timeout > 0.0:
            raise OptionsError(f"step timeout {self.step_timeout!r} s is invalid: expected > 0 s")
        if not (isinstance(self.max_steps, int | float) and self.max_steps >= 1):
            raise OptionsError(f"max_steps {self.max_steps!r} is invalid: expected a number of steps >= 1")
        self.loops.check()
        return self
