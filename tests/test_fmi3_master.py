"""FMI 3.0 FMUs in the master: the hand-written C FMUs passthrough3 and motor3 of examples/c_fmus, alone
and mixed with FMI 2.0 FMUs in one system (types, units, termination, FMU state, reset, the checks)."""

from __future__ import annotations

import zipfile

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from cosim import RunOptions, Session, read_csv, simulate
from cosim.errors import SystemCheckError
from cosim.fmi import inspect_fmu, open_fmu
from cosim.fmi.kinds import kind, shape
from cosim.quadrotor import MISSION, default_system
from cosim.system import Component, Connection, System
from cosim.system.checks import check_system

from .c_fmus import build_c_fmu

STOP = 2.0


@pytest.fixture(scope="module")
def fmus3(tmp_path_factory):
    out = tmp_path_factory.mktemp("fmi3")
    return {n: build_c_fmu(n, out) for n in ("passthrough3", "motor3", "motor", "passthrough", "counter")}


def _columns(folder, *names):
    cols, data = read_csv(folder / "results.csv")
    return data[:, 0], [data[:, cols.index(n)] for n in names]


def _with_motor(built_fmus, motor):
    """The mission with one motor-lag FMU between the controller and the plant."""
    system = default_system(built_fmus)
    system.connections = [c for c in system.connections if not (c.dst == "plant" and c.src == "controller")]
    system.components["motor"] = Component("motor", motor, {"tau": 0.005})
    for k in range(1, 5):
        system.connections += [Connection("controller", f"omega{k}", "motor", f"omega_cmd{k}"),
                               Connection("motor", f"omega{k}", "plant", f"omega{k}")]
    return system


def test_fmi3_types_move_as_the_engine_kinds(fmus3):
    assert validate_fmu(str(fmus3["passthrough3"])) == [] and validate_fmu(str(fmus3["motor3"])) == []
    md = inspect_fmu("p", fmus3["passthrough3"])
    kinds = {v.name: (kind(v), v.type) for v in md.modelVariables}
    assert kinds["y"] == ("Real", "Float64") and kinds["yf"] == ("Real", "Float32")
    assert kinds["yi"] == ("Integer", "Int32") and kinds["yb"] == ("Boolean", "Boolean")
    assert kinds["ys"] == ("String", "String")
    assert {u.variable.name: [d.name for d in u.dependencies] for u in md.outputs}["yb"] == ["ub"]
    assert not md.coSimulation.canGetAndSetFMUstate
    assert inspect_fmu("m", fmus3["motor3"]).coSimulation.canGetAndSetFMUstate


def test_an_fmi3_motor_in_the_fmi2_mission_equals_the_fmi2_motor(built_fmus, fmus3, tmp_path):
    runs = {}
    for name in ("motor", "motor3"):
        s = simulate(_with_motor(built_fmus, fmus3[name]), tmp_path / name,
                     RunOptions(stop=STOP, step=1e-3, observers=(MISSION,)))
        assert s["status"] == "completed", s["message"]
        runs[name] = _columns(tmp_path / name, "plant.x", "plant.y", "plant.z", "motor.omega1")[1]
    # the same exact exponential step in both: the FMI version changes nothing in the results
    for a, b in zip(runs["motor"], runs["motor3"], strict=True):
        assert float(np.max(np.abs(a - b))) <= 1e-12
    assert float(np.ptp(runs["motor3"][3])) > 1.0  # the rotors did move


def test_every_scalar_type_passes_through_fmi3_between_fmi2_counters(fmus3, tmp_path):
    comps = {"a": Component("a", fmus3["counter"]), "p": Component("p", fmus3["passthrough3"]),
             "b": Component("b", fmus3["counter"]), "q": Component("q", fmus3["passthrough3"])}
    conns = [Connection("a", "n", "p", "ui"), Connection("a", "even", "p", "ub"), Connection("a", "parity", "p", "us"),
             Connection("p", "yi", "b", "m"), Connection("p", "yb", "b", "b"), Connection("p", "ys", "b", "said"),
             Connection("b", "echo", "q", "uf"), Connection("b", "heard", "q", "u")]
    system = System("mixed", comps, conns, 0.0, 1.0, 0.1)
    s = simulate(system, tmp_path / "run", RunOptions(output_interval=0.1))
    assert s["status"] == "completed", s["message"]
    _, (echo, heard, yf, y) = _columns(tmp_path / "run", "b.echo", "b.heard", "q.yf", "q.y")
    # by hand (Gauss-Seidel, no lag): after step k, a has n = k, even = (k % 2 == 0), parity "even" or
    # "odd"; b gets them through p (Int32, Boolean, String) and echoes n + even and the word's length
    assert list(echo) == [float(k + (k % 2 == 0)) for k in range(11)]
    assert list(heard) == [float(len("even" if k % 2 == 0 else "odd")) for k in range(11)]
    assert list(yf) == list(echo) and list(y) == list(heard)  # Float32 and Float64 on the way back


def test_an_fmu_that_asks_to_terminate_ends_the_run_and_keeps_the_results(fmus3, tmp_path):
    comps = {"a": Component("a", fmus3["counter"]), "p": Component("p", fmus3["passthrough3"], {"terminate_at": 0.55}),
             "b": Component("b", fmus3["counter"])}
    system = System("stops", comps, [Connection("a", "n", "p", "ui"), Connection("p", "yi", "b", "m")], 0.0, 1.0, 0.1)
    s = simulate(system, tmp_path / "run", RunOptions(output_interval=0.1))
    assert s["status"] == "terminated" and s["failed_component"] == "p" and s["t_end"] == pytest.approx(0.6)
    assert s["message"].startswith("p: asked to end the simulation (terminateSimulation of fmi3DoStep) at t = 0.6 s")
    assert "reached terminate_at = 0.55 s" in s["message"]
    # the last row is the time p reached, with p's outputs there; b, after it in the order, had not stepped
    t, (yi, echo) = _columns(tmp_path / "run", "p.yi", "b.echo")
    assert t[-1] == pytest.approx(0.6) and list(yi) == [float(k) for k in range(7)]
    assert list(echo) == [float(k) for k in range(6)] + [5.0]


def test_a_stateless_fmi3_fmu_is_refused_for_rollback_by_name(fmus3, tmp_path):
    comps = {"a": Component("a", fmus3["motor3"]), "p": Component("p", fmus3["passthrough3"])}
    system = System("s", comps, [Connection("a", "omega1", "p", "u")], 0.0, 1.0, 0.1)
    with pytest.raises(ValueError, match=r"canGetAndSetFMUState in FMI 3.0.*: p \("):
        simulate(system, tmp_path / "run", RunOptions(tolerance=1e-6, min_step=1e-3, max_step=0.1))


def test_rollback_through_fmi3_state_equals_the_half_step(built_fmus, fmus3, tmp_path):
    system = _with_motor(built_fmus, fmus3["motor3"])
    # a tolerance that accepts every step: each step is taken whole, put back with fmi3SetFMUState, and
    # taken again as two halves, which must give the fixed-step run at the half step bit for bit
    ctl = simulate(system, tmp_path / "ctl", RunOptions(stop=0.5, step=2e-3, tolerance=1e9, min_step=1e-3,
                                                         max_step=2e-3, output_interval=0.01))
    fixed = simulate(system, tmp_path / "fixed", RunOptions(stop=0.5, step=1e-3, output_interval=0.01))
    assert ctl["status"] == fixed["status"] == "completed", ctl["message"]
    assert (tmp_path / "ctl" / "results.csv").read_bytes() == (tmp_path / "fixed" / "results.csv").read_bytes()
    assert ctl["step_control"]["steps_rejected"] == 0 and ctl["step_control"]["steps_taken"] == 250


def test_a_session_resets_the_fmi3_motor_and_instantiates_the_pass_through_again(fmus3, tmp_path):
    comps = {"m": Component("m", fmus3["motor3"]), "p": Component("p", fmus3["passthrough3"])}
    system = System("s", comps, [Connection("m", "omega1", "p", "u")], 0.0, 0.2, 1e-3)
    session = Session(system)
    try:
        first = session.run(tmp_path / "1", RunOptions(output_interval=0.01), {"m.omega_cmd1": 1000.0})
        second = session.run(tmp_path / "2", RunOptions(output_interval=0.01), {"m.omega_cmd1": 1000.0})
    finally:
        session.close()
    assert first["status"] == second["status"] == "completed"
    assert (tmp_path / "1" / "results.csv").read_bytes() == (tmp_path / "2" / "results.csv").read_bytes()
    _, (y,) = _columns(tmp_path / "1", "p.y")
    assert y[-1] == pytest.approx(1000.0)  # omega1 settles on the command, as the motor's equilibrium


def test_checks_apply_across_fmi_versions(built_fmus, fmus3):
    # an algebraic loop through an FMI 3.0 and an FMI 2.0 pass-through
    comps = {"p": Component("p", fmus3["passthrough3"]), "f": Component("f", fmus3["passthrough"])}
    loop = System("loop", comps, [Connection("p", "y", "f", "u"), Connection("f", "y", "p", "u")], 0.0, 1.0, 0.1)
    mds = {n: inspect_fmu(n, c.source) for n, c in loop.components.items()}
    assert any("algebraic loop" in str(p) for p in check_system(loop, mds))
    # types: an FMI 3.0 Boolean cannot drive an FMI 2.0 Real; units: rpm to a unitless FMI 3.0 input warns
    system = _with_motor(built_fmus, fmus3["motor3"])
    system.components["p"] = Component("p", fmus3["passthrough3"])
    system.connections += [Connection("p", "yb", "controller", "z_d"), Connection("motor", "omega2", "p", "u")]
    mds = {n: inspect_fmu(n, c.source) for n, c in system.components.items()}
    text = [str(p) for p in check_system(system, mds)]
    assert "error: controller.z_d: type mismatch in p.yb -> controller.z_d: Boolean to Real" in text
    assert "warning: p.u: motor.omega2 -> p.u: rpm to no unit: connected as is" in text


def test_an_fmi3_array_connected_to_a_scalar_is_refused_naming_both_ends(fmus3, tmp_path):
    arrays = tmp_path / "arrays.fmu"
    with zipfile.ZipFile(fmus3["passthrough3"]) as src, zipfile.ZipFile(arrays, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                array = (b'    <Float64 name="yv" valueReference="12" causality="output" variability="continuous">'
                         b'<Dimension start="3"/></Float64>\n')
                data = data.replace(b"  </ModelVariables>", array + b"  </ModelVariables>")
            dst.writestr(item, data)
    comps = {"p": Component("p", arrays), "f": Component("f", fmus3["passthrough"])}
    system = System("arrays", comps, [Connection("p", "yv", "f", "u")], 0.0, 1.0, 0.1)
    with pytest.raises(SystemCheckError, match=r"f\.u: cannot connect p\.yv -> f\.u: p\.yv is an array of "
                                               r"dimensions 3, f\.u a scalar"):
        simulate(system, tmp_path / "run", RunOptions(output_interval=0.1))
    comp = open_fmu("p", arrays)
    assert kind(comp.variables["yv"]) == "Real" and shape(comp.variables["yv"]) == (3,)
