"""The trajectory's splines without numpy and scipy: equal to scipy's clamped CubicSpline to rounding.

scipy is the independent reference here: the standard-library spline of fmus/core/trajectory.py
must give the same values, velocities and accelerations as ``scipy.interpolate.CubicSpline`` with
clamped ends, at every sample of the paper's mission and of waypoint trajectories.
"""

from __future__ import annotations

import random
import subprocess
import sys

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from fmus.core import trajectory
from fmus.core.trajectory import Mission, PiecewiseCubic, WaypointTrajectory, clamped_spline

TOL = 1e-12  # absolute, on signals of order 1 to 10 (m, m/s, m/s2, rad)


def scipy_spline(knots, values, start_slope=0.0, end_slope=0.0) -> PiecewiseCubic:
    """The clamped spline as scipy builds it, in the evaluator the FMU uses."""
    s = CubicSpline(knots, values, bc_type=((1, start_slope), (1, end_slope)))
    return PiecewiseCubic(s.x, [tuple(s.c[:, k]) for k in range(s.c.shape[1])])


def samples(reference, times) -> np.ndarray:
    return np.array([reference(float(t)) for t in times])


@pytest.mark.parametrize("n", [2, 3, 4, 5, 8, 13])
def test_clamped_spline_equals_scipy(n):
    rng = random.Random(n)
    knots = sorted(rng.uniform(0.0, 20.0) for _ in range(n))
    values = [rng.uniform(-5.0, 5.0) for _ in range(n)]
    slopes = (rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0))
    ours, ref = clamped_spline(knots, values, *slopes), scipy_spline(knots, values, *slopes)
    assert ours.breaks == ref.breaks
    for t in np.linspace(knots[0], knots[-1], 2001)[1:-1]:
        assert ours(float(t)) == pytest.approx(ref(float(t)), rel=TOL, abs=TOL)
    for k, v in zip(knots, values, strict=True):  # through its knots, at the end slopes given
        assert ours(k)[0] == pytest.approx(v, abs=1e-12)
    assert ours.start[1] == pytest.approx(slopes[0], abs=1e-12)
    assert ours.end[1] == pytest.approx(slopes[1], abs=1e-12)


def test_mission_equals_the_scipy_spline_at_every_sample(monkeypatch):
    times = np.round(np.arange(70001) * 1e-3, 12)  # the mission's 70 s at its 1 ms step, ends included
    ours = samples(Mission().reference, times)
    monkeypatch.setattr(trajectory, "clamped_spline", scipy_spline)
    ref = samples(Mission().reference, times)
    assert np.max(np.abs(ours - ref)) <= TOL


@pytest.mark.parametrize("table", [
    "0 0 0 0 0\n2 1 -1 1 0.3\n5 2 0 3 -0.2\n6.5 0 1 2 0\n9 0.5 0.5 0.5 1",
    "0 0 0 1 0\n3 1 2 0 0.5",
])
def test_waypoints_equal_the_scipy_spline_at_every_sample(monkeypatch, table):
    times = np.linspace(-1.0, 10.0, 11001)
    ours = samples(WaypointTrajectory.from_table(table).reference, times)
    monkeypatch.setattr(trajectory, "clamped_spline", scipy_spline)
    ref = samples(WaypointTrajectory.from_table(table).reference, times)
    assert np.max(np.abs(ours - ref)) <= TOL


def test_the_slaves_import_without_numpy_and_scipy():
    code = ("import sys\n"
            "for name in ('numpy', 'scipy'):\n"
            "    sys.modules[name] = None  # any import of them raises ImportError\n"
            "import pythonfmu, pythonfmu3\n"
            "from fmus.plant_slave import QuadPlant\n"
            "from fmus.controller_slave import QuadController\n"
            "from fmus.trajectory_slave import QuadTrajectory\n"
            "from fmus.fmi3_slave import Fmi3Adapter\n"
            "s = QuadTrajectory(instance_name='t')\n"
            "s.setup_experiment(0.0)\n"
            "s.enter_initialization_mode()\n"
            "s.exit_initialization_mode()\n"
            "s.do_step(0.0, 5.0)\n"
            "print(s._values[s.span('output')[0] + 6])\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert float(proc.stdout) == pytest.approx(2.0, abs=1e-12)  # z_d(5 s): half the 4 m climb
