"""An FMI 2.0 co-simulation FMU as one component of a system (:class:`Fmi2Component`).

What FMI 2.0 has of its own: ``fmi2SetupExperiment`` before initialisation, a step with one flag,
the types Real, Integer, Boolean and String (all of them the engine's buffer types), and messages
that are printf formats, delivered with the instance's name (:class:`LogRouter`).
"""

from __future__ import annotations

from collections import deque
from ctypes import POINTER, byref, c_char_p, c_double, c_int, c_void_p
from pathlib import Path
from typing import Any, ClassVar

from fmpy.fmi1 import calloc, free
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2Boolean,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Integer,
    fmi2Real,
    printLogMessage,
)

from ..errors import FmiStatus, FmuLoadError, Outcome, RunEnded, status_label
from .base import FmuComponent, shared_signatures, terminated_message

__all__ = ["Fmi2Component", "LogRouter"]

_CO_SIMULATION = 1  # fmi2Type fmi2CoSimulation
_LAST_SUCCESSFUL_TIME, _TERMINATED = 2, 3  # fmi2StatusKind

# fmpy's printing logger, kept alive so that it can be put back as the process's message sink
_PRINT_LOGGER = fmi2CallbackLoggerTYPE(printLogMessage)


def _add_logger_proxy(callbacks: fmi2CallbackFunctions) -> None:
    try:
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(byref(callbacks))
    except Exception:
        pass


class LogRouter:
    """Delivers FMI 2.0 messages to the component that sent them, by instance name.

    fmpy formats printf-style messages in a native proxy that keeps a single Python callback for
    the whole process; every component of a run therefore shares this router's callback, and the
    router hands each message to the component with that instance name. :meth:`release` puts
    fmpy's printing logger back, so no callback of a finished run is left behind.
    """

    def __init__(self) -> None:
        self.sinks: dict[str, deque] = {}
        self.unrouted: deque[tuple[str, str, str]] = deque(maxlen=50)
        self.callback = fmi2CallbackLoggerTYPE(self._log)

    def _log(self, env, instance, status, category, message) -> None:
        name = instance.decode("utf-8", "replace") if instance else ""
        text = message.decode("utf-8", "replace") if message else ""
        sink = self.sinks.get(name)
        if sink is not None:
            sink.append((status_label(status), text))
        else:
            self.unrouted.append((name, status_label(status), text))

    def callbacks(self, name: str, sink: deque) -> fmi2CallbackFunctions:
        """The callback structure for one instance, its messages going to ``sink``."""
        self.sinks[name] = sink
        cb = fmi2CallbackFunctions()
        cb.logger = self.callback
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        _add_logger_proxy(cb)
        return cb

    def release(self) -> None:
        """Make fmpy's printing logger the process's message sink again."""
        cb = fmi2CallbackFunctions()
        cb.logger = _PRINT_LOGGER
        _add_logger_proxy(cb)


class Fmi2Component(FmuComponent):
    """One instance of an FMI 2.0 co-simulation FMU in a system (see :class:`~cosim.fmi.base.FmuComponent`)."""

    FMI, STATE, COUNTED, LOADER = "fmi2", "FMUstate", False, FMU2Slave
    NATIVE: ClassVar[dict[str, tuple[Any, str]]] = {
        "Real": (fmi2Real, "Real"), "Integer": (fmi2Integer, "Integer"), "Boolean": (fmi2Boolean, "Boolean"),
        "Enumeration": (fmi2Integer, "Integer")}
    SIGNATURES: ClassVar[dict[str, tuple[Any, tuple]]] = {
        **shared_signatures("FMUstate"),
        "Instantiate": (c_void_p, (c_char_p, c_int, c_char_p, c_char_p, POINTER(fmi2CallbackFunctions), c_int, c_int)),
        "SetupExperiment": (c_int, (c_void_p, c_int, c_double, c_double, c_int, c_double)),
        "EnterInitializationMode": (c_int, (c_void_p,)),
        "DoStep": (c_int, (c_void_p, c_double, c_double, c_int)),
        "GetBooleanStatus": (c_int, (c_void_p, c_int, POINTER(c_int))),
        "GetRealStatus": (c_int, (c_void_p, c_int, POINTER(c_double))),
    }

    def _new_instance(self, router: LogRouter | None) -> int | None:
        self._router = router if router is not None else LogRouter()
        self._callbacks = self._router.callbacks(self.name, self.messages)
        resources = Path(self.folder, "resources").as_uri()
        return self.function("Instantiate")(self.name.encode("utf-8"), _CO_SIMULATION, (self.md.guid or "").encode(),
                                            resources.encode("utf-8"), byref(self._callbacks), False, True)

    def _route_messages(self, router: LogRouter) -> None:
        # the FMU keeps the structure it was instantiated with, whose logger is fmpy's proxy: it
        # reaches the newest router once this one is registered
        self._router = router
        router.callbacks(self.name, self.messages)

    def setup(self, start: float, stop: float | None) -> None:
        """``fmi2SetupExperiment`` and ``fmi2EnterInitializationMode``."""
        self.time = start
        self._call("SetupExperiment", False, 0.0, start, stop is not None, stop if stop is not None else 0.0)
        self._call("EnterInitializationMode")

    def do_step(self, t: float, h: float) -> None:
        """``fmi2DoStep`` from ``t`` over ``h`` [s].

        Raises
        ------
        RunEnded
            The FMU returned ``fmi2Discard`` with ``fmi2Terminated`` true: it asks to end the
            simulation, at ``fmi2LastSuccessfulTime`` (status ``terminated``).
        FmiError
            Any other status worse than warning (a discard alone: the FMU could not complete the step).
        """
        self.time = t
        status = self._do_step(self.handle, t, h, self.no_set_prior)
        if status:
            if status == FmiStatus.DISCARD and self._status(_TERMINATED):
                reached = self._status(_LAST_SUCCESSFUL_TIME)
                reached = t + h if reached is None else reached
                detail = self.last_message()
                raise RunEnded(Outcome("terminated", terminated_message(self.name, reached, detail), self.name,
                                       reached))
            self.check("fmi2DoStep", status)

    def _status(self, which: int) -> Any:
        """``fmi2GetBooleanStatus`` (``fmi2Terminated``) or ``fmi2GetRealStatus`` (``fmi2LastSuccessfulTime``):
        the value, or ``None`` when the FMU does not answer."""
        boolean = which == _TERMINATED
        value = c_int() if boolean else c_double()
        try:
            status = self.function("GetBooleanStatus" if boolean else "GetRealStatus")(self.handle, which,
                                                                                       byref(value))
        except FmuLoadError:  # the binary does not export it
            return None
        if status > FmiStatus.WARNING:
            return None
        return bool(value.value) if boolean else value.value
