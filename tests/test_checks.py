"""Checks before the first step, the dependency order, and bad FMU files."""

from __future__ import annotations

import zipfile
from pathlib import Path
from types import SimpleNamespace

import pytest

from cosim.errors import FmuLoadError
from cosim.fmi import inspect_fmu
from cosim.quadrotor import default_system
from cosim.system import Component, Connection, System
from cosim.system.checks import check_system
from cosim.system.graph import algebraic_loop, init_order, loops, step_order


@pytest.fixture(scope="module")
def mds(built_fmus):
    return {n: inspect_fmu(n, p) for n, p in built_fmus.items()}


def messages(system, mds):
    return [str(p) for p in check_system(system, mds)]


def assert_found(expect, system, mds):
    got = messages(system, mds)
    assert any(expect in m for m in got), got


def test_the_default_system_is_clean(built_fmus, mds):
    assert messages(default_system(built_fmus), mds) == []


@pytest.mark.parametrize(("change", "expect"), [
    (Connection("rotor", "x", "controller", "x"), "error: rotor.x: unknown component in connection rotor.x -> "
                                                  "controller.x (components: trajectory, wind, plant, controller)"),
    (Connection("plant", "altitude", "controller", "z"), "error: plant.altitude: no such variable (source of "
                                                         "connection plant.altitude -> controller.z)"),
    (Connection("controller", "x", "plant", "omega1"), "error: controller.x: connection controller.x -> plant.omega1 "
                                                       "starts at a variable of causality input"),
    (Connection("plant", "x", "controller", "e_x"), "error: controller.e_x: connection plant.x -> controller.e_x "
                                                    "ends at a variable of causality output"),
    (Connection("plant", "phi", "controller", "y"), "error: controller.y: unit mismatch in plant.phi -> "
                                                    "controller.y: rad to m: different dimensions"),
    (Connection("trajectory", "x_d", "controller", "x"), "error: controller.x: input driven by two sources: "
                                                         "plant.x -> controller.x and trajectory.x_d -> controller.x"),
])
def test_connection_problems_name_the_component_and_variable(built_fmus, mds, change, expect):
    system = default_system(built_fmus)
    system.connections.append(change)
    assert_found(expect, system, mds)


def test_unconnected_input_is_a_warning(built_fmus, mds):
    system = default_system(built_fmus)
    system.connections = [c for c in system.connections if c.dst_var != "psi_d"]
    assert messages(system, mds) == ["warning: controller.psi_d: input not connected; it keeps its start value 0.0"]


@pytest.mark.parametrize(("comp", "name", "value", "expect"), [
    ("plant", "mass", "1", "error: plant.mass: no such parameter; did you mean plant.m"),  # m: "vehicle mass"
    ("controller", "gama1", "1", "error: controller.gama1: no such parameter; did you mean controller.Gamma1"),
    ("plant", "m", "heavy", "error: plant.m: value 'heavy' is not a number"),
    ("plant", "m", "-0.8", "error: plant.m: value -0.8 kg is invalid: expected >= 0 kg"),
    ("plant", "m", "nan", "error: plant.m: value nan kg is invalid: expected a finite number"),
    ("plant", "flap_on", "maybe", "error: plant.flap_on: value 'maybe' is not a boolean (true/false)"),
    ("plant", "x", "1", "error: plant.x: cannot be set: its causality is output"),
])
def test_parameter_problems(built_fmus, mds, comp, name, value, expect):
    system = default_system(built_fmus)
    system.components[comp].parameters[name] = value
    assert_found(expect, system, mds)


def _fake(name, inputs, outputs, feedthrough):
    ins = [SimpleNamespace(name=i, causality="input", type="Real", unit=None, start="0") for i in inputs]
    outs = [SimpleNamespace(name=o, causality="output", type="Real", unit=None, start=None) for o in outputs]
    deps = [SimpleNamespace(variable=o, dependencies=list(ins) if feedthrough else [], dependenciesKind=None)
            for o in outs]
    return SimpleNamespace(modelVariables=ins + outs, outputs=deps, initialUnknowns=deps, unitDefinitions=[])


def test_an_algebraic_loop_is_named_with_its_path_and_how_it_is_solved():
    mds = {"a": _fake("a", ["u"], ["y"], True), "b": _fake("b", ["u"], ["y"], True)}
    system = System("loop", {"a": Component("a", Path("a.fmu")), "b": Component("b", Path("b.fmu"))},
                    [Connection("a", "y", "b", "u"), Connection("b", "y", "a", "u")])
    assert algebraic_loop(system, mds) == ["a.u", "a.y", "b.u", "b.y"]
    assert_found("note: a: algebraic loop a.u -> a.y -> b.u -> b.y -> a.u: Gauss-Seidel solves it by iteration",
                 system, mds)
    (loop,) = loops(system, mds)
    assert loop.components == ("a", "b") and [str(c) for c in loop.connections] == ["a.y -> b.u", "b.y -> a.u"]
    assert [type(item).__name__ for item in init_order(system, mds)] == ["Loop"]
    mds["b"] = _fake("b", ["u"], ["y"], False)  # a state in the loop breaks it
    assert algebraic_loop(system, mds) == [] and messages(system, mds) == []
    assert step_order(system, mds) == ["b", "a"]


def test_step_and_initialisation_order_of_the_default_system(built_fmus, mds):
    system = default_system(built_fmus)
    assert step_order(system, mds) == ["trajectory", "wind", "plant", "controller"]  # the wind before the plant
    order = [str(c) for c in init_order(system, mds)]
    # the controller's inputs are set before its rotor speeds are read for the plant
    assert max(order.index(f"plant.{v} -> controller.{v}") for v in ("x", "z", "psidot")) < order.index(
        "controller.omega1 -> plant.omega1")


def _rewrite(src: Path, dst: Path, edit) -> Path:
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            out = edit(item.filename, data)
            if out is not None:
                zout.writestr(item.filename, out)
    return dst


@pytest.mark.parametrize(("edit", "expect"), [
    (lambda n, d: d.replace(b'fmiVersion="2.0"', b'fmiVersion="1.0"') if n == "modelDescription.xml" else d,
     "FMI 1.0 is not supported; only FMI 2.0 and 3.0 co-simulation FMUs are"),
    (lambda n, d: d.replace(b"<CoSimulation", b"<ModelExchange") if n == "modelDescription.xml" else d,
     "has no Co-Simulation interface (its model description declares Model Exchange); the master runs "
     "Co-Simulation FMUs only"),
    (lambda n, d: None if n.startswith("binaries/") else d,
     "no binary for this platform (binaries/linux64/QuadPlant.so is missing)"),
    (lambda n, d: None if n == "modelDescription.xml" else d, "not an FMU (no modelDescription.xml in the archive)"),
    (lambda n, d: b"<fmiModelDescription" if n == "modelDescription.xml" else d,
     "modelDescription.xml cannot be read"),
])
def test_bad_fmu_files_are_refused_by_name(built_fmus, tmp_path, edit, expect):
    bad = _rewrite(built_fmus["plant"], tmp_path / "bad.fmu", edit)
    with pytest.raises(FmuLoadError) as info:
        inspect_fmu("plant", bad)
    assert str(info.value).startswith(f"plant: {bad}: ") and expect in str(info.value)


def test_missing_and_non_zip_files(tmp_path):
    with pytest.raises(FmuLoadError, match=r"plant: .*nothing.fmu: no such file"):
        inspect_fmu("plant", tmp_path / "nothing.fmu")
    (tmp_path / "text.fmu").write_text("hello")
    with pytest.raises(FmuLoadError, match=r"not an FMU \(not a zip archive\)"):
        inspect_fmu("plant", tmp_path / "text.fmu")


def test_an_array_parameter_takes_its_values_separated_by_spaces_or_commas():
    from cosim.system.checks import coerce_value

    from .fakes import Var

    var = Var("k", "parameter", "Float64", "0 0 0", dimensions=[SimpleNamespace(start=3, valueReference=None)])
    assert coerce_value(var, "1 2.5 -3") == [1.0, 2.5, -3.0] and coerce_value(var, "1,2,3") == [1.0, 2.0, 3.0]
    assert coerce_value(var, [4, 5, 6]) == [4.0, 5.0, 6.0]
    with pytest.raises(ValueError, match=r"k is an array of dimensions 3: it takes 3 values, not 2"):
        coerce_value(var, "1 2")
    var.max = 2.0
    with pytest.raises(ValueError, match=r"value 3\.0 is invalid: expected <= 2"):
        coerce_value(var, "1 2 3")


def test_a_swapped_in_fmu_without_a_connected_variable_is_refused_naming_the_connection(built_fmus, tmp_path):
    """It used to end in a StopIteration from the wiring, which took every connection's ends to exist."""
    from cosim import RunOptions, SystemCheckError, simulate

    other = _rewrite(built_fmus["controller"], tmp_path / "controller.fmu", lambda n, d: d.replace(
        b'name="xddot_d"', b'name="xddot_wanted"') if n == "modelDescription.xml" else d)
    with pytest.raises(SystemCheckError) as found:
        simulate(default_system(built_fmus).with_fmu("controller", other), tmp_path / "run",
                 RunOptions(stop=0.01, step=1e-3))
    assert "error: controller.xddot_d: no such variable (destination of connection trajectory.xddot_d -> " \
           "controller.xddot_d)" in [str(p) for p in found.value.problems]
    assert not (tmp_path / "run" / "results.csv").exists()


def test_a_misspelt_attribute_of_a_system_or_component_is_refused():
    """``component.fmu = path`` for ``component.source`` would otherwise be kept and never read: the run would
    fly the old FMU without a word."""
    comp = Component("controller", Path("controller.fmu"))
    system = System("s", {"controller": comp}, [])
    with pytest.raises(AttributeError, match="'fmu'"):
        comp.fmu = Path("other.fmu")
    with pytest.raises(AttributeError, match="'step_size'"):
        system.step_size = 0.001
    comp.source = Path("other.fmu")  # the real names still take values
    assert system.components["controller"].source == Path("other.fmu")
