"""An FMI 3.0 co-simulation FMU as one component of a system (:class:`Fmi3Component`).

What FMI 3.0 has of its own:

* **Types.** Each variable moves as one of the engine's kinds (:func:`cosim.fmi.kinds.kind`: ``Real``
  for Float64 and Float32, ``Integer`` for the eight integer types, ``Boolean``, ``String``,
  ``Enumeration``). Where an FMU's type is the engine's buffer type (Float64, Int32) a port calls
  the FMU on that buffer directly, as for FMI 2.0; otherwise it converts
  (:class:`cosim.fmi.ports.ConvertingPort`). Arrays of fixed dimensions move element by element and
  are recorded one column per element. Arrays sized by structural parameters have their dimensions
  fixed from the parameters' values (:mod:`cosim.fmi.structural`), which :meth:`Fmi3Component.configure`
  sets in Configuration Mode before any other. Clock variables, and connections or settings of Binary
  variables and String arrays, are refused by the checks (:func:`cosim.fmi.kinds.unsupported`).
* **Messages.** FMI 3.0's logger gets no instance name, and its messages are not printf formats:
  each instance has a callback of its own that appends to its messages.
* **Stepping.** ``fmi3DoStep`` is called with ``noSetFMUStatePriorToCurrentPoint`` true (false when
  the master may roll the step back). An FMU that sets ``terminateSimulation`` ends the run
  (:class:`~cosim.errors.RunEnded` with the status ``terminated``). The FMU is instantiated with
  ``eventModeUsed`` and ``earlyReturnAllowed`` false: ``eventHandlingNeeded`` is then only noted
  in its messages, once, and an early return, which the FMU was not allowed, is an error.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from ctypes import POINTER, byref, c_bool, c_char_p, c_double, c_int, c_size_t, c_uint32, c_void_p
from typing import Any, ClassVar

from fmpy.fmi3 import (
    FMU3Slave,
    fmi3Boolean,
    fmi3Float32,
    fmi3Float64,
    fmi3Int8,
    fmi3Int16,
    fmi3Int32,
    fmi3Int64,
    fmi3IntermediateUpdateCallback,
    fmi3LogMessageCallback,
    fmi3UInt8,
    fmi3UInt16,
    fmi3UInt32,
    fmi3UInt64,
)

from ..errors import FmiError, FmiStatus, Outcome, RunEnded, status_label
from .base import FmuComponent, shared_signatures, terminated_message

__all__ = ["NATIVE", "Fmi3Component"]

# FMI 3.0 type -> (the FMU's ctype, the name in fmi3Get<...>/fmi3Set<...>)
NATIVE: dict[str, tuple[Any, str]] = {
    "Float64": (fmi3Float64, "Float64"),
    "Float32": (fmi3Float32, "Float32"),
    "Int8": (fmi3Int8, "Int8"),
    "UInt8": (fmi3UInt8, "UInt8"),
    "Int16": (fmi3Int16, "Int16"),
    "UInt16": (fmi3UInt16, "UInt16"),
    "Int32": (fmi3Int32, "Int32"),
    "UInt32": (fmi3UInt32, "UInt32"),
    "Int64": (fmi3Int64, "Int64"),
    "UInt64": (fmi3UInt64, "UInt64"),
    "Boolean": (fmi3Boolean, "Boolean"),
    "Enumeration": (fmi3Int64, "Int64"),
}


class Fmi3Component(FmuComponent):
    """One instance of an FMI 3.0 co-simulation FMU in a system (see the module docstring)."""

    FMI, STATE, COUNTED, LOADER = "fmi3", "FMUState", True, FMU3Slave
    INSTANTIATE = "InstantiateCoSimulation"
    NATIVE: ClassVar[dict[str, tuple[Any, str]]] = NATIVE
    SIGNATURES: ClassVar[dict[str, tuple[Any, tuple]]] = {
        **shared_signatures("FMUState"),
        "InstantiateCoSimulation": (c_void_p, (c_char_p, c_char_p, c_char_p, c_bool, c_bool, c_bool, c_bool,
                                               POINTER(c_uint32), c_size_t, c_void_p, fmi3LogMessageCallback,
                                               fmi3IntermediateUpdateCallback)),
        "EnterInitializationMode": (c_int, (c_void_p, c_bool, c_double, c_double, c_bool, c_double)),
        "EnterConfigurationMode": (c_int, (c_void_p,)), "ExitConfigurationMode": (c_int, (c_void_p,)),
        "DoStep": (c_int, (c_void_p, c_double, c_double, c_bool, POINTER(c_bool), POINTER(c_bool), POINTER(c_bool),
                           POINTER(c_double))),
    }

    def _new_instance(self, router: Any) -> int | None:
        """``fmi3InstantiateCoSimulation`` (logging on, no event mode, no early return)."""
        log, intermediate = fmi3LogMessageCallback(self._on_message), fmi3IntermediateUpdateCallback()
        self._callbacks = (log, intermediate)
        self._flags = (fmi3Boolean(), fmi3Boolean(), fmi3Boolean(), fmi3Float64())
        self._flag_refs = tuple(byref(f) for f in self._flags)
        self._event_noted = False
        resources = os.path.join(self.folder, "resources") + os.path.sep
        return self.function("InstantiateCoSimulation")(
            self.name.encode("utf-8"), (self.md.guid or "").encode("utf-8"), resources.encode("utf-8"), False, True,
            False, False, (c_uint32 * 0)(), 0, None, log, intermediate)

    def _on_message(self, env, status, category, message) -> None:
        self.messages.append((status_label(status), message.decode("utf-8", "replace") if message else ""))

    def _route_messages(self, router: Any) -> None:
        pass  # the instance's own callback keeps delivering to its messages

    def configure(self, values: Mapping[str, Any]) -> None:
        """Set structural parameters in Configuration Mode, before any other value (none: nothing is called)."""
        if not values:
            return
        self._call("EnterConfigurationMode")
        for name, value in values.items():
            self.set_value(name, value)
        self._call("ExitConfigurationMode")

    def setup(self, start: float, stop: float | None) -> None:
        """``fmi3EnterInitializationMode`` with the start and stop time (no tolerance)."""
        self.time = start
        self._call("EnterInitializationMode", False, 0.0, start, stop is not None, stop if stop is not None else 0.0)

    def do_step(self, t: float, h: float) -> None:
        """``fmi3DoStep`` from ``t`` over ``h`` [s].

        Raises
        ------
        RunEnded
            The FMU set ``terminateSimulation`` (status ``terminated``).
        FmiError
            A status worse than warning, or an early return.
        """
        self.time = t
        status = self._do_step(self.handle, t, h, self.no_set_prior, *self._flag_refs)
        event, terminate, early, last = self._flags
        if terminate.value and status <= FmiStatus.DISCARD:
            detail = self.last_message()
            reached = last.value if t < last.value <= t + h else t + h
            raise RunEnded(Outcome("terminated", terminated_message(self.name, reached, detail, "fmi3"), self.name,
                                   reached))
        if status:
            self.check("fmi3DoStep", status)
        if early.value:
            raise FmiError(self.name, "fmi3DoStep", FmiStatus.ERROR, t, f"returned early, at t = {last.value:.9g} s, "
                           "although it was instantiated with earlyReturnAllowed = false")
        if event.value and not self._event_noted:
            self._event_noted = True
            self.messages.append(("ok", f"eventHandlingNeeded at t = {t + h:.9g} s: ignored, since the master does "
                                        "not use event mode (noted once)"))
