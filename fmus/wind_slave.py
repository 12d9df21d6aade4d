"""Wind FMU: the wind in the world frame out, from a steady wind, a 1-cos gust and Dryden turbulence.

A source with no inputs. Each ``do_step`` advances the turbulence's shaping filters over the step,
discretised exactly for its size (:mod:`fmus.core.wind`), and gives the wind at the step's end. The
step count and the filters' five states are the FMU state, so a rollback replays the same turbulence;
the noise is a function of ``seed`` and of the step count alone, the same in every host.
"""

from __future__ import annotations

from .core import wind
from .core.layout import WIND
from .core.wind import WindParams
from .slave import ComponentSlave
from .variables import parameter_specs, signal_specs

__all__ = ["QuadWind"]


class QuadWind(ComponentSlave):
    """Steady wind, a 1-cos gust and MIL-F-8785C Dryden turbulence, in the world frame."""

    description = ("Wind in the world frame: steady wind, 1-cos discrete gust and Dryden turbulence "
                   "(MIL-F-8785C low altitude), reproducible by seed")

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self._register(signal_specs(WIND, "output") + parameter_specs(WindParams, "wind"))
        self._o = self.span("output")
        self._steps = 0
        self._s: tuple[float, ...] = (0.0,) * 5
        self._by_step: dict[float, wind.WindConstants] = {}

    def _configure(self) -> None:
        self.params = WindParams(**self.group_values("wind"))
        self._by_step = {}
        self._first = wind.constants(self.params, 1.0)  # the start's state does not depend on the step

    def _for(self, h: float) -> wind.WindConstants:
        c = self._by_step.get(h)
        if c is None:
            c = self._by_step[h] = wind.constants(self.params, h)
        return c

    def _start(self) -> None:
        self._steps = 0
        self._s = wind.initial_state(self._first)
        self._publish(self._first, self._time)

    def _advance(self, t: float, h: float) -> None:
        c = self._for(h)
        self._steps += 1
        self._s = wind.advance(c, self._s, self._steps)
        self._publish(c, t + h)

    def _publish(self, c: wind.WindConstants, t: float) -> None:
        self._values[self._o[0]:self._o[1]] = wind.velocity(c, t, self._s)

    def _hidden(self) -> list[float]:
        return [float(self._steps), *self._s]

    def _restore(self, hidden: list[float]) -> None:
        self._steps = int(hidden[0])
        self._s = tuple(float(v) for v in hidden[1:])
