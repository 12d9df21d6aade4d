"""The FMI 3.0 face of a component, on pythonfmu3: a thin adapter around the component's FMI 2.0 slave.

The component definitions (variables, units, limits, hooks, state) are the slave classes of this
package, written once. An FMI 3.0 FMU's entry module makes a subclass of :class:`Fmi3Adapter`
naming one of them as :attr:`Fmi3Adapter.component`. The adapter makes an instance of it and hands
each call of pythonfmu3's binary to it, with FMI 3.0's names: ``get_float64`` is the slave's
``get_real``, ``get_int32`` its ``get_integer``, and so on. Real variables are FMI 3.0 Float64,
Integer variables Int32, with the value references of the FMI 2.0 FMU.

What pythonfmu3 0.3.4's binary needs, besides:

* the independent variable ``time`` (value reference :data:`TIME_VR`), which FMI 3.0 asks for. The
  binary does not pass the start time of ``fmi3EnterInitializationMode`` to Python; the project's
  launcher sets ``time`` to it just before (``builders/csrc/fmi3_launcher.c``), which starts the
  slave's clock there;
* messages with the ``debug`` attribute it reads (pythonfmu3's, not pythonfmu's), as they are: FMI
  3.0's logger is no printf format, so ``%`` is not escaped;
* the references the binary releases when a call raises, taken before (as for pythonfmu 0.7,
  :func:`fmus.refcounts.survive_raise`), here of the adapter, the object the binary holds.
"""

from __future__ import annotations

from typing import Any, ClassVar

from pythonfmu3 import Fmi3Slave
from pythonfmu3.enums import Fmi3Status
from pythonfmu3.fmi3slave import Fmi3StepResult

from .refcounts import survive_raise
from .slave import ComponentSlave

__all__ = ["TIME_VR", "Fmi3Adapter"]

# clear of the component's own value references, 0 .. n - 1; pythonfmu3 0.3.4 passes value references
# to Python as signed 32-bit integers, so the largest one that arrives as it is
TIME_VR = 2**31 - 1
_STEPPED = Fmi3StepResult(Fmi3Status.ok)
_REFUSED = Fmi3StepResult(Fmi3Status.discard)  # the slave logged why; the instance stays usable


class Fmi3Adapter(Fmi3Slave):
    """Hands pythonfmu3's calls to an instance of :attr:`component` (see the module docstring)."""

    component: ClassVar[type[ComponentSlave]]

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        inner = self.component(**kwargs)
        # the slave's messages go to this queue, read by the binary, as pythonfmu3 makes them: with the
        # debug flag it reads, and not escaped
        inner.log = lambda msg, status=Fmi3Status.ok, category=None, debug=None: Fmi3Slave.log(
            self, str(msg), status, category)
        inner._survive = lambda: survive_raise(self)
        self.inner = inner
        self.description = inner.description
        # the calls with nothing to translate go to the slave's own methods; time reads as its clock
        inner.time_vr = TIME_VR
        self.get_float64 = inner.get_real
        self.get_int32, self.set_int32 = inner.get_integer, inner.set_integer
        self.get_boolean, self.set_boolean = inner.get_boolean, inner.set_boolean
        self.get_string, self.set_string = inner.get_string, inner.set_string
        self.enter_initialization_mode = inner.enter_initialization_mode
        self.exit_initialization_mode = inner.exit_initialization_mode
        self._get_fmu_state, self._set_fmu_state = inner._get_fmu_state, inner._set_fmu_state

    def do_step(self, current_time: float, step_size: float) -> Fmi3StepResult:
        # a result with the attributes the binary looks up: it asks for status and terminateSimulation,
        # and a missing one costs it an AttributeError each step
        return _STEPPED if self.inner.do_step(current_time, step_size) else _REFUSED

    def set_float64(self, vrs: list[int], values: list[float]) -> None:
        if vrs and vrs[0] == TIME_VR:  # the launcher, alone, before initialisation: the slave's clock starts here
            self.inner.setup_experiment(float(values[0]))
            vrs, values = vrs[1:], values[1:]
            if not vrs:
                return
        self.inner.set_real(vrs, values)
