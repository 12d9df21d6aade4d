"""Mission and waypoint splines: knots, C2 continuity, rest at the ends, geometry."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from fmus.core.layout import REFERENCE
from fmus.core.params import MissionParams
from fmus.core.trajectory import Mission, WaypointTrajectory, s_curve

IX = REFERENCE.index
EPS = 1e-9


def test_climb_passes_through_its_knots():
    climb = s_curve(10.0, 4.0, 5.0)
    assert climb.breaks == [0.0, 2.5, 5.0, 7.5, 10.0]
    for t, z in zip(climb.breaks, [0.0, 1 / 3, 2.0, 11 / 3, 4.0], strict=True):
        assert climb(t)[0] == pytest.approx(z, abs=1e-14)
    # docs/model.md §5: peak velocity 0.8 m/s at 5 s, triangular acceleration of +-0.32 m/s2
    assert climb(5.0)[1] == pytest.approx(0.8, rel=1e-12)
    assert climb(2.5)[2] == pytest.approx(0.32, rel=1e-12)
    assert climb(7.5)[2] == pytest.approx(-0.32, rel=1e-12)


def test_circle_angle_passes_through_its_knots():
    angle = s_curve(50.0, 2 * math.pi, 5.0)
    expect = [0, 0.0581776, 0.3490659, 5.9341195, 6.2250077, 2 * math.pi]
    assert angle.breaks == [0.0, 2.5, 5.0, 45.0, 47.5, 50.0]
    for t, th in zip(angle.breaks, expect, strict=True):
        assert angle(t)[0] == pytest.approx(th, abs=1e-7)
    assert angle(25.0)[1] == pytest.approx(2 * math.pi / 45.0, rel=1e-12)


@pytest.mark.parametrize("t_knot", [0.0, 2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 55.0, 57.5, 60.0, 70.0])
def test_mission_is_c2_at_every_knot(t_knot):
    m = Mission()
    before = np.array(m.reference(t_knot - EPS))
    after = np.array(m.reference(t_knot + EPS))
    at = np.array(m.reference(t_knot))
    np.testing.assert_allclose(before, after, atol=1e-8)
    np.testing.assert_allclose(at, after, atol=1e-8)


def test_mission_velocity_and_acceleration_are_derivatives():
    m = Mission()
    h = 1e-5
    for t in np.linspace(0.1, 69.9, 157):
        r0, rp, rm = (np.array(m.reference(s)) for s in (t, t + h, t - h))
        for axis in range(4):
            p, v, a = 3 * axis, 3 * axis + 1, 3 * axis + 2
            assert (rp[p] - rm[p]) / (2 * h) == pytest.approx(r0[v], abs=1e-7)
            assert (rp[v] - rm[v]) / (2 * h) == pytest.approx(r0[a], abs=1e-6)


def test_mission_geometry():
    m = Mission()
    top = (0.0, 0.0, 4.0)
    for t in (10.0, 60.0, 65.0, 70.0, 100.0):
        r = m.reference(t)
        assert (r[IX["x_d"]], r[IX["y_d"]], r[IX["z_d"]]) == pytest.approx(top, abs=1e-12)
        assert all(r[IX[n]] == 0.0 for n in REFERENCE.names if "dot" in n)
    for t in np.linspace(10.0, 60.0, 101):
        r = m.reference(t)
        radius = math.hypot(r[IX["x_d"]] + 5.0, r[IX["y_d"]])
        assert radius == pytest.approx(5.0, abs=1e-12)
        assert r[IX["z_d"]] == 4.0 and r[IX["psi_d"]] == 0.0
    # counter-clockwise from the top: first along +y; speed 2*pi*5/45 m/s in cruise
    assert m.reference(12.0)[IX["ydot_d"]] > 0.0 and abs(m.reference(12.0)[IX["xdot_d"]]) < 1e-2
    r = m.reference(35.0)
    assert (r[IX["x_d"]], r[IX["y_d"]]) == pytest.approx((-10.0, 0.0), abs=1e-12)
    assert math.hypot(r[IX["xdot_d"]], r[IX["ydot_d"]]) == pytest.approx(0.69813, abs=1e-5)
    assert math.hypot(r[IX["xddot_d"]], r[IX["yddot_d"]]) == pytest.approx(0.09748, abs=1e-5)


def test_mission_dimensions_are_parameters():
    p = MissionParams(x0=1.0, y0=2.0, z0=0.5, climb_height=3.0, climb_time=6.0, climb_ramp=2.0,
                      circle_radius=2.0, circle_time=30.0, circle_ramp=4.0, circle_centre_bearing=0.0,
                      counter_clockwise=False, hover_time=5.0, psi=0.4)
    m = Mission(p)
    assert m.duration == 41.0
    assert m.reference(6.0)[IX["z_d"]] == pytest.approx(3.5, abs=1e-12)
    assert p.centre == pytest.approx((3.0, 2.0))
    r = m.reference(21.0)
    assert math.hypot(r[IX["x_d"]] - 3.0, r[IX["y_d"]] - 2.0) == pytest.approx(2.0, abs=1e-12)
    assert m.reference(7.0)[IX["ydot_d"]] > 0.0  # clockwise, centre to the +x side: moves along +y first
    assert m.reference(3.0)[IX["psi_d"]] == 0.4
    assert m.reference(41.0)[:9] == pytest.approx((1, 0, 0, 2, 0, 0, 3.5, 0, 0), abs=1e-12)


def test_waypoints_pass_through_and_rest_at_both_ends():
    t = [0.0, 4.0, 9.0, 12.0]
    x, y, z, psi = [0, 2, 3, 1], [0, -1, 2, 2], [0, 3, 3, 1], [0, 0.5, -0.2, 0]
    w = WaypointTrajectory(t, x, y, z, psi)
    for k, tk in enumerate(t):
        r = w.reference(tk)
        assert (r[0], r[3], r[6], r[9]) == pytest.approx((x[k], y[k], z[k], psi[k]), abs=1e-12)
    for end in (0.0, 12.0):
        r = w.reference(end)
        np.testing.assert_allclose([r[i] for i in (1, 2, 4, 5, 7, 8, 10, 11)], 0.0, atol=1e-12)
    for tk in w.knots:
        np.testing.assert_allclose(w.reference(tk - EPS), w.reference(tk + EPS), atol=1e-7)


def test_two_waypoints_make_a_rest_to_rest_move():
    w = WaypointTrajectory([0.0, 5.0], [0, 1], [0, 0], [1, 1], [0, 0])
    assert w.reference(2.5)[0] == pytest.approx(0.5, abs=1e-12)
    assert w.reference(1e-9)[2] == pytest.approx(0.0, abs=1e-7)
    assert w.reference(5.0 - 1e-9)[2] == pytest.approx(0.0, abs=1e-7)


def test_waypoint_table_and_bad_input():
    w = WaypointTrajectory.from_table("# t x y z psi\n0 0 0 0 0\n5, 1, 1, 2, 0\n10 0 0 2 0  # back\n")
    assert w.duration == 10.0
    with pytest.raises(ValueError, match="strictly increasing"):
        WaypointTrajectory([0, 2, 1], [0] * 3, [0] * 3, [0] * 3, [0] * 3)
    with pytest.raises(ValueError, match="y has 2 values, times has 3"):
        WaypointTrajectory([0, 1, 2], [0] * 3, [0] * 2, [0] * 3, [0] * 3)
    with pytest.raises(ValueError, match="z has a non-finite value"):
        WaypointTrajectory([0, 1], [0, 0], [0, 0], [0, math.nan], [0, 0])
    with pytest.raises(ValueError, match=r"\(line 2\): expected 5 values"):
        WaypointTrajectory.from_table("0 0 0 0 0\n1 2 3\n")
    with pytest.raises(ValueError, match="at least 2"):
        WaypointTrajectory.from_table("0 0 0 0 0\n")


@pytest.mark.parametrize(("text", "message"), [
    ("# t x y z psi\n0 0 0 0 0\n\n5 1 1 1 0\n5 2 2 2 0\n", "row 3 (line 5): t = 5.0 s is not after the previous "
                                                               "row's 5.0 s; times must increase strictly"),
    ("0 0 0 0 0; 1 0 0 0 0; 0.5 0 0 0 0", "row 3 (line 1): t = 0.5 s is not after the previous row's 1.0 s"),
    ("0 0 0 0 0\n1 0 nan 0 0\n", "row 2 (line 2): y = nan is not a finite number"),
    ("0 0 0 0 0\n1 0 0 0 inf\n", "row 2 (line 2): psi = inf is not a finite number"),
    ("0 0 0 0 0\n1 0 0 zero 0\n", "row 2 (line 2): not a number in '1 0 0 zero 0'"),
    ("# only a comment\n", "waypoint table has 0 rows; it needs at least 2"),
    ("0 0 0 0 0 # one row\n", "waypoint table has 1 row; it needs at least 2"),
])
def test_a_bad_table_is_refused_naming_its_row(text, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        WaypointTrajectory.from_table(text)


def test_rows_on_one_line_between_semicolons_are_the_same_table():
    lines = WaypointTrajectory.from_table("0 0 0 1 0\n4 1 2 1 0.5\n9 0 0 1 0\n")
    one = WaypointTrajectory.from_table("0 0 0 1 0; 4, 1, 2, 1, 0.5;9 0 0 1 0;")
    assert [one.reference(t) for t in (0.0, 2.5, 6.0, 9.0)] == [lines.reference(t) for t in (0.0, 2.5, 6.0, 9.0)]


def test_the_compact_table_reads_back_as_the_same_trajectory():
    w = WaypointTrajectory.from_table("# t x y z psi\n0 -0.0 0 0 0\n2.5 0.1 -3e-9 1 0.25\n7 1e3 2 1 0.5\n")
    assert w.table() == "0,0,0,0,0;2.5,0.1,-3e-09,1,0.25;7,1000,2,1,0.5"
    again = WaypointTrajectory.from_table(w.table())
    assert again.rows == w.rows and again.reference(3.3) == w.reference(3.3)
