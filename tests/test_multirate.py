"""Multi-rate co-simulation: each component at its own communication step, a whole multiple of the base step."""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cosim import RunOptions, read_csv, read_ssp, simulate, write_ssp
from cosim.quadrotor import MISSION, quadrotor_system
from cosim.system import Component, Connection, System

from .c_fmus import build_c_fmu

HOSTS = Path(__file__).resolve().parent / "hosts"


@pytest.fixture(scope="module")
def counter(tmp_path_factory):
    return build_c_fmu("counter", tmp_path_factory.mktemp("counter"))


def _chain(counter: Path) -> System:
    """src (every base step) -> slow (every 3) -> sink (every base step), through the Integer ``n -> m``;
    each ``echo`` (Real) is its ``m`` as it was when the component last stepped."""
    comps = {n: Component(n, counter) for n in ("src", "slow", "sink")}
    return System("chain", comps, [Connection("src", "n", "slow", "m"), Connection("slow", "n", "sink", "m")],
                  0.0, 1.2, 0.1, rates={"slow": 0.3})


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_a_slow_component_samples_its_inputs_and_holds_its_outputs(counter, tmp_path, algorithm):
    s = simulate(_chain(counter), tmp_path, RunOptions(algorithm=algorithm, output_interval=0.1))
    assert s["status"] == "completed", s["message"]
    assert s["rates"] == {"src": 0.1, "slow": pytest.approx(0.3), "sink": 0.1} and s["steps"] == 12
    names, data = read_csv(tmp_path / "results.csv")
    tau = np.rint(data[:, 0] / 0.1).astype(int)  # time in base steps, 0..12
    slow, sink = data[:, names.index("slow.echo")], data[:, names.index("sink.echo")]
    # by hand. src counts its steps: src.n = tau. slow steps at tau = 0, 3, 6, 9 over 0.3 s, taking
    # src.n then (Jacobi: the value at the start of the step; Gauss-Seidel: after src's step, one
    # more), and says what it took when its step ends: held over the next three base steps
    taken = 0 if algorithm == "jacobi" else 1
    expect_slow = [0 if t < 3 else 3 * (t // 3) - 3 + taken for t in tau]
    # slow.n = its steps, published when each ends (t = 3, 6, 9, 12); sink takes it every base step
    expect_sink = [0 if t == 0 else (t - 1) // 3 for t in tau]
    assert list(slow) == expect_slow
    assert list(sink) == expect_sink


@pytest.mark.parametrize(("rates", "stop", "expect"), [
    ({"slow": 0.25}, 1.2, "slow: communication step 0.25 s is not a whole multiple of the base step 0.1 s"),
    ({"slow": 0.5}, 1.2, "slow: communication step 0.5 s does not divide the run's 1.2 s"),
    ({"slow": -0.3}, 1.2, "slow: communication step -0.3 s is invalid: expected > 0 s"),
    ({"rotor": 0.3}, 1.2, "rate of rotor: no such component; components: src, slow, sink"),
])
def test_bad_rates_are_refused_before_anything_runs(counter, tmp_path, rates, stop, expect):
    system = _chain(counter)
    system.rates = {}
    with pytest.raises(ValueError, match="^" + re.escape(expect)):
        simulate(system, tmp_path / "out", RunOptions(stop=stop, rates=rates, output_interval=0.1))
    assert not (tmp_path / "out").exists()


def test_rates_on_the_command_line_and_in_the_ssd(built_fmus, counter, tmp_path):
    ssp = write_ssp(_chain(counter), tmp_path / "chain.ssp")
    back, extracted = read_ssp(ssp)
    shutil.rmtree(extracted)
    assert back.rates == {"slow": 0.3}
    # the exported mission carries libcosim's StepSizeHint for each rate given
    proc = subprocess.run([sys.executable, "-m", "cosim", "export-ssp", str(tmp_path / "q.ssp"), "--fmu-dir",
                           str(built_fmus["plant"].parent), "--rate", "controller=0.005"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    import zipfile

    ssd = zipfile.ZipFile(tmp_path / "q.ssp").read("SystemStructure.ssd").decode()
    assert '<osp:StepSizeHint value="0.005"' in ssd
    bad = subprocess.run([sys.executable, "-m", "cosim", "simulate", "--fmu-dir", str(built_fmus["plant"].parent),
                          "--stop", "1", "--rate", "controller=0.0015", "--out", str(tmp_path / "bad")],
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2
    assert "controller: communication step 0.0015 s is not a whole multiple of the base step 0.001 s" in bad.stderr


def test_libcosim_runs_the_exported_rates_as_the_projects_jacobi(built_fmus, tmp_path):
    system = quadrotor_system(built_fmus)
    system.rates = {"controller": 0.005, "trajectory": 0.01}
    ssp = write_ssp(system, tmp_path / "rates.ssp")
    back, extracted = read_ssp(ssp)
    try:
        ours = simulate(back, tmp_path / "jacobi", RunOptions(stop=10.0, step=1e-3, algorithm="jacobi",
                                                              observers=(MISSION,)))
    finally:
        shutil.rmtree(extracted)
    assert ours["status"] == "completed" and ours["rates"]["controller"] == 0.005
    proc = subprocess.run([sys.executable, str(HOSTS / "libcosim_ssp.py"), str(ssp), "10", "0.001", "0.5"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    theirs = np.array(json.loads(proc.stdout.strip().splitlines()[-1]))
    names, data = read_csv(tmp_path / "jacobi" / "results.csv")
    idx = [int(np.argmin(np.abs(data[:, 0] - ti))) for ti in theirs[:, 0]]
    pos = data[:, [names.index(f"plant.{a}") for a in "xyz"]]
    assert len(theirs) == 20 and np.allclose(data[idx, 0], theirs[:, 0])
    assert np.max(np.abs(pos[idx] - theirs[:, 1:])) < 1e-6
    # and the rates matter: the single-rate run differs by far more than that
    single = simulate(quadrotor_system(built_fmus), tmp_path / "single",
                      RunOptions(stop=10.0, step=1e-3, algorithm="jacobi", output_interval=0.5))
    assert single["status"] == "completed"
    names1, one = read_csv(tmp_path / "single" / "results.csv")
    z = names1.index("plant.z")
    assert np.max(np.abs(one[1:, z] - theirs[:, 3])) > 1e-5
    assert math.isfinite(ours["mission"]["max_tilt_deg"])
