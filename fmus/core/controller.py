"""Adaptive backstepping position and yaw controller with the flapping-angle estimator.

Implements eqs 11-48 of the paper as corrected in docs/model.md §3 (corrections C5-C9, C13): altitude (eq 16),
x and y virtual controls (eqs 19, 23), the estimator (corrected eq 27), pitch and roll
(eqs 31-38) and yaw (eq 47), followed by the mixer (inverse of eq 7). The derivatives of the
virtual controls that the paper leaves open are produced by second-order command filters
(command-filtered backstepping), so the controller is a smooth continuous-time system.

Contract, as for the plant: ``derivatives(t, xc, u, p)`` and ``outputs(t, xc, u, p)``, with
``xc`` the 14 states of :data:`~fmus.core.layout.CONTROLLER_STATE` and ``u`` the 12 measured
plant states followed by the 12 reference signals of :data:`~fmus.core.layout.REFERENCE`.
:func:`evaluate` returns both at the cost of one evaluation.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from math import atan2, cos, nan, sin, sqrt
from typing import Any

from .layout import CONTROLLER_STATE, PLANT_STATE, REFERENCE
from .mixer import speeds_sq
from .params import ControllerParams
from .rotation import body_velocity, matrix, trig

__all__ = ["KERNELS", "N_INPUTS", "Law", "bind", "constants", "derivatives", "evaluate", "hold", "hold_at", "hold_from",
           "initial_state", "law_outputs", "law_rates", "outputs", "singular", "singular_message", "with_inputs"]

N_INPUTS = len(PLANT_STATE) + len(REFERENCE)
Law = Callable[..., Any]  # law(t, xc) -> dxc; law(t, xc, True) -> (dxc, y)
Constants = tuple[float, ...]
_SQRT2 = sqrt(2.0)
_SINGULAR = 1e-9  # below this magnitude a divisor of the law is taken as zero
SINGULAR_NAMES = ("", "cos(psi)cos(theta)cos(phi)", "cos(psi)cos(phi) + sin(psi)sin(theta)sin(phi)",
                  "phi_z^T xi_hat + cos(theta)cos(phi)", "U1 [N]")
"""By the code :func:`hold` and :func:`law_rates` return: the quantity that vanished (code 0: none)."""
_NAN14 = (nan,) * len(CONTROLLER_STATE)


def initial_state() -> list[float]:
    """Controller state at rest: integrals, estimates and filters all zero (paper's mission)."""
    return [0.0] * len(CONTROLLER_STATE)


def constants(p: ControllerParams) -> Constants:
    """The parameter-only factors that the kernels read (gains, filter coefficients, inertia ratios), as floats."""
    m, g = p.m, p.g
    Ixx, Iyy, Izz = p.Ixx, p.Iyy, p.Izz
    c1, c2, lam1 = p.c1, p.c2, p.lam1
    c3, c4, lam2 = p.c3, p.c4, p.lam2
    c5, c6, lam3 = p.c5, p.c6, p.lam3
    c7, c8, lam4 = p.c7, p.c8, p.lam4
    wn, zeta = p.filter_wn, p.filter_zeta
    return (
        m, g, c1, lam1, 1.0 + lam1 - c1 * c1, c1 + c2, c1 * lam1,  # 0-6: altitude
        c3, lam2, 1.0 + lam2 - c3 * c3, c3 + c4, c3 * lam2,  # 7-11: x
        c5, lam3, 1.0 + lam3 - c5 * c5, c5 + c6, c5 * lam3,  # 12-16: y
        p.Gamma1, p.Gamma2, wn * wn, 2.0 * zeta * wn,  # 17-20: estimator and command filters
        p.c_ux, p.K_ux, p.c_bth, p.K_bth, _SQRT2 * Iyy / p.l, (Izz - Ixx) / Iyy,  # 21-26: pitch
        p.c_uy, p.K_uy, p.c_bph, p.K_bph, _SQRT2 * Ixx / p.l, (Iyy - Izz) / Ixx,  # 27-32: roll
        c7, lam4, -(Ixx - Iyy) / Izz, 1.0 + lam4 - c7 * c7, c7 + c8, c7 * lam4, Izz,  # 33-39: yaw
        p.Cf, p.Cq,  # 40-41: mixer
    )


def singular(value: float) -> bool:
    """Whether a divisor of the law is taken as zero (also for NaN)."""
    return not abs(value) > _SINGULAR


# ------------------------------------------------------------------------------------------------ kernels
# Plain functions of floats and of the constants' tuple: the FMU and the reference runs call them from
# Python, the batch engine compiles these very functions (cosim/batch). Each unpacks the tuples it reads
# in one statement, which in Python costs less than indexing them value by value.

def hold(c: Constants, x: Sequence[float], r: Sequence[float]) -> tuple[int, float, tuple[float, ...]]:
    """What depends on the inputs alone: the measured state ``x`` (12) and the reference ``r`` (12).

    The rotation matrix, the flapping regressors, the tracking errors and the attitude terms of the
    pitch, roll and yaw channels. Returns ``(code, value, held)``: ``code`` > 0 when the attitude is
    singular (:data:`SINGULAR_NAMES`, ``value`` the vanishing divisor), else 0.
    """
    return hold_at(c, x, r, trig(x[3], x[4], x[5]))


def hold_at(c: Constants, x: Sequence[float], r: Sequence[float],
            s: Sequence[float]) -> tuple[int, float, tuple[float, ...]]:
    """:func:`hold` with the sines and cosines of the measured attitude given (:func:`~fmus.core.rotation.trig`)."""
    R = matrix(s)
    ub, vb = body_velocity(R, x[6], x[7], x[8])
    return hold_from(c, x, r, s, R, atan2(vb, ub))


def hold_from(c: Constants, x: Sequence[float], r: Sequence[float], s: Sequence[float], R: Sequence[float],
              alpha: float) -> tuple[int, float, tuple[float, ...]]:
    """:func:`hold_at` with the rotation matrix ``R`` of the attitude (:func:`~fmus.core.rotation.matrix`) and
    the direction ``alpha`` [rad] of the horizontal body velocity given.

    ``alpha`` is ``atan2(v_b, u_b)`` of the measured state (:func:`~fmus.core.rotation.body_velocity`), as
    the plant's diagnostic output of that name (:func:`fmus.core.plant.diagnostics_at`), so a caller that
    has both at one state computes it once.
    """
    (_, g, c1, _, z_pos, _, _, c3, _, x_pos, _, _, c5, _, y_pos, _, _, _, _, _, _, _, _, _, _, _, th_ratio, _, _,
     _, _, _, ph_ratio, c7, _, yaw_ratio, yaw_pos_gain, _, _, _, _, _) = c
    x1, x2, x3, _, _, psi, x7, x8, x9, x10, x11, x12 = x
    xr, xr_d, xr_dd, yr, yr_d, yr_dd, zr, zr_d, zr_dd, psr, psr_d, psr_dd = r

    # regressors (eq 8) and the flapping disturbance estimates
    R11, R12, R13, R21, R22, R23, R31, R32, R33 = R
    ca, sa = cos(alpha), sin(alpha)
    phx1, phx2 = R11 * ca + R12 * sa, R11 * sa - R12 * ca
    phy1, phy2 = R21 * ca + R22 * sa, R21 * sa - R22 * ca
    phz1, phz2 = R31 * ca + R32 * sa, R31 * sa - R32 * ca

    # altitude (eqs 11-16), x and y virtual controls (eqs 17-24): the state-free parts
    e1 = zr - x3
    z_drive, z_prop = g + z_pos * e1, c1 * e1
    e3 = xr - x1
    x_drive, x_prop = x_pos * e3, c3 * e3
    e5 = yr - x2
    y_drive, y_prop = y_pos * e5, c5 * e5

    # pitch channel (eqs 29-33) and roll channel (eqs 34-38): the attitude terms
    sph, cph, sth, _, sps, cps = s
    a_th = cps * R33
    th_rate12, th_rate10 = (sps * sth * cph - cps * sph) * x12, (cps * sth * sph - sps * cph) * x10
    th_coupling = th_ratio * x12 * x10
    a_ph = R22
    ph_rate12, ph_rate11 = (sps * sph + cps * sth * cph) * x12, sps * R33 * x11
    ph_coupling = ph_ratio * x11 * x12

    # yaw (eqs 39-48)
    e7 = psr - psi
    yaw_drive = yaw_ratio * x10 * x11 + yaw_pos_gain * e7
    yaw_prop = c7 * e7
    held = (e1, e3, e5, e7, zr_d, zr_dd, z_prop, z_drive, x9, xr_d, xr_dd, x_prop, x_drive, x7,
            yr_d, yr_dd, y_prop, y_drive, x8, phx1, phx2, phy1, phy2, phz1, phz2, R13, R23, R33,
            a_th, th_rate12, th_rate10, th_coupling, a_ph, ph_rate12, ph_rate11, ph_coupling,
            x10, x11, x12, psr_d, psr_dd, yaw_prop, yaw_drive)
    if singular(a_th):
        return 1, a_th, held
    if singular(a_ph):
        return 2, a_ph, held
    return 0, 0.0, held


def law_rates(c: Constants, hd: Sequence[float], xc: Sequence[float]) -> tuple[int, float, float, tuple[float, ...]]:
    """``(code, value, U1, dxc)``: the derivative of the 14 states ``xc`` with the inputs' part ``hd``
    of :func:`hold` held, and the thrust U1 [N]; ``code`` > 0 (and ``dxc`` NaN) where the law is
    singular (:data:`SINGULAR_NAMES`)."""
    (m, _, _, lam1, _, z_gain, z_int, _, lam2, _, x_gain, x_int, _, lam3, _, y_gain, y_int, Gamma1, Gamma2, wn2,
     zw2, c_ux, K_ux, _, _, _, _, c_uy, K_uy, _, _, _, _, _, _, _, _, _, _, _, _, _) = c
    (e1, e3, e5, e7, zr_d, zr_dd, z_prop, z_drive, x9, xr_d, xr_dd, x_prop, x_drive, x7,
     yr_d, yr_dd, y_prop, y_drive, x8, phx1, phx2, phy1, phy2, phz1, phz2, R13, R23, R33,
     a_th, th_rate12, th_rate10, _, a_ph, ph_rate12, ph_rate11, _, _, _, _, _, _, _, _) = hd
    I1, I3, I5, _, bh, bph, qux, qux_d, quy, quy_d, qth, qth_d, qph, qph_d = xc
    e2 = zr_d + lam1 * I1 + z_prop - x9
    den = phz1 * bh + phz2 * bph + R33
    if singular(den):
        return 3, den, nan, _NAN14
    U1 = m / den * (z_drive + z_gain * e2 + zr_dd - z_int * I1)
    if singular(U1):
        return 4, U1, U1, _NAN14
    m_U1 = m / U1
    U1_m = U1 / m
    e4 = xr_d + lam2 * I3 + x_prop - x7
    beta_ux = m_U1 * (x_drive + x_gain * e4 + xr_dd - x_int * I3) - (phx1 * bh + phx2 * bph)
    e6 = yr_d + lam3 * I5 + y_prop - x8
    beta_uy = m_U1 * (y_drive + y_gain * e6 + yr_dd - y_int * I5) - (phy1 * bh + phy2 * bph)

    # flapping-angle estimator (corrected eq 27: the law of the estimate)
    dbh = -U1_m * Gamma1 * (e2 * phz1 + e4 * phx1 + e6 * phy1)
    dbph = -U1_m * Gamma2 * (e2 * phz2 + e4 * phx2 + e6 * phy2)

    # stage-1 command filters give beta_u*,c and their derivatives
    e_ux = qux - R13
    beta_th = (qux_d + th_rate12 + th_rate10 + (U1_m * e4 + c_ux * e_ux) / K_ux) / a_th
    e_uy = quy - R23
    beta_ph = (-quy_d + ph_rate12 + ph_rate11 - (U1_m * e6 + c_uy * e_uy) / K_uy) / a_ph
    return 0, 0.0, U1, (
        e1, e3, e5, e7, dbh, dbph,
        qux_d, wn2 * (beta_ux - qux) - zw2 * qux_d,
        quy_d, wn2 * (beta_uy - quy) - zw2 * quy_d,
        qth_d, wn2 * (beta_th - qth) - zw2 * qth_d,
        qph_d, wn2 * (beta_ph - qph) - zw2 * qph_d,
    )


def law_outputs(c: Constants, hd: Sequence[float], xc: Sequence[float], U1: float) -> tuple[float, ...]:
    """The outputs (:data:`~fmus.core.layout.CONTROLLER_OUTPUTS`) for the thrust ``U1`` [N] of
    :func:`law_rates`: U2..U4, then the mixer, whose negative squared speeds are clipped to zero."""
    (_, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, K_ux, c_bth, K_bth, th_scale, _, _, K_uy,
     c_bph, K_bph, ph_scale, _, _, lam4, _, _, yaw_gain, yaw_int, Izz, Cf, Cq) = c
    (e1, e3, e5, e7, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, R13, R23, _, a_th, _, _,
     th_coupling, a_ph, _, _, ph_coupling, x10, x11, x12, psr_d, psr_dd, yaw_prop, yaw_drive) = hd
    _, _, _, I7, bh, bph, qux, _, quy, _, qth, qth_d, qph, qph_d = xc
    e_ux = qux - R13
    e_uy = quy - R23
    e_bth = qth - x11
    U3 = th_scale * (qth_d - th_coupling + (K_ux * e_ux * a_th + c_bth * e_bth) / K_bth)
    e_bph = qph - x10
    U2 = ph_scale * (qph_d - ph_coupling + (-K_uy * e_uy * a_ph + c_bph * e_bph) / K_bph)
    e8 = psr_d + lam4 * I7 + yaw_prop - x12
    U4 = Izz * (yaw_drive + yaw_gain * e8 + psr_dd - yaw_int * I7)
    s1, s2, s3, s4 = speeds_sq(U1, U2, U3, U4, Cf, Cq)
    # counted in floats: numpy's booleans would add as a logical or
    saturated = (1.0 if s1 < 0.0 else 0.0) + (1.0 if s2 < 0.0 else 0.0) + (1.0 if s3 < 0.0 else 0.0) + (
        1.0 if s4 < 0.0 else 0.0)
    return (
        sqrt(s1) if s1 > 0.0 else 0.0, sqrt(s2) if s2 > 0.0 else 0.0,
        sqrt(s3) if s3 > 0.0 else 0.0, sqrt(s4) if s4 > 0.0 else 0.0,
        U1, U2, U3, U4, s1, s2, s3, s4, bh, bph, e3, e5, e1, e7, saturated,
    )


KERNELS = (singular, hold_from, hold_at, hold, law_rates, law_outputs)
"""The controller's kernels, callees before callers (what a compiler of the core takes)."""


# ------------------------------------------------------------------------------------------------ API
def singular_message(code: int, value: float) -> str:
    """What the law says where it is singular: the vanishing quantity (``code``, :data:`SINGULAR_NAMES`), its value."""
    return f"controller: {SINGULAR_NAMES[code]} = {value!r}; the control law is singular here"


def _raise(code: int, value: float) -> None:
    raise ZeroDivisionError(singular_message(code, value))


def bind(p: ControllerParams) -> Callable[[Sequence[float]], Law]:
    """The control law for the parameters ``p``: ``bind(p)(u)`` is ``with_inputs(u, p)``.

    What depends on the parameters alone (:func:`constants`) is computed once here, so a caller
    that keeps the bound law pays only for the inputs per step.
    """
    c = constants(p)
    n = len(PLANT_STATE)

    def with_inputs(u: Sequence[float]) -> Law:
        code, value, hd = hold_at(c, u[:n], u[n:], trig(u[3], u[4], u[5]))
        if code:
            _raise(code, value)

        def law(t: float, xc: Sequence[float], outputs: bool = False):
            code, value, U1, dxc = law_rates(c, hd, xc)
            if code:
                _raise(code, value)
            if not outputs:
                return dxc
            return dxc, law_outputs(c, hd, xc, U1)

        return law

    return with_inputs


def with_inputs(u: Sequence[float], p: ControllerParams) -> Law:
    """The control law with the inputs ``u`` held: ``law(t, xc)`` and ``law(t, xc, True)``.

    Everything that depends on the inputs alone (the rotation matrix, the flapping regressors,
    the tracking errors, the attitude terms of the pitch, roll and yaw channels) is computed once
    here; ``law(t, xc)`` then returns the state derivative (what an integrator over a
    communication step needs) and ``law(t, xc, True)`` returns ``(dxc, y)`` with the outputs.
    :func:`evaluate` is ``with_inputs(u, p)(t, xc, True)``; :func:`bind` keeps the parameter part.

    Raises
    ------
    ZeroDivisionError
        Here if the inputs put the law at a singular attitude (thrust direction horizontal, or
        yaw at +-90 degrees); from ``law`` if the thrust vanishes. The message names the quantity.
    """
    return bind(p)(u)


def evaluate(
    t: float, xc: Sequence[float], u: Sequence[float], p: ControllerParams
) -> tuple[list[float], tuple[float, ...]]:
    """Evaluate the control law once.

    Parameters
    ----------
    t : float
        Time [s] (the law is time invariant; the reference carries the time dependence).
    xc : sequence of 14 floats
        Controller state, :data:`~fmus.core.layout.CONTROLLER_STATE`.
    u : sequence of 24 floats
        Measured plant state (:data:`~fmus.core.layout.PLANT_STATE`) then reference
        (:data:`~fmus.core.layout.REFERENCE`).
    p : ControllerParams
        Gains, adaptation, command filters and the controller's model of the vehicle.

    Returns
    -------
    dxc : list of 14 floats
        Controller state derivative.
    y : tuple of floats
        Outputs in the order of :data:`~fmus.core.layout.CONTROLLER_OUTPUTS`.

    Raises
    ------
    ZeroDivisionError
        If the law is singular at this point (zero thrust, thrust direction horizontal, or
        yaw at +-90 degrees), naming the vanishing quantity.
    """
    dxc, y = with_inputs(u, p)(t, xc, True)
    return list(dxc), y


def derivatives(t: float, xc: Sequence[float], u: Sequence[float], p: ControllerParams) -> list[float]:
    """Controller state derivative (see :func:`evaluate`)."""
    return list(with_inputs(u, p)(t, xc))


def outputs(t: float, xc: Sequence[float], u: Sequence[float], p: ControllerParams) -> tuple[float, ...]:
    """Controller outputs, :data:`~fmus.core.layout.CONTROLLER_OUTPUTS` (see :func:`evaluate`)."""
    return evaluate(t, xc, u, p)[1]
