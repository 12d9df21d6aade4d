"""The paper's 70 s mission flown by the monolithic reference, checked against the paper's bounds
and docs/model.md's figures; fixed-step RK4 against solve_ivp."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from cosim import read_csv
from cosim.quadrotor import run_reference
from fmus.core.closed_loop import ClosedLoop
from fmus.core.params import ControllerParams, MissionParams, PlantParams
from fmus.core.trajectory import Mission

pytestmark = pytest.mark.slow


# DOP853 at rtol 1e-10 needs about 600 000 evaluations for the 70 s mission (a minute here); the
# first 20 s hold the climb, the circle's acceleration and its cruise, where every state moves
IVP_STOP = 20.0


@pytest.fixture(scope="module")
def runs(tmp_path_factory, mission_reference):
    loop = ClosedLoop(PlantParams(), ControllerParams(), Mission())
    d = tmp_path_factory.mktemp("DOP853")
    return {"rk4": mission_reference, "DOP853": (run_reference(loop, d, method="DOP853", step=1e-3, stop=IVP_STOP), d)}


@pytest.mark.parametrize("method", ["rk4", "DOP853"])
def test_mission_within_the_papers_bounds(runs, method):
    s, _ = runs[method]
    assert s["status"] == "completed" and s["t_end"] == (70.0 if method == "rk4" else IVP_STOP)
    err = s["mission"]["max_abs_error"]
    assert err["x"] <= 0.05 and err["y"] <= 0.23 and err["z"] <= 0.02  # paper, simulation section
    assert err["psi"] < 1e-9
    assert s["mission"]["max_tilt_deg"] < 10.0
    assert s["mission"]["clipped_samples"] == 0 and s["mission"]["rotor_speed_sq_min_rpm2"] > 0.0


def test_rotor_speeds_span_the_climbs_acceleration(runs):
    """Independent: in the climb the thrust is m (g + z''_d); the S-curve's peak acceleration is
    2 V / Ta with V = D / (T - Ta) (docs/model.md §5), so the squared rotor speeds span
    m (g -+ a) / (4 Cf). The attitude and the circle need less than that."""
    s, _ = runs["rk4"]
    p, m = PlantParams(), MissionParams()
    a = 2.0 * (m.climb_height / (m.climb_time - m.climb_ramp)) / m.climb_ramp  # 0.32 m/s²
    assert s["mission"]["rotor_speed_sq_min_rpm2"] == pytest.approx(p.m * (p.g - a) / (4 * p.Cf), rel=1e-6)
    assert s["mission"]["rotor_speed_sq_max_rpm2"] == pytest.approx(p.m * (p.g + a) / (4 * p.Cf), rel=1e-6)
    # regression guard: the figures docs/model.md §6 gives for this implementation
    assert s["mission"]["rotor_speed_sq_min_rpm2"] == pytest.approx(1.5234e6, rel=1e-4)
    assert s["mission"]["rotor_speed_sq_max_rpm2"] == pytest.approx(1.6261e6, rel=1e-4)


def test_cruise_tilt_balances_the_flapping_drag(runs):
    """Independent: cruising the circle at V = 2 pi R / (T - Ta) the controller must cancel the flapping
    drag kc V along the path and ks V across it (docs/model.md §2.5), with the centripetal
    acceleration V²/R across; the tilt is atan(|a| / g), between the two ways the across terms add."""
    s, _ = runs["rk4"]
    p, m = PlantParams(), MissionParams()
    kc = ks = 2 * p.A1c * math.sqrt(p.Cf * p.g) / (p.k_w * math.sqrt(p.m) * p.r)
    v = 2 * math.pi * m.circle_radius / (m.circle_time - m.circle_ramp)
    centripetal = v**2 / m.circle_radius
    low, high = (math.degrees(math.atan(math.hypot(kc * v, ks * v + sign * centripetal) / p.g)) for sign in (-1, 1))
    assert low <= s["mission"]["max_tilt_deg"] <= high  # 6.04 to 6.85 degrees
    assert s["mission"]["max_tilt_deg"] == pytest.approx(6.17, abs=0.01)  # regression guard (docs/model.md §6)


def test_the_slow_estimate_grows_in_proportion_to_the_adaptation_gain(runs, tmp_path):
    """Independent: with a small Γ the estimate barely feeds back, so the errors driving eq 27 do not
    depend on Γ and the estimate at 50 s is proportional to it: half the gain, half the ratio."""
    s, _ = runs["rk4"]
    ratio = s["mission"]["flapping_estimate_ratio"]
    assert ratio["t"] == 50.0
    half = ControllerParams().Gamma1 / 2
    loop = ClosedLoop(PlantParams(), ControllerParams(Gamma1=half, Gamma2=half), Mission())
    halved = run_reference(loop, tmp_path, step=2e-3, stop=50.0, output_interval=0.1)["mission"]
    halved = halved["flapping_estimate_ratio"]
    for angle in ("beta", "beta_perp"):
        assert halved[angle] / ratio[angle] == pytest.approx(0.5, rel=0.02)
        assert ratio[angle] == pytest.approx(0.022, abs=0.001)  # regression guard (docs/model.md §6)


def test_errors_within_two_centimetres(runs):
    """The paper's bounds (above) are loose; docs/model.md §6 gives this implementation's 1-2 cm (regression guard)."""
    s, _ = runs["rk4"]
    assert all(0.005 < s["mission"]["max_abs_error"][a] < 0.02 for a in "xyz")


def test_rk4_and_solve_ivp_agree(runs):
    (_, d_rk), (_, d_ivp) = runs["rk4"], runs["DOP853"]
    names_rk, rk = read_csv(d_rk / "results.csv")
    names_ivp, ivp = read_csv(d_ivp / "results.csv")
    assert names_rk == names_ivp and rk.shape == (7001, len(names_rk)) and ivp.shape == (2001, len(names_rk))
    rk = rk[:2001]
    np.testing.assert_array_equal(rk[:, 0], ivp[:, 0])
    pos = [names_rk.index(f"plant.{a}") for a in "xyz"]
    assert np.max(np.abs(rk[:, pos] - ivp[:, pos])) < 1e-4


def test_results_and_summary_files(runs):
    s, d = runs["rk4"]
    on_disk = json.loads((d / "summary.json").read_text())
    assert on_disk["status"] == s["status"] and on_disk["mission"]["max_abs_error"] == s["mission"]["max_abs_error"]
    assert {"status", "t_end", "wall_time_s", "mission"} <= set(on_disk)
    assert {"max_abs_error", "max_tilt_deg", "rotor_speed_sq_min_rpm2", "rotor_speed_sq_max_rpm2",
            "clipped_samples"} <= set(on_disk["mission"])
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


def test_the_tracking_errors_are_measured_from_the_reference_and_the_plant_whatever_the_controller_calls_them():
    from cosim.quadrotor.mission import MissionMetrics

    names = ["trajectory.x_d", "trajectory.y_d", "trajectory.z_d", "trajectory.psi_d", "plant.x", "plant.y",
             "plant.z", "plant.psi", "plant.phi", "plant.theta", "ctrl.err_x"]  # a controller of other names
    rows = [[1.0, 2.0, 3.0, 0.5, 0.75, 2.5, 3.0, 0.25, 0.0, 0.0, 99.0],
            [1.0, 2.0, 3.0, 0.5, 1.5, 2.0, 2.0, 0.5, 0.0, 0.0, -99.0]]
    m = MissionMetrics(names)
    for k, row in enumerate(rows):
        assert m.update(0.01 * k, row) == (0, 0.0)
    assert m.summary()["max_abs_error"] == {"x": 0.5, "y": 0.5, "z": 1.0, "psi": 0.25}
    # without the reference or the plant, the controller's own errors, as before
    own = MissionMetrics(["controller.e_x", "controller.e_z"])
    own.update(0.0, [-0.125, 0.25])
    assert own.summary()["max_abs_error"] == {"x": 0.125, "z": 0.25}


def test_the_rotor_speeds_are_read_through_what_drives_the_plant_and_its_conversion():
    from cosim.quadrotor.mission import MissionMetrics

    names = ["plant.x", "motor.w1", "motor.w2", "motor.w3", "motor.w4"]  # speeds in rad/s, converted to rpm
    rpm = 30.0 / math.pi
    drivers = {f"plant.omega{k}": (f"motor.w{k}", rpm, 0.0) for k in range(1, 5)}
    m = MissionMetrics(names, drivers=drivers)
    m.update(0.0, [0.0, 100.0, 110.0, 120.0, 130.0])
    m.update(0.001, [0.0, 90.0, 110.0, 120.0, 140.0])
    out = m.summary()
    assert out["rotor_speed_sq_min_rpm2"] == pytest.approx((90.0 * rpm) ** 2, rel=1e-15)
    assert out["rotor_speed_sq_max_rpm2"] == pytest.approx((140.0 * rpm) ** 2, rel=1e-15)
    assert MissionMetrics(names).summary()["rotor_speed_sq_min_rpm2"] is None  # nothing drives the plant's rotors
