"""FMUs this project did not write, in the loop: no units, other units, linear transformations,
Integer and Boolean connections. The FMUs are the hand-written C ones of examples/c_fmus."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim import GENERIC_FIELDS, RunOptions, read_csv, read_ssp, simulate, write_ssp
from cosim.fmi import inspect_fmu
from cosim.quadrotor import MISSION, default_system
from cosim.quadrotor.plots import plot_run
from cosim.system import Component, Connection, System
from cosim.system.checks import check_system

from .c_fmus import build_c_fmu

STOP = 3.0


@pytest.fixture(scope="module")
def foreign(tmp_path_factory):
    out = tmp_path_factory.mktemp("foreign")
    return {n: build_c_fmu(n, out) for n in ("passthrough", "motor", "motor_rads", "counter")}


def _columns(summary_dir, *names):
    cols, data = read_csv(summary_dir / "results.csv")
    return data[:, 0], [data[:, cols.index(n)] for n in names]


def _between(fmus, fmu, name, inputs, outputs, params=None, n=4):
    """The mission with component ``name`` (or ``name1..4``, one per rotor) between controller and plant."""
    system = default_system(fmus)
    system.connections = [c for c in system.connections if not (c.dst == "plant" and c.src == "controller")]
    if n == 1:
        system.components[name] = Component(name, fmu, dict(params or {}))
        for k in range(1, 5):
            system.connections += [Connection("controller", f"omega{k}", name, inputs(k)),
                                   Connection(name, outputs(k), "plant", f"omega{k}")]
        return system
    for k in range(1, 5):
        system.components[f"{name}{k}"] = Component(f"{name}{k}", fmu, dict(params or {}))
        system.connections += [Connection("controller", f"omega{k}", f"{name}{k}", inputs(k)),
                               Connection(f"{name}{k}", outputs(k), "plant", f"omega{k}")]
    return system


def _fly(system, out):
    s = simulate(system, out, RunOptions(stop=STOP, step=1e-3, observers=(MISSION,)))
    assert s["status"] == "completed", s["message"]
    return s


def test_a_unitless_pass_through_per_rotor_leaves_the_mission_unchanged(built_fmus, foreign, tmp_path):
    direct = _fly(default_system(built_fmus), tmp_path / "direct")
    through = _fly(_between(built_fmus, foreign["passthrough"], "ft", lambda k: "u", lambda k: "y"), tmp_path / "ft")
    _, a = _columns(tmp_path / "direct", "plant.x", "plant.y", "plant.z", "controller.omega1")
    _, b = _columns(tmp_path / "ft", "plant.x", "plant.y", "plant.z", "controller.omega1")
    assert max(float(np.max(np.abs(p - q))) for p, q in zip(a, b, strict=True)) <= 1e-12
    # one warning line per connection with one side unitless, and the run goes on
    assert len(through["warnings"]) == 8 and direct["warnings"] == []
    assert "warning: ft1.u: controller.omega1 -> ft1.u: rpm to no unit: connected as is" in through["warnings"]
    assert "warning: plant.omega1: ft1.y -> plant.omega1: no unit to rpm: connected as is" in through["warnings"]


def test_connector_units_in_the_system_replace_a_missing_fmu_unit(built_fmus, foreign, tmp_path):
    system = _between(built_fmus, foreign["passthrough"], "ft", lambda k: "u", lambda k: "y")
    for k in range(1, 5):
        system.connector_units[(f"ft{k}", "u")] = system.connector_units[(f"ft{k}", "y")] = "rpm"
    mds = {n: inspect_fmu(n, c.source) for n, c in system.components.items()}
    assert [p for p in check_system(system, mds) if p.level != "note"] == []  # no unit warning any more
    back, extracted = read_ssp(write_ssp(system, tmp_path / "ft.ssp"))  # written back and read again
    try:
        assert back.connector_units[("ft1", "u")] == "rpm"
        assert [p for p in check_system(back, mds) if p.level != "note"] == []
    finally:
        import shutil

        shutil.rmtree(extracted)


def test_a_rad_per_second_motor_drives_the_rpm_plant_through_conversions(built_fmus, foreign, tmp_path):
    tau = {"tau": 0.02}
    rpm = _between(built_fmus, foreign["motor"], "motor", lambda k: f"omega_cmd{k}", lambda k: f"omega{k}", tau, n=1)
    rads = _between(built_fmus, foreign["motor_rads"], "motor", lambda k: f"omega_cmd{k}", lambda k: f"omega{k}", tau,
                    n=1)
    _fly(rpm, tmp_path / "rpm")
    s = _fly(rads, tmp_path / "rads")
    _, a = _columns(tmp_path / "rpm", "plant.x", "plant.z", "plant.phi")
    _, b = _columns(tmp_path / "rads", "plant.x", "plant.z", "plant.phi")
    # rpm -> rad/s -> rpm: the two factors are exact inverses up to rounding
    assert max(float(np.max(np.abs(p - q))) for p, q in zip(a, b, strict=True)) <= 1e-9
    _, (w,) = _columns(tmp_path / "rads", "motor.omega1")
    assert w[0] == pytest.approx(1254.8965016901793 * math.pi / 30, rel=1e-11)  # in rad/s (results keep 12 digits)
    notes = s["notes"]
    assert "note: motor.omega_cmd1: controller.omega1 -> motor.omega_cmd1: converted from rpm to rad/s " \
           "(x 0.10471975512)" in notes
    assert "note: plant.omega1: motor.omega1 -> plant.omega1: converted from rad/s to rpm (x 9.54929658551)" in notes
    assert s["warnings"] == []


def test_different_dimensions_are_refused(built_fmus, foreign):
    system = default_system(built_fmus)
    system.components["motor"] = Component("motor", foreign["motor_rads"])
    system.connections.append(Connection("plant", "z", "motor", "omega_cmd1"))
    mds = {n: inspect_fmu(n, c.source) for n, c in system.components.items()}
    errors = [str(p) for p in check_system(system, mds) if p.level == "error"]
    assert errors == ["error: motor.omega_cmd1: unit mismatch in plant.z -> motor.omega_cmd1: m to rad/s: "
                      "different dimensions"]


def test_a_linear_transformation_on_a_connection(built_fmus, tmp_path):
    system = default_system(built_fmus)
    system.connections = [Connection(c.src, c.src_var, c.dst, c.dst_var, transform=(1.0, 1.0))
                          if c.dst_var == "z_d" else c for c in system.connections]
    s = _fly(system, tmp_path / "lt")
    assert "note: controller.z_d: trajectory.z_d -> controller.z_d: linear transformation dst = 1 * src + 1 (m to m)" \
        in s["notes"]
    _, (e_z, z, z_d) = _columns(tmp_path / "lt", "controller.e_z", "plant.z", "trajectory.z_d")
    # the controller sees the reference 1 m higher (to the 12 digits results.csv keeps)
    assert np.max(np.abs(e_z + z - (z_d + 1.0))) < 1e-10
    back, extracted = read_ssp(write_ssp(system, tmp_path / "lt.ssp"))
    try:
        assert [c.transform for c in back.connections if c.dst_var == "z_d"] == [(1.0, 1.0)]
    finally:
        import shutil

        shutil.rmtree(extracted)


def test_integer_boolean_and_string_connections(foreign, tmp_path):
    comps = {n: Component(n, foreign["counter"]) for n in ("a", "b")}
    system = System("counters", comps, [Connection("a", "n", "b", "m"), Connection("a", "even", "b", "b"),
                                        Connection("a", "parity", "b", "said")], 0.0, 1.0, 0.1)
    for algorithm, lag in (("gauss-seidel", 0), ("jacobi", 1)):
        s = simulate(system, tmp_path / algorithm, RunOptions(algorithm=algorithm, output_interval=0.1,
                                                              observers=(MISSION,)))
        assert s["status"] == "completed", s["message"]
        # the engine's generic facts, and nothing else: the mission's observer does not attach here
        assert {"status", "message", "t_end", "steps", "rows", "fmus", "parameters", "wall_time_s"} <= set(s)
        assert set(s) <= set(GENERIC_FIELDS)
        t, (echo, heard) = _columns(tmp_path / algorithm, "b.echo", "b.heard")
        # by hand: after step k, a has n = k, even = (k % 2 == 0) and parity "even" or "odd"; b echoes
        # n + even and the length of the word, a step later in Jacobi
        steps = [max(k - lag, 0) for k in range(11)]
        assert list(echo) == [float(n + (n % 2 == 0)) for n in steps], algorithm
        assert list(heard) == [float(len("even" if n % 2 == 0 else "odd")) for n in steps], algorithm
        assert t[-1] == pytest.approx(1.0)
    # a system the mission's plots know nothing about gets one figure per component
    written = plot_run(tmp_path / "jacobi" / "results.csv", tmp_path / "jacobi")
    assert sorted(p.name for p in written) == ["signals_a.png", "signals_b.png"]
    assert all(p.stat().st_size > 5_000 for p in written)


def test_an_integer_cannot_drive_a_real(built_fmus, foreign):
    system = default_system(built_fmus)
    system.components["k"] = Component("k", foreign["counter"])
    system.connections.append(Connection("k", "n", "controller", "z_d"))
    mds = {n: inspect_fmu(n, c.source) for n, c in system.components.items()}
    assert "error: controller.z_d: type mismatch in k.n -> controller.z_d: Integer to Real" in [
        str(p) for p in check_system(system, mds)]


def test_unit_conversions_from_their_definitions():
    from cosim.system.units import Unit, connection_scale

    kelvin = Unit("K", (0, 0, 0, 0, 1, 0, 0, 0))
    celsius = Unit("degC", (0, 0, 0, 0, 1, 0, 0, 0), 1.0, 273.15)
    deg = Unit("deg", (0, 0, 0, 0, 0, 0, 0, 1), math.pi / 180)
    rad = Unit("rad", (0, 0, 0, 0, 0, 0, 0, 1))
    to_k = connection_scale(celsius, kelvin)
    assert to_k.kind == "convert" and to_k.factor == 1.0 and to_k.offset == pytest.approx(273.15)
    back = connection_scale(kelvin, celsius)
    assert back.factor * 300.0 + back.offset == pytest.approx(26.85)  # 300 K is 26.85 degC
    assert connection_scale(deg, rad).factor == pytest.approx(math.pi / 180)
    assert connection_scale(deg, kelvin).text == "deg to K: different dimensions"
    assert connection_scale(Unit("furlong"), rad).text == "furlong to rad: no definition to convert by"
    assert connection_scale(Unit("furlong"), Unit("furlong")).kind == "same"
