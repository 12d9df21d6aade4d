"""The batch engine's flight loop: every vehicle of a chunk through the FMU route's scheme, compiled.

:func:`fly` takes the vehicles in parallel (numba's ``prange``, one thread per core); each vehicle
runs its whole flight in a loop of plain floats, with nothing allocated per step. The scheme is the
one ``quadfmu simulate`` runs with the three FMUs under Gauss-Seidel (``t_k = t0 + k*h``):

1. the trajectory publishes its reference at ``t_k + h``;
2. the plant integrates over ``[t_k, t_k + h]`` with the rotor speeds of the controller's last
   outputs held (its RK4 sub-steps), then gives its state and diagnostics;
3. the controller takes that state and the new reference, integrates its own state over the same
   step with them held, and gives its outputs at the new state;
4. the sample at ``t_k + h``: every watched output (the reference, the plant's state, diagnostics
   and derivatives, the controller's outputs and derivatives) must be finite, then the mission's
   metrics are updated and its tilt and box guards applied.

The step functions are the core's own kernels (:mod:`cosim.batch.compiled`). What each vehicle ends
with is coded in ``status`` (:data:`STATUS`); :mod:`cosim.batch.fleet` turns it into the FMU
route's summary.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba.core import types
from numba.extending import intrinsic
from numba.np.unsafe.ndarray import to_fixed_tuple

from .compiled import JIT, compiled_kernels

__all__ = ["METRICS", "ROW", "STATUS", "fly", "reference_tables"]

_K = compiled_kernels()
N_PLANT, N_CONTROLLER = 16, 42  # the lengths of plant.constants and controller.constants (Fleet checks them)
trig, matrix = _K.rotation_trig, _K.rotation_matrix
plant_hold, plant_rates, plant_rates_at, plant_diagnostics_at = (_K.plant_hold, _K.plant_rates, _K.plant_rates_at,
                                                                 _K.plant_diagnostics_at)
controller_hold_at, controller_hold_from = _K.controller_hold_at, _K.controller_hold_from
controller_rates, controller_outputs = _K.controller_law_rates, _K.controller_law_outputs
mission_reference = _K.trajectory_mission_reference

STATUS = ("completed", "non-finite output", "tilt", "box", "plant outputs not finite after its step",
          "controller singular in its step", "controller state not finite after its step")
"""What ``status[i]`` codes: the run's end (0 completed, 1-3 diverged at a sample, 4-6 a component's step failed).

The row of a vehicle that ended with 4 holds the plant's state and diagnostics after the step in
their places; with 6, the controller's state in the place of its derivatives."""
METRICS = ("max_abs_error_x", "max_abs_error_y", "max_abs_error_z", "max_abs_error_psi", "min_cos_tilt",
           "rotor_speed_sq_min_rpm2", "rotor_speed_sq_max_rpm2", "clipped_samples")
"""The columns of ``metrics``: the running extremes of the mission's observer."""
ROW = 75  # reference 12, plant state 12, diagnostics 6, plant derivatives 12, controller outputs 19 and derivatives 14
_RAD_TO_DEG = 180.0 / math.pi  # what math.degrees multiplies by
_NAN19 = (math.nan,) * 19
_NAN14 = (math.nan,) * 14


@numba.njit(inline="always", **JIT)
def _load(values, out):
    for j in range(out.size):
        out[j] = values[j]


def _floats(*tuples) -> int:
    """The common length of tuples of floats (numba types), or a TypingError."""
    if not all(isinstance(t, types.UniTuple) and t.dtype == types.float64 for t in tuples) or len(
            {t.count for t in tuples}) != 1:
        raise numba.core.errors.TypingError(f"expected tuples of floats of one length, got {tuples}")
    return tuples[0].count


@intrinsic
def _stage(typingctx, x, k, c):
    """``x + c k`` element by element, as a tuple: ``fmus.core.integrators.rk4_step``'s stage.

    Written as LLVM instructions because numba builds a tuple element by element
    (``tuple_setitem`` in a loop) through memory, about 80 ns for 12 elements against 1 ns here.
    Each element is one IEEE multiply and one add, unfused, as in Python."""
    n = _floats(x, k)

    def codegen(context, builder, signature, args):
        xv, kv, cv = args
        out = xv
        for j in range(n):
            term = builder.fmul(cv, builder.extract_value(kv, j))
            out = builder.insert_value(out, builder.fadd(builder.extract_value(xv, j), term), j)
        return out

    return x(x, k, types.float64), codegen


@intrinsic
def _combine(typingctx, x, a, b, c, d, h6):
    """The RK4 step's end ``x + h6 (a + 2 (b + c) + d)`` from its four stages, element by element, in
    ``rk4_step``'s order of operations (see :func:`_stage`)."""
    n = _floats(x, a, b, c, d)

    def codegen(context, builder, signature, args):
        xv, av, bv, cv, dv, hv = args
        two = context.get_constant(types.float64, 2.0)
        out = xv
        for j in range(n):
            bc = builder.fadd(builder.extract_value(bv, j), builder.extract_value(cv, j))
            total = builder.fadd(builder.fadd(builder.extract_value(av, j), builder.fmul(two, bc)),
                                 builder.extract_value(dv, j))
            out = builder.insert_value(out, builder.fadd(builder.extract_value(xv, j), builder.fmul(hv, total)), j)
        return out

    return x(x, a, b, c, d, types.float64), codegen


@numba.njit(inline="always", **JIT)
def _plant_step(c, hd, x, h, n, R):
    """``n`` RK4 steps of the plant over ``h`` (``fmus.core.integrators.rk4``) from ``x``, at whose
    attitude ``R`` is the rotation matrix: the state at the end."""
    dt = h / n if n > 1 else h
    h2, h6 = 0.5 * dt, dt / 6.0
    for sub in range(n):
        a = plant_rates_at(c, hd, x, R) if sub == 0 else plant_rates(c, hd, x)
        b = plant_rates(c, hd, _stage(x, a, h2))
        d3 = plant_rates(c, hd, _stage(x, b, h2))
        d4 = plant_rates(c, hd, _stage(x, d3, dt))
        x = _combine(x, a, b, d3, d4, h6)
    return x


@numba.njit(inline="always", **JIT)
def _controller_step(c, hd, x, h, n):
    """As :func:`_plant_step` for the controller: ``(code, value, x)``, a singular law stopping it."""
    dt = h / n if n > 1 else h
    h2, h6 = 0.5 * dt, dt / 6.0
    for _ in range(n):
        code, value, _, a = controller_rates(c, hd, x)
        if code:
            return code, value, x
        code, value, _, b = controller_rates(c, hd, _stage(x, a, h2))
        if code:
            return code, value, x
        code, value, _, d3 = controller_rates(c, hd, _stage(x, b, h2))
        if code:
            return code, value, x
        code, value, _, d4 = controller_rates(c, hd, _stage(x, d3, dt))
        if code:
            return code, value, x
        x = _combine(x, a, b, d3, d4, h6)
    return 0, 0.0, x


@numba.njit(inline="always", **JIT)
def _worse(largest, e):
    """The running largest error after ``e``: a NaN, once seen, stays (as ``MissionMetrics`` keeps it)."""
    return e if (e > largest or e != e) else largest


@numba.njit(inline="always", **JIT)
def _finite(values) -> bool:
    for v in values:
        if not math.isfinite(v):
            return False
    return True


@numba.njit(inline="always", **JIT)
def _outputs(c, hd, xc):
    """The controller's outputs and derivatives as its FMU gives them: NaN where the law is singular."""
    code, _, U1, dxc = controller_rates(c, hd, xc)
    if code:
        return _NAN19, dxc
    return controller_outputs(c, hd, xc, U1), dxc


@numba.njit(inline="always", **JIT)
def _reference(k, t, table, ix, g, cb, ccf, cl, ab, acf, al):
    """The trajectory's outputs after ``k`` steps: from the table row, or computed at ``t``."""
    if table.shape[0]:  # element by element: a view of the shared table would count references per step
        return (table[ix, k, 0], table[ix, k, 1], table[ix, k, 2], table[ix, k, 3], table[ix, k, 4], table[ix, k, 5],
                table[ix, k, 6], table[ix, k, 7], table[ix, k, 8], table[ix, k, 9], table[ix, k, 10], table[ix, k, 11])
    return mission_reference(t, g, cb, ccf, cl, ab, acf, al)


@numba.njit(parallel=True, **JIT)
def reference_tables(geo, cb, ccf, cl, ab, acf, al, t0, h, nsteps):
    """The trajectory's outputs of each mission (one per row of the arguments) at the grid's points.

    Row ``k + 1`` is the reference at ``(t0 + k*h) + h``, the time its FMU is given at the end of step ``k``.
    """
    out = np.empty((geo.shape[0], nsteps + 1, 12))
    for m in numba.prange(geo.shape[0]):
        for k in range(nsteps + 1):
            t = t0 if k == 0 else (t0 + (k - 1) * h) + h
            _load(mission_reference(t, geo[m], cb[m], ccf[m], cl[m], ab[m], acf[m], al[m]), out[m, k])
    return out


@numba.njit(**JIT)
def _fly_one(i, pc, cc, geo, cb, ccf, cl, ab, acf, al, table, tix, xp0, xc0, nsp, nsc, t0, h, nsteps, cos_bound,
             tilt_limit, box, status, kend, detail, metrics, rows):
    # the constants as tuples, which the kernels unpack for free (an array row would be loaded whole at each call)
    cp_, cc_, g, ix = to_fixed_tuple(pc[i], N_PLANT), to_fixed_tuple(cc[i], N_CONTROLLER), geo[i], tix[i]
    cb_, ccf_, cl_, ab_, acf_, al_ = cb[i], ccf[i], cl[i], ab[i], acf[i], al[i]
    xp, xc = to_fixed_tuple(xp0[i], 12), to_fixed_tuple(xc0[i], 14)
    err = (0.0, 0.0, 0.0, 0.0)
    min_cos, sq_min, sq_max, clipped = math.inf, math.inf, -math.inf, 0
    ref = _reference(0, t0, table, ix, g, cb_, ccf_, cl_, ab_, acf_, al_)
    s = trig(xp[3], xp[4], xp[5])  # the attitude's sines and cosines, shared by everything evaluated at xp
    R = matrix(s)
    code, _, hd = controller_hold_at(cc_, xp, ref, s)
    y, dxc = _NAN19, _NAN14
    if code == 0:
        y, dxc = _outputs(cc_, hd, xc)
    w1, w2, w3, w4 = y[0], y[1], y[2], y[3]  # the plant's inputs: the rotor speeds it steps with
    hdp = plant_hold(cp_, w1, w2, w3, w4)
    dg = plant_diagnostics_at(cp_, xp, w1, w2, w3, w4, R)
    end, k, value = 0, 0, 0.0
    while True:
        t = t0 + k * h
        # the sample at t: every watched output finite, then the mission's observer
        der = plant_rates_at(cp_, hdp, xp, R)
        # the plant's state and diagnostics were checked after its step (here at t0 only), a table's
        # reference when it was made
        if not (_finite(der) and _finite(y) and _finite(dxc) and (k > 0 or (_finite(xp) and _finite(dg)))
                and (table.shape[0] > 0 or _finite(ref))):
            _row(rows[i], ref, xp, dg, der, y, dxc)
            end = 1
            break
        err = (_worse(err[0], abs(y[14])), _worse(err[1], abs(y[15])), _worse(err[2], abs(y[16])),
               _worse(err[3], abs(y[17])))
        cos_tilt = s[1] * s[3]  # cos(phi) cos(theta)
        if cos_tilt < min_cos:
            min_cos = cos_tilt
        lo = hi = y[8]
        for j in range(9, 12):
            if y[j] < lo:
                lo = y[j]
            if y[j] > hi:
                hi = y[j]
        if lo < sq_min:
            sq_min = lo
        if hi > sq_max:
            sq_max = hi
        worst = y[18] if not dg[5] > y[18] else dg[5]  # max(saturated, clipped)
        if worst > 0.0:
            clipped += 1
        if cos_tilt < cos_bound:
            tilt = _RAD_TO_DEG * math.acos(max(-1.0, min(1.0, cos_tilt)))
            if tilt > tilt_limit:
                end, value = 2, cos_tilt
                break
        extent = abs(xp[0])
        for j in (1, 2):
            if abs(xp[j]) > extent:
                extent = abs(xp[j])
        if extent > box:
            end, value = 3, extent
            break
        if k == nsteps:
            break
        # the macro step from t: trajectory, plant, controller
        ref = _reference(k + 1, t + h, table, ix, g, cb_, ccf_, cl_, ab_, acf_, al_)
        w1, w2, w3, w4 = y[0], y[1], y[2], y[3]
        hdp = plant_hold(cp_, w1, w2, w3, w4)
        xp = _plant_step(cp_, hdp, xp, h, nsp[i], R)
        s = trig(xp[3], xp[4], xp[5])
        R = matrix(s)
        dg = plant_diagnostics_at(cp_, xp, w1, w2, w3, w4, R)
        if not (_finite(xp) and _finite(dg)):
            _row(rows[i], ref, xp, dg, der, y, dxc)  # the plant's outputs that were not finite, for the message
            end = 4
            break
        code, value, hd = controller_hold_from(cc_, xp, ref, s, R, dg[3])  # dg[3]: the plant's alpha at xp
        if code == 0:
            code, value, xc = _controller_step(cc_, hd, xc, h, nsc[i])
        if code:
            end = 5
            detail[i, 1] = code
            break
        if not _finite(xc):
            _row(rows[i], ref, xp, dg, der, y, xc)  # the states that were not finite, for the message
            end = 6
            break
        y, dxc = _outputs(cc_, hd, xc)
        k += 1
    status[i], kend[i], detail[i, 0] = end, k, value
    _load(err, metrics[i, 0:4])
    metrics[i, 4], metrics[i, 5], metrics[i, 6], metrics[i, 7] = min_cos, sq_min, sq_max, clipped


@numba.njit(**JIT)
def _row(row, ref, xp, dg, der, y, dxc):
    """The watched outputs of a sample in their order (:data:`ROW` values)."""
    _load(ref, row[0:12])
    _load(xp, row[12:24])
    _load(dg, row[24:30])
    _load(der, row[30:42])
    _load(y, row[42:61])
    _load(dxc, row[61:75])


@numba.njit(parallel=True, **JIT)
def fly(pc, cc, geo, cb, ccf, cl, ab, acf, al, table, tix, xp0, xc0, nsp, nsc, t0, h, nsteps, cos_bound, tilt_limit,
        box, status, kend, detail, metrics, rows):
    """Fly every vehicle of the arrays (one per row) from ``t0`` over ``nsteps`` steps of ``h`` [s].

    Parameters are per vehicle: the plant's and the controller's constants (``pc``, ``cc``), the
    mission's geometry and splines (``geo``; climb and angle breaks, coefficients and last
    interval), the initial states and the RK4 sub-steps per communication step of each component.
    ``table`` holds the reference of each distinct mission at every grid point (:func:`reference_tables`)
    and ``tix`` each vehicle's row of it; an empty table has the reference computed in the loop.
    ``cos_bound`` and ``tilt_limit`` [deg] are the tilt guard's, ``box`` [m] the box guard's.
    Written per vehicle: ``status`` (:data:`STATUS`), ``kend`` (grid points passed), ``detail``
    (the cosine of the tilt, the extent [m] or the vanishing divisor; the singular code),
    ``metrics`` (:data:`METRICS`) and ``rows`` (the last sample's watched outputs).
    """
    for i in numba.prange(pc.shape[0]):
        _fly_one(i, pc, cc, geo, cb, ccf, cl, ab, acf, al, table, tix, xp0, xc0, nsp, nsc, t0, h, nsteps, cos_bound,
                 tilt_limit, box, status, kend, detail, metrics, rows)
