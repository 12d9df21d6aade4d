"""Quadrotor plant: Newton-Euler translation with blade flapping (corrected eq 6) and eq 2b.

The contract is ``derivatives(t, x, u, p) -> dx`` with ``x`` the 12 states of
:data:`~fmus.core.layout.PLANT_STATE` and ``u`` the four rotor speeds [rpm], optionally followed by
the wind ``w_x, w_y, w_z`` [m/s] in the world frame (:data:`~fmus.core.layout.WIND`, still air when
left out). The flapping sees the apparent velocity ``R^T (v - w)`` (docs/model.md §9). Rotor speeds
below zero are clipped to zero (a rotor cannot reverse); :func:`outputs` reports how many were.

Plain floats on purpose: one call is made several times per integration step, and float
arithmetic is an order of magnitude faster than numpy on arrays this small.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from math import atan2, inf, sqrt

from .layout import PLANT_INPUTS, PLANT_STATE, WIND
from .mixer import controls
from .params import PlantParams
from .records import parameter_names, parameter_values, record
from .rotation import body_velocity, matrix, rotation, trig

__all__ = ["KERNELS", "PlantConstants", "bind", "clip", "constants", "derivatives", "diagnostics", "diagnostics_at",
           "flapping_gain", "gain", "hold", "hover_speed", "outputs", "rates", "rates_at", "with_inputs"]

_SQRT2 = sqrt(2.0)
_XDOT, _YDOT, _ZDOT, _PHIDOT, _THETADOT, _PSIDOT = PLANT_STATE.indices("xdot", "ydot", "zdot", "phidot", "thetadot",
                                                                        "psidot")
_DERIVED = ("flap_scale", "kwr", "roll_gain", "roll_arm", "pitch_gain", "pitch_arm", "yaw_gain")

PlantConstants = record("PlantConstants", parameter_names(PlantParams) + _DERIVED, """What the plant's kernels read.

Every field of :class:`~fmus.core.params.PlantParams` as a float (``flap_on`` 1 or 0, ``flap_omega``
the index of its value in rms, mean, per_rotor; see :func:`~fmus.core.records.parameter_values`), then
the factors of eqs 2b and 5 that depend on the parameters alone: ``flap_scale = Cf/(k_w r)`` [N s/m/rpm],
``kwr = k_w r`` [m rad/s/rpm], the inertia ratios ``roll_gain = (Iyy - Izz)/Ixx``, ``pitch_gain =
(Izz - Ixx)/Iyy``, ``yaw_gain = (Ixx - Iyy)/Izz`` and the arm over inertia factors ``roll_arm =
l/(sqrt(2) Ixx)``, ``pitch_arm = l/(sqrt(2) Iyy)`` [m/(kg m2)].""", __name__)


def hover_speed(p: PlantParams) -> float:
    """The speed of all four rotors that holds the vehicle, ``sqrt(m g /(4 Cf))`` [rpm] (docs/model.md §2.5)."""
    return sqrt(p.m * p.g / (4.0 * p.Cf))


def constants(p: PlantParams) -> PlantConstants:
    """What the plant's kernels (:func:`hold`, :func:`rates`, :func:`diagnostics`) read of ``p``."""
    Ixx, Iyy, Izz = p.Ixx, p.Iyy, p.Izz
    return PlantConstants(**parameter_values(p), flap_scale=p.Cf / (p.k_w * p.r), kwr=p.k_w * p.r,
                          roll_gain=(Iyy - Izz) / Ixx, roll_arm=p.l / (_SQRT2 * Ixx), pitch_gain=(Izz - Ixx) / Iyy,
                          pitch_arm=p.l / (_SQRT2 * Iyy), yaw_gain=(Ixx - Iyy) / Izz)


# ------------------------------------------------------------------------------------------------ kernels
# Plain functions of floats and of the constants' record: the FMU and the reference runs call them from
# Python, the batch engine compiles these very functions (cosim/batch). Each reads the records by name.

def gain(c: PlantConstants, w1: float, w2: float, w3: float, w4: float, thrust: float) -> float:
    """``k = Tf / Vtip`` [N s/m] from the clipped rotor speeds [rpm] (see :func:`flapping_gain`)."""
    scale, mode = c.flap_scale, c.flap_omega  # flap_omega: the index of rms, mean, per_rotor
    if mode == 0.0:  # rms: Tf / (k_w r wbar) with wbar = sqrt(Tf / (4 Cf)) equals 4 Cf wbar / (k_w r)
        return 4.0 * scale * sqrt(0.25 * (w1 * w1 + w2 * w2 + w3 * w3 + w4 * w4))
    if mode == 2.0:  # per_rotor
        return scale * (w1 + w2 + w3 + w4)
    wbar = 0.25 * (w1 + w2 + w3 + w4)  # mean
    return thrust / (c.kwr * wbar) if wbar > 0.0 else 0.0


def clip(w1: float, w2: float, w3: float, w4: float) -> tuple[float, float, float, float, int]:
    """The rotor speeds with negative ones set to zero, and how many were."""
    clipped = 0
    if w1 < 0.0:
        w1, clipped = 0.0, clipped + 1
    if w2 < 0.0:
        w2, clipped = 0.0, clipped + 1
    if w3 < 0.0:
        w3, clipped = 0.0, clipped + 1
    if w4 < 0.0:
        w4, clipped = 0.0, clipped + 1
    return w1, w2, w3, w4, clipped


def hold(c: PlantConstants, w1: float, w2: float, w3: float, w4: float, wx: float, wy: float,
         wz: float) -> tuple[float, float, float, float, float, float, float, float]:
    """What depends on the inputs alone: ``(U1, k, roll, pitch, yaw inputs, wx, wy, wz)`` (eq 7, the flapping
    gain) from the rotor speeds [rpm] and the wind [m/s] in the world frame."""
    w1, w2, w3, w4, _ = clip(w1, w2, w3, w4)
    U1, U2, U3, U4 = controls(w1 * w1, w2 * w2, w3 * w3, w4 * w4, c.Cf, c.Cq)
    k = gain(c, w1, w2, w3, w4, U1) if c.flap_on else 0.0
    return U1, k, c.roll_arm * U2, c.pitch_arm * U3, U4 / c.Izz, wx, wy, wz


def rates(c: PlantConstants, hd: Sequence[float], x: Sequence[float]) -> tuple[float, ...]:
    """``dx/dt`` of the 12 states ``x`` with the speeds' part ``hd`` of :func:`hold` held."""
    return rates_at(c, hd, x, rotation(x[3], x[4], x[5]))


def rates_at(c: PlantConstants, hd: Sequence[float], x: Sequence[float], R: Sequence[float]) -> tuple[float, ...]:
    """:func:`rates` with the rotation matrix of the state's attitude given (:func:`~fmus.core.rotation.rotation`)."""
    U1, k, roll_input, pitch_input, yaw_input, wx, wy, wz = hd
    xd, yd, zd, phid, thd, psid = x[_XDOT], x[_YDOT], x[_ZDOT], x[_PHIDOT], x[_THETADOT], x[_PSIDOT]
    m = c.m
    R11, R12, R13, R21, R22, R23, R31, R32, R33 = R
    fx = fy = 0.0
    if c.flap_on:
        A1c, A1s = c.A1c, c.A1s
        # the apparent velocity R^T (v - w), rotation.body_velocity written out: this runs at every RK4
        # stage, where a call costs (v - 0.0 is v to the bit: still air flies as it did before wind)
        ax, ay, az = xd - wx, yd - wy, zd - wz
        ub = R11 * ax + R21 * ay + R31 * az
        vb = R12 * ax + R22 * ay + R32 * az
        fx = -k * (A1c * ub + A1s * vb)
        fy = -k * (-A1s * ub + A1c * vb)
    return (
        xd, yd, zd, phid, thd, psid,
        (R11 * fx + R12 * fy + R13 * U1) / m,
        (R21 * fx + R22 * fy + R23 * U1) / m,
        (R31 * fx + R32 * fy + R33 * U1) / m - c.g,
        c.roll_gain * thd * psid + roll_input,
        c.pitch_gain * psid * phid + pitch_input,
        c.yaw_gain * phid * thd + yaw_input,
    )


def diagnostics(c: PlantConstants, x: Sequence[float], w1: float, w2: float, w3: float, w4: float, wx: float,
                wy: float, wz: float) -> tuple[float, float, float, float, float, float]:
    """The outputs of :func:`outputs` from the constants, the rotor speeds [rpm] and the wind [m/s]."""
    return diagnostics_at(c, x, w1, w2, w3, w4, wx, wy, wz, rotation(x[3], x[4], x[5]))


def diagnostics_at(c: PlantConstants, x: Sequence[float], w1: float, w2: float, w3: float, w4: float, wx: float,
                   wy: float, wz: float, R: Sequence[float]) -> tuple[float, float, float, float, float, float]:
    """:func:`diagnostics` with the rotation matrix of the state's attitude given."""
    xd, yd, zd = x[_XDOT], x[_YDOT], x[_ZDOT]
    w1, w2, w3, w4, clipped = clip(w1, w2, w3, w4)
    thrust = c.Cf * (w1 * w1 + w2 * w2 + w3 * w3 + w4 * w4)
    ub, vb = body_velocity(R, xd - wx, yd - wy, zd - wz)  # the apparent velocity
    speed = sqrt(ub * ub + vb * vb)
    if thrust > 0.0:
        mu = gain(c, w1, w2, w3, w4, thrust) * speed / thrust
    else:
        mu = 0.0 if speed == 0.0 else inf
    return (-mu * c.A1c * c.flap_on, -mu * c.A1s * c.flap_on, mu, atan2(vb, ub), thrust, float(clipped))


KERNELS = (gain, clip, hold, rates_at, rates, diagnostics_at, diagnostics)
"""The plant's kernels, callees before callers (what a compiler of the core takes)."""


# ------------------------------------------------------------------------------------------------ API
def flapping_gain(w1: float, w2: float, w3: float, w4: float, thrust: float, p: PlantParams) -> float:
    """Return ``k = Tf / Vtip`` [N s/m], the factor of the in-plane flapping force.

    The in-plane body force is ``-k * [[A1c, A1s], [-A1s, A1c]] @ [u, v]``. Written this way
    the force has no division by the speed and is smooth at zero body velocity (the alpha-free
    form of docs/model.md §2.2). ``w1..w4`` are the clipped rotor speeds [rpm].
    """
    return gain(constants(p), w1, w2, w3, w4, thrust)


def bind(p: PlantParams) -> Callable[[Sequence[float]], Callable[[float, Sequence[float]], tuple[float, ...]]]:
    """The plant for the parameters ``p``: ``bind(p)(u)`` is ``with_inputs(u, p)``.

    The parameter-only factors (:func:`constants`) are computed once here, the speeds' part
    (:func:`hold`) once per ``u``.
    """
    c = constants(p)

    def with_inputs(u: Sequence[float]) -> Callable[[float, Sequence[float]], tuple[float, ...]]:
        w1, w2, w3, w4, wx, wy, wz = _inputs(u)
        hd = hold(c, w1, w2, w3, w4, wx, wy, wz)

        def f(t: float, x: Sequence[float]) -> tuple[float, ...]:
            return rates_at(c, hd, x, matrix(trig(x[3], x[4], x[5])))  # rates(), one call less per stage

        return f

    return with_inputs


def with_inputs(u: Sequence[float], p: PlantParams) -> Callable[[float, Sequence[float]], tuple[float, ...]]:
    """The plant's right-hand side ``f(t, x)`` with the rotor speeds ``u`` [rpm] (and the wind) held.

    What depends on the speeds alone (clipping, eq 7, the flapping gain) is computed once here,
    so integrating over a communication step costs one rotation matrix per stage.
    :func:`derivatives` is ``with_inputs(u, p)(t, x)``; :func:`bind` keeps the parameter part.
    """
    return bind(p)(u)


def derivatives(t: float, x: Sequence[float], u: Sequence[float], p: PlantParams) -> list[float]:
    """State derivative of the plant.

    Parameters
    ----------
    t : float
        Time [s] (the plant is time invariant).
    x : sequence of 12 floats
        State in the order of :data:`~fmus.core.layout.PLANT_STATE` [m, rad, m/s, rad/s].
    u : sequence of 4 or 7 floats
        Rotor speeds [rpm], negative values taken as zero; then the wind ``w_x, w_y, w_z`` [m/s] in the
        world frame (zero when only the speeds are given).
    p : PlantParams
        Plant parameters.

    Returns
    -------
    list of 12 floats
        ``dx/dt``: velocities, Euler rates, accelerations [m/s2] and angular accelerations [rad/s2].
    """
    return list(with_inputs(u, p)(t, x))


def outputs(t: float, x: Sequence[float], u: Sequence[float], p: PlantParams) -> tuple[float, ...]:
    """Diagnostics in the order of :data:`~fmus.core.layout.PLANT_OUTPUTS`.

    Returns ``(beta, beta_perp, mu, alpha, thrust, clipped)``: the flapping angles of the
    small-advance-ratio eq 3 [rad] (zero when flapping is off), the advance ratio, the direction
    of the horizontal body velocity [rad] (``atan2(0, 0) = 0``), the applied thrust [N] and the
    number of clipped rotor speeds.
    """
    return diagnostics(constants(p), x, *_inputs(u))


def _inputs(u: Sequence[float]) -> tuple[float, ...]:
    """The rotor speeds and the wind of ``u``: 4 speeds (still air) or 4 speeds and 3 wind components."""
    if len(u) == len(PLANT_INPUTS):
        return (*u, 0.0, 0.0, 0.0)
    if len(u) != len(PLANT_INPUTS) + len(WIND):
        raise ValueError(f"plant inputs: expected {len(PLANT_INPUTS)} rotor speeds and optionally {len(WIND)} "
                         f"wind components, got {len(u)} values")
    return tuple(u)
