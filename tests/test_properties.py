"""Property-based tests of the core (hypothesis): random valid parameters, states and inputs."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fmus.core import controller, plant
from fmus.core.params import ControllerParams, MissionParams, PlantParams
from fmus.core.trajectory import Mission, polynomial

SETTINGS = settings(max_examples=60, deadline=None)
angle = st.floats(-1.2, 1.2)
finite = st.floats(-20.0, 20.0)


@st.composite
def plant_params(draw):
    return PlantParams(
        m=draw(st.floats(0.1, 5.0)), Ixx=draw(st.floats(1e-4, 0.1)), Iyy=draw(st.floats(1e-4, 0.1)),
        Izz=draw(st.floats(1e-4, 0.1)), l=draw(st.floats(0.05, 1.0)), Cf=draw(st.floats(1e-7, 1e-5)),
        Cq=draw(st.floats(1e-12, 1e-7)), r=draw(st.floats(0.02, 0.5)), A1c=draw(st.floats(0.0, 3.0)),
        A1s=draw(st.floats(0.0, 3.0)), k_w=draw(st.sampled_from([math.pi / 30.0, 1.0])),
        flap_omega=draw(st.sampled_from(["rms", "mean", "per_rotor"])), flap_on=draw(st.booleans()))


states = st.tuples(finite, finite, finite, angle, angle, angle, finite, finite, finite,
                   st.floats(-10, 10), st.floats(-10, 10), st.floats(-10, 10))
speeds = st.tuples(*[st.floats(-500.0, 5000.0)] * 4)


@SETTINGS
@given(plant_params(), states, speeds)
def test_plant_returns_finite_values(p, x, u):
    dx = plant.derivatives(0.0, x, u, p)
    assert len(dx) == 12 and all(math.isfinite(v) for v in dx)
    beta, beta_perp, mu, alpha, thrust, clipped = plant.outputs(0.0, x, u, p)
    assert thrust >= 0.0 and 0 <= clipped <= 4 and clipped == sum(w < 0 for w in u)
    if thrust > 0.0:
        assert all(math.isfinite(v) for v in (beta, beta_perp, mu, alpha)) and mu >= 0.0


@SETTINGS
@given(states, st.tuples(*[st.floats(-2.0, 2.0)] * 12), st.tuples(*[st.floats(-0.1, 0.1)] * 14),
       st.floats(1e-5, 1e-2), st.floats(60.0, 300.0))
def test_controller_returns_finite_values(x, ref, xc, gamma, wn):
    x = list(x)
    x[3], x[4] = x[3] / 2.0, x[4] / 2.0  # away from the thrust-axis singularity
    p = ControllerParams(Gamma1=gamma, Gamma2=gamma, filter_wn=wn)
    dxc, y = controller.evaluate(0.0, xc, tuple(x) + tuple(ref), p)
    assert all(math.isfinite(v) for v in dxc) and all(math.isfinite(v) for v in y)
    assert all(w >= 0.0 for w in y[:4])


@st.composite
def missions(draw):
    climb_time = draw(st.floats(1.0, 30.0))
    circle_time = draw(st.floats(5.0, 100.0))
    return MissionParams(
        x0=draw(st.floats(-10, 10)), y0=draw(st.floats(-10, 10)), z0=draw(st.floats(0, 5)),
        climb_height=draw(st.floats(0.1, 20.0)), climb_time=climb_time,
        climb_ramp=draw(st.floats(0.05, 0.5)) * climb_time, circle_radius=draw(st.floats(0.5, 20.0)),
        circle_time=circle_time, circle_ramp=draw(st.floats(0.05, 0.5)) * circle_time,
        circle_centre_bearing=draw(st.floats(-math.pi, math.pi)), counter_clockwise=draw(st.booleans()),
        hover_time=draw(st.floats(0.0, 20.0)), psi=draw(st.floats(-1.0, 1.0)))


def _piece_limits(spline):
    """Value, slope and curvature at each interior break, from the left and from the right."""
    for k in range(1, len(spline.coeffs)):
        left = polynomial(spline.coeffs, k - 1, spline.breaks[k] - spline.breaks[k - 1])
        right = polynomial(spline.coeffs, k, 0.0)
        yield left, right


@SETTINGS
@given(missions())
def test_mission_spline_is_c2_and_rests_at_both_ends(p):
    m = Mission(p)
    for spline in (m.climb_spline, m.angle_spline):
        size = 1.0 + max(abs(c) for piece in spline.coeffs for c in piece)
        for left, right in _piece_limits(spline):
            assert np.allclose(left, right, rtol=1e-9, atol=1e-9 * size)
    # across the segment boundaries (climb to circle, circle to hover) the signals are continuous too:
    # over 2 eps they change by at most jerk * 2 eps, a tiny fraction of the largest acceleration
    eps = 1e-7 * min(p.climb_ramp, p.circle_ramp)
    theta_dot = max(abs(m.angle_spline(t)[1]) for t in m.angle_spline.breaks)
    theta_dd = max(abs(m.angle_spline(t)[2]) for t in m.angle_spline.breaks)
    acc = max(abs(m.climb_spline(t)[2]) for t in m.climb_spline.breaks) + p.circle_radius * (theta_dot**2 + theta_dd)
    scale = 1.0 + max(p.climb_height, p.circle_radius) + acc
    for t in (p.climb_time, p.climb_time + p.circle_time):
        a, b = np.array(m.reference(t - eps)), np.array(m.reference(t + eps))
        assert np.max(np.abs(a - b)) < 1e-5 * scale
    start, end = m.reference(0.0), m.reference(m.duration)
    for r in (start, end):
        assert all(abs(r[i]) < 1e-9 * scale for i in (1, 2, 4, 5, 7, 8, 10, 11))
    top = (p.x0, p.y0, p.z0 + p.climb_height)
    assert np.allclose([end[0], end[3], end[6]], top, atol=1e-9 * scale)
