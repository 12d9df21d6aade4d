"""Plant FMU: rotor speeds and the wind in, the 12 states and the flapping diagnostics out.

The state is integrated with RK4 inside ``do_step``, the rotor speeds and the wind held over the
communication step (still air by default: the inputs ``w_x, w_y, w_z`` start at 0). The diagnostics
(flapping angles, advance ratio, thrust, clipped rotors) are those of the end of the last step with the
inputs applied during it; of all outputs only the state derivatives ``der_*`` depend directly on the
inputs (they are computed when read).
"""

from __future__ import annotations

from .core import plant
from .core.layout import PLANT_INPUTS, PLANT_OUTPUTS, PLANT_STATE, WIND
from .core.params import PlantParams
from .slave import ComponentSlave
from .variables import derivative_specs, max_step_spec, parameter_specs, signal_specs, start_specs

__all__ = ["QuadPlant"]

_DEFAULTS = PlantParams()
HOVER_RPM = plant.hover_speed(_DEFAULTS)


class QuadPlant(ComponentSlave):
    """Quadrotor 6-DOF dynamics with rotor blade flapping (Lin and Xu, 2016)."""

    description = ("Quadrotor Newton-Euler dynamics with rotor blade flapping in moving air; rotor speeds in rpm, "
                   "wind in m/s")

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self._register(
            signal_specs(PLANT_INPUTS, "input", starts=[HOVER_RPM] * 4)
            + signal_specs(WIND, "input", starts=[0.0] * len(WIND))
            + signal_specs(PLANT_STATE, "output")
            + signal_specs(PLANT_OUTPUTS, "output", discrete=("clipped",),
                           bounds={"mu": (0.0, None), "thrust": (0.0, None), "clipped": (0.0, 4.0)})
            + derivative_specs(PLANT_STATE)
            + parameter_specs(PlantParams, "plant")
            + start_specs(PLANT_STATE)
            + [max_step_spec()]
        )
        o0, _ = self.span("output")
        n, m = len(PLANT_STATE), len(PLANT_OUTPUTS)
        self._ox = (o0, o0 + n)
        self._oy = (o0 + n, o0 + n + m)
        self._od = (o0 + n + m, o0 + 2 * n + m)
        self.lazy_outputs([f"der_{name}" for name in PLANT_STATE.names])
        self._x: list[float] = [0.0] * len(PLANT_STATE)

    def _configure(self) -> None:
        self.params = PlantParams(**self.group_values("plant"))
        self.constants = plant.constants(self.params)
        self.bound = plant.bind(self.params)

    def _start(self) -> None:
        self._x = self.start_values()
        self._publish()

    def _advance(self, t: float, h: float) -> None:
        self._x = self.held_input_rk4(self.held_law(), self._x, t, h)
        self._publish()
        self._dirty = True  # the derivatives follow the state and the next inputs

    def _refresh(self) -> None:
        self._values[self._od[0]:self._od[1]] = self.held_law()(self._time, self._x)

    def _publish(self) -> None:
        v = self._values
        v[self._ox[0]:self._ox[1]] = self._x
        v[self._oy[0]:self._oy[1]] = plant.diagnostics(self.constants, self._x, *self.held_inputs())

    def _hidden(self) -> list[float]:
        return list(self._x)

    def _restore(self, hidden: list[float]) -> None:
        self._x = [float(v) for v in hidden]
