"""The common FMI 2.0 co-simulation slave of the components, on pythonfmu.

A component subclass declares its variables (:class:`~fmus.variables.VarSpec`, built from the
core's layouts and parameter metadata by :mod:`fmus.variables`) and implements four hooks; this
base does the FMI bookkeeping:

* every value lives in one list indexed by value reference, so ``get_real``/``set_real`` are a
  slice or a list comprehension, not pythonfmu's per-variable getter calls; the references of the
  last read and of the last write are checked once and remembered (a master asks for the same
  ones every step);
* inputs are held over a communication step: the core's right-hand side is built from them once
  (:meth:`held_law`) and reused until an input is set again;
* ``set_*`` refuses outputs, unknown references, wrong types, and fixed parameters after
  initialisation, logging the variable's name;
* ``exit_initialization_mode`` builds the parameter dataclasses (which validate themselves) and
  computes the outputs, so a master reading them at t = 0 gets real values;
* ``do_step`` checks the communication point and the step size, integrates, checks that the
  result is finite, and turns any exception into a logged error and a refused step;
* FMU state: the values *and* the hidden state (plant state, controller integrals, filters,
  estimates, time) are saved, restored and serialised (JSON, float round trip is exact);
* log messages are escaped for hosts that treat them as printf formats;
* start values baked in at build time (``quadfmu build --waypoints``) are read from the FMU's own
  ``resources/starts.json`` when an instance is made (:func:`fmus.variables.with_baked_starts`).

Status mapping (a property of pythonfmu 0.7's C layer, which offers nothing else to Python code):
a refused or failed step returns ``fmi2Discard`` with an ``fmi2Error`` log message and the
instance stays usable; an exception (invalid parameter at initialisation, bad ``set_*`` call)
ends the call with ``fmi2Fatal`` after the message is logged.

Before a call raises, the slave takes the references that C layer releases
(:func:`fmus.refcounts.survive_raise`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

from .core.fields import check_range
from .core.integrators import not_finite_after_step, rk4, step_failed, substeps
from .refcounts import survive_raise
from .variables import VarSpec, with_baked_starts

__all__ = ["ComponentSlave", "non_finite"]

_PY = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}
_TIME_TOL = 1e-9  # relative tolerance on the communication point


class ComponentSlave(Fmi2Slave):
    """Base of the plant, controller and trajectory slaves (see the module docstring).

    Subclasses call :meth:`_register` with their specs in ``__init__`` and implement
    :meth:`_configure`, :meth:`_start`, :meth:`_advance`, :meth:`_hidden` and :meth:`_restore`; a
    subclass whose outputs depend directly on its inputs also implements :meth:`_refresh`. A subclass
    with inputs sets :attr:`bound` (the core's ``bind(params)``) in :meth:`_configure`.
    """

    specs: list[VarSpec]
    time_vr: int | None = None  # a value reference that reads as the slave's time (FMI 3.0's independent variable)
    dependency_aliases: dict[str, tuple[str, ...]] = {}  # noqa: RUF012  (read-only class data)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._values: list[Any] = []
        self._time = 0.0
        self._phase = "instantiated"  # then "initialization", "initialized", "failed"
        self._dirty = False  # outputs must be recomputed from the current inputs before a get
        self.bound: Callable[[list[float]], Any] | None = None  # the core's bind(params), set by _configure
        self._held: Any = None  # what bound made of the current inputs; None after any set
        # the plans of the last get_real, (references, lo, hi, lazy, timed), and set_real, (references, phase, lo,
        # hi): plain tuples, unpacked by name at every call; a named tuple's unpacking took 82 ns against 13 ns
        self._real_read: tuple = (None, None, 0, True, False)
        self._real_write: tuple = (None, "", None, 0)
        self._config_key: tuple | None = None
        self._substeps: dict[float, int] = {}  # communication step -> number of RK4 sub-steps

    # ----------------------------------------------------------------------------- variables
    def _register(self, specs: Sequence[VarSpec]) -> None:
        self.specs = with_baked_starts(list(specs), getattr(self, "resources", None), self.instance_name)
        self._values = [s.start if s.start is not None else (0.0 if s.kind == "Real" else 0)
                        for s in self.specs]
        self.vr = {s.name: i for i, s in enumerate(self.specs)}
        kinds: dict[str, set[int]] = {k: set() for k in _PY}
        settable_run: dict[str, set[int]] = {k: set() for k in _PY}
        settable_init: dict[str, set[int]] = {k: set() for k in _PY}
        for i, s in enumerate(self.specs):
            kinds[s.kind].add(i)
            if s.causality == "input":
                settable_run[s.kind].add(i)
                settable_init[s.kind].add(i)
            elif s.causality == "parameter":
                settable_init[s.kind].add(i)
            self.register_variable(self._pyfmu_variable(i, s))
        self._kinds = {k: frozenset(v) for k, v in kinds.items()}
        self._settable_run = {k: frozenset(v) for k, v in settable_run.items()}
        self._settable_init = {k: frozenset(v) for k, v in settable_init.items()}
        self.inputs = [i for i, s in enumerate(self.specs) if s.causality == "input"]
        self.outputs = [i for i, s in enumerate(self.specs) if s.causality == "output"]
        self._parameters = [i for i, s in enumerate(self.specs) if s.causality == "parameter"]
        self._output_span = self.span("output")
        self._output_names = [self.specs[i].name for i in self.outputs]
        self._u = self.span("input")
        if self.outputs and self.outputs != list(range(*self._output_span)):
            raise ValueError(f"{type(self).__name__}: outputs must be declared together")
        if any(self.specs[i].kind != "Real" for i in self.outputs):
            raise ValueError(f"{type(self).__name__}: the outputs must all be Real")
        self._lazy: frozenset[int] = frozenset()  # outputs that _refresh recomputes from the current inputs

    def experiment_stop(self) -> float | None:
        """The stop time [s] its start values call for, which the model description's ``DefaultExperiment``
        states (``None``: the mission's)."""
        return None

    def lazy_outputs(self, names: Sequence[str]) -> None:
        """Declare the outputs that depend directly on the inputs: :meth:`_refresh` recomputes them."""
        self._lazy = frozenset(self.vr[n] for n in names)

    def _pyfmu_variable(self, vr: int, s: VarSpec):
        values = self._values
        kwargs: dict[str, Any] = {
            "causality": getattr(Fmi2Causality, s.causality),
            "variability": getattr(Fmi2Variability, s.fmi_variability),
            "description": s.description,
            "getter": lambda: values[vr],
        }
        if s.causality != "output":
            kwargs["setter"] = lambda value: values.__setitem__(vr, value)
        if s.causality == "parameter":
            kwargs["initial"] = Fmi2Initial.exact
        elif s.causality == "output":
            kwargs["initial"] = Fmi2Initial.calculated
        return _PY[s.kind](s.name, **kwargs)

    def group_values(self, group: str) -> dict[str, Any]:
        """Current values of the parameters of one group, by name."""
        return {s.name: self._values[i] for i, s in enumerate(self.specs) if s.group == group}

    def value(self, name: str) -> Any:
        """Current value of a variable by name (for tests and hooks)."""
        return self._values[self.vr[name]]

    # ----------------------------------------------------------------------------- logging
    def log(self, msg: str, status: Fmi2Status = Fmi2Status.ok, category: str | None = None,
            debug: Any = None) -> None:
        """Queue a message for the FMI logger; ``%`` is escaped (hosts use it as a printf format)."""
        super().log(str(msg).replace("%", "%%"), status, category)

    def _survive(self) -> None:
        """Before a call raises: take the references the binary releases (see the module docstring)."""
        survive_raise(self)

    def _error(self, msg: str) -> None:
        self.log(f"{self.instance_name}: {msg}", Fmi2Status.error)

    # ----------------------------------------------------------------------------- get / set
    def _check_read(self, kind: str, vrs: Sequence[int]) -> None:
        if not self._kinds[kind].issuperset(vrs):
            self._refuse(kind, vrs, self._kinds[kind], "read")

    def _check_write(self, kind: str, vrs: Sequence[int]) -> None:
        allowed = self._settable_run if self._phase == "initialized" else self._settable_init
        if not allowed[kind].issuperset(vrs):
            self._refuse(kind, vrs, allowed[kind], "set")

    def _get(self, kind: str, vrs: Sequence[int]) -> list[Any]:
        self._check_read(kind, vrs)
        if self._phase != "initialized":
            if self._phase == "initialization":
                try:
                    self._provisional_outputs(log=False)
                except (ValueError, KeyError, ZeroDivisionError):
                    pass  # reported, with the parameter, by fmi2ExitInitializationMode
        elif self._dirty and not self._lazy.isdisjoint(vrs):
            self._dirty = False
            self._refresh()
        values = self._values
        return [values[i] for i in vrs]

    def _set(self, kind: str, vrs: Sequence[int], new: Sequence[Any], convert: Callable) -> None:
        self._check_write(kind, vrs)
        if len(new) != len(vrs):
            msg = f"cannot set {len(vrs)} variables from {len(new)} values"
            self._error(msg)
            self._survive()
            raise ValueError(f"{self.instance_name}: {msg}")
        converted = [convert(x) for x in new]  # all or nothing
        values = self._values
        for i, x in zip(vrs, converted, strict=True):
            values[i] = x
        self._dirty = True
        self._held = None

    def _refuse(self, kind: str, vrs: Sequence[int], allowed: frozenset, action: str) -> None:
        bad = next(i for i in vrs if i not in allowed)
        if not 0 <= bad < len(self.specs):
            msg = f"cannot {action} value reference {bad}: no such variable"
        else:
            s = self.specs[bad]
            if s.kind != kind:
                msg = f"cannot {action} {s.name} as {kind}: it is a {s.kind} variable"
            elif s.causality == "output":
                msg = f"cannot set {s.name}: it is an output"
            else:
                msg = f"cannot set parameter {s.name} after initialisation (variability fixed)"
        self._error(msg)
        self._survive()
        raise ValueError(f"{self.instance_name}: {msg}")

    def get_real(self, vrs):
        # the hot path: a master reads the same references every step; they are checked once
        refs, lo, hi, lazy, timed = self._real_read
        if vrs != refs:
            self._real_read = self._read_plan(vrs)
            refs, lo, hi, lazy, timed = self._real_read
        if timed:
            return self._with_time(vrs)
        if self._phase != "initialized":
            return self._get("Real", vrs)
        if lazy and self._dirty:
            self._dirty = False
            self._refresh()
        if lo is None:
            values = self._values
            return [values[i] for i in vrs]
        return self._values[lo:hi]

    def _read_plan(self, vrs: list[int]) -> tuple[list[int], int | None, int, bool, bool]:
        """(references, slice bounds when contiguous, whether they include a lazy output, whether they
        include :attr:`time_vr`)."""
        timed = self.time_vr is not None and self.time_vr in vrs
        self._check_read("Real", [i for i in vrs if i != self.time_vr] if timed else vrs)
        lo, hi = _contiguous(vrs)
        return list(vrs), lo, hi, not self._lazy.isdisjoint(vrs), timed

    def _with_time(self, vrs: list[int]) -> list[float]:
        """The values of ``vrs``, :attr:`time_vr` read as the slave's time (a request seldom made)."""
        others = iter(self.get_real([i for i in vrs if i != self.time_vr]))
        return [self._time if i == self.time_vr else next(others) for i in vrs]

    def get_integer(self, vrs):
        return self._get("Integer", vrs)

    def get_boolean(self, vrs):
        return self._get("Boolean", vrs)

    def get_string(self, vrs):
        return self._get("String", vrs)

    def set_real(self, vrs, values):
        refs, phase, lo, hi = self._real_write
        if vrs != refs or self._phase != phase:
            self._real_write = self._write_plan(vrs)
            refs, phase, lo, hi = self._real_write
        if lo is None or len(values) != hi - lo:
            self._set("Real", vrs, values, float)
            return
        self._values[lo:hi] = map(float, values)
        self._dirty = True
        self._held = None

    def _write_plan(self, vrs: list[int]) -> tuple[list[int], str, int | None, int]:
        """(references, phase they were checked in, slice bounds when contiguous)."""
        self._check_write("Real", vrs)
        return (list(vrs), self._phase, *_contiguous(vrs))

    def set_integer(self, vrs, values):
        self._set("Integer", vrs, values, int)

    def set_boolean(self, vrs, values):
        self._set("Boolean", vrs, values, bool)

    def set_string(self, vrs, values):
        self._set("String", vrs, values, str)

    # ----------------------------------------------------------------------------- life cycle
    def setup_experiment(self, start_time: float = 0.0, stop_time: float | None = None,
                         tolerance: float | None = None) -> None:
        self._time = float(start_time)

    def enter_initialization_mode(self) -> None:
        self._phase = "initialization"

    def exit_initialization_mode(self) -> None:
        self._provisional_outputs()
        self._phase = "initialized"
        self._dirty = False

    def _provisional_outputs(self, log: bool = True) -> None:
        """Outputs from the current parameters, start values and inputs (initialisation mode)."""
        try:
            self._ensure_configured()
            self._start()
            self._refresh()
        except (ValueError, KeyError, ZeroDivisionError) as exc:
            if not log:
                raise
            self._phase = "failed"
            self._error(f"initialisation failed: {exc}")
            self._survive()
            raise

    def _ensure_configured(self) -> None:
        key = tuple(self._values[i] for i in self._parameters)
        if key != self._config_key:
            self._check_parameters()
            self._configure()
            self._config_key = key
            self._substeps = {}
            self._held = None

    def _check_parameters(self) -> None:
        for i in self._parameters:
            s, v = self.specs[i], self._values[i]
            if s.kind != "Real":
                continue
            check_range(f"parameter {s.name} = {v!r} {s.unit}".rstrip(), v, s.unit,
                        gt=s.min if s.gt else None, ge=None if s.gt else s.min, le=s.max)

    def start_values(self) -> list[float]:
        """Values of the ``*_start`` parameters, in layout order."""
        return [float(self._values[i]) for i, s in enumerate(self.specs) if s.group == "start"]

    def span(self, causality: str) -> tuple[int, int]:
        """First and one-past-last value reference of a contiguous block of inputs or outputs."""
        idx = self.inputs if causality == "input" else self.outputs
        return (idx[0], idx[-1] + 1) if idx else (0, 0)

    def do_step(self, current_time: float, step_size: float) -> bool:
        if self._phase != "initialized":
            self._error(f"do_step called in state {self._phase}; initialise the FMU first")
            return False
        expected = self._time
        if abs(current_time - expected) > _TIME_TOL * max(1.0, abs(expected)):
            self._error(f"do_step at t = {current_time!r} s, expected the communication point "
                        f"t = {expected!r} s")
            return False
        if not step_size > 0.0:
            self._error(f"do_step with step size {step_size!r} s at t = {current_time!r} s; expected > 0")
            return False
        try:
            self._advance(current_time, step_size)
        except Exception as exc:
            self._error(step_failed(current_time, exc))
            return False
        bad = self._non_finite()
        if bad:
            self._error(not_finite_after_step(current_time, bad))
            return False
        self._time = current_time + step_size
        return True

    # ----------------------------------------------------------------------------- FMU state
    def _get_fmu_state(self) -> dict[str, Any]:
        return {"values": list(self._values), "hidden": self._hidden(), "time": self._time,
                "phase": self._phase, "dirty": self._dirty}

    def _set_fmu_state(self, state: dict[str, Any]) -> None:
        values = state["values"]
        if len(values) != len(self._values):
            msg = f"FMU state has {len(values)} values, this FMU has {len(self._values)}"
            self._error(msg)
            self._survive()
            raise ValueError(msg)
        self._values[:] = values
        self._held = None
        self._time = float(state["time"])
        self._phase = state["phase"]
        if self._phase == "initialized":
            self._ensure_configured()
            self._restore(state["hidden"])
        self._dirty = bool(state["dirty"])

    # ----------------------------------------------------------------------------- hooks
    def _configure(self) -> None:
        """Build the parameter objects from the current values (they validate themselves)."""
        raise NotImplementedError

    def _start(self) -> None:
        """Set the hidden state from the start parameters and compute the outputs."""
        raise NotImplementedError

    def _advance(self, t: float, h: float) -> None:
        """Integrate the hidden state from ``t`` over ``h`` with the inputs held; set the outputs."""
        raise NotImplementedError

    def _refresh(self) -> None:
        """Recompute outputs that depend directly on inputs (default: none do)."""

    def _hidden(self) -> list[float]:
        """A JSON-ready copy of the hidden state."""
        return []

    def _restore(self, hidden: list[float]) -> None:
        """Restore the hidden state saved by :meth:`_hidden`."""

    def _non_finite(self) -> list[str]:
        """Names of non-finite outputs (a subclass with lazy outputs checks its hidden state)."""
        o0, o1 = self._output_span
        return non_finite(self._output_names, self._values[o0:o1])

    def held_input_rk4(self, f: Callable[[float, Sequence[float]], Sequence[float]], x: list[float], t: float,
                       h: float) -> list[float]:
        """Integrate ``dx/dt = f(t, x)`` over ``[t, t + h]`` in equal RK4 sub-steps of at most ``max_step``.

        ``f`` is a core right-hand side with this step's inputs held (``with_inputs(u, params)``).
        """
        n = self._substeps.get(h)
        if n is None:
            n = self._substeps[h] = self.substeps(h, self._values[self.vr["max_step"]])[0]
        return rk4(f, t, x, h, n)

    def held_law(self) -> Any:
        """:attr:`bound` applied to the current inputs, made once until an input is set again."""
        held = self._held
        if held is None:
            held = self._held = self.bound(self.held_inputs())
        return held

    def held_inputs(self) -> list[float]:
        """The current values of the inputs, in value-reference order."""
        return self._values[self._u[0]:self._u[1]]

    @staticmethod
    def substeps(h: float, max_step: float) -> tuple[int, float]:
        """The internal RK4 steps that cover a communication step ``h`` (:func:`~fmus.core.integrators.substeps`)."""
        return substeps(h, max_step)


def _contiguous(vrs: Sequence[int]) -> tuple[int | None, int]:
    """``(lo, hi)`` when ``vrs`` is ``lo, lo + 1, ..., hi - 1``; ``(None, 0)`` otherwise."""
    if vrs and list(vrs) == list(range(vrs[0], vrs[0] + len(vrs))):
        return vrs[0], vrs[0] + len(vrs)
    return None, 0


def non_finite(names: Sequence[str], values: Sequence[float]) -> list[str]:
    """The names of the values that are not finite (one C-level pass when all are)."""
    if math.isfinite(sum(values)):
        return []
    return [n for n, v in zip(names, values, strict=True) if not math.isfinite(v)]
