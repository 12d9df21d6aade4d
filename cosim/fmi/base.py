"""A co-simulation FMU as one component of a system, whatever its FMI version.

:class:`FmuComponent` holds everything the versions share; an adapter for each version
(:mod:`cosim.fmi.fmi2`, :mod:`cosim.fmi.fmi3`) fills in the tables of its functions and types and
the four calls whose arguments differ: instantiation, set-up, the step and message routing.

* **Loading.** The FMU's folder comes from the process's extraction cache
  (:data:`cosim.fmi.archive.EXTRACTIONS`), one per file; fmpy's ``FMU2Slave`` or ``FMU3Slave`` loads
  the binary, and the component calls the FMU's exported FMI functions itself, through prototypes
  of its own with the standard's signatures (fmpy's public ``dll`` attribute gives their addresses).
* **The GIL.** An FMU whose binary runs Python code in this interpreter (a pythonfmu FMU: its
  resources name the slave module) is called without releasing the GIL, which its binary would only
  take back at once; any other FMU is called with the GIL released, so that other threads (the
  master's step watchdog) run while it computes.
* **Values.** Value references are resolved once; inputs and outputs move in one batched call per
  type and direction through preallocated buffers (:mod:`cosim.fmi.ports`).
* **Errors.** Every FMI status other than OK (and warning, which is logged) raises
  :class:`~cosim.errors.FmiError`, naming the component, the FMI function, the status, the
  simulation time and the FMU's last message.
* **Life cycle.** :meth:`FmuComponent.close` terminates (unless the FMU failed fatally), frees the
  instance and unloads the binary on every path.
"""

from __future__ import annotations

import ctypes
import functools
from collections import deque
from collections.abc import Mapping, Sequence
from ctypes import byref, c_int, c_void_p
from pathlib import Path
from typing import Any, ClassVar

from ..errors import FmiError, FmiStatus, FmuLoadError
from .archive import EXTRACTIONS, Lease
from .kinds import element_names, shape, size, unrecordable, unsupported
from .ports import BUFFERS, ConvertingPort, Port, ValuesPort

__all__ = ["FmuComponent", "shared_signatures", "terminated_message"]

_WARNING, _FATAL = int(FmiStatus.WARNING), int(FmiStatus.FATAL)  # plain ints: compared on every call

_HOW_ASKED = {"fmi2": "fmi2DoStep returned discard with fmi2Terminated",
              "fmi3": "terminateSimulation of fmi3DoStep"}


def terminated_message(name: str, reached: float, detail: str = "", fmi: str = "fmi2") -> str:
    """How a run ends when the FMU ``name`` asked to end the simulation at ``reached`` [s], with its newest
    messages (``detail``): FMI 2.0's fmi2Discard with fmi2Terminated, or FMI 3.0's ``terminateSimulation``
    (``fmi="fmi3"``)."""
    return (f"{name}: asked to end the simulation ({_HOW_ASKED[fmi]}) at "
            f"t = {reached:.9g} s" + (f": {detail}" if detail else ""))


# Instances that can never be freed (they failed fatally, or hang in a call), with the callbacks
# they were given: FMI requires those to outlive the instance, and such an instance lives as long
# as the process. The one process-wide list of the FMI layer, append-only.
_UNFREED: list[tuple[Any, Any]] = []

_STRING = (ctypes.c_char_p, "String")
_NOISE = ("Fatal py exception encountered",)  # pythonfmu's line after an exception its slave already explained


@functools.cache
def _prototype(python: bool, restype: Any, argtypes: tuple) -> Any:
    """The function type, made once (ctypes makes a new class for every ``PYFUNCTYPE`` call)."""
    return (ctypes.PYFUNCTYPE if python else ctypes.CFUNCTYPE)(restype, *argtypes)


def shared_signatures(state: str) -> dict[str, tuple[Any, tuple]]:
    """The signatures that FMI 2.0 and 3.0 share, ``state`` being the version's spelling of FMU state."""
    handle_only = (c_int, (c_void_p,))
    return {"Reset": handle_only, "Terminate": handle_only, "ExitInitializationMode": handle_only,
            "FreeInstance": (None, (c_void_p,)), f"Get{state}": (c_int, (c_void_p, ctypes.POINTER(c_void_p))),
            f"Set{state}": (c_int, (c_void_p, c_void_p)), f"Free{state}": (c_int, (c_void_p, ctypes.POINTER(c_void_p)))}


class FmuComponent:
    """One instance of a co-simulation FMU in a system; make one with :func:`cosim.fmi.open_fmu`.

    Parameters
    ----------
    name : str
        Instance name in the system (used in every message).
    path : Path
        The FMU file.
    md : fmpy.model_description.ModelDescription
        Its model description, as :func:`cosim.fmi.inspect_fmu` read it.
    in_process_python : bool
        Whether its binary runs Python code in this interpreter.
    """

    FMI: ClassVar[str]  # the prefix of the FMI function names: "fmi2" or "fmi3"
    STATE: ClassVar[str]  # the spelling of "FMU state" in the function names
    COUNTED: ClassVar[bool]  # the getters and setters take nValues after the values (FMI 3.0)
    LOADER: ClassVar[type]  # fmpy's class that loads the binary
    NATIVE: ClassVar[dict[str, tuple[Any, str]]]  # variable type -> (its C type, its name in Get<..>/Set<..>)
    SIGNATURES: ClassVar[dict[str, tuple[Any, tuple]]]  # function (without prefix) -> (restype, argtypes)
    INSTANTIATE: ClassVar[str] = "Instantiate"  # the instantiation function, without the prefix

    def __init__(self, name: str, path: Path, md: Any, in_process_python: bool = False) -> None:
        self.name = name
        self.path = Path(path)
        self.md = md
        self.variables = {v.name: v for v in md.modelVariables}
        self.messages: deque[tuple[str, str]] = deque(maxlen=50)
        self.in_process_python = in_process_python
        self.handle: int | None = None  # the FMU's instance pointer
        self.time = 0.0
        # noSetFMUStatePriorToCurrentPoint of every step: cleared by a master that may roll steps back
        self.no_set_prior = True
        self._library: Any = None  # fmpy's FMU2Slave or FMU3Slave
        self._lease: Lease | None = None
        self._functions: dict[str, Any] = {}
        self._callbacks: Any = None
        self._fatal = False
        self._instantiated = False
        self._initialized = False

    # ----------------------------------------------------------------------------- the version's calls
    def _new_instance(self, router: Any) -> int | None:
        """Instantiate the FMU (its messages going to ``router`` or the component); the handle or None."""
        raise NotImplementedError

    def _route_messages(self, router: Any) -> None:
        """Send the instance's messages on through ``router`` (a reset run)."""
        raise NotImplementedError

    def setup(self, start: float, stop: float | None) -> None:
        """Give the experiment (start and stop time [s]) and enter initialisation mode."""
        raise NotImplementedError

    def do_step(self, t: float, h: float) -> None:
        """One communication step from ``t`` over ``h`` [s]."""
        raise NotImplementedError

    # ----------------------------------------------------------------------------- calling the FMU
    def direct(self, address: int, argtypes: Sequence[Any] | None = None, restype: Any = c_int) -> Any:
        """The function at ``address`` behind a prototype returning ``restype``.

        Without ``argtypes`` the callable converts nothing (pass ctypes objects). A pythonfmu FMU
        is called holding the GIL, any other with the GIL released (see the module docstring).
        """
        return _prototype(self.in_process_python, restype, tuple(argtypes or ()))(address)

    def address(self, function: str) -> int:
        """The address of the FMU's exported ``<prefix><function>`` (``DoStep``: ``fmi2DoStep``)."""
        try:
            return ctypes.cast(getattr(self._library.dll, self.FMI + function), c_void_p).value
        except AttributeError:
            raise FmuLoadError(f"{self.name}: {self.path}: the binary exports no {self.FMI}{function}") from None

    def function(self, function: str) -> Any:
        """The FMU's ``<prefix><function>`` with the standard's signature (:attr:`SIGNATURES`), made once.

        A function without a listed signature (the getters and setters of values) converts nothing:
        pass it ctypes objects, the instance as ``c_void_p(handle)``.
        """
        found = self._functions.get(function)
        if found is None:
            restype, argtypes = self.SIGNATURES.get(function, (c_int, None))
            found = self._functions[function] = self.direct(self.address(function), argtypes, restype)
        return found

    def check(self, function: str, status: int) -> None:
        """Raise :class:`FmiError` for a status worse than warning (and remember a fatal one)."""
        if status > _WARNING:
            if status == _FATAL:
                self._fatal = True
            raise FmiError(self.name, function, status, self.time, self.last_message())

    def _call(self, function: str, *args: Any) -> None:
        self.check(self.FMI + function, self.function(function)(self.handle, *args))

    def last_message(self) -> str:
        """The FMU's newest messages of status warning or worse (up to three, oldest first).

        pythonfmu's C layer follows a slave's own message with a line of its own that says no more
        (:data:`_NOISE`); it is left out when there is another.
        """
        found: list[str] = []
        for status, text in reversed(self.messages):
            if status == "ok":
                break
            if not text.startswith(_NOISE) or len(self.messages) == 1:
                found.append(" ".join(text.split()))
            if len(found) == 3:
                break
        if not found and self.messages:
            found.append(" ".join(self.messages[-1][1].split()))
        return "; ".join(reversed(found))

    # ----------------------------------------------------------------------------- life cycle
    def load(self) -> None:
        """Take the FMU's extracted folder and load its binary (once; :meth:`instantiate` calls it)."""
        if self._library is not None:
            return
        try:
            exclusive = bool(getattr(self.md.coSimulation, "canBeInstantiatedOnlyOncePerProcess", False))
            self._lease = EXTRACTIONS.lease(self.path, f"{self.name}: {self.path}", exclusive=exclusive)
            self._library = self.LOADER(guid=self.md.guid, unzipDirectory=str(self._lease.folder),
                                        modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=self.name)
        except Exception as exc:
            self.close()
            raise FmuLoadError(f"{self.name}: {self.path}: cannot load the FMU: {exc}") from None

    @property
    def folder(self) -> Path | None:
        """Where the FMU is extracted (while loaded)."""
        return self._lease.folder if self._lease is not None else None

    def instantiate(self, router: Any = None) -> None:
        """Instantiate the FMU (logging on), loading it first if need be.

        Parameters
        ----------
        router : cosim.fmi.LogRouter, optional
            Shared by every component of a run (FMI 2.0 routes messages through it); a component
            alone gets one of its own.
        """
        self.load()
        try:
            handle = self._new_instance(router)
        except Exception as exc:
            handle, detail = None, str(exc)
        else:
            detail = ""
        if not handle:
            detail = self.last_message() or detail
            self.close()
            raise FmuLoadError(f"{self.name}: {self.path}: {self.FMI}{self.INSTANTIATE} failed"
                               + (f": {detail}" if detail else ""))
        self.handle = handle
        self._do_step = self.function("DoStep")
        self._instantiated, self._initialized, self._fatal = True, False, False
        self.time = 0.0

    @property
    def reusable(self) -> bool:
        """Whether the instance can be reset or freed: it is not hung and did not fail fatally."""
        return self._library is not None and not self._fatal

    def reset(self, router: Any) -> None:
        """Reset: the instance as just instantiated, its messages now going through ``router``.

        Raises
        ------
        FmiError
            The FMU refused (then free it and instantiate again).
        """
        self._route_messages(router)
        self.messages.clear()
        status = self.function("Reset")(self.handle)
        self._instantiated, self._initialized = True, False
        self.check(f"{self.FMI}Reset", status)
        self.time = 0.0

    def configure(self, values: Mapping[str, Any]) -> None:
        """Set structural parameters (FMI 3.0, :meth:`cosim.fmi.fmi3.Fmi3Component.configure`); FMI 2.0 has none."""
        if values:
            raise FmiError.refused(self.name, f"{self.FMI}Set", self.time, f"{', '.join(values)}: FMI 2.0 has no "
                                   "structural parameters")

    def adopt(self, md: Any) -> None:
        """Take ``md`` as the model description: the same FMU's, with the dimensions of its arrays fixed
        (:func:`cosim.fmi.structural.resolve`)."""
        self.md = md
        self.variables = {v.name: v for v in md.modelVariables}

    def exit_initialization(self) -> None:
        """Leave initialisation mode."""
        self._call("ExitInitializationMode")
        self._initialized = True

    def free(self) -> None:
        """Terminate (when initialised) and free the instance; the binary and the folder stay.

        An instance that failed fatally is not called at all (FMI allows no call after a fatal
        status): it is kept, with its callbacks, for the rest of the process.
        """
        if self._library is None or not self._instantiated:
            return
        self._instantiated = False
        if self._fatal:
            _UNFREED.append((self._library, self._callbacks))
            self._library = None
            return
        if self._initialized:
            try:
                self.function("Terminate")(self.handle)
            except Exception:
                pass
        self.function("FreeInstance")(self.handle)
        self._initialized = False
        self.handle = None

    def abandon(self) -> None:
        """Leave the instance as it is (a call into it may still be running): call nothing.

        The instance, its callbacks and its binary are kept for the rest of the process (the call
        under way may still log); :meth:`close` then does nothing more.
        """
        if self._library is not None:
            _UNFREED.append((self._library, self._callbacks))
        self._library, self._instantiated = None, False
        self._release()

    def close(self) -> None:
        """Free the instance (see :meth:`free`), unload the binary, give the folder back."""
        try:
            self.free()
            library, self._library = self._library, None
            if library is not None:
                library.freeLibrary()
        finally:
            self._instantiated = False
            self._functions.clear()
            self._release()

    def _release(self) -> None:
        if self._lease is not None:
            EXTRACTIONS.release(self._lease)
            self._lease = None

    # ----------------------------------------------------------------------------- single values
    def _native(self, name: str, setting: bool = False) -> tuple[Any, Any, str]:
        """The variable, its C type (``None`` for a binary, which is only read) and its type's name in the
        getters and setters."""
        v = self.variables[name]
        why = unsupported(v) if setting else unrecordable(v)
        if why:
            raise FmiError.refused(self.name, f"{self.FMI}{'Set' if setting else 'Get'}", self.time, f"{name} is {why}")
        if v.type == "Binary":  # unsupported() refuses to set one
            return v, None, "Binary"
        ctype, suffix = _STRING if v.type == "String" else self.NATIVE[v.type]
        return v, ctype, suffix

    def _calls(self, names: list[str], verb: str) -> list[tuple[int, Any, str, list[int]]]:
        """One call per FMU type over ``names``: ``(address, C type, function name, positions in names)``."""
        groups: dict[str, tuple[Any, list[int]]] = {}
        for i, n in enumerate(names):
            ctype, suffix = self._native(n, setting=verb == "Set")[1:]
            groups.setdefault(suffix, (ctype, []))[1].append(i)
        return [(self.address(verb + suffix), ctype, f"{self.FMI}{verb}{suffix}", index)
                for suffix, (ctype, index) in groups.items()]

    def _single(self, verb: str, name: str, value: Any = None) -> Any:
        v, ctype, suffix = self._native(name, setting=verb == "Set")
        if ctype is None:  # a binary, read as hex
            port = self.values_port([name])
            port.transfer()
            return port.values if shape(v) else port.values[0]
        n = size(v)
        vr = (ctypes.c_uint32 * 1)(v.valueReference)
        if verb == "Set":
            values = list(value) if n > 1 else [value]
            if len(values) != n:
                raise FmiError.refused(self.name, f"{self.FMI}Set{suffix}", self.time,
                                       f"{name} holds {n} values, {len(values)} given")
            arr = (ctype * n)(*(str(x).encode("utf-8") if suffix == "String" else x for x in values))
        else:
            arr = (ctype * n)()
        count = (ctypes.c_size_t(n),) if self.COUNTED else ()
        status = self.function(verb + suffix)(c_void_p(self.handle), vr, ctypes.c_size_t(1), arr, *count)
        self.check(f"{self.FMI}{verb}{suffix}", status)
        if suffix == "String":
            out = [x.decode("utf-8") if x is not None else "" for x in arr]
        else:
            out = [bool(x) for x in arr] if v.type == "Boolean" else list(arr)
        return out if shape(v) else out[0]

    def set_value(self, name: str, value: Any) -> None:
        """Set one variable by name (parameters and start values, before the run); an array takes a sequence."""
        self._single("Set", name, value)

    def get_value(self, name: str) -> Any:
        """Get one variable by name; an array's values come as a list, row-major."""
        return self._single("Get", name)

    # ----------------------------------------------------------------------------- batched I/O
    def port(self, names: list[str], kind: str, direction: str) -> Port:
        """A batched reader (``"get"``) or writer (``"set"``) of variables of one kind (arrays included).

        One call on the engine's buffer where every variable has the buffer's type; a
        :class:`~cosim.fmi.ports.ConvertingPort` otherwise.
        """
        verb = "Get" if direction == "get" else "Set"
        buffer = BUFFERS[kind]
        if not names:
            return Port(self, None, [], buffer, f"{self.FMI}{verb}")
        vrs, sizes = self._layout(names)
        calls = self._calls(names, verb)
        if len(calls) == 1 and calls[0][1] == buffer:
            address, _, function, _ = calls[0]
            return Port(self, address, vrs, buffer, function, self.COUNTED, sizes, names)
        elements = [e for n in names for e in element_names(n, self.variables[n])]
        return ConvertingPort(self, names, vrs, sizes, buffer, verb == "Get", calls, self.COUNTED, elements)

    def values_port(self, names: list[str]) -> ValuesPort:
        """A reader of variables of any kind (FMI 3.0 binaries included), for the results."""
        vrs, sizes = self._layout(names)
        return ValuesPort(self, names, vrs, sizes, self._calls(names, "Get"), self.COUNTED)

    def _layout(self, names: list[str]) -> tuple[list[int], list[int]]:
        """The value references of ``names`` and how many values each holds."""
        return [self.variables[n].valueReference for n in names], [size(self.variables[n]) for n in names]

    # ----------------------------------------------------------------------------- FMU state
    def get_state(self) -> c_void_p:
        """Save the FMU's state: an opaque handle (free it with :meth:`free_state`)."""
        state = c_void_p()
        self._call(f"Get{self.STATE}", byref(state))
        return state

    def set_state(self, state: c_void_p) -> None:
        """Put back a saved state."""
        self._call(f"Set{self.STATE}", state)

    def free_state(self, state: c_void_p) -> None:
        """Free a saved state."""
        self._call(f"Free{self.STATE}", byref(state))
