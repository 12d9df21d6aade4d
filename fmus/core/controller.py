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
from .records import parameter_names, parameter_values, record
from .rotation import body_velocity, matrix, trig

__all__ = ["KERNELS", "N_INPUTS", "ControllerConstants", "ControllerHold", "Law", "bind", "constants", "derivatives",
           "evaluate", "hold", "hold_at", "hold_from", "initial_state", "law_outputs", "law_rates", "outputs",
           "singular", "singular_message", "with_inputs"]

N_INPUTS = len(PLANT_STATE) + len(REFERENCE)
Law = Callable[..., Any]  # law(t, xc) -> dxc; law(t, xc, True) -> (dxc, y)
_SQRT2 = sqrt(2.0)
_SINGULAR = 1e-9  # below this magnitude a divisor of the law is taken as zero
SINGULAR_NAMES = ("", "cos(psi)cos(theta)cos(phi)", "cos(psi)cos(phi) + sin(psi)sin(theta)sin(phi)",
                  "phi_z^T xi_hat + cos(theta)cos(phi)", "U1 [N]")
"""By the code :func:`hold` and :func:`law_rates` return: the quantity that vanished (code 0: none)."""
_NAN14 = (nan,) * len(CONTROLLER_STATE)
# the positions of the signals the kernels read in the measured state, the reference and the controller state
_X, _Y, _Z, _PSI = PLANT_STATE.indices("x", "y", "z", "psi")
_XDOT, _YDOT, _ZDOT, _PHIDOT, _THETADOT, _PSIDOT = PLANT_STATE.indices("xdot", "ydot", "zdot", "phidot", "thetadot",
                                                                        "psidot")
_X_D, _XDOT_D, _XDDOT_D, _Y_D, _YDOT_D, _YDDOT_D = REFERENCE.indices("x_d", "xdot_d", "xddot_d", "y_d", "ydot_d",
                                                                     "yddot_d")
_Z_D, _ZDOT_D, _ZDDOT_D, _PSI_D, _PSIDOT_D, _PSIDDOT_D = REFERENCE.indices("z_d", "zdot_d", "zddot_d", "psi_d",
                                                                           "psidot_d", "psiddot_d")
_I1, _I3, _I5, _I7, _BH, _BPH = CONTROLLER_STATE.indices("I1", "I3", "I5", "I7", "beta_hat", "beta_perp_hat")
_QUX, _QUX_D, _QUY, _QUY_D = CONTROLLER_STATE.indices("f_ux", "f_ux_dot", "f_uy", "f_uy_dot")
_QTH, _QTH_D, _QPH, _QPH_D = CONTROLLER_STATE.indices("f_th", "f_th_dot", "f_ph", "f_ph_dot")

_DERIVED = ("z_pos", "z_gain", "z_int", "x_pos", "x_gain", "x_int", "y_pos", "y_gain", "y_int", "wn2", "zw2",
            "th_scale", "th_ratio", "ph_scale", "ph_ratio", "yaw_ratio", "yaw_pos_gain", "yaw_gain", "yaw_int")

ControllerConstants = record("ControllerConstants", parameter_names(ControllerParams) + _DERIVED, """What the
controller's kernels read.

Every field of :class:`~fmus.core.params.ControllerParams` as a float, then the factors of the law
that depend on the parameters alone (see :func:`constants`).""", __name__)

ControllerHold = record("ControllerHold", (
    "e1", "e3", "e5", "e7", "zr_d", "zr_dd", "z_prop", "z_drive", "zdot", "xr_d", "xr_dd", "x_prop", "x_drive",
    "xdot", "yr_d", "yr_dd", "y_prop", "y_drive", "ydot", "phx1", "phx2", "phy1", "phy2", "phz1", "phz2", "R13",
    "R23", "R33", "a_th", "th_rate12", "th_rate10", "th_coupling", "a_ph", "ph_rate12", "ph_rate11", "ph_coupling",
    "phidot", "thetadot", "psidot", "psr_d", "psr_dd", "yaw_prop", "yaw_drive"), """What the control law holds
over a step: the part of it that depends on the inputs alone (:func:`hold`).

The tracking errors ``e1, e3, e5, e7`` (z, x, y, yaw), the reference's rates, the state-free terms of
the altitude, x and y channels (``*_prop``, ``*_drive``), the measured rates, the flapping regressors
``ph*`` (eq 8), the third column of the rotation matrix, and the attitude terms of the pitch, roll and
yaw channels.""", __name__)


def initial_state() -> list[float]:
    """Controller state at rest: integrals, estimates and filters all zero (paper's mission)."""
    return [0.0] * len(CONTROLLER_STATE)


def constants(p: ControllerParams) -> ControllerConstants:
    """The parameter-only factors that the kernels read (gains, filter coefficients, inertia ratios).

    Beside the parameters: for the altitude ``z_pos = 1 + lam1 - c1^2``, ``z_gain = c1 + c2``,
    ``z_int = c1 lam1`` (and so for x with c3, c4, lam2 and y with c5, c6, lam3), the command
    filters' ``wn2 = wn^2`` and ``zw2 = 2 zeta wn``, pitch and roll ``th_scale = sqrt(2) Iyy/l``,
    ``th_ratio = (Izz - Ixx)/Iyy``, ``ph_scale = sqrt(2) Ixx/l``, ``ph_ratio = (Iyy - Izz)/Ixx``, yaw
    ``yaw_ratio = -(Ixx - Iyy)/Izz``, ``yaw_pos_gain = 1 + lam4 - c7^2``, ``yaw_gain = c7 + c8``,
    ``yaw_int = c7 lam4``.
    """
    Ixx, Iyy, Izz = p.Ixx, p.Iyy, p.Izz
    c1, c3, c5, c7 = p.c1, p.c3, p.c5, p.c7
    wn = p.filter_wn
    return ControllerConstants(
        **parameter_values(p),
        z_pos=1.0 + p.lam1 - c1 * c1, z_gain=c1 + p.c2, z_int=c1 * p.lam1,
        x_pos=1.0 + p.lam2 - c3 * c3, x_gain=c3 + p.c4, x_int=c3 * p.lam2,
        y_pos=1.0 + p.lam3 - c5 * c5, y_gain=c5 + p.c6, y_int=c5 * p.lam3,
        wn2=wn * wn, zw2=2.0 * p.filter_zeta * wn,
        th_scale=_SQRT2 * Iyy / p.l, th_ratio=(Izz - Ixx) / Iyy, ph_scale=_SQRT2 * Ixx / p.l,
        ph_ratio=(Iyy - Izz) / Ixx,
        yaw_ratio=-(Ixx - Iyy) / Izz, yaw_pos_gain=1.0 + p.lam4 - c7 * c7, yaw_gain=c7 + p.c8, yaw_int=c7 * p.lam4,
    )


def singular(value: float) -> bool:
    """Whether a divisor of the law is taken as zero (also for NaN)."""
    return not abs(value) > _SINGULAR


# ------------------------------------------------------------------------------------------------ kernels
# Plain functions of floats and of the records: the FMU and the reference runs call them from Python, the
# batch engine compiles these very functions (cosim/batch). Each reads the records by name and the
# states by the positions their layouts name.

def hold(c: ControllerConstants, x: Sequence[float], r: Sequence[float]) -> tuple[int, float, ControllerHold]:
    """What depends on the inputs alone: the measured state ``x`` (12) and the reference ``r`` (12).

    The rotation matrix, the flapping regressors, the tracking errors and the attitude terms of the
    pitch, roll and yaw channels. Returns ``(code, value, held)``: ``code`` > 0 when the attitude is
    singular (:data:`SINGULAR_NAMES`, ``value`` the vanishing divisor), else 0.
    """
    return hold_at(c, x, r, trig(x[3], x[4], x[5]))


def hold_at(c: ControllerConstants, x: Sequence[float], r: Sequence[float],
            s: Sequence[float]) -> tuple[int, float, ControllerHold]:
    """:func:`hold` with the sines and cosines of the measured attitude given (:func:`~fmus.core.rotation.trig`)."""
    R = matrix(s)
    ub, vb = body_velocity(R, x[_XDOT], x[_YDOT], x[_ZDOT])
    return hold_from(c, x, r, s, R, atan2(vb, ub))


def hold_from(c: ControllerConstants, x: Sequence[float], r: Sequence[float], s: Sequence[float], R: Sequence[float],
              alpha: float) -> tuple[int, float, ControllerHold]:
    """:func:`hold_at` with the rotation matrix ``R`` of the attitude (:func:`~fmus.core.rotation.matrix`) and
    the direction ``alpha`` [rad] of the horizontal body velocity given.

    ``alpha`` is ``atan2(v_b, u_b)`` of the measured state (:func:`~fmus.core.rotation.body_velocity`), as
    the plant's diagnostic output of that name (:func:`fmus.core.plant.diagnostics_at`), so a caller that
    has both at one state computes it once.
    """
    x1, x2, x3, psi = x[_X], x[_Y], x[_Z], x[_PSI]
    x7, x8, x9, x10, x11, x12 = x[_XDOT], x[_YDOT], x[_ZDOT], x[_PHIDOT], x[_THETADOT], x[_PSIDOT]
    xr, xr_d, xr_dd, yr, yr_d, yr_dd = r[_X_D], r[_XDOT_D], r[_XDDOT_D], r[_Y_D], r[_YDOT_D], r[_YDDOT_D]
    zr, zr_d, zr_dd, psr, psr_d, psr_dd = r[_Z_D], r[_ZDOT_D], r[_ZDDOT_D], r[_PSI_D], r[_PSIDOT_D], r[_PSIDDOT_D]

    # regressors (eq 8) and the flapping disturbance estimates
    R11, R12, R13, R21, R22, R23, R31, R32, R33 = R
    ca, sa = cos(alpha), sin(alpha)
    phx1, phx2 = R11 * ca + R12 * sa, R11 * sa - R12 * ca
    phy1, phy2 = R21 * ca + R22 * sa, R21 * sa - R22 * ca
    phz1, phz2 = R31 * ca + R32 * sa, R31 * sa - R32 * ca

    # altitude (eqs 11-16), x and y virtual controls (eqs 17-24): the state-free parts
    e1 = zr - x3
    z_drive, z_prop = c.g + c.z_pos * e1, c.c1 * e1
    e3 = xr - x1
    x_drive, x_prop = c.x_pos * e3, c.c3 * e3
    e5 = yr - x2
    y_drive, y_prop = c.y_pos * e5, c.c5 * e5

    # pitch channel (eqs 29-33) and roll channel (eqs 34-38): the attitude terms
    sph, cph, sth, _, sps, cps = s
    a_th = cps * R33
    th_rate12, th_rate10 = (sps * sth * cph - cps * sph) * x12, (cps * sth * sph - sps * cph) * x10
    th_coupling = c.th_ratio * x12 * x10
    a_ph = R22
    ph_rate12, ph_rate11 = (sps * sph + cps * sth * cph) * x12, sps * R33 * x11
    ph_coupling = c.ph_ratio * x11 * x12

    # yaw (eqs 39-48)
    e7 = psr - psi
    yaw_drive = c.yaw_ratio * x10 * x11 + c.yaw_pos_gain * e7
    yaw_prop = c.c7 * e7
    # in the order of ControllerHold's fields (by position: Python's keywords would cost 4 us a step)
    held = ControllerHold(e1, e3, e5, e7, zr_d, zr_dd, z_prop, z_drive, x9, xr_d, xr_dd, x_prop, x_drive, x7,
                          yr_d, yr_dd, y_prop, y_drive, x8, phx1, phx2, phy1, phy2, phz1, phz2, R13, R23, R33,
                          a_th, th_rate12, th_rate10, th_coupling, a_ph, ph_rate12, ph_rate11, ph_coupling,
                          x10, x11, x12, psr_d, psr_dd, yaw_prop, yaw_drive)
    if singular(a_th):
        return 1, a_th, held
    if singular(a_ph):
        return 2, a_ph, held
    return 0, 0.0, held


def law_rates(c: ControllerConstants, hd: ControllerHold,
              xc: Sequence[float]) -> tuple[int, float, float, tuple[float, ...]]:
    """``(code, value, U1, dxc)``: the derivative of the 14 states ``xc`` with the inputs' part ``hd``
    of :func:`hold` held, and the thrust U1 [N]; ``code`` > 0 (and ``dxc`` NaN) where the law is
    singular (:data:`SINGULAR_NAMES`)."""
    m, Gamma1, Gamma2, wn2, zw2 = c.m, c.Gamma1, c.Gamma2, c.wn2, c.zw2
    I1, I3, I5, bh, bph = xc[_I1], xc[_I3], xc[_I5], xc[_BH], xc[_BPH]
    qux, qux_d, quy, quy_d = xc[_QUX], xc[_QUX_D], xc[_QUY], xc[_QUY_D]
    qth, qth_d, qph, qph_d = xc[_QTH], xc[_QTH_D], xc[_QPH], xc[_QPH_D]
    phx1, phx2, phy1, phy2, phz1, phz2 = hd.phx1, hd.phx2, hd.phy1, hd.phy2, hd.phz1, hd.phz2
    e2 = hd.zr_d + c.lam1 * I1 + hd.z_prop - hd.zdot
    den = phz1 * bh + phz2 * bph + hd.R33
    if singular(den):
        return 3, den, nan, _NAN14
    U1 = m / den * (hd.z_drive + c.z_gain * e2 + hd.zr_dd - c.z_int * I1)
    if singular(U1):
        return 4, U1, U1, _NAN14
    m_U1 = m / U1
    U1_m = U1 / m
    e4 = hd.xr_d + c.lam2 * I3 + hd.x_prop - hd.xdot
    beta_ux = m_U1 * (hd.x_drive + c.x_gain * e4 + hd.xr_dd - c.x_int * I3) - (phx1 * bh + phx2 * bph)
    e6 = hd.yr_d + c.lam3 * I5 + hd.y_prop - hd.ydot
    beta_uy = m_U1 * (hd.y_drive + c.y_gain * e6 + hd.yr_dd - c.y_int * I5) - (phy1 * bh + phy2 * bph)

    # flapping-angle estimator (corrected eq 27: the law of the estimate)
    dbh = -U1_m * Gamma1 * (e2 * phz1 + e4 * phx1 + e6 * phy1)
    dbph = -U1_m * Gamma2 * (e2 * phz2 + e4 * phx2 + e6 * phy2)

    # stage-1 command filters give beta_u*,c and their derivatives
    e_ux = qux - hd.R13
    beta_th = (qux_d + hd.th_rate12 + hd.th_rate10 + (U1_m * e4 + c.c_ux * e_ux) / c.K_ux) / hd.a_th
    e_uy = quy - hd.R23
    beta_ph = (-quy_d + hd.ph_rate12 + hd.ph_rate11 - (U1_m * e6 + c.c_uy * e_uy) / c.K_uy) / hd.a_ph
    return 0, 0.0, U1, (  # in the order of CONTROLLER_STATE
        hd.e1, hd.e3, hd.e5, hd.e7, dbh, dbph,
        qux_d, wn2 * (beta_ux - qux) - zw2 * qux_d,
        quy_d, wn2 * (beta_uy - quy) - zw2 * quy_d,
        qth_d, wn2 * (beta_th - qth) - zw2 * qth_d,
        qph_d, wn2 * (beta_ph - qph) - zw2 * qph_d,
    )


def law_outputs(c: ControllerConstants, hd: ControllerHold, xc: Sequence[float], U1: float) -> tuple[float, ...]:
    """The outputs (:data:`~fmus.core.layout.CONTROLLER_OUTPUTS`) for the thrust ``U1`` [N] of
    :func:`law_rates`: U2..U4, then the mixer, whose negative squared speeds are clipped to zero."""
    qux, quy, qth, qth_d, qph, qph_d, I7 = xc[_QUX], xc[_QUY], xc[_QTH], xc[_QTH_D], xc[_QPH], xc[_QPH_D], xc[_I7]
    e_ux = qux - hd.R13
    e_uy = quy - hd.R23
    e_bth = qth - hd.thetadot
    U3 = c.th_scale * (qth_d - hd.th_coupling + (c.K_ux * e_ux * hd.a_th + c.c_bth * e_bth) / c.K_bth)
    e_bph = qph - hd.phidot
    U2 = c.ph_scale * (qph_d - hd.ph_coupling + (-c.K_uy * e_uy * hd.a_ph + c.c_bph * e_bph) / c.K_bph)
    e8 = hd.psr_d + c.lam4 * I7 + hd.yaw_prop - hd.psidot
    U4 = c.Izz * (hd.yaw_drive + c.yaw_gain * e8 + hd.psr_dd - c.yaw_int * I7)
    s1, s2, s3, s4 = speeds_sq(U1, U2, U3, U4, c.Cf, c.Cq)
    # counted in floats: numpy's booleans would add as a logical or
    saturated = (1.0 if s1 < 0.0 else 0.0) + (1.0 if s2 < 0.0 else 0.0) + (1.0 if s3 < 0.0 else 0.0) + (
        1.0 if s4 < 0.0 else 0.0)
    return (
        sqrt(s1) if s1 > 0.0 else 0.0, sqrt(s2) if s2 > 0.0 else 0.0,
        sqrt(s3) if s3 > 0.0 else 0.0, sqrt(s4) if s4 > 0.0 else 0.0,
        U1, U2, U3, U4, s1, s2, s3, s4, xc[_BH], xc[_BPH], hd.e3, hd.e5, hd.e1, hd.e7, saturated,
    )  # in the order of CONTROLLER_OUTPUTS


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
