"""Signal layouts, defined once: names, units, descriptions and indices.

Array packing in the core, column names in result files, FMU variable names and
python-control signal names all derive from these layouts.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "CONTROLLER_OUTPUTS",
    "CONTROLLER_STATE",
    "PLANT_INPUTS",
    "PLANT_OUTPUTS",
    "PLANT_STATE",
    "REFERENCE",
    "WIND",
    "Layout",
    "Signal",
]


@dataclass(frozen=True, slots=True)
class Signal:
    """One named scalar signal."""

    name: str
    unit: str
    description: str


class Layout:
    """An ordered set of signals: ``layout.names``, ``layout.units``, ``layout.index[name]``, ``indices(...)``."""

    def __init__(self, *signals: tuple[str, str, str]) -> None:
        self.signals = tuple(Signal(*s) for s in signals)
        self.names = tuple(s.name for s in self.signals)
        self.units = tuple(s.unit for s in self.signals)
        self.index = {name: i for i, name in enumerate(self.names)}
        if len(self.index) != len(self.names):
            raise ValueError(f"duplicate signal names in layout: {self.names}")

    def indices(self, *names: str) -> tuple[int, ...]:
        """The positions of the signals ``names`` (a kernel reads ``x[i]`` by a name's position, never a number)."""
        return tuple(self.index[n] for n in names)

    def __len__(self) -> int:
        return len(self.signals)

    def __iter__(self):
        return iter(self.signals)

    def __repr__(self) -> str:
        return f"Layout({', '.join(self.names)})"


PLANT_STATE = Layout(
    ("x", "m", "position along world X"),
    ("y", "m", "position along world Y"),
    ("z", "m", "height, world Z (up)"),
    ("phi", "rad", "roll angle (ZYX Euler)"),
    ("theta", "rad", "pitch angle (ZYX Euler)"),
    ("psi", "rad", "yaw angle (ZYX Euler)"),
    ("xdot", "m/s", "velocity along world X"),
    ("ydot", "m/s", "velocity along world Y"),
    ("zdot", "m/s", "velocity along world Z"),
    ("phidot", "rad/s", "roll angle rate"),
    ("thetadot", "rad/s", "pitch angle rate"),
    ("psidot", "rad/s", "yaw angle rate"),
)
"""Plant state, the paper's x1..x12: world position, Euler angles, their rates."""

PLANT_INPUTS = Layout(
    ("omega1", "rpm", "speed of rotor 1 (front left, clockwise)"),
    ("omega2", "rpm", "speed of rotor 2 (front right, counter-clockwise)"),
    ("omega3", "rpm", "speed of rotor 3 (rear right, clockwise)"),
    ("omega4", "rpm", "speed of rotor 4 (rear left, counter-clockwise)"),
)
"""Plant inputs: the four rotor speeds."""

WIND = Layout(
    ("w_x", "m/s", "wind velocity along world X"),
    ("w_y", "m/s", "wind velocity along world Y"),
    ("w_z", "m/s", "wind velocity along world Z (up)"),
)
"""The wind in the world frame: the wind component's outputs and the plant's other inputs (docs/model.md §9)."""

PLANT_OUTPUTS = Layout(
    ("beta", "rad", "longitudinal flapping angle"),
    ("beta_perp", "rad", "lateral flapping angle"),
    ("mu", "1", "advance ratio, from the apparent velocity"),
    ("alpha", "rad", "direction of the horizontal apparent body velocity, atan2(v, u)"),
    ("thrust", "N", "total rotor thrust actually applied"),
    ("clipped", "1", "number of rotors whose negative speed was clipped to zero"),
)
"""Plant diagnostics, beside the 12 states."""

REFERENCE = Layout(
    ("x_d", "m", "desired x"),
    ("xdot_d", "m/s", "desired x velocity"),
    ("xddot_d", "m/s2", "desired x acceleration"),
    ("y_d", "m", "desired y"),
    ("ydot_d", "m/s", "desired y velocity"),
    ("yddot_d", "m/s2", "desired y acceleration"),
    ("z_d", "m", "desired z"),
    ("zdot_d", "m/s", "desired z velocity"),
    ("zddot_d", "m/s2", "desired z acceleration"),
    ("psi_d", "rad", "desired yaw"),
    ("psidot_d", "rad/s", "desired yaw rate"),
    ("psiddot_d", "rad/s2", "desired yaw acceleration"),
)
"""Reference signals: position, velocity and acceleration of x, y, z and yaw."""

CONTROLLER_STATE = Layout(
    ("I1", "m.s", "integral of the altitude error e1"),
    ("I3", "m.s", "integral of the x error e3"),
    ("I5", "m.s", "integral of the y error e5"),
    ("I7", "rad.s", "integral of the yaw error e7"),
    ("beta_hat", "rad", "estimate of the longitudinal flapping angle"),
    ("beta_perp_hat", "rad", "estimate of the lateral flapping angle"),
    ("f_ux", "1", "command filter of beta_ux: filtered value"),
    ("f_ux_dot", "1/s", "command filter of beta_ux: filtered derivative"),
    ("f_uy", "1", "command filter of beta_uy: filtered value"),
    ("f_uy_dot", "1/s", "command filter of beta_uy: filtered derivative"),
    ("f_th", "rad/s", "command filter of beta_theta: filtered value"),
    ("f_th_dot", "rad/s2", "command filter of beta_theta: filtered derivative"),
    ("f_ph", "rad/s", "command filter of beta_phi: filtered value"),
    ("f_ph_dot", "rad/s2", "command filter of beta_phi: filtered derivative"),
)
"""Controller state: integrals, flapping estimates and four second-order command filters."""

CONTROLLER_OUTPUTS = Layout(
    ("omega1", "rpm", "commanded speed of rotor 1"),
    ("omega2", "rpm", "commanded speed of rotor 2"),
    ("omega3", "rpm", "commanded speed of rotor 3"),
    ("omega4", "rpm", "commanded speed of rotor 4"),
    ("U1", "N", "total thrust command"),
    ("U2", "N", "roll command, sqrt(2)/l times the roll torque"),
    ("U3", "N", "pitch command, sqrt(2)/l times the pitch torque"),
    ("U4", "N.m", "yaw torque command"),
    ("omega_sq1", "rpm2", "squared speed of rotor 1 from the mixer, before clipping"),
    ("omega_sq2", "rpm2", "squared speed of rotor 2 from the mixer, before clipping"),
    ("omega_sq3", "rpm2", "squared speed of rotor 3 from the mixer, before clipping"),
    ("omega_sq4", "rpm2", "squared speed of rotor 4 from the mixer, before clipping"),
    ("beta_hat", "rad", "estimate of the longitudinal flapping angle"),
    ("beta_perp_hat", "rad", "estimate of the lateral flapping angle"),
    ("e_x", "m", "tracking error x_d - x"),
    ("e_y", "m", "tracking error y_d - y"),
    ("e_z", "m", "tracking error z_d - z"),
    ("e_psi", "rad", "tracking error psi_d - psi"),
    ("saturated", "1", "number of rotors whose negative squared speed the mixer clipped to zero"),
)
"""Controller outputs: rotor speeds, U1..U4, mixer values, estimates, errors, saturation."""
