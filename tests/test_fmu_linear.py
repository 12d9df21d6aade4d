"""Linearisation through an FMU's interface (both routes) and linear against nonlinear step responses."""

from __future__ import annotations

import math
import subprocess
import sys

import control as ct
import numpy as np
import pytest

from cosim import RunOptions, read_csv, simulate
from cosim.analysis.fmu_linear import identify_fmu, linearize_fmu
from cosim.quadrotor import default_system, linear
from fmus.core.params import PlantParams

from .test_plant import _closed_form


def test_plant_fmu_through_its_derivative_outputs(built_fmus):
    lin = linearize_fmu(built_fmus["plant"], name="plant")
    ref = linear.linearize(linear.plant_system(), linear.trim_plant())
    p = PlantParams()
    k = 2 * p.A1c * math.sqrt(p.Cf * p.g) / (p.k_w * math.sqrt(p.m) * p.r)
    np.testing.assert_allclose(lin.A, _closed_form(p, k), rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(lin.A, ref.A, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(lin.B, ref.B, rtol=1e-6, atol=1e-12)
    assert list(lin.state_labels) == list(ref.state_labels) and list(lin.input_labels) == list(ref.input_labels)
    eig = np.linalg.eigvals(lin.A)
    assert np.min(np.abs(eig - (-k + 1j * k))) < 1e-6 * k


def test_controller_fmu_through_its_derivative_outputs(built_fmus):
    point = {"z": 4.0, "z_d": 4.0}
    lin = linearize_fmu(built_fmus["controller"], inputs=point, name="controller")
    u0 = np.zeros(24)
    u0[2], u0[12 + 6] = 4.0, 4.0
    ref = linear.linearize(linear.controller_system(), linear.OperatingPoint(np.zeros(14), u0, 0.0))
    np.testing.assert_allclose(lin.A, ref.A, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(lin.B, ref.B, rtol=1e-6, atol=1e-6)


def test_identification_of_the_plant_fmu_with_rollback(built_fmus):
    ident = identify_fmu(built_fmus["plant"], name="plant")
    assert ident.fit_error < 1e-4
    ref = linear.linearize(linear.plant_system(), linear.trim_plant())
    w = np.logspace(-0.5, 1.5, 9)  # 0.3 to 30 rad/s
    g_ref = np.array([ref(1j * wi) for wi in w])
    g_id = np.array([ident.system(1j * wi) for wi in w])[:, :12, :]
    assert np.max(np.abs(g_id - g_ref)) / np.max(np.abs(g_ref)) < 0.05
    eig = np.linalg.eigvals(ident.system.A)
    k = 1.119757
    assert np.min(np.abs(eig - (-k + 1j * k))) < 0.01 * k  # the flapping pair is found


def test_linearize_command_on_an_fmu(built_fmus, c_fmus):
    proc = subprocess.run([sys.executable, "-m", "cosim", "linearize", "--fmu", str(built_fmus["plant"])],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0 and "linearised through its der_<state> outputs (12 states)" in proc.stdout
    proc = subprocess.run([sys.executable, "-m", "cosim", "linearize", "--fmu", str(c_fmus["motor"])],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and "cannot be linearised through its interface" in proc.stderr


@pytest.mark.slow
@pytest.mark.parametrize(("axis", "size"), [("x", 0.05), ("z", 0.05), ("psi", 0.002)])
def test_linear_and_nonlinear_step_responses_agree(built_fmus, tmp_path, axis, size):
    """A small step of the reference at hover: co-simulation against the linearised closed loop."""
    x_d, z_d, psi_d = (size if axis == "x" else 0.0), 4.0 + (size if axis == "z" else 0.0), (
        size if axis == "psi" else 0.0)
    system = default_system(built_fmus)
    system.components["plant"].parameters["z_start"] = 4.0
    system.components["trajectory"].parameters["waypoints"] = f"0 {x_d} 0 {z_d} {psi_d}\n1000 {x_d} 0 {z_d} {psi_d}\n"
    s = simulate(system, tmp_path, RunOptions(stop=8.0, step=1e-3))
    assert s["status"] == "completed"
    names, data = read_csv(tmp_path / "results.csv")
    t, y = data[:, 0], data[:, names.index(f"plant.{axis}")] - (4.0 if axis == "z" else 0.0)
    lin = linear.linearize(linear.closed_loop_system(), linear.trim_closed_loop())
    u = np.zeros((lin.ninputs, t.size))  # the reference, then the wind (still)
    u[{"x": 0, "z": 6, "psi": 9}[axis]] = size
    resp = ct.forced_response(lin, T=t, U=u)
    y_lin = resp.outputs[list(lin.output_labels).index(axis)]
    assert np.max(np.abs(y)) > 0.5 * size  # it does respond
    print(f"step {axis} {size}: max |nonlinear - linear| = {np.max(np.abs(y - y_lin)):.3g}")
    assert np.max(np.abs(y - y_lin)) < 0.05 * size
