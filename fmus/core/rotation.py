"""ZYX Euler rotation from the body frame to the world frame (docs/model.md §1, correction C1)."""

from __future__ import annotations

from math import cos, sin

__all__ = ["rotation"]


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
    sph, cph = sin(phi), cos(phi)
    sth, cth = sin(theta), cos(theta)
    sps, cps = sin(psi), cos(psi)
    return (
        cps * cth, cps * sth * sph - sps * cph, cps * sth * cph + sps * sph,
        sps * cth, sps * sth * sph + cps * cph, sps * sth * cph - cps * sph,
        -sth, cth * sph, cth * cph,
    )
