"""The paper's 70 s mission flown by the monolithic reference, checked against the paper's bounds
and docs/model.md's figures; fixed-step RK4 against solve_ivp."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cosim.recording import read_csv
from cosim.reference import run_reference
from fmus.core.closed_loop import ClosedLoop
from fmus.core.params import ControllerParams, PlantParams
from fmus.core.trajectory import Mission

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    loop = ClosedLoop(PlantParams(), ControllerParams(), Mission())
    out = {}
    for method in ("rk4", "DOP853"):
        d = tmp_path_factory.mktemp(method)
        summary = run_reference(loop, d, method=method, step=1e-3)
        out[method] = (summary, d)
    return out


@pytest.mark.parametrize("method", ["rk4", "DOP853"])
def test_mission_within_the_papers_bounds(runs, method):
    s, _ = runs[method]
    assert s["status"] == "completed" and s["t_end"] == 70.0
    err = s["max_abs_error"]
    assert err["x"] <= 0.05 and err["y"] <= 0.23 and err["z"] <= 0.02  # paper, simulation section
    assert err["psi"] < 1e-9
    assert s["max_tilt_deg"] < 10.0
    assert s["clipped_samples"] == 0 and s["rotor_speed_sq_min_rpm2"] > 0.0


def test_mission_matches_the_model_notes(runs):
    s, _ = runs["rk4"]
    # docs/model.md §6: w_i^2 within [1.5234e6, 1.6261e6] rpm^2 in the nominal run
    assert s["rotor_speed_sq_min_rpm2"] == pytest.approx(1.5234e6, rel=1e-4)
    assert s["rotor_speed_sq_max_rpm2"] == pytest.approx(1.6261e6, rel=1e-4)
    # docs/model.md §6: with Gamma = 7e-5 the estimate is 0.022 of the true angle at t = 50 s
    ratio = s["flapping_estimate_ratio"]
    assert ratio["t"] == 50.0
    assert ratio["beta"] == pytest.approx(0.022, abs=0.001)
    assert ratio["beta_perp"] == pytest.approx(0.022, abs=0.001)
    # docs/model.md §6: errors of 1-2 cm per axis, tilt about 6 degrees in cruise
    assert all(0.005 < s["max_abs_error"][a] < 0.02 for a in "xyz")
    assert 5.5 < s["max_tilt_deg"] < 6.5


def test_rk4_and_solve_ivp_agree(runs):
    (_, d_rk), (_, d_ivp) = runs["rk4"], runs["DOP853"]
    names_rk, rk = read_csv(d_rk / "results.csv")
    names_ivp, ivp = read_csv(d_ivp / "results.csv")
    assert names_rk == names_ivp and rk.shape == ivp.shape == (7001, len(names_rk))
    np.testing.assert_array_equal(rk[:, 0], ivp[:, 0])
    pos = [names_rk.index(f"plant.{a}") for a in "xyz"]
    assert np.max(np.abs(rk[:, pos] - ivp[:, pos])) < 1e-4


def test_results_and_summary_files(runs):
    s, d = runs["rk4"]
    on_disk = json.loads((d / "summary.json").read_text())
    assert on_disk["status"] == s["status"] and on_disk["max_abs_error"] == s["max_abs_error"]
    for key in ("status", "t_end", "max_abs_error", "max_tilt_deg", "rotor_speed_sq_min_rpm2",
                "rotor_speed_sq_max_rpm2", "clipped_samples", "wall_time_s"):
        assert key in on_disk
    names, data = read_csv(d / "results.csv")
    assert names[0] == "time"
    for col in ("plant.x", "plant.phi", "plant.beta", "trajectory.x_d", "controller.beta_hat",
                "controller.omega1", "controller.U1"):
        assert col in names
    np.testing.assert_allclose(np.diff(data[:, 0]), 0.01, atol=1e-9)
    # the trajectory columns are the mission itself
    m = Mission()
    for row in data[::500]:
        assert row[names.index("trajectory.y_d")] == pytest.approx(m.reference(row[0])[3], abs=1e-9)


def test_larger_adaptation_gain_learns_the_flapping_angles(tmp_path):
    """docs/model.md §6: Gamma of about 7e-3 makes the estimate follow the flapping angle."""
    loop = ClosedLoop(PlantParams(), ControllerParams(Gamma1=7e-3, Gamma2=7e-3), Mission())
    s = run_reference(loop, tmp_path, step=2e-3, output_interval=0.1)
    assert s["status"] == "completed"
    assert 0.7 < s["flapping_estimate_ratio"]["beta"] < 1.1
