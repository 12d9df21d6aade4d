"""Batched transfers of values between the engine's buffers and an FMU, whatever its FMI version.

The engine moves each kind of value in a buffer of one C type (:data:`BUFFERS`): ``double`` for
Real, ``int`` for Integer, enumerations and Boolean. A :class:`Port` calls the FMU's getter or
setter on that buffer directly, which is the case of every FMI 2.0 variable and of FMI 3.0's
Float64 and Int32. A :class:`ConvertingPort` serves the FMI 3.0 types that differ from the buffer
(Float32, Boolean, the other integer widths): one call per type on a buffer of the FMU's type,
converted element by element. An integer that does not fit the 32 bits that connections carry is
refused, naming the variable.

A port counts values, not variables: an FMI 3.0 array of dimensions 3x2 is one value reference and
six values, in row-major order, at :attr:`Port.offsets` ``[name]``. Strings and FMI 3.0 binaries
are read for the results only, by a :class:`TextPort`.
"""

from __future__ import annotations

import ctypes
from collections.abc import Sequence
from typing import Any, Protocol

from ..errors import FmiError

__all__ = ["BUFFERS", "ConvertingPort", "Port", "PortOwner", "TextPort"]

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
    """

    def __init__(self, owner: PortOwner, names: list[str], vrs: list[int], sizes: list[int], buffer: Any,
                 getting: bool, groups: list[tuple[int, Any, str, list[int]]]) -> None:
        self.owner, self.function = owner, groups[0][2] if groups else ""
        self.offsets = _offsets(names, sizes)
        self.n = sum(sizes)
        self.values = (buffer * self.n)()
        self.view = memoryview(self.values).cast("B").cast(_FORMAT[buffer])
        self._getting = getting
        self._element_names = [f"{name}[{k + 1}]" if size > 1 else name
                               for name, size in zip(names, sizes, strict=True) for k in range(size)]
        self._calls = []
        handle = ctypes.c_void_p(owner.handle)
        for address, ctype, function, index in groups:
            elements = [e for i in index for e in range(self.offsets[names[i]][0], sum(self.offsets[names[i]]))]
            native = (ctype * len(elements))()
            group_vrs = (ctypes.c_uint32 * len(index))(*(vrs[i] for i in index))
            self._calls.append((owner.direct(address), (handle, group_vrs, ctypes.c_size_t(len(index)), native,
                                                        ctypes.c_size_t(len(elements))),
                                native, elements, function, ctype in _WIDE))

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
                        raise FmiError(self.owner.name, function, 3, self.owner.time,
                                       f"{self._element_names[i]} = {x} does not fit the 32-bit integers that "
                                       "connections carry")
                    values[i] = x


def _offsets(names: list[str], sizes: list[int]) -> dict[str, tuple[int, int]]:
    """Each variable's first value and number of values in a port's buffer."""
    out, start = {}, 0
    for name, size in zip(names, sizes, strict=True):
        out[name] = (start, size)
        start += size
    return out


class TextPort:
    """Reads strings (FMI 2.0 and 3.0) or FMI 3.0 binaries for the results: :attr:`texts` after each
    :meth:`transfer`, a binary as hex.

    Parameters
    ----------
    owner : PortOwner
    address : int
        ``fmi2GetString``, ``fmi3GetString`` or ``fmi3GetBinary``.
    vrs, sizes : list of int
        Value references and the number of values of each.
    function : str
        The function's name, for messages.
    counted : bool
        Pass ``nValues`` (FMI 3.0).
    binary : bool
        ``fmi3GetBinary``: each value comes with its size, and is written as hex.
    names : list of str
        The variables, whose values :attr:`offsets` locates in :attr:`texts`.
    """

    def __init__(self, owner: PortOwner, address: int, vrs: list[int], sizes: list[int], function: str,
                 counted: bool, binary: bool = False, names: list[str] | None = None) -> None:
        self.owner, self.function, self.binary = owner, function, binary
        self.offsets = _offsets(names or [], sizes if names else [])
        self.n = sum(sizes)
        self.texts: list[str] = [""] * self.n
        self._values = (ctypes.c_void_p if binary else ctypes.c_char_p) * self.n
        self._values = self._values()
        self._sizes = (ctypes.c_size_t * self.n)()
        head = (ctypes.c_void_p(owner.handle), (ctypes.c_uint32 * len(vrs))(*vrs), ctypes.c_size_t(len(vrs)))
        self._args = head + ((self._sizes,) if binary else ()) + (self._values,)
        if counted:
            self._args += (ctypes.c_size_t(self.n),)
        self._call = owner.direct(address)

    def transfer(self) -> None:
        """Read the values into :attr:`texts`."""
        status = self._call(*self._args)
        if status:
            self.owner.check(self.function, status)
        if self.binary:
            self.texts = [ctypes.string_at(v, s).hex() if v else "" for v, s in zip(self._values, self._sizes,
                                                                                    strict=True)]
        else:
            self.texts = [v.decode("utf-8", "replace") if v is not None else "" for v in self._values]
