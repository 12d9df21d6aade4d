"""ZYX Euler rotation from the body frame to the world frame (docs/model.md §1, correction C1)."""

from __future__ import annotations

from math import cos, sin

__all__ = ["body_velocity", "cos_tilt", "matrix", "rotation", "trig"]


def trig(phi: float, theta: float, psi: float) -> tuple[float, float, float, float, float, float]:
    """``(sin phi, cos phi, sin theta, cos theta, sin psi, cos psi)`` of roll, pitch and yaw [rad]."""
    return sin(phi), cos(phi), sin(theta), cos(theta), sin(psi), cos(psi)


def matrix(s: tuple[float, ...]) -> tuple[float, ...]:
    """``R`` row by row from the sines and cosines of :func:`trig` (see :func:`rotation`)."""
    sph, cph, sth, cth, sps, cps = s
    return (
        cps * cth, cps * sth * sph - sps * cph, cps * sth * cph + sps * sph,
        sps * cth, sps * sth * sph + cps * cph, sps * sth * cph - cps * sph,
        -sth, cth * sph, cth * cph,
    )


def rotation(phi: float, theta: float, psi: float) -> tuple[float, ...]:
    """Return ``R = Rz(psi) Ry(theta) Rx(phi)`` row by row as nine floats.

    Parameters
    ----------
    phi, theta, psi : float
        Roll, pitch and yaw [rad].

    Returns
    -------
    tuple of float
        ``(R11, R12, R13, R21, R22, R23, R31, R32, R33)``; column 3 is the thrust direction
        in world coordinates, so ``u_x = R13`` and ``u_y = R23``.
    """
    return matrix(trig(phi, theta, psi))


def body_velocity(R: tuple[float, ...], vx: float, vy: float, vz: float) -> tuple[float, float]:
    """``(u_b, v_b)``: the body x and y components of the world velocity ``(vx, vy, vz)`` [m/s],
    ``v^B = R^T v^W`` with ``R`` row by row (:func:`matrix`)."""
    R11, R12, _, R21, R22, _, R31, R32, _ = R
    return R11 * vx + R21 * vy + R31 * vz, R12 * vx + R22 * vy + R32 * vz


def cos_tilt(s: tuple[float, ...]) -> float:
    """``cos(phi) cos(theta)`` from the sines and cosines of :func:`trig`: the cosine of the tilt, the angle
    between the body z axis and the world vertical."""
    _, cph, _, cth, _, _ = s
    return cph * cth
