"""Batched transfers of values between the engine's buffers and an FMU, whatever its FMI version.

The engine moves each kind of value in a buffer of one C type (:data:`BUFFERS`): ``double`` for
Real, ``int`` for Integer, enumerations and Boolean. A :class:`Port` calls the FMU's getter or
setter on that buffer directly, which is the case of every FMI 2.0 variable and of FMI 3.0's
Float64 and Int32. A :class:`ConvertingPort` serves the FMI 3.0 types that differ from the buffer
(Float32, Boolean, the other integer widths): one call per type on a buffer of the FMU's type,
converted element by element. An integer that does not fit the 32 bits that connections carry is
refused, naming the variable.

A port counts values, not variables: an FMI 3.0 array of dimensions 3x2 is one value reference and
six values, in row-major order, at :attr:`Port.offsets` ``[name]``. What is recorded but not a Real
is read by a :class:`ValuesPort`, exactly, whatever its type and width.
"""

from __future__ import annotations

import ctypes
from collections.abc import Sequence
from typing import Any, Protocol

from ..errors import FmiError, FmiStatus

__all__ = ["BUFFERS", "ConvertingPort", "Port", "PortOwner", "ValuesPort"]

BUFFERS = {"Real": ctypes.c_double, "Integer": ctypes.c_int, "Boolean": ctypes.c_int, "Enumeration": ctypes.c_int}
"""The engine's buffer type of each kind."""

_FORMAT = {ctypes.c_double: "d", ctypes.c_int: "i"}
_INT32 = (-(2**31), 2**31 - 1)
_WIDE = (ctypes.c_int64, ctypes.c_uint32, ctypes.c_uint64)


class PortOwner(Protocol):
    """What a port needs of its component."""

    name: str
    time: float
    handle: int | None

    def direct(self, address: int, argtypes: Sequence[Any] | None = None, restype: Any = ctypes.c_int) -> Any: ...

    def check(self, function: str, status: int) -> None: ...


class Port:
    """Preallocated value references and values for one batched get or set.

    The FMI function is called through a prototype without argument types, with its arguments
    (FMI 3.0 adds ``nValues``: ``counted``) made into ctypes objects once: a call converts
    nothing. :attr:`view` is a memoryview of :attr:`values` (slicing it copies in C).

    Parameters
    ----------
    owner : PortOwner
        The component.
    address : int or None
        The FMI function's address (``None`` for a port with no variables, which calls nothing).
    vrs : list of int
        Value references.
    ctype
        The buffer's C type.
    function : str
        The FMI function's name, for messages.
    counted : bool
        Pass ``nValues`` after the values (FMI 3.0).
    sizes : list of int, optional
        The number of values of each variable (default one each).
    names : list of str, optional
        The variables, whose values :attr:`offsets` locates.
    """

    def __init__(self, owner: PortOwner, address: int | None, vrs: list[int], ctype: Any, function: str,
                 counted: bool = False, sizes: list[int] | None = None, names: list[str] | None = None) -> None:
        self.owner, self.function = owner, function
        sizes = sizes or [1] * len(vrs)
        self.offsets = _offsets(names or [], sizes)
        self.n = sum(sizes)  # values
        self.vrs = (ctypes.c_uint32 * len(vrs))(*vrs)
        self.values = (ctype * self.n)()
        self.view = memoryview(self.values).cast("B").cast(_FORMAT[ctype])
        self._call = owner.direct(address) if vrs else None
        self._args = (ctypes.c_void_p(owner.handle), self.vrs, ctypes.c_size_t(len(vrs)), self.values)
        if counted:
            self._args += (ctypes.c_size_t(self.n),)

    def transfer(self) -> None:
        """Call the function: read into :attr:`values` (a getter's port) or write them (a setter's)."""
        if self._call is not None:
            status = self._call(*self._args)
            if status:
                self.owner.check(self.function, status)


class ConvertingPort(Port):
    """A port over variables whose FMU types differ from its buffer's: one call per type, converted.

    :attr:`values` and :attr:`view` are the engine's buffer, as for :class:`Port`.

    Parameters
    ----------
    owner : PortOwner
    names : list of str
        The variables.
    vrs : list of int
        Their value references.
    sizes : list of int
        The number of values of each.
    buffer
        The engine's buffer type.
    getting : bool
        A getter's port (else a setter's).
    groups : list of (address, ctype, function, indices)
        One call per FMU type: the function's address, the FMU's C type, the function's name and
        the positions of its variables in ``names``.
    counted : bool
        Pass ``nValues`` (FMI 3.0).
    element_names : list of str
        The name of each value, for messages.
    """

    def __init__(self, owner: PortOwner, names: list[str], vrs: list[int], sizes: list[int], buffer: Any,
                 getting: bool, groups: list[tuple[int, Any, str, list[int]]], counted: bool,
                 element_names: list[str]) -> None:
        self.owner, self.function = owner, groups[0][2] if groups else ""
        self.offsets = _offsets(names, sizes)
        self.n = sum(sizes)
        self.values = (buffer * self.n)()
        self.view = memoryview(self.values).cast("B").cast(_FORMAT[buffer])
        self._getting = getting
        self._element_names = element_names
        self._calls = [(call, args, native, elements, function, ctype in _WIDE)
                       for call, args, native, _, elements, function, ctype
                       in _group_calls(owner, names, vrs, self.offsets, groups, counted)]

    def transfer(self) -> None:
        """Read every type's values and convert them into :attr:`values`, or convert and write them."""
        values = self.values
        for call, args, native, index, function, wide in self._calls:
            if not self._getting:
                for j, i in enumerate(index):
                    native[j] = values[i]
            status = call(*args)
            if status:
                self.owner.check(function, status)
            if self._getting:
                for j, i in enumerate(index):
                    x = native[j]
                    if wide and not _INT32[0] <= x <= _INT32[1]:
                        raise FmiError(self.owner.name, function, FmiStatus.ERROR, self.owner.time,
                                       f"{self._element_names[i]} = {x} does not fit the 32-bit integers that "
                                       "connections carry")
                    values[i] = x


def _group_calls(owner: PortOwner, names: list[str], vrs: list[int], offsets: dict[str, tuple[int, int]],
                 groups: list[tuple[int, Any, str, list[int]]], counted: bool) -> list[tuple]:
    """Each FMU type's call, made once: ``(call, its arguments, the native buffer, the sizes of a binary's
    values or None, the places of its values in the port, the function's name, the C type)``."""
    handle = ctypes.c_void_p(owner.handle)
    out = []
    for address, ctype, function, index in groups:
        elements = [e for i in index for e in range(offsets[names[i]][0], sum(offsets[names[i]]))]
        native = ((ctypes.c_void_p if ctype is None else ctype) * len(elements))()
        sizes_of = (ctypes.c_size_t * len(elements))() if ctype is None else None
        args = (handle, (ctypes.c_uint32 * len(index))(*(vrs[i] for i in index)), ctypes.c_size_t(len(index)))
        args += ((sizes_of,) if sizes_of is not None else ()) + (native,)
        if counted:
            args += (ctypes.c_size_t(len(elements)),)
        out.append((owner.direct(address), args, native, sizes_of, elements, function, ctype))
    return out


def _offsets(names: list[str], sizes: list[int]) -> dict[str, tuple[int, int]]:
    """Each variable's first value and number of values in a port's buffer."""
    out, start = {}, 0
    for name, size in zip(names, sizes, strict=True):
        out[name] = (start, size)
        start += size
    return out


class ValuesPort:
    """Reads variables of any kind for the results, exactly: :attr:`values` after each :meth:`transfer`.

    One call per FMU type, on a buffer of that type: integers of every width come out as Python
    integers (no 32-bit limit: nothing is connected through this port), booleans as 0 or 1, strings
    as text, FMI 3.0 binaries as hex.

    Parameters
    ----------
    owner : PortOwner
    names : list of str
        The variables, whose values :attr:`offsets` locates in :attr:`values`.
    vrs, sizes : list of int
        Their value references and numbers of values.
    groups : list of (address, ctype, function, indices)
        One call per FMU type: the getter's address, the FMU's C type (``None`` for a binary), its
        name and the positions of its variables in ``names``.
    counted : bool
        Pass ``nValues`` (FMI 3.0).
    """

    def __init__(self, owner: PortOwner, names: list[str], vrs: list[int], sizes: list[int],
                 groups: list[tuple[int, Any, str, list[int]]], counted: bool) -> None:
        self.owner = owner
        self.offsets = _offsets(names, sizes)
        self.n = sum(sizes)
        self.values: list[Any] = [0] * self.n
        self._calls = _group_calls(owner, names, vrs, self.offsets, groups, counted)

    def transfer(self) -> None:
        """Read every value into :attr:`values`."""
        values = self.values
        for call, args, native, sizes_of, elements, function, ctype in self._calls:
            status = call(*args)
            if status:
                self.owner.check(function, status)
            if ctype is None:  # binary: bytes as hex
                for j, e in enumerate(elements):
                    values[e] = ctypes.string_at(native[j], sizes_of[j]).hex() if native[j] else ""
            elif ctype is ctypes.c_char_p:
                for j, e in enumerate(elements):
                    values[e] = native[j].decode("utf-8", "replace") if native[j] is not None else ""
            elif ctype is ctypes.c_bool:
                for j, e in enumerate(elements):
                    values[e] = int(native[j])
            else:
                for j, e in enumerate(elements):
                    values[e] = native[j]
