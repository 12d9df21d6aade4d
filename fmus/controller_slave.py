"""Controller FMU: measured state and reference in, rotor speeds (and U1..U4, estimates,
errors, saturation) out.

Its 14 states (integrals, flapping estimates, command filters) are integrated with RK4 inside
``do_step`` with the inputs held over the step. Its outputs depend directly on its inputs: they
are recomputed from the current state and the current inputs whenever an input has been set.
"""

from __future__ import annotations

import math

from .core import controller
from .core.layout import CONTROLLER_OUTPUTS, CONTROLLER_STATE, PLANT_STATE, REFERENCE
from .core.params import ControllerParams
from .slave import ComponentSlave, non_finite
from .variables import derivative_specs, max_step_spec, parameter_specs, signal_specs, start_specs

__all__ = ["QuadController"]

_SPEEDS = ("omega1", "omega2", "omega3", "omega4")


class QuadController(ComponentSlave):
    """Adaptive backstepping position and yaw controller with flapping estimation and mixer."""

    description = ("Adaptive backstepping position/yaw controller with flapping-angle estimator, "
                   "command filters and mixer to rotor speeds in rpm")

    # the saturation count is computed from the squared speeds, so it depends on what they depend on
    dependency_aliases = {"saturated": ("omega_sq1", "omega_sq2", "omega_sq3", "omega_sq4")}  # noqa: RUF012

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        bounds = {n: (0.0, None) for n in _SPEEDS} | {"saturated": (0.0, 4.0)}
        self._register(
            signal_specs(PLANT_STATE, "input", starts=[0.0] * len(PLANT_STATE))
            + signal_specs(REFERENCE, "input", starts=[0.0] * len(REFERENCE))
            + signal_specs(CONTROLLER_OUTPUTS, "output", bounds=bounds, discrete=("saturated",))
            + derivative_specs(CONTROLLER_STATE)
            + parameter_specs(ControllerParams, "controller")
            + start_specs(CONTROLLER_STATE)
            + [max_step_spec()]
        )
        o0, o1 = self.span("output")
        self._o = (o0, o0 + len(CONTROLLER_OUTPUTS))
        self._od = (o0 + len(CONTROLLER_OUTPUTS), o1)
        self.lazy_outputs([self.specs[i].name for i in self.outputs])
        self._xc: list[float] = controller.initial_state()

    def _configure(self) -> None:
        self.params = ControllerParams(**self.group_values("controller"))
        self.bound = controller.bind(self.params)

    def _start(self) -> None:
        self._xc = self.start_values()

    def _advance(self, t: float, h: float) -> None:
        self._xc = self.held_input_rk4(self.held_law(), self._xc, t, h)
        self._dirty = True

    def _refresh(self) -> None:
        try:
            dxc, y = self.held_law()(self._time, self._xc, True)
        except ZeroDivisionError as exc:
            self._error(f"at t = {self._time!r} s: {exc}; outputs set to NaN")
            dxc, y = [math.nan] * len(CONTROLLER_STATE), (math.nan,) * len(CONTROLLER_OUTPUTS)
        self._values[self._o[0]:self._o[1]] = y
        self._values[self._od[0]:self._od[1]] = dxc

    def _non_finite(self) -> list[str]:
        return non_finite(CONTROLLER_STATE.names, self._xc)

    def _hidden(self) -> list[float]:
        return list(self._xc)

    def _restore(self, hidden: list[float]) -> None:
        self._xc = [float(v) for v in hidden]
