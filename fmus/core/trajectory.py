"""Reference trajectories built from C2 cubic splines: the paper's mission and user waypoints.

A trajectory answers ``reference(t)`` with the 12 signals of :data:`~fmus.core.layout.REFERENCE`
(position, velocity and acceleration of x, y, z and yaw). The splines are built and evaluated with
the standard library alone (a tridiagonal solve for the knot slopes, then bisection and Horner's
rule per step), so that the trajectory FMU needs nothing but Python; they equal scipy's
``CubicSpline(..., bc_type="clamped")`` to rounding (tests/test_trajectory.py).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from itertools import pairwise

from .params import MissionParams
from .records import record

__all__ = ["KERNELS", "Mission", "MissionGeometry", "PiecewiseCubic", "WaypointTrajectory", "clamped_spline",
           "cubic_at", "mission_reference", "s_curve", "waypoint_reference"]


MissionGeometry = record("MissionGeometry", ("t1", "t2", "x0", "y0", "z0", "z_top", "psi", "radius", "x_centre",
                                             "y_centre", "angle0", "sense"), """The mission's shape.

``t1``, ``t2``: the end times of the climb and the circle [s]; ``x0, y0, z0``: the start [m];
``z_top``: the height of the circle [m]; ``psi``: the yaw [rad]; ``radius``, ``x_centre``,
``y_centre``: the circle [m]; ``angle0``: the angle of the climb's top seen from the centre [rad];
``sense``: 1 counter-clockwise, -1 clockwise.""", __name__)

# ------------------------------------------------------------------------------------------------ kernels
# Plain functions of floats and of sequences that the trajectory's classes call and the batch engine
# compiles (cosim/batch): there the breaks and coefficients are rows of arrays.

def polynomial(coeffs: Sequence[Sequence[float]], k: int, dt: float) -> tuple[float, float, float]:
    """Value, first and second derivative of interval ``k``'s cubic at ``dt`` past its break."""
    c3, c2, c1, c0 = coeffs[k]
    return (((c3 * dt + c2) * dt + c1) * dt + c0, (3.0 * c3 * dt + 2.0 * c2) * dt + c1, 6.0 * c3 * dt + 2.0 * c2)


def cubic_at(breaks: Sequence[float], coeffs: Sequence[Sequence[float]], last: int,
             t: float) -> tuple[float, float, float]:
    """A spline of ``last + 1`` intervals at ``t``: value and derivatives, at rest at its end values outside.

    ``breaks`` holds at least ``last + 2`` breakpoints (later entries are ignored), ``coeffs[k]``
    the ``(c3, c2, c1, c0)`` of interval ``k``.
    """
    if t <= breaks[0]:
        return (polynomial(coeffs, 0, 0.0)[0], 0.0, 0.0)
    if t >= breaks[last + 1]:
        return (polynomial(coeffs, last, breaks[last + 1] - breaks[last])[0], 0.0, 0.0)
    k = 0
    while k < last and breaks[k + 1] <= t:
        k += 1
    return polynomial(coeffs, k, t - breaks[k])


def mission_reference(t: float, geo: MissionGeometry, climb_breaks: Sequence[float],
                      climb_coeffs: Sequence[Sequence[float]], climb_last: int, angle_breaks: Sequence[float],
                      angle_coeffs: Sequence[Sequence[float]], angle_last: int) -> tuple[float, ...]:
    """The 12 reference signals of the mission at ``t`` [s] (see :meth:`Mission.reference`).

    ``geo`` is :attr:`Mission.geometry`; the climb's and the circle angle's splines are given as
    for :func:`cubic_at`. The signals are returned in the order of :data:`~fmus.core.layout.REFERENCE`.
    """
    x0, y0, psi, ztop = geo.x0, geo.y0, geo.psi, geo.z_top
    if t < geo.t1:
        z, zd, zdd = cubic_at(climb_breaks, climb_coeffs, climb_last, t)
        return (x0, 0.0, 0.0, y0, 0.0, 0.0, geo.z0 + z, zd, zdd, psi, 0.0, 0.0)
    if t < geo.t2:
        th, w1, w2 = cubic_at(angle_breaks, angle_coeffs, angle_last, t - geo.t1)
        s, rc, xc, yc = geo.sense, geo.radius, geo.x_centre, geo.y_centre
        ang = geo.angle0 + s * th
        w1, w2 = s * w1, s * w2
        c, sn = math.cos(ang), math.sin(ang)
        return (xc + rc * c, -rc * sn * w1, -rc * (c * w1 * w1 + sn * w2),
                yc + rc * sn, rc * c * w1, rc * (-sn * w1 * w1 + c * w2),
                ztop, 0.0, 0.0, psi, 0.0, 0.0)
    return (x0, 0.0, 0.0, y0, 0.0, 0.0, ztop, 0.0, 0.0, psi, 0.0, 0.0)


def waypoint_reference(t: float, breaks: Sequence[float], coeffs: Sequence[Sequence[Sequence[float]]],
                       last: int) -> tuple[float, ...]:
    """The 12 reference signals of a waypoint trajectory at ``t`` [s] (see :meth:`WaypointTrajectory.reference`).

    The four axes x, y, z and yaw are splines on the same ``breaks``, with ``last + 1`` intervals as for
    :func:`cubic_at`; ``coeffs[a]`` holds axis ``a``'s coefficients.
    """
    x = cubic_at(breaks, coeffs[0], last, t)
    y = cubic_at(breaks, coeffs[1], last, t)
    z = cubic_at(breaks, coeffs[2], last, t)
    p = cubic_at(breaks, coeffs[3], last, t)
    return (x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2], p[0], p[1], p[2])


KERNELS = (polynomial, cubic_at, mission_reference, waypoint_reference)
"""The trajectory's kernels, callees before callers (what a compiler of the core takes)."""


class PiecewiseCubic:
    """A cubic spline evaluated in plain floats, held at its end values outside its range.

    Parameters
    ----------
    breaks : sequence of float
        Strictly increasing breakpoints [s], at least two.
    coeffs : sequence of (float, float, float, float)
        Per interval ``k``, the coefficients ``(c3, c2, c1, c0)`` of the cubic in ``t - breaks[k]``.
    """

    def __init__(self, breaks: Sequence[float], coeffs: Sequence[tuple[float, float, float, float]]) -> None:
        self.breaks = [float(b) for b in breaks]
        self.coeffs = [tuple(float(c) for c in k) for k in coeffs]
        self.last = len(self.coeffs) - 1
        self.start = polynomial(self.coeffs, 0, 0.0)
        self.end = polynomial(self.coeffs, self.last, self.breaks[-1] - self.breaks[-2])

    def __call__(self, t: float) -> tuple[float, float, float]:
        """Value, first and second derivative at ``t``; rest at the end values outside the range."""
        return cubic_at(self.breaks, self.coeffs, self.last, t)


def clamped_spline(knots: Sequence[float], values: Sequence[float], start_slope: float = 0.0,
                   end_slope: float = 0.0) -> PiecewiseCubic:
    """The C2 cubic spline through ``values`` at ``knots`` with given end slopes (clamped ends).

    The slopes ``s`` at the knots solve the tridiagonal system of C2 continuity,
    ``dx[i] s[i-1] + 2 (dx[i-1] + dx[i]) s[i] + dx[i-1] s[i+1] = 3 (dx[i] m[i-1] + dx[i-1] m[i])``
    with ``m`` the chord slopes, by forward elimination (the matrix is diagonally dominant, so no
    pivoting is needed). Each interval is then the cubic Hermite polynomial of its end values and slopes.

    Parameters
    ----------
    knots : sequence of float
        Strictly increasing knots [s], at least two.
    values : sequence of float
        Values at the knots [unit of the signal].
    start_slope, end_slope : float
        First derivatives at the first and last knot [unit/s].
    """
    x, y = [float(k) for k in knots], [float(v) for v in values]
    n = len(x)
    dx = [x[i + 1] - x[i] for i in range(n - 1)]
    m = [(y[i + 1] - y[i]) / dx[i] for i in range(n - 1)]
    slopes = [float(start_slope)] + [0.0] * (n - 2) + [float(end_slope)]
    if n > 2:  # unknowns s[1] .. s[n-2]; known end slopes moved to the right-hand side
        diag = [2.0 * (dx[i - 1] + dx[i]) for i in range(1, n - 1)]
        rhs = [3.0 * (dx[i] * m[i - 1] + dx[i - 1] * m[i]) for i in range(1, n - 1)]
        rhs[0] -= dx[1] * slopes[0]
        rhs[-1] -= dx[n - 3] * slopes[-1]
        for j in range(1, n - 2):  # row j (knot j+1): sub-diagonal dx[j+1], super-diagonal of row j-1 dx[j-1]
            w = dx[j + 1] / diag[j - 1]
            diag[j] -= w * dx[j - 1]
            rhs[j] -= w * rhs[j - 1]
        slopes[n - 2] = rhs[-1] / diag[-1]
        for j in range(n - 4, -1, -1):
            slopes[j + 1] = (rhs[j] - dx[j] * slopes[j + 2]) / diag[j]
    coeffs = []
    for i in range(n - 1):
        t = (slopes[i] + slopes[i + 1] - 2.0 * m[i]) / dx[i]
        coeffs.append((t / dx[i], (m[i] - slopes[i]) / dx[i] - t, slopes[i], y[i]))
    return PiecewiseCubic(x, coeffs)


def s_curve(duration: float, distance: float, ramp: float) -> PiecewiseCubic:
    """Rest-to-rest S-curve covering ``distance`` in ``duration`` with ramp time ``ramp``.

    A clamped cubic spline through waypoints chosen so that the acceleration is zero at both
    ends (docs/model.md §5): piecewise-linear acceleration, piecewise-constant jerk, C2.

    Parameters
    ----------
    duration : float
        Time of the motion T [s].
    distance : float
        Distance D covered [unit of the motion].
    ramp : float
        Acceleration ramp time Ta, ``0 < Ta <= T/2`` [s].
    """
    if not 0.0 < ramp <= duration / 2.0:
        raise ValueError(f"s_curve: ramp = {ramp!r} s is invalid: expected 0 < ramp <= duration/2")
    T, D, Ta = duration, distance, ramp
    W = D / (T - Ta)
    knots = [0.0, Ta / 2.0, Ta, T - Ta, T - Ta / 2.0, T]
    vals = [0.0, W * Ta / 12.0, W * Ta / 2.0, D - W * Ta / 2.0, D - W * Ta / 12.0, D]
    if math.isclose(Ta, T / 2.0):
        del knots[3], vals[3]
    return clamped_spline(knots, vals)


def _rest_to_rest(times: list[float], values: list[float]) -> PiecewiseCubic:
    """Clamped spline through ``values`` with zero velocity and zero acceleration at both ends.

    Two free knots are inserted (in the first and the last interval) and their values solved
    so that the second derivative vanishes at both ends; the spline is linear in them, so the
    2x2 system is that of the end accelerations' responses to each free value.
    """
    if len(times) == 2:
        extra = [times[0] + (times[1] - times[0]) / 3.0, times[0] + 2.0 * (times[1] - times[0]) / 3.0]
    else:
        extra = [0.5 * (times[0] + times[1]), 0.5 * (times[-2] + times[-1])]
    knots = [times[0], extra[0], *times[1:-1], extra[1], times[-1]]

    def build(a: float, b: float) -> PiecewiseCubic:
        return clamped_spline(knots, [values[0], a, *values[1:-1], b, values[-1]])

    def end_acc(a: float, b: float) -> tuple[float, float]:
        s = build(a, b)
        return s.start[2], s.end[2]

    base = end_acc(0.0, 0.0)
    ca, cb = end_acc(1.0, 0.0), end_acc(0.0, 1.0)
    j11, j21, j12, j22 = ca[0] - base[0], ca[1] - base[1], cb[0] - base[0], cb[1] - base[1]
    det = j11 * j22 - j12 * j21
    a = (-base[0] * j22 + base[1] * j12) / det
    b = (-base[1] * j11 + base[0] * j21) / det
    return build(a, b)


def _floats(values: Sequence[float]) -> list[float]:
    return [float(v) for v in values]


def _number(v: float) -> str:
    """The shortest text that reads back as ``v``: ``repr``, without a trailing ``.0``."""
    text = repr(v + 0.0)  # -0.0 as 0
    return text[:-2] if text.endswith(".0") else text


_TABLE_COLUMNS = ("t", "x", "y", "z", "psi")


class WaypointTrajectory:
    """Reference through user waypoints, at rest (zero velocity and acceleration) at both ends.

    Each axis (x, y, z and yaw) is a C2 cubic spline through its waypoints with two extra knots, in
    the first and the last interval, whose values make the acceleration vanish at both ends
    (docs/model.md, "Waypoints"). Before the first time and after the last the reference rests at
    the first and the last waypoint.

    Parameters
    ----------
    times : sequence of float
        Strictly increasing waypoint times [s], at least two.
    x, y, z : sequence of float
        Waypoint positions [m].
    psi : sequence of float
        Waypoint yaw angles [rad].
    """

    def __init__(self, times: Sequence[float], x: Sequence[float], y: Sequence[float],
                 z: Sequence[float], psi: Sequence[float]) -> None:
        t = _floats(times)
        if len(t) < 2:
            raise ValueError(f"WaypointTrajectory: times needs at least 2 values, got {len(t)}")
        if not all(map(math.isfinite, t)) or any(b <= a for a, b in pairwise(t)):
            raise ValueError(f"WaypointTrajectory: times must be finite and strictly increasing, got {t}")
        axes = {"x": x, "y": y, "z": z, "psi": psi}
        splines = []
        for name, vals in axes.items():
            v = _floats(vals)
            if len(v) != len(t):
                raise ValueError(f"WaypointTrajectory: {name} has {len(v)} values, times has {len(t)}")
            if not all(map(math.isfinite, v)):
                raise ValueError(f"WaypointTrajectory: {name} has a non-finite value: {v}")
            splines.append(_rest_to_rest(t, v))
        self.times = t
        self.rows = [tuple(r) for r in zip(t, *(_floats(v) for v in axes.values()), strict=True)]
        """The waypoints ``(t, x, y, z, psi)``."""
        self.breaks = splines[0].breaks
        """The splines' breakpoints [s], shared by the four axes (they depend on the times alone)."""
        self.coeffs = [s.coeffs for s in splines]
        """Per axis x, y, z, yaw: the ``(c3, c2, c1, c0)`` of each interval."""
        self.last = splines[0].last
        """The index of the splines' last interval."""
        self.knots = sorted(set(self.breaks))
        self.duration = t[-1]

    @classmethod
    def from_table(cls, text: str) -> WaypointTrajectory:
        """Read a waypoint table: one row ``t x y z psi`` [s, m, m, m, rad] per line or between semicolons,
        the numbers separated by spaces or commas; ``#`` starts a comment to the end of its line.

        Raises
        ------
        ValueError
            A row that is not five finite numbers, times that do not increase strictly, or fewer than two
            rows; the message names the row (counted from 1 among the rows) and its line.
        """
        rows: list[list[float]] = []
        for n, line in enumerate(text.splitlines(), start=1):
            for part in line.split("#", 1)[0].split(";"):
                part = part.strip()
                if not part:
                    continue
                at = f"waypoint table row {len(rows) + 1} (line {n})"
                values = part.replace(",", " ").split()
                if len(values) != len(_TABLE_COLUMNS):
                    raise ValueError(f"{at}: expected 5 values t x y z psi, got {part!r}")
                try:
                    row = [float(v) for v in values]
                except ValueError:
                    raise ValueError(f"{at}: not a number in {part!r}") from None
                for name, v in zip(_TABLE_COLUMNS, row, strict=True):
                    if not math.isfinite(v):
                        raise ValueError(f"{at}: {name} = {v!r} is not a finite number")
                if rows and not row[0] > rows[-1][0]:
                    raise ValueError(f"{at}: t = {row[0]!r} s is not after the previous row's {rows[-1][0]!r} s; "
                                     "times must increase strictly")
                rows.append(row)
        if len(rows) < 2:
            raise ValueError(f"waypoint table has {len(rows)} row{'' if len(rows) == 1 else 's'}; "
                             "it needs at least 2 (t x y z psi)")
        return cls(*zip(*rows, strict=True))

    def table(self) -> str:
        """The waypoints as a table in its compact form, ``t,x,y,z,psi;t,x,y,z,psi...``: one line without
        spaces, the numbers exact (read back by :meth:`from_table` to the same trajectory), which any
        host's text field, command line or configuration file carries as it is."""
        return ";".join(",".join(_number(v) for v in row) for row in self.rows)

    def reference(self, t: float) -> tuple[float, ...]:
        """The 12 reference signals at time ``t`` [s] (see :data:`~fmus.core.layout.REFERENCE`)."""
        return waypoint_reference(t, self.breaks, self.coeffs, self.last)


class Mission:
    """The paper's mission: vertical climb, circle at constant height, hover; constant yaw.

    Parameters
    ----------
    p : MissionParams
        Dimensions of the mission.
    """

    def __init__(self, p: MissionParams | None = None) -> None:
        self.params = p = p if p is not None else MissionParams()
        self.climb_spline = s_curve(p.climb_time, p.climb_height, p.climb_ramp)
        self.angle_spline = s_curve(p.circle_time, 2.0 * math.pi, p.circle_ramp)
        xc, yc = p.centre
        self.geometry = MissionGeometry(
            t1=p.climb_time, t2=p.climb_time + p.circle_time, x0=p.x0, y0=p.y0, z0=p.z0,
            z_top=p.z0 + p.climb_height, psi=p.psi, radius=p.circle_radius, x_centre=xc, y_centre=yc,
            angle0=p.circle_centre_bearing + math.pi, sense=1.0 if p.counter_clockwise else -1.0)
        """The mission's shape (:class:`MissionGeometry`)."""
        self.duration = p.duration
        self.knots = sorted(set(self.climb_spline.breaks + [p.climb_time + b for b in self.angle_spline.breaks]
                                + [self.duration]))

    def reference(self, t: float) -> tuple[float, ...]:
        """The 12 reference signals at time ``t`` [s] (see :data:`~fmus.core.layout.REFERENCE`)."""
        c, a = self.climb_spline, self.angle_spline
        return mission_reference(t, self.geometry, c.breaks, c.coeffs, c.last, a.breaks, a.coeffs, a.last)
