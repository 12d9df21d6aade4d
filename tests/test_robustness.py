"""Fault injection through the command line: every fault ends with its own status and exit code,
a message naming what failed, no traceback, the results so far readable, nothing left behind."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

from cosim import RunOptions, read_csv, simulate, write_ssp
from cosim.quadrotor import default_system
from cosim.system import Component, Connection

ROOT = Path(__file__).resolve().parents[1]


def run_cli(args, tmpdir: Path, timeout=300, **popen):
    tmpdir.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, TMPDIR=str(tmpdir))
    return subprocess.run([sys.executable, "-m", "cosim", *args], capture_output=True, text=True,
                          timeout=timeout, env=env, cwd=ROOT)


def leftovers(tmpdir: Path) -> list[str]:
    return sorted(p.name for p in tmpdir.iterdir()) if tmpdir.exists() else []


def fault_system(built_fmus, fault, mode, fail_at=0.5):
    system = default_system(built_fmus)
    system.components["fault"] = Component("fault", fault, {"mode": float(mode), "fail_at": fail_at})
    system.connections.append(Connection("plant", "z", "fault", "u"))
    return system


@pytest.mark.parametrize(("mode", "extra", "status", "text", "t_last"), [
    (1, [], "discarded", "fault: fmi2DoStep returned discard at t = 0.5 s: step from t = 0.5 s discarded", 0.5),
    (2, [], "error", "fault: fmi2DoStep returned error at t = 0.5 s: step from t = 0.5 s failed on purpose", 0.5),
    (3, [], "diverged", "non-finite value at t = 0.501 s: fault.y", 0.501),
    (4, ["--step-timeout", "0.5"], "timeout", "fault: fmi2DoStep from t = 0.5 s still running after", 0.5),
])
def test_faults_during_a_run(built_fmus, c_fmus, tmp_path, mode, extra, status, text, t_last):
    ssp = write_ssp(fault_system(built_fmus, c_fmus["fault"], mode), tmp_path / "fault.ssp")
    began = time.monotonic()
    proc = run_cli(["simulate", str(ssp), "--stop", "2", "--quiet", "--no-plots", "--out", str(tmp_path / "out"),
                    *extra], tmp_path / "tmp")
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    assert text in proc.stdout + proc.stderr
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["status"] == status and s["failed_component"] == "fault" and text in s["message"]
    _, data = read_csv(tmp_path / "out" / "results.csv")
    assert data[-1, 0] == pytest.approx(t_last) and np.all(np.isfinite(data[:-1, 1:]))
    assert leftovers(tmp_path / "tmp") == []  # extraction folders removed
    if mode == 4:
        assert time.monotonic() - began < 25.0  # did not wait for the 30 s step


def test_a_hung_step_in_library_use_returns_the_summary(built_fmus, c_fmus, tmp_path, monkeypatch):
    """simulate() in-process: the caller gets its summary back; the process (this test run) goes on."""
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    system = fault_system(built_fmus, c_fmus["fault"], mode=4)  # its step at 0.5 s sleeps 30 s
    began = time.monotonic()
    s = simulate(system, tmp_path / "out", RunOptions(stop=2.0, step=1e-3, step_timeout=0.5))
    assert time.monotonic() - began < 20.0  # did not wait for the 30 s step
    assert s["status"] == "timeout" and s["failed_component"] == "fault"
    assert "fault: fmi2DoStep from t = 0.5 s still running after" in s["message"]
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["status"] == "timeout"
    _, data = read_csv(tmp_path / "out" / "results.csv")
    assert data[-1, 0] == pytest.approx(0.5) and np.all(np.isfinite(data[:, 1:]))
    # no folder per run is left: at most the process's extraction cache, which the next sessions reuse and
    # the process removes when it exits (the hung instance's binary stays loaded meanwhile)
    from cosim.fmi.archive import EXTRACTIONS

    assert [tmp_path / "tmp" / name for name in leftovers(tmp_path / "tmp")] in ([], [EXTRACTIONS.root])
    # and the same process runs the next system normally
    again = simulate(default_system(built_fmus), tmp_path / "again", RunOptions(stop=0.2, step=1e-3))
    assert again["status"] == "completed"


def test_an_fmu_raising_inside_do_step(tmp_path, built_fmus):
    from pythonfmu import FmuBuilder

    raising = FmuBuilder.build_FMU(ROOT / "tests/fmus/raising/raising.py", dest=tmp_path)
    system = default_system(built_fmus)
    system.components["raising"] = Component("raising", Path(raising), {"fail_at": 0.3})
    s = simulate(system, tmp_path / "out", RunOptions(stop=1.0, step=1e-3))
    assert s["status"] == "error" and s["failed_component"] == "raising"
    assert "raising: fmi2DoStep returned fatal at t = 0.3 s" in s["message"]
    assert "raised inside do_step at t = 0.3" in s["message"]
    _, data = read_csv(tmp_path / "out" / "results.csv")
    assert data[-1, 0] == pytest.approx(0.3)


def _edit_fmu(src: Path, dst: Path, edit=None, extra=()) -> Path:
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            data = edit(item.filename, data) if edit else data
            if data is not None:
                zout.writestr(item.filename, data)
        for name, data in extra:
            zout.writestr(name, data)
    return dst


def _link(name: str) -> zipfile.ZipInfo:
    info = zipfile.ZipInfo(name)
    info.external_attr = 0o120777 << 16  # the mode of a symbolic link
    return info


@pytest.mark.parametrize(("make", "expect"), [
    (lambda src, dst: _edit_fmu(src, dst, extra=[("../evil.txt", "x")]),
     "refused: the archive entry '../evil.txt' is a path with '..', outside the extraction folder"),
    (lambda src, dst: _edit_fmu(src, dst, extra=[("/tmp/evil.txt", "x")]),
     "refused: the archive entry '/tmp/evil.txt' is an absolute path, outside the extraction folder"),
    (lambda src, dst: _edit_fmu(src, dst, extra=[(_link("resources/evil"), "/etc")]),
     "refused: the archive entry 'resources/evil' is a symbolic link, outside the extraction folder"),
    (lambda src, dst: _edit_fmu(src, dst, lambda n, d: d.replace(b'fmiVersion="2.0"', b'fmiVersion="1.0"')
                                if n == "modelDescription.xml" else d),
     "FMI 1.0 is not supported; only FMI 2.0 and 3.0 co-simulation FMUs are"),
    (lambda src, dst: _edit_fmu(src, dst, lambda n, d: d[:200] if n == "modelDescription.xml" else d),
     "modelDescription.xml cannot be read"),
])
def test_bad_fmu_files_on_the_command_line(built_fmus, tmp_path, make, expect):
    bad = make(built_fmus["controller"], tmp_path / "bad.fmu")
    proc = run_cli(["simulate", "--fmu-dir", str(built_fmus["plant"].parent), "--fmu", f"controller={bad}",
                    "--out", str(tmp_path / "out")], tmp_path / "tmp")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert f"controller: {bad}: {expect}" in proc.stderr
    assert not (tmp_path / "evil.txt").exists() and not Path("/tmp/evil.txt").exists()
    assert leftovers(tmp_path / "tmp") == []


def test_zero_mass_is_refused_before_anything_loads_by_the_parameter_class_bound(built_fmus, tmp_path):
    """min="0" in the model description admits 0 kg; the parameter class says m > 0, and the command line
    checks it first."""
    proc = run_cli(["simulate", "--fmu-dir", str(built_fmus["plant"].parent), "--set", "plant.m=0", "--quiet",
                    "--no-plots", "--out", str(tmp_path / "out")], tmp_path / "tmp")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "quadfmu simulate: error: plant.m: PlantParams.m = 0.0 kg is invalid: expected > 0 kg" in proc.stderr
    assert not (tmp_path / "out" / "results.csv").exists() and leftovers(tmp_path / "tmp") == []


def test_zero_mass_through_the_library_fails_initialisation_naming_the_parameter_without_pythonfmus_line(
        built_fmus, tmp_path):
    system = default_system(built_fmus)
    system.components["plant"].parameters["m"] = 0.0
    s = simulate(system, tmp_path / "out", RunOptions(stop=0.1, step=1e-3))
    assert s["status"] == "error" and s["failed_component"] == "plant" and s["steps"] == 0
    assert s["message"] == ("plant: fmi2ExitInitializationMode returned fatal at t = 0 s: plant: initialisation "
                            "failed: parameter m = 0.0 kg is invalid: expected > 0 kg")


def test_sigterm_keeps_the_results(built_fmus, tmp_path):
    env = dict(os.environ, TMPDIR=str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    proc = subprocess.Popen([sys.executable, "-m", "cosim", "simulate", "--fmu-dir", str(built_fmus["plant"].parent),
                             "--quiet", "--no-plots", "--out", str(tmp_path / "out")], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline and not (tmp_path / "out" / "results.csv").exists():
        time.sleep(0.1)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "Traceback" not in err
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["status"] == "interrupted" and "SIGTERM" in s["message"] and "status: interrupted" in out
    _, data = read_csv(tmp_path / "out" / "results.csv")
    assert data.shape[0] >= 2 and data[-1, 0] == pytest.approx(s["t_end"], abs=0.011)
    assert leftovers(tmp_path / "tmp") == []


def test_two_runs_in_one_process_do_not_interfere(built_fmus, tmp_path):
    a = simulate(default_system(built_fmus), tmp_path / "a", RunOptions(stop=3.0, step=1e-3))
    heavy = default_system(built_fmus)
    heavy.components["plant"].parameters["m"] = 0.9
    b = simulate(heavy, tmp_path / "b", RunOptions(stop=3.0, step=1e-3))
    c = simulate(default_system(built_fmus), tmp_path / "c", RunOptions(stop=3.0, step=1e-3))
    assert a["status"] == b["status"] == c["status"] == "completed"
    _, ra = read_csv(tmp_path / "a" / "results.csv")
    _, rb = read_csv(tmp_path / "b" / "results.csv")
    _, rc = read_csv(tmp_path / "c" / "results.csv")
    np.testing.assert_array_equal(ra, rc)
    assert not np.array_equal(ra, rb)


def test_parallel_processes_do_not_interfere(built_fmus, tmp_path):
    fmu_dir = str(built_fmus["plant"].parent)
    env = dict(os.environ, TMPDIR=str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    procs = [subprocess.Popen([sys.executable, "-m", "cosim", "simulate", "--fmu-dir", fmu_dir, "--stop", "3",
                               "--quiet", "--no-plots", "--out", str(tmp_path / f"run{i}")], cwd=ROOT, env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE) for i in range(3)]
    for p in procs:
        p.communicate(timeout=300)
        assert p.returncode == 0
    results = [read_csv(tmp_path / f"run{i}" / "results.csv")[1] for i in range(3)]
    for r in results[1:]:
        np.testing.assert_array_equal(r, results[0])
    assert leftovers(tmp_path / "tmp") == []
