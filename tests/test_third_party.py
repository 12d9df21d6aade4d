"""The FMUs in independent FMI tools: fmpy's validator, the fmu-manipulation-toolbox checker,
and the libcosim co-simulation engine (through libcosimpy) flying the closed loop."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

HOSTS = Path(__file__).resolve().parent / "hosts"
BIN = Path(sys.executable).parent


@pytest.mark.parametrize("name", ["plant", "controller", "trajectory"])
def test_fmpy_validate_command(built_fmus, name):
    proc = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(built_fmus[name])],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "No problems found" in proc.stdout


@pytest.mark.parametrize("name", ["plant", "controller", "trajectory"])
def test_fmu_manipulation_toolbox_checker(built_fmus, name):
    fmutool = shutil.which("fmutool", path=str(BIN)) or shutil.which("fmutool")
    assert fmutool, "fmutool comes with the test extras (fmu-manipulation-toolbox)"
    proc = subprocess.run([fmutool, "-input", str(built_fmus[name]), "-check"],
                          capture_output=True, text=True, timeout=300)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert "This FMU seems to be compliant with FMI-2.0." in out
    assert "No semantic error against the FMI-2 standard." in out
    assert "ERROR" not in out and "WARNING" not in out


def test_libcosim_flies_the_closed_loop(built_fmus):
    folder = built_fmus["plant"].parent
    proc = subprocess.run([sys.executable, str(HOSTS / "libcosim_loop.py"), str(folder), "15", "0.002"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert result["ok"] and result["time"] == pytest.approx(15.0)
    assert result["variables"] == {"plant": 61, "controller": 104, "trajectory": 26}
    assert max(abs(e) for e in result["errors"]) < 0.02  # tracking mid-circle, as in the reference run
    assert result["position"][2] == pytest.approx(4.0, abs=0.02)


def test_a_host_that_is_not_python_runs_the_plant_with_libpython_preloaded(built_fmus, tmp_path):
    """tests/hosts/c_host.c is a plain C FMI host; the FMU needs the Python runtime preloaded."""
    import os
    import sysconfig
    import zipfile

    from fmpy import read_model_description

    gcc = shutil.which("gcc")
    libpython = Path(sysconfig.get_config_var("LIBDIR") or "", sysconfig.get_config_var("LDLIBRARY") or "")
    if not gcc or not libpython.is_file():
        pytest.skip("needs gcc and a shared libpython")
    host = tmp_path / "c_host"
    subprocess.run([gcc, "-O1", "-o", str(host), str(HOSTS / "c_host.c"), "-ldl"], check=True, timeout=120)
    unpacked = tmp_path / "plant"
    zipfile.ZipFile(built_fmus["plant"]).extractall(unpacked)
    md = read_model_description(str(unpacked))
    thrust = next(v.valueReference for v in md.modelVariables if v.name == "thrust")
    args = [str(host), str(unpacked / "binaries/linux64/QuadPlant.so"), (unpacked / "resources").as_uri(),
            md.guid, str(thrust), "5", "0.01"]
    bare = subprocess.run(args, capture_output=True, text=True, timeout=60)
    assert bare.returncode == 2 and "undefined symbol" in bare.stderr  # the FMU needs libpython
    env = dict(os.environ, LD_PRELOAD=str(libpython))
    proc = subprocess.run(args, capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr
    rows = [tuple(map(float, line.split())) for line in proc.stdout.splitlines()]
    assert len(rows) == 5 and rows[-1][0] == pytest.approx(0.05)
    assert all(v == pytest.approx(0.8 * 9.81, rel=1e-12) for _, v in rows)


def test_pythonfmu_deploy_finds_the_requirements(built_fmus):
    pythonfmu = shutil.which("pythonfmu", path=str(BIN)) or shutil.which("pythonfmu")
    assert pythonfmu
    proc = subprocess.run([pythonfmu, "deploy", "-f", str(built_fmus["trajectory"])],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "numpy" in proc.stdout and "scipy" in proc.stdout
