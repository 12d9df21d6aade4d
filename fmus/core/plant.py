"""Quadrotor plant: Newton-Euler translation with blade flapping (corrected eq 6) and eq 2b.

The contract is ``derivatives(t, x, u, p) -> dx`` with ``x`` the 12 states of
:data:`~fmus.core.layout.PLANT_STATE` and ``u`` the four rotor speeds [rpm]. Rotor speeds below
zero are clipped to zero (a rotor cannot reverse); :func:`outputs` reports how many were.

Plain floats on purpose: one call is made several times per integration step, and float
arithmetic is an order of magnitude faster than numpy on arrays this small.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from math import atan2, inf, sqrt

from .mixer import controls_from_speeds_sq
from .params import PlantParams
from .rotation import rotation

__all__ = ["bind", "derivatives", "flapping_gain", "hover_speed", "outputs", "with_inputs"]

_SQRT2 = sqrt(2.0)


def hover_speed(p: PlantParams) -> float:
    """The speed of all four rotors that holds the vehicle, ``sqrt(m g /(4 Cf))`` [rpm] (docs/model.md §2.5)."""
    return sqrt(p.m * p.g / (4.0 * p.Cf))


def flapping_gain(w1: float, w2: float, w3: float, w4: float, thrust: float, p: PlantParams) -> float:
    """Return ``k = Tf / Vtip`` [N s/m], the factor of the in-plane flapping force.

    The in-plane body force is ``-k * [[A1c, A1s], [-A1s, A1c]] @ [u, v]``. Written this way
    the force has no division by the speed and is smooth at zero body velocity (the alpha-free
    form of docs/model.md §2.2). ``w1..w4`` are the clipped rotor speeds [rpm].
    """
    scale = p.Cf / (p.k_w * p.r)
    mode = p.flap_omega
    if mode == "rms":
        # Tf / (k_w r wbar) with wbar = sqrt(Tf / (4 Cf)) equals 4 Cf wbar / (k_w r)
        return 4.0 * scale * sqrt(0.25 * (w1 * w1 + w2 * w2 + w3 * w3 + w4 * w4))
    if mode == "per_rotor":
        return scale * (w1 + w2 + w3 + w4)
    wbar = 0.25 * (w1 + w2 + w3 + w4)  # "mean"
    return thrust / (p.k_w * p.r * wbar) if wbar > 0.0 else 0.0


def _clip(u: Sequence[float]) -> tuple[float, float, float, float, int]:
    w1, w2, w3, w4 = u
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


def bind(p: PlantParams) -> Callable[[Sequence[float]], Callable[[float, Sequence[float]], list[float]]]:
    """The plant for the parameters ``p``: ``bind(p)(u)`` is ``with_inputs(u, p)``.

    The parameter-only factors (inertia ratios, arm over inertia) are computed once here.
    """
    flap_on = p.flap_on
    A1c, A1s = p.A1c, p.A1s
    m, g = p.m, p.g
    Ixx, Iyy, Izz = p.Ixx, p.Iyy, p.Izz
    roll_gain, roll_arm = (Iyy - Izz) / Ixx, p.l / (_SQRT2 * Ixx)
    pitch_gain, pitch_arm = (Izz - Ixx) / Iyy, p.l / (_SQRT2 * Iyy)
    yaw_gain = (Ixx - Iyy) / Izz

    def with_inputs(u: Sequence[float]) -> Callable[[float, Sequence[float]], list[float]]:
        w1, w2, w3, w4, _ = _clip(u)
        U1, U2, U3, U4 = controls_from_speeds_sq(w1 * w1, w2 * w2, w3 * w3, w4 * w4, p)
        k = flapping_gain(w1, w2, w3, w4, U1, p) if flap_on else 0.0
        roll_input, pitch_input, yaw_input = roll_arm * U2, pitch_arm * U3, U4 / Izz

        def f(t: float, x: Sequence[float]) -> list[float]:
            _, _, _, phi, theta, psi, xd, yd, zd, phid, thd, psid = x
            R11, R12, R13, R21, R22, R23, R31, R32, R33 = rotation(phi, theta, psi)
            fx = fy = 0.0
            if flap_on:
                ub = R11 * xd + R21 * yd + R31 * zd  # body velocity, v^B = R^T v^W (w dropped)
                vb = R12 * xd + R22 * yd + R32 * zd
                fx = -k * (A1c * ub + A1s * vb)
                fy = -k * (-A1s * ub + A1c * vb)
            return [
                xd, yd, zd, phid, thd, psid,
                (R11 * fx + R12 * fy + R13 * U1) / m,
                (R21 * fx + R22 * fy + R23 * U1) / m,
                (R31 * fx + R32 * fy + R33 * U1) / m - g,
                roll_gain * thd * psid + roll_input,
                pitch_gain * psid * phid + pitch_input,
                yaw_gain * phid * thd + yaw_input,
            ]

        return f

    return with_inputs


def with_inputs(u: Sequence[float], p: PlantParams) -> Callable[[float, Sequence[float]], list[float]]:
    """The plant's right-hand side ``f(t, x)`` with the rotor speeds ``u`` [rpm] held.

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
    u : sequence of 4 floats
        Rotor speeds [rpm]; negative values are taken as zero.
    p : PlantParams
        Plant parameters.

    Returns
    -------
    list of 12 floats
        ``dx/dt``: velocities, Euler rates, accelerations [m/s2] and angular accelerations [rad/s2].
    """
    return with_inputs(u, p)(t, x)


def outputs(t: float, x: Sequence[float], u: Sequence[float], p: PlantParams) -> tuple[float, ...]:
    """Diagnostics in the order of :data:`~fmus.core.layout.PLANT_OUTPUTS`.

    Returns ``(beta, beta_perp, mu, alpha, thrust, clipped)``: the flapping angles of the
    small-advance-ratio eq 3 [rad] (zero when flapping is off), the advance ratio, the direction
    of the horizontal body velocity [rad] (``atan2(0, 0) = 0``), the applied thrust [N] and the
    number of clipped rotor speeds.
    """
    _, _, _, phi, theta, psi, xd, yd, zd = x[:9]
    w1, w2, w3, w4, clipped = _clip(u)
    thrust = p.Cf * (w1 * w1 + w2 * w2 + w3 * w3 + w4 * w4)
    R11, R12, _, R21, R22, _, R31, R32, _ = rotation(phi, theta, psi)
    ub = R11 * xd + R21 * yd + R31 * zd
    vb = R12 * xd + R22 * yd + R32 * zd
    speed = sqrt(ub * ub + vb * vb)
    if thrust > 0.0:
        mu = flapping_gain(w1, w2, w3, w4, thrust, p) * speed / thrust
    else:
        mu = 0.0 if speed == 0.0 else inf
    on = 1.0 if p.flap_on else 0.0
    return (-mu * p.A1c * on, -mu * p.A1s * on, mu, atan2(vb, ub), thrust, float(clipped))
