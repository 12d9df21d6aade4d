"""The whole loop as one FMU (``quadfmu build --system``): fmu-manipulation-toolbox's container around the
system's FMUs, run in fmusim (clean environment) and fmpy against ``quadfmu simulate`` on the same system."""

from __future__ import annotations

import csv
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from cosim import RunOptions, read_csv, simulate
from cosim.errors import ContainerError
from cosim.hosts import clean_environment, run_fmusim
from cosim.quadrotor import quadrotor_system
from cosim.system import Component, Connection
from cosim.system.container import build_system_fmu

from .c_fmus import build_c_fmu
from .test_portable_fmus import foreign_machine, namespace  # noqa: F401  (namespace: a fixture)

BIN = Path(sys.executable).parent
STOP, STEP = 10.0, 1e-3
TOL = 1e-9  # m, plant.x, y and z at every common sample


def reference(system, out: Path, stop: float = STOP) -> tuple[list[str], np.ndarray]:
    summary = simulate(system, out, RunOptions(stop=stop, step=STEP))
    assert summary["status"] == "completed", summary["message"]
    return read_csv(out / "results.csv")


def _rows(path: Path) -> tuple[list[str], np.ndarray]:
    rows = list(csv.reader(path.read_text(encoding="utf-8").splitlines()))
    return [h.strip('"') for h in rows[0]], np.array([[float(v) for v in r] for r in rows[1:]])


def largest_difference(ref: tuple[list[str], np.ndarray], got_names: list[str], got: np.ndarray) -> float:
    names, data = ref
    t_ref, t_got = np.round(data[:, names.index("time")], 9), np.round(got[:, got_names.index("time")], 9)
    common = np.intersect1d(t_ref, t_got)
    assert len(common) >= 0.9 * len(t_ref), (len(common), len(t_ref))
    a, b = np.searchsorted(t_ref, common), np.searchsorted(t_got, common)
    return max(float(np.max(np.abs(data[a, names.index(f"plant.{q}")] - got[b, got_names.index(f"plant.{q}")])))
               for q in "xyz")


def fmusim_run(fmusim, fmu: Path, stop: float = STOP, start=None, **kwargs):
    run = run_fmusim(fmusim, fmu, stop, 0.01, start=start, timeout=600, **kwargs)
    assert run.returncode == 0, run.log[-3000:]
    return run.columns, np.array(run.rows)


@pytest.fixture(scope="module")
def system(built_fmus):
    return quadrotor_system(built_fmus)


@pytest.fixture(scope="module")
def system_fmu(system, tmp_path_factory) -> Path:
    return build_system_fmu(system, tmp_path_factory.mktemp("system") / "quadrotor.fmu", step=STEP)


@pytest.fixture(scope="module")
def flown(system, tmp_path_factory):
    return reference(system, tmp_path_factory.mktemp("reference"))


@pytest.fixture(scope="module")
def flown_heavier(system, tmp_path_factory):
    return reference(system.with_parameters({"plant.m": 0.9}), tmp_path_factory.mktemp("heavier"))


# ---------------------------------------------------------------------------------- the same flight
def test_fmusim_flies_the_system_fmu_as_quadfmu_simulate(system_fmu, flown, fmusim):
    assert largest_difference(flown, *fmusim_run(fmusim, system_fmu)) <= TOL


def test_fmusim_with_a_parameter_changed(system_fmu, flown_heavier, flown, fmusim):
    names, rows = fmusim_run(fmusim, system_fmu, start={"plant.m": 0.9})
    assert largest_difference(flown_heavier, names, rows) <= TOL
    assert largest_difference(flown, names, rows) > 1e-3  # and the change did reach the plant


def test_fmpy_flies_the_system_fmu_as_quadfmu_simulate(system_fmu, flown, flown_heavier):
    for start, ref in (({}, flown), ({"plant.m": 0.9}, flown_heavier)):
        result = simulate_fmu(str(system_fmu), stop_time=STOP, output_interval=0.01, start_values=start,
                              output=["plant.x", "plant.y", "plant.z"])
        got = np.column_stack([result[n] for n in ("time", "plant.x", "plant.y", "plant.z")])
        assert largest_difference(ref, ["time", "plant.x", "plant.y", "plant.z"], got) <= TOL


def test_the_systems_own_values_are_the_start_values(system, tmp_path, fmusim):
    heavier = system.with_parameters({"plant.m": 0.9})
    fmu = build_system_fmu(heavier, tmp_path / "heavier.fmu", step=STEP)
    m = next(v for v in read_model_description(str(fmu)).modelVariables if v.name == "plant.m")
    assert float(m.start) == 0.9
    ref = reference(heavier, tmp_path / "ref", stop=5.0)
    assert largest_difference(ref, *fmusim_run(fmusim, fmu, stop=5.0)) <= TOL  # nothing set by the host


def test_an_ssp_becomes_one_fmu_with_its_values(system, tmp_path, fmusim):
    from cosim import write_ssp

    ssp = write_ssp(system.with_parameters({"plant.m": 0.9, "trajectory.circle_radius": 3.0}), tmp_path / "s.ssp")
    out = tmp_path / "from_ssp.fmu"
    proc = subprocess.run([sys.executable, "-m", "cosim", "build", "--system", str(ssp), "--out", str(out)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    starts = {v.name: v.start for v in read_model_description(str(out)).modelVariables}
    assert float(starts["plant.m"]) == 0.9 and float(starts["trajectory.circle_radius"]) == 3.0  # the .ssv values
    ref = reference(system.with_parameters({"plant.m": 0.9, "trajectory.circle_radius": 3.0}), tmp_path / "ref",
                    stop=5.0)
    assert largest_difference(ref, *fmusim_run(fmusim, out, stop=5.0)) <= TOL


def test_the_fmi3_system_fmu_flies_too(built_fmus3, flown, fmusim, tmp_path):
    fmu = build_system_fmu(quadrotor_system(built_fmus3), tmp_path / "quadrotor3.fmu", fmi=3, step=STEP)
    assert read_model_description(str(fmu)).fmiVersion == "3.0"
    assert largest_difference(flown, *fmusim_run(fmusim, fmu)) <= TOL


# --------------------------------------------------------------------------------- what it exposes
def test_names_units_and_descriptions(system_fmu, built_fmus):
    md = read_model_description(str(system_fmu))
    variables = {v.name: v for v in md.modelVariables}
    inner = {(c, v.name): v for c in ("plant", "controller", "trajectory")
             for v in read_model_description(str(built_fmus[c])).modelVariables}
    plant = {name: v for (c, name), v in inner.items() if c == "plant"}
    outputs = {n for n, v in variables.items() if v.causality == "output"}
    assert {"plant.x", "plant.z", "controller.omega1", "controller.beta_hat", "trajectory.z_d"} <= outputs
    assert not any(n.split(".", 1)[1].startswith("der_") for n in outputs)
    for name, unit in (("plant.m", "kg"), ("plant.x", "m"), ("controller.omega1", "rpm"),
                       ("trajectory.circle_radius", "m"), ("controller.Gamma1", "s2/m2")):
        assert variables[name].unit == unit == inner[tuple(name.split("."))].unit, name
    assert variables["plant.m"].causality == "parameter"
    assert variables["plant.m"].description == plant["m"].description
    assert variables["controller.Gamma1"].causality == "parameter"
    assert {u.name for u in md.unitDefinitions} >= {"kg", "m", "rpm"}
    assert "no FMU state" in md.description and not md.coSimulation.canGetAndSetFMUstate
    names = [v.name for v in md.modelVariables]
    assert len(names) == len(set(names))
    string = next(v for v in md.modelVariables if v.name == "plant.flap_omega")
    assert string.start == "rms"


def test_only_the_outputs_asked_for(system, tmp_path):
    fmu = build_system_fmu(system, tmp_path / "2-xyz loop.fmu", outputs=["plant.x", "plant.y", "plant.z"])
    assert read_model_description(str(fmu)).coSimulation.modelIdentifier == "system_2_xyz_loop"  # a C name
    assert validate_fmu(str(fmu)) == []
    outputs = [v.name for v in read_model_description(str(fmu)).modelVariables if v.causality == "output"]
    assert outputs == ["plant.x", "plant.y", "plant.z"]


def test_fmpy_validate_and_fmutool_accept_both_versions(system_fmu, built_fmus3, tmp_path):
    fmu3 = build_system_fmu(quadrotor_system(built_fmus3), tmp_path / "q3.fmu", fmi=3)
    fmutool = shutil.which("fmutool", path=str(BIN)) or shutil.which("fmutool")
    for version, fmu in ((2, system_fmu), (3, fmu3)):
        assert validate_fmu(str(fmu)) == []
        proc = subprocess.run([fmutool, "-input", str(fmu), "-check"], capture_output=True, text=True, timeout=300)
        out = proc.stdout + proc.stderr
        assert proc.returncode == 0, out
        assert f"This FMU seems to be compliant with FMI-{version}.0." in out
        assert f"No semantic error against the FMI-{version} standard." in out


# ---------------------------------------------------------------------------------------- refusals
def test_what_the_container_cannot_do_is_refused_with_the_reason(system, built_fmus, tmp_path):
    rated = system.with_parameters({})
    rated.rates["plant"] = 0.002
    assert system.rates == {}  # a copy's rates are its own
    with pytest.raises(ContainerError, match=r"own rates \(plant every 0.002 s\)"):
        build_system_fmu(rated, tmp_path / "r.fmu", step=STEP)
    with pytest.raises(ContainerError, match="no output 'nope'"):
        build_system_fmu(system, tmp_path / "o.fmu", outputs=["plant.nope"])
    scaled = system.with_parameters({})
    scaled.connections = [Connection(c.src, c.src_var, c.dst, c.dst_var, (2.0, 0.0)) if c.dst_var == "omega1"
                          and c.dst == "plant" else c for c in scaled.connections]
    with pytest.raises(ContainerError, match=r"controller\.omega1 -> plant\.omega1 converts its value"):
        build_system_fmu(scaled, tmp_path / "s.fmu", step=STEP)
    assert not list(tmp_path.glob("*.fmu"))  # nothing left behind


def test_an_algebraic_loop_is_refused(tmp_path):
    gain = build_c_fmu("gain", tmp_path)
    from cosim.system import System

    looped = System("loop", {"a": Component("a", gain), "b": Component("b", gain)},
                    [Connection("a", "y", "b", "u"), Connection("b", "y", "a", "u")], stop=1.0, step=0.01)
    with pytest.raises(ContainerError, match="algebraic loop"):
        build_system_fmu(looped, tmp_path / "loop.fmu")


# ------------------------------------------------------------------------------ a third party inside
def test_a_c_fmu_in_the_loop_builds_and_flies_as_one_fmu(built_fmus, tmp_path, fmusim):
    """Four instances of the hand-written C pass-through between the controller and the plant."""
    through = build_c_fmu("passthrough", tmp_path)
    system = quadrotor_system(built_fmus)
    system.connections = [c for c in system.connections if not (c.dst == "plant" and c.src == "controller")]
    for k in range(1, 5):
        system.components[f"ft{k}"] = Component(f"ft{k}", through)
        system.connections += [Connection("controller", f"omega{k}", f"ft{k}", "u"),
                               Connection(f"ft{k}", "y", "plant", f"omega{k}")]
    fmu = build_system_fmu(system, tmp_path / "through.fmu", step=STEP)
    assert {f"ft{k}.y" for k in range(1, 5)} <= {v.name for v in read_model_description(str(fmu)).modelVariables}
    ref = reference(system, tmp_path / "ref", stop=5.0)
    assert largest_difference(ref, *fmusim_run(fmusim, fmu, stop=5.0)) <= TOL


# ------------------------------------------------------------------------------------- it travels
def test_the_system_fmu_flies_on_a_machine_with_only_the_distributions_python(namespace, system_fmu, flown, fmusim,  # noqa: F811
                                                                             tmp_path):
    folder = tmp_path / "carried"
    folder.mkdir()
    host, fmu = Path(shutil.copy2(fmusim, folder / "fmusim")), Path(shutil.copy2(system_fmu, folder / "q.fmu"))
    got = fmusim_run(host, fmu, stop=5.0, wrapper=foreign_machine(tmp_path))
    names, data = flown
    early = (names, data[data[:, names.index("time")] <= 5.0 + 1e-9])
    assert largest_difference(early, *got) <= TOL


# ------------------------------------------------------------------------------------- the command
def test_quadfmu_build_system(tmp_path):
    out = tmp_path / "loop.fmu"
    proc = subprocess.run([sys.executable, "-m", "cosim", "build", "--system", "--out", str(out), "--output",
                           "plant.z", "--set", "plant.m=0.9"], capture_output=True, text=True, timeout=600,
                          env={**clean_environment(), "PATH": f"{BIN}:/usr/bin:/bin"})
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.splitlines()[0] == str(out)
    assert "trajectory, wind, plant, controller stepped in this order every 0.001 s; 1 outputs" in proc.stdout
    md = read_model_description(str(out))
    assert float(next(v.start for v in md.modelVariables if v.name == "plant.m")) == 0.9
    with zipfile.ZipFile(out) as zf:
        assert "resources/container.txt" in zf.namelist()
    bad = subprocess.run([sys.executable, "-m", "cosim", "build", "--system", "--out", str(tmp_path / "r.fmu"),
                          "--rate", "plant=0.002"], capture_output=True, text=True, timeout=600)
    assert bad.returncode == 2 and "own rates" in bad.stderr
    stray = subprocess.run([sys.executable, "-m", "cosim", "build", "--step", "0.1"], capture_output=True, text=True)
    assert stray.returncode == 2 and "--step is an option of --system" in stray.stderr
