"""Parameters of the plant, the controller and the mission, with the paper's values as defaults.

Every field carries its unit (SI, but rotor speeds in rpm), a description and its admissible range (see
:mod:`fmus.core.fields`); construction validates them and raises :class:`ValueError` naming the
parameter, the value and the unit. Rotor speeds are in rpm throughout, as the paper gives
``Cf`` and ``Cq`` per rpm squared.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType

from .fields import param, validate
from .wind import WindParams

__all__ = [
    "COMPONENT_PARAMETERS",
    "MISSION_EXPERIMENT",
    "ControllerParams",
    "Experiment",
    "MissionParams",
    "PlantParams",
    "VehicleConstants",
]


@dataclass(frozen=True, slots=True)
class VehicleConstants:
    """Constants of the vehicle that both the plant and the controller's model use."""

    m: float = param(0.8, "kg", "vehicle mass", gt=0.0)
    g: float = param(9.81, "m/s2", "gravitational acceleration", gt=0.0)
    l: float = param(0.5, "m", "distance from the centre of mass to each rotor axis", gt=0.0)  # noqa: E741
    Ixx: float = param(1.5e-3, "kg.m2", "moment of inertia about the body x axis", gt=0.0)
    Iyy: float = param(1.5e-3, "kg.m2", "moment of inertia about the body y axis", gt=0.0)
    Izz: float = param(1.5e-3, "kg.m2", "moment of inertia about the body z axis", gt=0.0)
    Cf: float = param(1.2459e-6, "N/rpm2", "rotor thrust coefficient, T = Cf*w^2 with w in rpm", gt=0.0)
    Cq: float = param(3.29e-11, "N.m/rpm2", "rotor drag-torque coefficient, Q = Cq*w^2", gt=0.0)

    def __post_init__(self) -> None:
        validate(self)


@dataclass(frozen=True, slots=True)
class PlantParams(VehicleConstants):
    """Plant parameters: the vehicle constants plus the rotor blade-flapping model (eqs 3-6)."""

    r: float = param(0.1, "m", "rotor blade radius", gt=0.0)
    A1c: float = param(1.5, "1", "longitudinal flapping coefficient A_1c", ge=0.0)
    A1s: float = param(1.5, "1", "lateral flapping coefficient A_1s", ge=0.0)
    k_w: float = param(
        math.pi / 30.0, "rad/s/rpm",
        "factor from the rotor speed unit of Cf to rad/s in the tip speed (pi/30; 1 reads rpm as rad/s)",
        gt=0.0,
    )
    flap_omega: str = param(
        "rms", "", "rotor speed used by the flapping model: rms, mean or per_rotor",
        choices=("rms", "mean", "per_rotor"),
    )
    flap_on: bool = param(True, "", "blade flapping force on (true) or off (false)")


@dataclass(frozen=True, slots=True)
class ControllerParams(VehicleConstants):
    """Adaptive backstepping gains (paper, simulation section), estimator and command filters.

    The vehicle constants inherited here are the controller's *model* of the vehicle; they
    default to the plant's values and may differ from them to study model error.
    """

    lam1: float = param(5e-5, "1/s", "integral gain of the altitude loop (lambda_1)", ge=0.0)
    lam2: float = param(4e-5, "1/s", "integral gain of the x loop (lambda_2)", ge=0.0)
    lam3: float = param(5e-5, "1/s", "integral gain of the y loop (lambda_3)", ge=0.0)
    lam4: float = param(2e-3, "1/s", "integral gain of the yaw loop (lambda_4)", ge=0.0)
    c1: float = param(2.7, "1/s", "altitude position gain", gt=0.0)
    c2: float = param(2.5, "1/s", "altitude velocity gain", gt=0.0)
    c3: float = param(6.0, "1/s", "x position gain", gt=0.0)
    c4: float = param(5.5, "1/s", "x velocity gain", gt=0.0)
    c5: float = param(6.0, "1/s", "y position gain", gt=0.0)
    c6: float = param(5.0, "1/s", "y velocity gain", gt=0.0)
    c7: float = param(3.0, "1/s", "yaw angle gain", gt=0.0)
    c8: float = param(2.0, "1/s", "yaw rate gain", gt=0.0)
    K_ux: float = param(0.6, "1", "Lyapunov weight of the thrust-direction error e_ux", gt=0.0)
    K_uy: float = param(0.9, "1", "Lyapunov weight of the thrust-direction error e_uy", gt=0.0)
    K_bth: float = param(0.5, "1", "Lyapunov weight of the pitch-rate error", gt=0.0)
    K_bph: float = param(0.8, "1", "Lyapunov weight of the roll-rate error", gt=0.0)
    c_ux: float = param(16.0, "1/s", "gain of the thrust-direction error e_ux", gt=0.0)
    c_uy: float = param(15.0, "1/s", "gain of the thrust-direction error e_uy", gt=0.0)
    c_bth: float = param(16.0, "1/s", "gain of the pitch-rate error", gt=0.0)
    c_bph: float = param(22.0, "1/s", "gain of the roll-rate error", gt=0.0)
    Gamma1: float = param(7e-5, "s2/m2", "adaptation gain of the flapping estimate beta_hat", ge=0.0)
    Gamma2: float = param(7e-5, "s2/m2", "adaptation gain of the flapping estimate beta_perp_hat", ge=0.0)
    filter_wn: float = param(100.0, "rad/s", "natural frequency of the command filters", gt=0.0)
    filter_zeta: float = param(0.9, "1", "damping ratio of the command filters", gt=0.0)


@dataclass(frozen=True, slots=True)
class MissionParams:
    """Dimensions of the paper's mission: climb, circle, hover, constant yaw.

    The circle starts and ends at the top of the climb; its centre lies at distance
    ``circle_radius`` from there in the direction ``circle_centre_bearing`` (measured from the
    world x axis), which for the defaults puts it at (-5, 0, 4) m.
    """

    x0: float = param(0.0, "m", "start position, world x")
    y0: float = param(0.0, "m", "start position, world y")
    z0: float = param(0.0, "m", "start height, world z (up)")
    psi: float = param(0.0, "rad", "constant desired yaw angle", ge=-1.5, le=1.5)
    climb_height: float = param(4.0, "m", "height gained by the vertical climb", gt=0.0)
    climb_time: float = param(10.0, "s", "duration of the climb", gt=0.0)
    climb_ramp: float = param(5.0, "s", "acceleration ramp time of the climb, at most climb_time/2", gt=0.0)
    circle_radius: float = param(5.0, "m", "radius of the circle", gt=0.0)
    circle_time: float = param(50.0, "s", "duration of the circle", gt=0.0)
    circle_ramp: float = param(5.0, "s", "acceleration ramp time of the circle, at most circle_time/2", gt=0.0)
    circle_centre_bearing: float = param(
        math.pi, "rad", "direction from the climb top to the circle centre, from the world x axis"
    )
    counter_clockwise: bool = param(True, "", "circle direction seen from above: true counter-clockwise")
    hover_time: float = param(10.0, "s", "duration of the final hover", ge=0.0)

    def __post_init__(self) -> None:
        validate(self)
        for ramp, total in (("climb_ramp", "climb_time"), ("circle_ramp", "circle_time")):
            if getattr(self, ramp) > getattr(self, total) / 2.0:
                raise ValueError(
                    f"MissionParams.{ramp} = {getattr(self, ramp)!r} s is invalid: expected <= "
                    f"{total}/2 = {getattr(self, total) / 2.0:g} s"
                )

    @property
    def duration(self) -> float:
        """Total mission time [s]."""
        return self.climb_time + self.circle_time + self.hover_time

    @property
    def centre(self) -> tuple[float, float]:
        """World (x, y) of the circle centre [m]."""
        return (self.x0 + self.circle_radius * math.cos(self.circle_centre_bearing),
                self.y0 + self.circle_radius * math.sin(self.circle_centre_bearing))


COMPONENT_PARAMETERS = MappingProxyType({"plant": PlantParams, "controller": ControllerParams,
                                         "trajectory": MissionParams, "wind": WindParams})
"""The parameter class of each of the project's components, by component name."""


@dataclass(frozen=True, slots=True)
class Experiment:
    """A run's time span and communication step [s]."""

    start: float
    stop: float
    step: float


MISSION_EXPERIMENT = Experiment(0.0, MissionParams().duration, 1e-3)
"""The paper's 70 s mission at a 1 ms communication step: the FMUs' DefaultExperiment and the default system's."""
