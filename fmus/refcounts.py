"""What pythonfmu's C layer does to reference counts when a slave's call raises, and the slave's answer.

pythonfmu 0.7's C layer (and pythonfmu3 0.3's) releases the Python instance, its class and its log
queue once when a call raises and once more when the instance is freed. Before raising, a slave
takes one extra reference to each (:func:`survive_raise`), so a host that still calls
``fmi2Terminate`` and ``fmi2FreeInstance`` afterwards works on live objects instead of crashing.
"""

from __future__ import annotations

import ctypes
from typing import Any

__all__ = ["survive_raise"]


def survive_raise(slave: Any) -> None:
    """Take the references that pythonfmu 0.7 (and pythonfmu3 0.3) release when a call raises: the
    instance the binary holds, its class and its log queue."""
    for obj in (slave, type(slave), slave.log_queue):
        ctypes.pythonapi.Py_IncRef(ctypes.py_object(obj))
