"""Eq 7 (squared rotor speeds to U1..U4) and its exact inverse, the mixer (docs/model.md §4).

Rotor layout (X configuration, body z up): 1 front left and 3 rear right spin clockwise seen
from above, 2 front right and 4 rear left counter-clockwise.
"""

from __future__ import annotations

from .params import VehicleConstants

__all__ = ["controls", "controls_from_speeds_sq", "speeds_sq", "speeds_sq_from_controls"]


def controls(w1: float, w2: float, w3: float, w4: float, cf: float, cq: float) -> tuple[float, float, float, float]:
    """Eq 7 with the coefficients ``cf`` [N/rpm2] and ``cq`` [N m/rpm2] given: the compiled form of
    :func:`controls_from_speeds_sq`."""
    return (
        cf * (w1 + w2 + w3 + w4),
        cf * (w1 - w2 - w3 + w4),
        cf * (-w1 - w2 + w3 + w4),
        cq * (w1 - w2 + w3 - w4),
    )


def speeds_sq(U1: float, U2: float, U3: float, U4: float, cf: float, cq: float) -> tuple[float, float, float, float]:
    """The inverse of eq 7 with the coefficients given: the compiled form of :func:`speeds_sq_from_controls`."""
    a = 0.25 * U1 / cf
    b = 0.25 * U2 / cf
    c = 0.25 * U3 / cf
    d = 0.25 * U4 / cq
    return (a + b - c + d, a - b - c - d, a - b + c + d, a + b + c - d)


def controls_from_speeds_sq(
    w1: float, w2: float, w3: float, w4: float, p: VehicleConstants
) -> tuple[float, float, float, float]:
    """Eq 7: squared rotor speeds [rpm^2] to ``(U1, U2, U3, U4)`` [N, N, N, N m]."""
    return controls(w1, w2, w3, w4, p.Cf, p.Cq)


def speeds_sq_from_controls(
    U1: float, U2: float, U3: float, U4: float, p: VehicleConstants
) -> tuple[float, float, float, float]:
    """Inverse of eq 7: ``(U1, U2, U3, U4)`` to squared rotor speeds [rpm^2], not clipped.

    The rows of the eq 7 matrix are orthogonal, so the inverse is exact. A negative result
    means the demanded wrench cannot be produced; the caller decides how to clip.
    """
    return speeds_sq(U1, U2, U3, U4, p.Cf, p.Cq)
