"""The batch engine's flight loop: every vehicle of a chunk through the FMU route's scheme, compiled.

:func:`fly` flies a span of the vehicles without the GIL, so that threads share them (one per core,
:func:`cosim.batch.engine.fly_vehicles`); each vehicle runs its whole flight in a loop of plain floats,
with nothing allocated per step. The scheme is :class:`cosim.engine.schemes.GaussSeidel`'s, as
``quadfmu simulate`` runs it with the project's FMUs
in the default system's dependency order (``t_k = t0 + k*h``):

1. the trajectory publishes its reference at ``t_k + h``, the wind advances its filters over the
   step and gives the wind at ``t_k + h``; the plant and the controller step over ``t_{k+1} - t_k``,
   as the FMU route passes the step (the wind's filters keep the constants of ``h``, which the wind
   FMU's differ from in the last bits at most);
2. the plant integrates over ``[t_k, t_k + h]`` with the rotor speeds of the controller's last
   outputs and that wind held (its RK4 sub-steps), then gives its state and diagnostics;
3. the controller takes that state and the new reference, integrates its own state over the same
   step with them held, and gives its outputs at the new state;
4. the sample at ``t_k + h``: every watched output (the reference, the wind, the plant's state, diagnostics
   and derivatives, the controller's outputs and derivatives) must be finite, then the mission's
   kernel (:func:`cosim.quadrotor.mission_kernel.mission_sample`, the one the FMU route's observer
   calls) updates its metrics and applies its tilt and box guards.

The step functions are the core's own kernels (:mod:`cosim.batch.compiled`). What each vehicle ends
with is coded in ``status`` (:data:`STATUS`); :mod:`cosim.batch.fleet` turns it into the FMU
route's summary.
"""

from __future__ import annotations

import itertools
import math

import numba
from numba.core import cgutils, types
from numba.extending import intrinsic
from numba.np.unsafe.ndarray import to_fixed_tuple

from fmus.core.controller import ControllerConstants
from fmus.core.layout import CONTROLLER_OUTPUTS, CONTROLLER_STATE, PLANT_OUTPUTS, PLANT_STATE, REFERENCE, WIND
from fmus.core.plant import PlantConstants
from fmus.core.trajectory import MissionGeometry
from fmus.core.wind import WindConstants

from ..quadrotor.mission_kernel import BOX_CODE, TILT_CODE, MissionTally
from .compiled import INNER, JIT, compiled_kernels, jit

__all__ = ["METRICS", "ROW", "ROW_PARTS", "ROW_SLICES", "STATUS", "fly", "reference_tables"]

_K = compiled_kernels()
trig, matrix, cos_tilt = _K.rotation_trig, _K.rotation_matrix, _K.rotation_cos_tilt
plant_hold, plant_rates, plant_rates_at, plant_diagnostics_at = (_K.plant_hold, _K.plant_rates, _K.plant_rates_at,
                                                                 _K.plant_diagnostics_at)
controller_hold_at, controller_hold_from = _K.controller_hold_at, _K.controller_hold_from
controller_rates, controller_outputs = _K.controller_law_rates, _K.controller_law_outputs
mission_reference, waypoint_reference = _K.trajectory_mission_reference, _K.trajectory_waypoint_reference
mission_sample, extremes, initial_tally = _K.mission_mission_sample, _K.mission_extremes, _K.mission_initial_tally
wind_initial, wind_advance, wind_velocity = _K.wind_initial_state, _K.wind_advance, _K.wind_velocity

COMPLETED, NON_FINITE, TILT, BOX, PLANT_FAILED, SINGULAR, CONTROLLER_FAILED = range(7)
STATUS = ("completed", "non-finite output", "tilt", "box", "plant outputs not finite after its step",
          "controller singular in its step", "controller state not finite after its step")
"""What ``status[i]`` codes: the run's end (0 completed, 1-3 diverged at a sample, 4-6 a component's step failed).

The row of a vehicle that ended with 4 holds the plant's state and diagnostics after the step in
their places; with 6, the controller's state in the place of its derivatives."""
assert (TILT, BOX, BOX_CODE) == (STATUS.index("tilt"), STATUS.index("box"), TILT_CODE + 1)  # the guards' ends
DETAIL = ("value", "singular_code")
"""The columns of ``detail``: the tilt [deg], the extent [m] or the vanishing divisor; the singular code."""
VALUE, SINGULAR_CODE = range(len(DETAIL))
METRICS = MissionTally.compiled._fields
"""The columns of ``metrics``: the mission's tally (:class:`~cosim.quadrotor.mission_kernel.MissionTally`)."""

ROW_PARTS = {"reference": ("trajectory.", REFERENCE), "wind": ("wind.", WIND), "plant_state": ("plant.", PLANT_STATE),
             "plant_outputs": ("plant.", PLANT_OUTPUTS), "plant_derivatives": ("plant.der_", PLANT_STATE),
             "controller_outputs": ("controller.", CONTROLLER_OUTPUTS),
             "controller_derivatives": ("controller.der_", CONTROLLER_STATE)}
"""The parts of a sample's row of watched outputs, in order: the prefix of their columns and their layout."""
_OFFSETS = (0, *itertools.accumulate(len(layout) for _, layout in ROW_PARTS.values()))
ROW_SLICES = {part: slice(*ends) for part, ends in zip(ROW_PARTS, itertools.pairwise(_OFFSETS), strict=True)}
"""Where each part of :data:`ROW_PARTS` lies in a row."""
ROW = _OFFSETS[-1]
"""The length of a sample's row."""
_REF0, _WV0, _XP0, _DG0, _DER0, _Y0, _DXC0, _END = _OFFSETS  # where each part begins (globals: numba's constants)

N_PLANT, N_CONTROLLER, N_GEOMETRY, N_WIND = (len(r.compiled._fields) for r in (PlantConstants, ControllerConstants,
                                                                                 MissionGeometry, WindConstants))
N_PSTATE, N_CSTATE, N_REF = len(PLANT_STATE), len(CONTROLLER_STATE), len(REFERENCE)
# the signals the loop reads by name: the plant's state and diagnostics, the controller's outputs
_X, _Y, _Z, _PHI, _THETA, _PSI = PLANT_STATE.indices("x", "y", "z", "phi", "theta", "psi")
_ALPHA, _CLIPPED = PLANT_OUTPUTS.indices("alpha", "clipped")
_W1, _W2, _W3, _W4 = CONTROLLER_OUTPUTS.indices("omega1", "omega2", "omega3", "omega4")
_SAT = CONTROLLER_OUTPUTS.index["saturated"]
_X_D, _Y_D, _Z_D, _PSI_D = REFERENCE.indices("x_d", "y_d", "z_d", "psi_d")
_NAN_Y = (math.nan,) * len(CONTROLLER_OUTPUTS)
_NAN_DXC = (math.nan,) * N_CSTATE


def _as_record(cls: type):
    """An intrinsic that views a tuple of floats as the compiled twin of the record ``cls`` (the same struct)."""
    twin = cls.compiled
    n = len(twin._fields)

    @intrinsic
    def view(typingctx, tup):
        if not (isinstance(tup, types.UniTuple) and tup.dtype == types.float64 and tup.count == n):
            raise numba.core.errors.TypingError(f"{twin.__name__} is {n} floats, got {tup}")

        def codegen(context, builder, signature, args):
            return args[0]

        return types.NamedUniTuple(types.float64, n, twin)(tup), codegen

    return view


_plant_constants, _controller_constants, _geometry, _wind_constants = (
    _as_record(r) for r in (PlantConstants, ControllerConstants, MissionGeometry, WindConstants))


@jit(**INNER)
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
def _table_row(typingctx, table, ix, k):
    """``table[ix, k, :]`` of a 3-D array of floats as a tuple of :data:`N_REF` floats, read element by element:
    a view of the shared table would count references per step."""
    if not (isinstance(table, types.Array) and table.ndim == 3 and table.dtype == types.float64):
        raise numba.core.errors.TypingError(f"expected a 3-D array of floats, got {table}")
    row = types.UniTuple(types.float64, N_REF)

    def codegen(context, builder, signature, args):
        arr = context.make_array(signature.args[0])(context, builder, args[0])
        shape, strides = cgutils.unpack_tuple(builder, arr.shape), cgutils.unpack_tuple(builder, arr.strides)
        first = [context.cast(builder, v, t, types.intp) for v, t in zip(args[1:], signature.args[1:], strict=True)]
        out = cgutils.get_null_value(context.get_value_type(row))
        for j in range(N_REF):
            where = [*first, context.get_constant(types.intp, j)]
            ptr = cgutils.get_item_pointer2(context, builder, data=arr.data, shape=shape, strides=strides,
                                            layout=signature.args[0].layout, inds=where)
            out = builder.insert_value(out, builder.load(ptr), j)
        return out

    return row(table, ix, k), codegen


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


@jit(**INNER)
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


@jit(**INNER)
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


@jit(**INNER)
def _finite(values) -> bool:
    for v in values:
        if not math.isfinite(v):
            return False
    return True


@jit(**INNER)
def _outputs(c, hd, xc):
    """The controller's outputs and derivatives as its FMU gives them: NaN where the law is singular."""
    code, _, U1, dxc = controller_rates(c, hd, xc)
    if code:
        return _NAN_Y, dxc
    return controller_outputs(c, hd, xc, U1), dxc


@jit(**INNER)
def _extent(xp):
    """The largest absolute world coordinate [m], as ``max(map(abs, (x, y, z)))``."""
    extent = abs(xp[_X])
    for v in (abs(xp[_Y]), abs(xp[_Z])):
        if v > extent:
            extent = v
    return extent


@jit(**INNER)
def _trajectory(t, g, cb, ccf, cl, ab, acf, al, wb, wcf, wl):
    """The trajectory's outputs at ``t``: of the waypoint table when it has one (``wl >= 0``), else of the mission."""
    if wl >= 0:
        return waypoint_reference(t, wb, wcf, wl)
    return mission_reference(t, g, cb, ccf, cl, ab, acf, al)


@jit(**INNER)
def _reference(k, t, table, ix, g, cb, ccf, cl, ab, acf, al, wb, wcf, wl):
    """The trajectory's outputs after ``k`` steps: from the table row, or computed at ``t``."""
    if table.shape[0]:
        return _table_row(table, ix, k)
    return _trajectory(t, g, cb, ccf, cl, ab, acf, al, wb, wcf, wl)


@jit(nogil=True, **JIT)
def reference_tables(lo, hi, geo, cb, ccf, cl, ab, acf, al, wb, wcf, wl, t0, h, out):
    """The trajectory's outputs of missions ``lo`` to ``hi - 1`` (rows of the arguments) at the grid's points,
    into ``out[m]``: row ``k`` is the reference at ``t0 + k*h``, the time its FMU reaches at the end of step
    ``k - 1`` (``t + h`` with the step the FMU route passes, :func:`cosim.engine.schemes.span`). Runs without
    the GIL, so that threads may share the missions."""
    for m in range(lo, hi):
        g = _geometry(to_fixed_tuple(geo[m], N_GEOMETRY))
        for k in range(out.shape[1]):
            t = t0 + k * h
            _load(_trajectory(t, g, cb[m], ccf[m], cl[m], ab[m], acf[m], al[m], wb[m], wcf[m], wl[m]), out[m, k])


@jit(**INNER)
def _fly_one(i, pc, cc, wc, geo, cb, ccf, cl, ab, acf, al, wb, wcf, wl, table, tix, xp0, xc0, nsp, nsc, t0, h,
             nsteps, cos_bound, tilt_limit, box, status, kend, detail, metrics, rows):
    # the constants as records, which the kernels read for free (an array row would be loaded whole at each call)
    cp_ = _plant_constants(to_fixed_tuple(pc[i], N_PLANT))
    cc_ = _controller_constants(to_fixed_tuple(cc[i], N_CONTROLLER))
    wc_ = _wind_constants(to_fixed_tuple(wc[i], N_WIND))
    g, ix = _geometry(to_fixed_tuple(geo[i], N_GEOMETRY)), tix[i]
    cb_, ccf_, cl_, ab_, acf_, al_, wb_, wcf_, wl_ = cb[i], ccf[i], cl[i], ab[i], acf[i], al[i], wb[i], wcf[i], wl[i]
    xp, xc = to_fixed_tuple(xp0[i], N_PSTATE), to_fixed_tuple(xc0[i], N_CSTATE)
    tally = initial_tally()
    ref = _reference(0, t0, table, ix, g, cb_, ccf_, cl_, ab_, acf_, al_, wb_, wcf_, wl_)
    ws = wind_initial(wc_)
    wv = wind_velocity(wc_, t0, ws)
    s = trig(xp[_PHI], xp[_THETA], xp[_PSI])  # the attitude's sines and cosines, shared by all evaluated at xp
    R = matrix(s)
    code, _, hd = controller_hold_at(cc_, xp, ref, s)
    y, dxc = _NAN_Y, _NAN_DXC
    if code == 0:
        y, dxc = _outputs(cc_, hd, xc)
    w1, w2, w3, w4 = y[_W1], y[_W2], y[_W3], y[_W4]  # the plant's inputs: the rotor speeds it steps with
    wx, wy, wz = wv
    hdp = plant_hold(cp_, w1, w2, w3, w4, wx, wy, wz)
    dg = plant_diagnostics_at(cp_, xp, w1, w2, w3, w4, wx, wy, wz, R)
    end, k, value = COMPLETED, 0, 0.0
    while True:
        t = t0 + k * h
        # the sample at t: every watched output finite, then the mission's observer
        der = plant_rates_at(cp_, hdp, xp, R)
        # the plant's state and diagnostics were checked after its step (here at t0 only), a table's
        # reference when it was made
        if not (_finite(der) and _finite(y) and _finite(dxc) and (k > 0 or (_finite(xp) and _finite(dg)))
                and (table.shape[0] > 0 or _finite(ref)) and _finite(wv)):
            _row(rows[i], ref, wv, xp, dg, der, y, dxc)
            end = NON_FINITE
            break
        # the squared rotor speeds the plant gets: the controller's outputs, as MissionMetrics reads them
        lo, hi = extremes(y[_W1] * y[_W1], y[_W2] * y[_W2], y[_W3] * y[_W3], y[_W4] * y[_W4])
        clip = y[_SAT] if not dg[_CLIPPED] > y[_SAT] else dg[_CLIPPED]  # max(saturated, clipped)
        # the tracking errors from the reference and the plant, as MissionMetrics measures them
        guard, value, tally = mission_sample(tally, ref[_X_D] - xp[_X], ref[_Y_D] - xp[_Y], ref[_Z_D] - xp[_Z],
                                             ref[_PSI_D] - xp[_PSI], cos_tilt(s), lo, hi, clip, _extent(xp),
                                             cos_bound, tilt_limit, box)
        if guard:
            end = TILT if guard == TILT_CODE else BOX
            break
        if k == nsteps:
            break
        # the macro step from t: trajectory, wind, plant, controller, over the grid points' difference as the
        # FMU route passes it (cosim.engine.schemes.span)
        tn = t0 + (k + 1) * h
        hk = tn - t  # t + hk is tn to the bit
        ref = _reference(k + 1, tn, table, ix, g, cb_, ccf_, cl_, ab_, acf_, al_, wb_, wcf_, wl_)
        ws = wind_advance(wc_, ws, k + 1)
        wv = wind_velocity(wc_, tn, ws)
        w1, w2, w3, w4 = y[_W1], y[_W2], y[_W3], y[_W4]
        wx, wy, wz = wv
        hdp = plant_hold(cp_, w1, w2, w3, w4, wx, wy, wz)
        xp = _plant_step(cp_, hdp, xp, hk, nsp[i], R)
        s = trig(xp[_PHI], xp[_THETA], xp[_PSI])
        R = matrix(s)
        dg = plant_diagnostics_at(cp_, xp, w1, w2, w3, w4, wx, wy, wz, R)
        if not (_finite(xp) and _finite(dg)):
            _row(rows[i], ref, wv, xp, dg, der, y, dxc)  # the plant's outputs that were not finite, for the message
            end = PLANT_FAILED
            break
        if wx == 0.0 and wy == 0.0 and wz == 0.0:  # in still air the plant's alpha is the controller's, to the bit
            code, value, hd = controller_hold_from(cc_, xp, ref, s, R, dg[_ALPHA])
        else:  # the plant's is of the apparent velocity; the controller measures the ground velocity
            code, value, hd = controller_hold_at(cc_, xp, ref, s)
        if code == 0:
            code, value, xc = _controller_step(cc_, hd, xc, hk, nsc[i])
        if code:
            end = SINGULAR
            detail[i, SINGULAR_CODE] = code
            break
        if not _finite(xc):
            _row(rows[i], ref, wv, xp, dg, der, y, xc)  # the states that were not finite, for the message
            end = CONTROLLER_FAILED
            break
        y, dxc = _outputs(cc_, hd, xc)
        k += 1
    status[i], kend[i], detail[i, VALUE] = end, k, value
    _load(tally, metrics[i])


@jit(**INNER)
def _row(row, ref, wv, xp, dg, der, y, dxc):
    """The watched outputs of a sample in their order (:data:`ROW_PARTS`)."""
    _load(ref, row[_REF0:_WV0])
    _load(wv, row[_WV0:_XP0])
    _load(xp, row[_XP0:_DG0])
    _load(dg, row[_DG0:_DER0])
    _load(der, row[_DER0:_Y0])
    _load(y, row[_Y0:_DXC0])
    _load(dxc, row[_DXC0:_END])


@jit(nogil=True, **JIT)
def fly(lo, hi, pc, cc, wc, geo, cb, ccf, cl, ab, acf, al, wb, wcf, wl, table, tix, xp0, xc0, nsp, nsc, t0, h, nsteps,
        cos_bound, tilt_limit, box, status, kend, detail, metrics, rows):
    """Fly vehicles ``lo`` to ``hi - 1`` of the arrays (one per row) from ``t0`` over ``nsteps`` steps of ``h`` [s].

    Parameters are per vehicle: the plant's, the controller's and the wind's constants (``pc``, ``cc``, ``wc``), the
    mission's geometry and splines (``geo``; climb and angle breaks, coefficients and last
    interval), the waypoint splines (``wb`` breaks, ``wcf`` coefficients per axis, ``wl`` last interval, -1
    for a vehicle that flies the mission), the initial states and the RK4 sub-steps per communication step of
    each component.
    ``table`` holds the reference of each distinct mission at every grid point (:func:`reference_tables`)
    and ``tix`` each vehicle's row of it; an empty table has the reference computed in the loop.
    ``cos_bound`` and ``tilt_limit`` [deg] are the tilt guard's, ``box`` [m] the box guard's.
    Written per vehicle: ``status`` (:data:`STATUS`), ``kend`` (grid points passed), ``detail``
    (the tilt [deg], the extent [m] or the vanishing divisor; the singular code), ``metrics`` (the
    mission's tally, :data:`METRICS`) and ``rows`` (the last sample's watched outputs).
    Runs without the GIL, so that threads may share the vehicles (:func:`cosim.batch.engine.fly_vehicles`).
    """
    for i in range(lo, hi):
        _fly_one(i, pc, cc, wc, geo, cb, ccf, cl, ab, acf, al, wb, wcf, wl, table, tix, xp0, xc0, nsp, nsc, t0, h,
                 nsteps, cos_bound, tilt_limit, box, status, kend, detail, metrics, rows)
