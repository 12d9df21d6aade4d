"""FMI 3.0 arrays sized by structural parameters (examples/c_fmus/sized3), an FMU alone on the command line, and
FMUs without co-simulation.

``sized3`` has two structural parameters, ``n`` and ``m``, that it accepts in Configuration Mode only; they size a
parameter, an input and two outputs (one of them n x m). Its outputs are compared with fmusim's, at the start values
and with the structural parameters changed, and the arrays connect between two instances as fixed ones do.
"""

from __future__ import annotations

import re
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from cosim import Component, Connection, RunOptions, System, SystemCheckError, simulate
from cosim.fmi.structural import resolve
from cosim.observe.recorder import read_columns

from .c_fmus import build_c_fmu
from .test_standard_fmus import fmusim_columns

CHANGED = {"n": "5", "m": "1", "gain": "0.5 1 1.5 2 2.5", "u": "1 1 2 3 5"}


@pytest.fixture(scope="module")
def sized(tmp_path_factory) -> Path:
    return build_c_fmu("sized3", tmp_path_factory.mktemp("sized"))


def quadfmu(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cosim", *args], capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("start", [{}, CHANGED], ids=["start values", "changed"])
def test_outputs_sized_by_structural_parameters_equal_fmusims(sized, fmusim, tmp_path, start):
    out = tmp_path / "ours"
    proc = quadfmu("simulate", str(sized), "--out", str(out), "--quiet", "--no-plots",
                   *[a for k, v in start.items() for a in ("--set", f"sized3.{k}={v}")])
    assert proc.returncode == 0, proc.stderr
    mine = read_columns(out / "results.csv")
    theirs = fmusim_columns(fmusim, sized, tmp_path / "fmusim.csv", 1.0, 0.1, start)
    n, m = int(start.get("n", 3)), int(start.get("m", 2))
    assert [c for c in mine if c.startswith("sized3.y[")] == [f"sized3.y[{k}]" for k in range(1, n + 1)]
    assert len([c for c in mine if c.startswith("sized3.z[")]) == n * m  # one column per element, row-major
    assert "sized3.z[2,1]" in mine and (m == 1 or "sized3.z[1,2]" in mine)
    np.testing.assert_allclose(mine["time"], [float(t) for t in theirs["time"]], atol=1e-12)
    for column in ("y", "z", "total"):
        cells = [[float(v) for v in c.split()] for c in theirs[column]]
        names = [c for c in mine if c == f"sized3.{column}" or c.startswith(f"sized3.{column}[")]
        got = np.column_stack([mine[c] for c in names])
        np.testing.assert_allclose(got, np.array(cells), rtol=1e-12, atol=1e-12)  # results.csv has 12 digits
    if start:  # and the change did reach the FMU: y[k] = gain[k] u[k] + (k + 1) t
        np.testing.assert_allclose(mine["sized3.y[5]"], 12.5 + 5 * mine["time"], rtol=1e-12)


def test_arrays_of_the_same_dimensions_connect_and_others_are_refused_by_name(sized, tmp_path):
    comps = {"a": Component("a", sized, {"n": 2}), "b": Component("b", sized, {"n": 2, "gain": "10 20"})}
    s = simulate(System("pair", comps, [Connection("a", "y", "b", "u")], 0.0, 0.5, 0.1), tmp_path / "pair",
                 RunOptions(record=["a.y", "b.y"]))
    assert s["status"] == "completed", s["message"]
    got = read_columns(tmp_path / "pair" / "results.csv")
    t = got["time"]
    for k, g in enumerate((10.0, 20.0)):  # a.u = 0: a.y[k] = (k + 1) t; b.y[k] = g a.y[k] + (k + 1) t
        np.testing.assert_allclose(got[f"b.y[{k + 1}]"], (g + 1) * (k + 1) * t, rtol=1e-12)
    comps["b"] = Component("b", sized, {"n": 3})
    with pytest.raises(SystemCheckError, match=re.escape("b.u: cannot connect a.y -> b.u: a.y is an array of "
                                                         "dimensions 2, b.u an array of dimensions 3")):
        simulate(System("pair", comps, [Connection("a", "y", "b", "u")], 0.0, 0.5, 0.1), tmp_path / "bad")


@pytest.mark.parametrize(("settings", "message"), [
    (["--set", "sized3.n=9"], "sized3.n: value 9 is invalid: expected >= 1 and <= 8"),
    (["--set", "sized3.n=2", "--set", "sized3.gain=1 2 3"],
     "sized3.gain: value '1 2 3': gain is an array of dimensions 2: it takes 2 values, not 3"),
    (["--set", "sized3.m=two"], "sized3.m: value 'two' is not an integer"),
])
def test_a_structural_value_the_fmu_cannot_take_is_refused_before_the_run(sized, tmp_path, settings, message):
    proc = quadfmu("simulate", str(sized), "--out", str(tmp_path / "o"), "--quiet", "--no-plots", *settings)
    assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert not (tmp_path / "o" / "results.csv").exists()


def test_a_structural_parameter_that_cannot_be_changed_is_named(sized):
    from cosim.fmi import inspect_fmu

    md = inspect_fmu("c", sized)
    next(v for v in md.modelVariables if v.name == "m").variability = "constant"
    fixed, problems = resolve(md, {"m": 3}, "c")
    assert [str(p) for p in problems] == ["error: c.m: cannot be changed: a structural parameter of variability "
                                          "constant (it sizes z)"]
    fixed, problems = resolve(md, {"n": 4}, "c")  # m keeps its start value
    assert not problems and [d.start for d in next(v for v in fixed.modelVariables if v.name == "z").dimensions] == [
        4, 2]
    assert next(v for v in md.modelVariables if v.name == "z").dimensions[0].start is None  # the original is kept


def test_a_sweep_over_a_structural_parameter_resizes_each_run(sized, tmp_path):
    from cosim.engine.session import Session

    with Session(System("alone", {"c": Component("c", sized)}, [], 0.0, 0.2, 0.1)) as session:
        for n in (2, 4, 3):
            s = session.run(tmp_path / str(n), RunOptions(), {"c.n": n})
            assert s["status"] == "completed", s["message"]
            cols = read_columns(tmp_path / str(n) / "results.csv")
            assert [c for c in cols if c.startswith("c.y[")] == [f"c.y[{k}]" for k in range(1, n + 1)]
            np.testing.assert_allclose(cols["c.total"], n * (n + 1) / 2 * cols["time"], rtol=1e-12)


def test_fmus_without_co_simulation_are_refused_naming_their_interfaces(built_fmus, tmp_path):
    def only(interface: bytes, name: str) -> Path:
        dst = tmp_path / f"{name}.fmu"
        with zipfile.ZipFile(built_fmus["wind"]) as zin, zipfile.ZipFile(dst, "w") as zout:
            for item in zin.infolist():
                data = zin.read(item.filename)
                if item.filename == "modelDescription.xml":
                    data = data.replace(b"<CoSimulation", interface).replace(b"</CoSimulation", b"</ModelExchange")
                zout.writestr(item.filename, data)
        return dst

    me = only(b"<ModelExchange", "me")
    for args in (["simulate", str(me)], ["simulate", str(me), "--step", "0.01", "--stop", "1"]):
        proc = quadfmu(*args, "--out", str(tmp_path / "o"), "--quiet")
        assert proc.returncode == 2, proc.stderr
        assert ("has no Co-Simulation interface (its model description declares Model Exchange); the master runs "
                "Co-Simulation FMUs only") in proc.stderr and "step" not in proc.stderr.split("interface")[0]
    with pytest.raises(Exception, match="declares Model Exchange"):  # the Python API, before any word on the step
        simulate(System("s", {"c": Component("c", me)}, []), tmp_path / "api")


def test_a_lone_fmu_runs_on_its_default_experiment(sized, tmp_path):
    proc = quadfmu("simulate", str(sized), "--out", str(tmp_path / "o"), "--quiet", "--no-plots")
    assert proc.returncode == 0, proc.stderr
    t = read_columns(tmp_path / "o" / "results.csv")["time"]
    assert t[0] == 0.0 and t[-1] == pytest.approx(1.0) and len(t) == 11  # 0 to 1 s by 0.1 s, its experiment
    no_step = tmp_path / "nostep.fmu"
    with zipfile.ZipFile(sized) as zin, zipfile.ZipFile(no_step, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            zout.writestr(item.filename, data.replace(b' stepSize="0.1"', b"") if item.filename.endswith(".xml")
                          else data)
    proc = quadfmu("simulate", str(no_step), "--out", str(tmp_path / "o2"), "--quiet")
    assert proc.returncode == 2 and "system 'nostep' gives no step; pass --step" in proc.stderr, proc.stderr
