"""Linearised analysis with python-control: trim, the plant against the closed form, the closed loop."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import control as ct
import numpy as np
import pytest

from cosim.quadrotor import linear
from fmus.core.closed_loop import ClosedLoop
from fmus.core.params import ControllerParams, PlantParams
from fmus.core.trajectory import WaypointTrajectory

from .conftest import HOVER_RPM, jacobian
from .test_plant import _closed_form

K = 1.119757  # docs/model.md §2.5, 1/s


def test_hover_trim_and_the_closed_form():
    op = linear.trim_plant()
    np.testing.assert_allclose(op.inputs, [HOVER_RPM] * 4 + [0.0] * 3, atol=5e-5)  # the speeds, in still air
    assert op.residual < 1e-9
    lin = linear.linearize(linear.plant_system(), op)
    assert list(lin.state_labels) == ["x", "y", "z", "phi", "theta", "psi", "xdot", "ydot", "zdot", "phidot",
                                      "thetadot", "psidot"]
    assert list(lin.input_labels) == ["omega1", "omega2", "omega3", "omega4", "w_x", "w_y", "w_z"]
    p = PlantParams()
    k = 2 * p.A1c * math.sqrt(p.Cf * p.g) / (p.k_w * math.sqrt(p.m) * p.r)
    assert k == pytest.approx(K, abs=5e-7)
    np.testing.assert_allclose(lin.A, _closed_form(p, k), rtol=1e-6, atol=1e-9)
    # the wind enters as the velocity does, with the opposite sign: the flapping drag of the apparent velocity
    np.testing.assert_allclose(lin.B[6:, 4:7], -lin.A[6:, 6:9], rtol=1e-6, atol=1e-9)  # the dynamic rows
    assert not lin.B[:6, 4:7].any()  # the wind moves no position: the kinematic rows
    assert lin.B[6, 4] == pytest.approx(K, rel=1e-6) and lin.B[7, 4] == pytest.approx(-K, rel=1e-6)
    np.testing.assert_allclose(lin.B[8, :4], [3.908689e-3] * 4, rtol=1e-6)  # docs/model.md §2.5, per rpm
    np.testing.assert_allclose(lin.B[9, :4], 7.370294e-1 * np.array([1, -1, -1, 1]), rtol=1e-6)
    eig = np.linalg.eigvals(lin.A)
    for target in (-k + 1j * k, -k - 1j * k):
        assert np.min(np.abs(eig - target)) < 1e-6 * k
    # python-control's own linearisation agrees to its one-sided step: it finds d(zddot)/d(phi) =
    # -g*eps/2 = -4.9e-6 where the exact value is 0, the reason this project differentiates centrally
    theirs = ct.linearize(linear.plant_system(), op.states, op.inputs)
    np.testing.assert_allclose(theirs.A, lin.A, rtol=1e-5, atol=1e-5)
    assert abs(theirs.A[8, 3]) > 1e-6 and lin.A[8, 3] == 0.0


def test_controllability_and_observability():
    plant_lin = linear.linearize(linear.plant_system(), linear.trim_plant())
    s = linear.structure(plant_lin)
    assert s["controllable"] and s["observable"]
    # at hover the height is decoupled: from z alone the flapping pair -k +- jk is unobservable
    only_z = ct.ss(plant_lin.A, plant_lin.B, plant_lin.C[2:3], plant_lin.D[2:3])
    s = linear.structure(only_z)
    assert not s["observable"] and s["controllable"]
    assert any(abs(complex(*m) - complex(-K, K)) < 1e-5 for m in s["unobservable_modes"])
    cl = linear.linearize(linear.closed_loop_system(), linear.trim_closed_loop())
    assert linear.structure(cl)["observable"]  # the closed loop's outputs include every plant state


def test_forward_flight_trim():
    op = linear.trim_plant(speed=2.0)
    assert op.residual < 1e-8
    phi, theta = op.states[3], op.states[4]
    assert abs(phi) > 0.0 and theta > 0.0  # pitched forward against the flapping drag, rolled by A1s
    # the horizontal thrust balances the flapping drag k*V (small-angle check)
    assert math.hypot(math.tan(phi), math.tan(theta)) * 9.81 == pytest.approx(math.sqrt(2) * K * 2.0, rel=0.1)


def test_closed_loop_is_wired_like_the_core_closed_loop():
    op = linear.trim_closed_loop()
    assert op.residual == 0.0
    lin = linear.linearize(linear.closed_loop_system(), op)
    loop = ClosedLoop(PlantParams(), ControllerParams(), WaypointTrajectory([0, 1], [0, 0], [0, 0], [4, 4], [0, 0]))
    a_core = jacobian(lambda z: loop.derivatives(5.0, z), op.states)
    np.testing.assert_allclose(lin.A, a_core, rtol=1e-6, atol=1e-6)


def test_closed_loop_at_hover_is_stable_with_the_ideal_altitude_and_yaw_poles():
    lin = linear.linearize(linear.closed_loop_system(), linear.trim_closed_loop())
    poles = np.array([r[0] for r in linear.poles_table(lin)])
    assert np.max(poles.real) < 0.0
    cp = ControllerParams()
    for lam, c_a, c_b in ((cp.lam1, cp.c1, cp.c2), (cp.lam4, cp.c7, cp.c8)):
        for p in np.linalg.eigvals(np.array([[0, 1, 0], [-lam, -c_a, 1], [0, -1, -c_b]])):
            assert np.min(np.abs(poles - p)) < 1e-5


def test_loop_margins():
    margins = linear.loop_margins()
    assert set(margins) == {"x", "y", "z", "psi"}
    for axis, m in margins.items():
        assert 25.0 < m["phase_margin_deg"] < 90.0, axis
        assert m["gain_crossover_rad_s"] > 1.0
        # the broken loop closed again with unit gain is stable: the loop transfer is consistent
        closed = ct.feedback(m["loop"], 1, sign=-1)
        assert np.max(np.real(closed.poles())) < 1e-9


def test_linearize_command(tmp_path):
    out = tmp_path / "cl.json"
    proc = subprocess.run([sys.executable, "-m", "cosim", "linearize", "--what", "closed-loop", "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "phase margin" in proc.stdout and "damping" in proc.stdout and "controllable: " in proc.stdout
    data = json.loads(out.read_text())
    assert len(data["states"]) == 26 and np.array(data["A"]).shape == (26, 26)
    assert data["inputs"][:3] == ["x_d", "xdot_d", "xddot_d"] and set(data["margins"]) == {"x", "y", "z", "psi"}
    npz = np.load(out.with_suffix(".npz"))
    np.testing.assert_array_equal(npz["A"], np.array(data["A"]))
    proc = subprocess.run([sys.executable, "-m", "cosim", "linearize", "--what", "controller", "--at", "forward:2"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and "operating point of the plant only" in proc.stderr
