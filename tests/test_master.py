"""The co-simulation master: accuracy against the monolithic reference, libcosim cross-check,
swapping in FMUs that pythonfmu did not make, failures and interruptions."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from cosim import RunOptions, read_csv, read_ssp, simulate, write_ssp
from cosim.quadrotor import MISSION, default_system, quadrotor_system
from cosim.quadrotor.plots import plot_run
from cosim.system import Component, Connection

HOSTS = Path(__file__).resolve().parent / "hosts"


def positions(path: Path) -> tuple[np.ndarray, np.ndarray]:
    names, data = read_csv(path)
    return data[:, 0], data[:, [names.index(f"plant.{a}") for a in "xyz"]]


@pytest.fixture(scope="module")
def reference(mission_reference):
    """The continuous-time closed loop (RK4 at 1 ms, 8 µm from DOP853: docs/cosimulation.md)."""
    return positions(mission_reference[1] / "results.csv")


@pytest.mark.slow
def test_mission_matches_the_continuous_reference_within_a_millimetre(built_fmus, reference, tmp_path):
    s = simulate(default_system(built_fmus), tmp_path, RunOptions(step=1e-3, observers=(MISSION,)))
    assert s["status"] == "completed" and s["steps"] == 70000 and s["t_end"] == 70.0
    t, pos = positions(tmp_path / "results.csv")
    t_ref, pos_ref = reference
    np.testing.assert_array_equal(t, t_ref)
    assert np.max(np.abs(pos - pos_ref)) < 1e-3  # at every sample (every 10 ms)
    err = s["mission"]["max_abs_error"]
    assert err["x"] <= 0.05 and err["y"] <= 0.23 and err["z"] <= 0.02 and s["mission"]["clipped_samples"] == 0
    for key in ("algorithm", "step", "steps", "fmus", "wall_time_s"):
        assert key in s
    assert {"max_tilt_deg", "rotor_speed_sq_min_rpm2", "metric_samples"} <= set(s["mission"])
    assert json.loads((tmp_path / "summary.json").read_text())["status"] == "completed"


def test_jacobi_agrees_with_libcosim(built_fmus, tmp_path):
    ssp = write_ssp(quadrotor_system(built_fmus), tmp_path / "quadrotor.ssp")
    system, extracted = read_ssp(ssp)
    try:
        ours = simulate(system, tmp_path / "jacobi", RunOptions(stop=10.0, step=1e-3, algorithm="jacobi"))
    finally:
        import shutil

        shutil.rmtree(extracted)
    assert ours["status"] == "completed"
    proc = subprocess.run([sys.executable, str(HOSTS / "libcosim_ssp.py"), str(ssp), "10", "0.001", "0.5"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    theirs = np.array(json.loads(proc.stdout.strip().splitlines()[-1]))
    t, pos = positions(tmp_path / "jacobi" / "results.csv")
    idx = [int(np.argmin(np.abs(t - ti))) for ti in theirs[:, 0]]
    assert len(theirs) == 20 and np.allclose(t[idx], theirs[:, 0])
    assert np.max(np.abs(pos[idx] - theirs[:, 1:])) < 1e-6


def test_gauss_seidel_and_jacobi_differ_by_the_delay_only(built_fmus, tmp_path):
    runs = {}
    for alg in ("gauss-seidel", "jacobi"):
        s = simulate(default_system(built_fmus), tmp_path / alg, RunOptions(stop=12.0, step=1e-3, algorithm=alg))
        assert s["status"] == "completed"
        runs[alg] = positions(tmp_path / alg / "results.csv")[1]
    diff = np.max(np.abs(runs["gauss-seidel"] - runs["jacobi"]))
    assert 0.0 < diff < 1e-3


def _with_motor(fmus, motor, tau):
    system = default_system(fmus)
    system.components["motor"] = Component("motor", motor, {"tau": tau})
    system.connections = [c for c in system.connections if not (c.dst == "plant" and c.src == "controller")]
    system.connections += [Connection("controller", f"omega{k}", "motor", f"omega_cmd{k}") for k in range(1, 5)]
    system.connections += [Connection("motor", f"omega{k}", "plant", f"omega{k}") for k in range(1, 5)]
    return system


def test_a_c_fmu_inserted_between_controller_and_plant(built_fmus, c_fmus, tmp_path):
    """First-order rotor dynamics written in C (no pythonfmu), inserted through an SSP file."""
    ssp = write_ssp(_with_motor(built_fmus, c_fmus["motor"], 0.01), tmp_path / "motor.ssp")
    proc = subprocess.run([sys.executable, "-m", "cosim", "simulate", str(ssp), "--stop", "20", "--quiet",
                           "--no-plots", "--out", str(tmp_path / "out")], capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["status"] == "completed" and set(s["fmus"]) == {"trajectory", "wind", "plant", "controller", "motor"}
    err = s["mission"]["max_abs_error"]
    assert err["x"] < 0.05 and err["y"] < 0.23 and err["z"] < 0.02
    names, data = read_csv(tmp_path / "out" / "results.csv")
    cmd, actual = data[:, names.index("controller.omega1")], data[:, names.index("motor.omega1")]
    assert 0.0 < np.max(np.abs(cmd - actual)) < 50.0  # the motor lags the command


def test_too_slow_motors_make_the_loop_diverge(built_fmus, c_fmus, tmp_path):
    s = simulate(_with_motor(built_fmus, c_fmus["motor"], 0.02), tmp_path,
                 RunOptions(stop=30.0, step=1e-3, observers=(MISSION,)))
    assert s["status"] == "diverged" and "tilt" in s["message"]
    _, data = read_csv(tmp_path / "results.csv")
    assert data[-1, 0] == pytest.approx(s["t_end"])


def test_swapping_a_component_by_file(built_fmus, tmp_path):
    import shutil

    other = tmp_path / "elsewhere" / "controller.fmu"
    other.parent.mkdir()
    shutil.copy(built_fmus["controller"], other)
    s = simulate(default_system(built_fmus).with_fmu("controller", other), tmp_path / "run",
                 RunOptions(stop=1.0, step=1e-3))
    assert s["status"] == "completed" and s["fmus"]["controller"] == str(other)


def _with_fault(fmus, fault, mode, fail_at=0.5):
    system = default_system(fmus)
    system.components["fault"] = Component("fault", fault, {"mode": float(mode), "fail_at": fail_at})
    system.connections.append(Connection("plant", "z", "fault", "u"))
    return system


@pytest.mark.parametrize(("mode", "status", "text"), [
    (1, "discarded", "fault: fmi2DoStep returned discard at t = 0.5 s: step from t = 0.5 s discarded on purpose"),
    (2, "error", "fault: fmi2DoStep returned error at t = 0.5 s: step from t = 0.5 s failed on purpose"),
    (3, "diverged", "non-finite value at t = 0.501 s: fault.y"),
])
def test_a_failing_fmu_ends_the_run_with_its_reason_and_keeps_the_results(built_fmus, c_fmus, tmp_path,
                                                                          mode, status, text):
    s = simulate(_with_fault(built_fmus, c_fmus["fault"], mode), tmp_path, RunOptions(stop=2.0, step=1e-3))
    assert s["status"] == status and text in s["message"]
    assert s["failed_component"] == "fault"
    _, data = read_csv(tmp_path / "results.csv")
    assert data[-1, 0] == pytest.approx(0.5 if mode != 3 else 0.501)
    assert json.loads((tmp_path / "summary.json").read_text())["status"] == status


def test_interrupted_run_says_so_and_keeps_the_results(built_fmus, tmp_path):
    fmu_dir = built_fmus["plant"].parent
    proc = subprocess.Popen([sys.executable, "-m", "cosim", "simulate", "--fmu-dir", str(fmu_dir), "--quiet",
                             "--no-plots", "--out", str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    deadline = time.time() + 120
    while time.time() < deadline and not (tmp_path / "results.csv").exists():
        time.sleep(0.1)
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["status"] == "interrupted" and 0 < s["t_end"] < 70
    _, data = read_csv(tmp_path / "results.csv")
    assert data[-1, 0] == pytest.approx(s["t_end"], abs=0.011)


def test_transfers_follow_the_connections_whatever_their_order(built_fmus, tmp_path):
    # rotor speeds 1 and 2 crossed and the connection list reversed: the batched copies between
    # the ports must still deliver each output to the input it is connected to
    system = default_system(built_fmus)
    swap = {"omega1": "omega2", "omega2": "omega1"}
    system.connections = [Connection(c.src, c.src_var, c.dst, swap.get(c.dst_var, c.dst_var)) if c.dst == "plant"
                          else c for c in reversed(system.connections)]
    record = ["controller.omega1", "controller.omega2", "controller.omega3", "plant.omega1", "plant.omega2",
              "plant.omega3", "trajectory.z_d", "controller.z_d", "plant.z", "controller.z"]
    s = simulate(system, tmp_path, RunOptions(stop=0.05, step=1e-3, output_interval=1e-3, record=record))
    assert s["status"] == "completed", s["message"]
    names, data = read_csv(tmp_path / "results.csv")
    col = {n: data[:, names.index(n)] for n in record}
    # Gauss-Seidel: the plant steps with the controller's outputs of the previous step
    for dst, src in (("plant.omega1", "controller.omega2"), ("plant.omega2", "controller.omega1"),
                     ("plant.omega3", "controller.omega3")):
        np.testing.assert_allclose(col[dst][1:], col[src][:-1], rtol=1e-11)
    np.testing.assert_allclose(col["controller.z_d"], col["trajectory.z_d"], rtol=1e-11)
    np.testing.assert_allclose(col["controller.z"], col["plant.z"], rtol=1e-11, atol=1e-15)


def test_status_and_metrics_do_not_depend_on_what_is_recorded(built_fmus, c_fmus, tmp_path):
    """The guards and metrics read every output; --record only chooses the columns of results.csv."""
    runs = {}
    for label, record in (("all", None), ("one", ["controller.omega1"])):
        s = simulate(default_system(built_fmus), tmp_path / label,
                     RunOptions(stop=2.0, step=1e-3, record=record, observers=(MISSION,)))
        runs[label] = s
    assert runs["one"]["mission"] == runs["all"]["mission"]
    assert runs["one"]["mission"]["metric_samples"] == 2001
    assert runs["one"]["mission"]["max_abs_error"] == runs["all"]["mission"]["max_abs_error"]
    assert runs["one"]["mission"]["max_tilt_deg"] == runs["all"]["mission"]["max_tilt_deg"]
    names, data = read_csv(tmp_path / "one" / "results.csv")
    assert names == ["time", "controller.omega1"] and data.shape == (201, 2)
    diverging = default_system(built_fmus)
    diverging.components["controller"].parameters["m"] = 1e30  # a controller that believes in a huge mass
    for label, record in (("all-div", None), ("one-div", ["controller.omega1"])):
        s = simulate(diverging, tmp_path / label,
                     RunOptions(stop=2.0, step=1e-3, record=record, observers=(MISSION,)))
        runs[label] = s
    assert runs["all-div"]["status"] == runs["one-div"]["status"] == "diverged"
    assert runs["all-div"]["message"] == runs["one-div"]["message"]
    assert runs["all-div"]["t_end"] == runs["one-div"]["t_end"]


def test_the_non_finite_guard_covers_outputs_that_are_not_recorded(built_fmus, c_fmus, tmp_path):
    """A NaN on an output nobody records, nor any observer reads, still ends the run, naming it."""
    s = simulate(_with_fault(built_fmus, c_fmus["fault"], 3), tmp_path,
                 RunOptions(stop=2.0, step=1e-3, record=["controller.omega1"]))
    assert s["status"] == "diverged" and "non-finite value at t = 0.501 s: fault.y" in s["message"]
    assert s["failed_component"] == "fault" and "mission" not in s  # no observer was asked for


def test_observers_names_may_not_clash(built_fmus, tmp_path):
    with pytest.raises(ValueError, match="observer names"):
        simulate(default_system(built_fmus), tmp_path, RunOptions(stop=0.01, step=1e-3, observers=(MISSION, MISSION)))


def test_the_rotor_metrics_are_the_squared_speeds_the_plant_gets(built_fmus, c_fmus, tmp_path):
    """Read from what drives plant.omega1..4: here a motor model between the controller and the plant, whose
    lagging speeds the metrics follow, not the controller's commands; without it, the controller's speeds, whose
    squares are its omega_sq to rounding (what the metrics read before, from the controller's omega_sq)."""
    every_step = RunOptions(stop=2.0, step=1e-3, output_interval=1e-3, observers=(MISSION,))
    for name, system, source in (("motor", _with_motor(built_fmus, c_fmus["motor"], 0.01), "motor.omega"),
                                 ("direct", default_system(built_fmus), "controller.omega")):
        s = simulate(system, tmp_path / name, every_step)
        names, data = read_csv(tmp_path / name / "results.csv")
        squares = np.column_stack([data[:, names.index(f"{source}{k}")] ** 2 for k in range(1, 5)])
        m = s["mission"]
        assert m["rotor_speed_inputs"] == {f"plant.omega{k}": {"from": f"{source}{k}", "factor": 1.0, "offset": 0.0}
                                           for k in range(1, 5)}
        assert "rotors.png" in {p.name for p in plot_run(tmp_path / name / "results.csv", tmp_path / name)}
        assert m["rotor_speed_sq_min_rpm2"] == pytest.approx(squares.min(), rel=1e-10)  # results.csv: 12 digits
        assert m["rotor_speed_sq_max_rpm2"] == pytest.approx(squares.max(), rel=1e-10)
        mixer = np.column_stack([data[:, names.index(f"controller.omega_sq{k}")] for k in range(1, 5)])
        if name == "direct":
            assert m["rotor_speed_sq_min_rpm2"] == pytest.approx(mixer.min(), rel=1e-10)
        else:  # the motor lags: the plant gets other speeds than the controller asks
            assert m["rotor_speed_sq_max_rpm2"] != pytest.approx(mixer.max(), rel=1e-6), (m, mixer.max())


def test_simulate_returns_a_run_with_the_columns_sections_and_figures_of_the_command_line(built_fmus, tmp_path):
    from cosim import Run

    run = simulate(default_system(built_fmus), tmp_path / "api", RunOptions(stop=1.0, observers=(MISSION,)))
    assert isinstance(run, Run) and run["status"] == "completed"
    assert json.loads((tmp_path / "api" / "summary.json").read_text()) == json.loads(json.dumps(run))  # keys as ever
    names, data = read_csv(run.results)
    np.testing.assert_array_equal(run.column("plant.z"), data[:, names.index("plant.z")])
    assert run.time[-1] == pytest.approx(1.0) and run.mission.max_tilt_deg == run["mission"]["max_tilt_deg"]
    drawn = run.plot()
    cli = subprocess.run([sys.executable, "-m", "cosim", "simulate", "--stop", "1", "--quiet", "--fmu-dir",
                          str(built_fmus["plant"].parent), "--out", str(tmp_path / "cli")],
                         capture_output=True, text=True, timeout=600)
    assert cli.returncode == 0, cli.stderr[-2000:]
    assert sorted(p.name for p in drawn) == sorted(p.name for p in (tmp_path / "cli").glob("*.png")) != []
    assert all(p.parent == run.folder and p.stat().st_size > 10_000 for p in drawn)
    assert [p.name for p in plot_run(run.folder)] == [p.name for p in drawn]  # a run's folder, as its results
