"""Every error of the engine and its tools, on one base class, and how a run ends.

All of them derive from :class:`CosimError`; the ones that mean bad input also derive from
``ValueError`` (as python-control's do), so ``except ValueError`` keeps catching them. Each message
names the component, the variable or the file, and the value.

A run ends one way: with an :class:`Outcome` (a status, a message, the component at fault). Anything
that ends a run early raises :class:`RunEnded` carrying its outcome: the engine's non-finite guard,
an observer's guard, an FMU that asks to terminate, a step that overran its time limit, an
interruption, and the monolithic reference run's failures alike. An :class:`FmiError` inside a run
ends it too, with the outcome :attr:`FmiError.outcome`.

This module imports nothing of the project: every room of :mod:`cosim` may import it.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

__all__ = ["FMI_STATUS", "STATUSES", "ArchiveError", "ContainerError", "CosimError", "FmiError", "FmiStatus",
           "FmuLoadError", "LoopNotConverged", "MissingExtra", "OptionsError",
           "Outcome", "Problem", "RunEnded", "SessionError", "SspError", "SweepError", "SystemCheckError",
           "UsageError", "status_label"]

class FmiStatus(IntEnum):
    """The status an FMI function returns: ``fmi2Status`` and ``fmi3Status`` share the codes (FMI 3.0 has no
    pending)."""

    OK = 0
    WARNING = 1
    DISCARD = 2
    ERROR = 3
    FATAL = 4
    PENDING = 5

    @property
    def label(self) -> str:
        """The name as messages and ``summary.json`` give it: ``"discard"``."""
        return self.name.lower()


FMI_STATUS = tuple(s.label for s in FmiStatus)
"""The FMI status codes 0 to 5 by name (``fmi2Status`` and ``fmi3Status`` share them)."""

STATUSES = ("completed", "diverged", "discarded", "error", "terminated", "interrupted", "timeout", "failed")
"""How a run can end (:attr:`Outcome.status`)."""


def status_label(code: int) -> str:
    """The name of an FMI status code (``"discard"`` for 2), or ``"illegal status N"``."""
    try:
        return FmiStatus(code).label
    except ValueError:
        return f"illegal status {code}"


@dataclass(frozen=True)
class Outcome:
    """How a run ended.

    Attributes
    ----------
    status : str
        One of :data:`STATUSES`.
    message : str
        What happened, where and when; empty for a completed run.
    component : str or None
        The component at fault, when there is one.
    time : float or None
        The time the run reached [s], when it ended off its grid (an FMU that asked to end the
        simulation at its last successful time); else the run's last grid point tells.
    """

    status: str
    message: str = ""
    component: str | None = None
    time: float | None = None


COMPLETED = Outcome("completed")


@dataclass(frozen=True)
class Problem:
    """One finding of the checks: ``level`` is ``error`` (the run is refused), ``warning`` or ``note``."""

    level: str
    component: str
    variable: str
    message: str

    @property
    def text(self) -> str:
        """What and where, without the level: for a message that says "error" already."""
        where = f"{self.component}.{self.variable}" if self.variable else self.component
        return f"{where}: {self.message}"

    def __str__(self) -> str:
        return f"{self.level}: {self.text}"


class CosimError(Exception):
    """The base of every error raised by :mod:`cosim`."""


class FmuLoadError(CosimError):
    """An FMU file that cannot be used; the message names the component and the file."""


class ArchiveError(CosimError, ValueError):
    """An archive entry that would reach outside the folder it is extracted into."""


class SspError(CosimError, ValueError):
    """A system description that cannot be read; the message names the file and the element."""


class ContainerError(CosimError):
    """A system that cannot become one FMU (``quadfmu build --system``), or a container that could not be built."""


class OptionsError(CosimError, ValueError):
    """Run options that do not fit the system (a step, stop time, rate or tolerance); nothing has run."""


class SweepError(CosimError, ValueError):
    """A sweep specification that cannot be read or resumed; the message quotes it."""


class MissingExtra(SweepError):  # noqa: N818  (a SweepError whose message names the extra to install)
    """A sweep that needs an optional dependency that is not installed: the message says which extra brings it."""

    def __init__(self, what: str, extra: str) -> None:
        super().__init__(f"{what} need the {extra} extra: pip install 'quadrotor-fmi[{extra}]'")


class UsageError(CosimError, ValueError):
    """Bad input on the command line; the message says what and where."""


class SessionError(CosimError, RuntimeError):
    """A session that cannot run again (an instance of its last run cannot be called)."""


class SystemCheckError(CosimError):
    """The system cannot run: its problems, each naming the component and the variable."""

    def __init__(self, problems: list[Problem]) -> None:
        self.problems = problems
        super().__init__("; ".join(str(p) for p in problems))


class FmiError(CosimError):
    """An FMI call that did not return OK.

    Attributes
    ----------
    component, function : str
    status : str
        ``discard``, ``error``, ``fatal`` (or ``pending``).
    time : float
        Simulation time of the call [s].
    """

    def __init__(self, component: str, function: str, status: int, time: float, detail: str = "") -> None:
        self.component, self.function, self.time = component, function, time
        self.status = status_label(status)
        text = f"{component}: {function} returned {self.status} at t = {time:.9g} s"
        super().__init__(text + (f": {detail}" if detail else ""))

    @classmethod
    def refused(cls, component: str, function: str, time: float, why: str) -> FmiError:
        """An error that no FMI call returned: ``function`` was not called, because of ``why``. It ends a run
        as an ``error`` does."""
        error = cls(component, function, FmiStatus.ERROR, time)
        error.args = (f"{component}: {function} not called at t = {time:.9g} s: {why}",)
        return error

    @property
    def outcome(self) -> Outcome:
        """The run's outcome when this error ends it: ``discarded`` for a discard, else ``error``."""
        return Outcome("discarded" if self.status == "discard" else "error", str(self), self.component)


class LoopNotConverged(CosimError):  # noqa: N818  (the engine turns it into the run's outcome)
    """An algebraic loop's iteration did not converge (the engine ends the run as ``failed``, saying so)."""

    def __init__(self, iterations: int, residual: float) -> None:
        super().__init__(f"{iterations} iterations, residual {residual:.3g}")
        self.iterations, self.residual = iterations, residual


class RunEnded(CosimError):  # noqa: N818  (an outcome, not a fault: the run reports it in its summary)
    """Ends a run with :attr:`outcome` (raised between steps, or by an FMU call that asks to end)."""

    def __init__(self, outcome: Outcome) -> None:
        super().__init__(outcome.message)
        self.outcome = outcome
