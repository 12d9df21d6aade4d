"""Error-controlled communication steps: rollback restores the FMUs exactly, the controller meets its
tolerance on a system with a known solution, and bad settings are refused before the first step."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from scipy.linalg import expm

from cosim import RunOptions, read_csv, simulate
from cosim.engine.stepcontrol import StepControl, error_norm
from cosim.quadrotor import MISSION, default_system
from cosim.system import Component, Connection, System

from .c_fmus import build_c_fmu

KA = KB = 10.0  # N/m to the wall, 1 kg each
KC, DC = 1000.0, 1.0  # the stiff coupling


@pytest.fixture(scope="module")
def mass(tmp_path_factory):
    return build_c_fmu("mass", tmp_path_factory.mktemp("mass"))


def _two_masses(mass, stop=2.0) -> System:
    """A two-mass oscillator split into two FMUs: A (at x = 1 m at rest) and B with the coupling."""
    comps = {"A": Component("A", mass, {"k": KA, "x0": 1.0}),
             "B": Component("B", mass, {"k": KB, "kc": KC, "dc": DC})}
    conns = [Connection("A", "x", "B", "x_in"), Connection("A", "v", "B", "v_in"),
             Connection("B", "F_out", "A", "F_ext")]
    return System("two masses", comps, conns, 0.0, stop, 1e-3)


def _exact(t: np.ndarray) -> np.ndarray:
    """x_A and x_B of the monolithic linear system, by the matrix exponential."""
    m = np.array([[0, 1, 0, 0], [-(KA + KC), -DC, KC, DC], [0, 0, 0, 1], [KC, DC, -(KB + KC), -DC]], dtype=float)
    return np.array([(expm(m * ti) @ [1.0, 0.0, 0.0, 0.0])[[0, 2]] for ti in t])


def _error(folder) -> float:
    names, data = read_csv(folder / "results.csv")
    return float(np.max(np.abs(data[:, [names.index("A.x"), names.index("B.x")]] - _exact(data[:, 0]))))


def test_the_controller_pays_for_tolerance_with_steps_and_lands_on_the_output_grid(mass, tmp_path):
    errors, steps = {}, {}
    for tol in (1e-4, 1e-6):
        s = simulate(_two_masses(mass), tmp_path / f"{tol}",
                     RunOptions(tolerance=tol, min_step=1e-5, output_interval=0.01))
        assert s["status"] == "completed" and s["t_end"] == pytest.approx(2.0, abs=1e-12)
        c = s["step_control"]
        assert c["steps_taken"] == s["steps"] > 0 and c["steps_forced"] == 0
        assert 1e-5 <= c["smallest_step"] <= c["largest_step"] <= 0.01
        errors[tol], steps[tol] = _error(tmp_path / f"{tol}"), c["steps_taken"]
        t = read_csv(tmp_path / f"{tol}" / "results.csv")[1][:, 0]
        assert len(t) == 201 and np.max(np.abs(t - np.round(t / 0.01) * 0.01)) < 1e-12  # on the output grid
    # first order in the step, second in the local error: a 100 x tighter tolerance, ~10 x the steps
    # and ~10 x less error against the exact solution
    assert 5.0 < steps[1e-6] / steps[1e-4] < 20.0
    assert 5.0 < errors[1e-4] / errors[1e-6] < 20.0
    assert errors[1e-6] < 0.02  # m, on an amplitude of 1 m


def test_a_rolled_back_step_leaves_no_trace(built_fmus, mass, tmp_path):
    """With a tolerance no step fails, every step is taken whole, rolled back, and taken as two
    halves: bit for bit the fixed-step run at half the step, for pythonfmu and C FMUs alike."""
    cases = {"mission": (default_system(built_fmus), 1.0), "two masses": (_two_masses(mass, 1.0), 1.0)}
    for label, (system, stop) in cases.items():
        loose = simulate(system, tmp_path / label / "loose",
                         RunOptions(stop=stop, step=0.01, tolerance=1e9, min_step=0.01, max_step=0.01,
                                    output_interval=0.01, observers=(MISSION,)))
        c = loose["step_control"]
        assert c["steps_taken"] == 100 and c["steps_rejected"] == 0, label
        fixed = simulate(system, tmp_path / label / "fixed",
                         RunOptions(stop=stop, step=0.005, output_interval=0.01, observers=(MISSION,)))
        assert (tmp_path / label / "loose" / "results.csv").read_bytes() == \
            (tmp_path / label / "fixed" / "results.csv").read_bytes(), label
        if label == "mission":  # the metrics see the accepted steps: every 10 ms here, every 5 ms there
            sampled = ("metric_samples", "rms_error")  # both are over the samples taken
            assert {k: v for k, v in loose["mission"].items() if k not in sampled} == \
                {k: v for k, v in fixed["mission"].items() if k not in sampled}


def test_rejected_steps_are_rolled_back_and_retried_shorter(mass, tmp_path):
    s = simulate(_two_masses(mass, 0.5), tmp_path, RunOptions(step=0.01, tolerance=1e-7, min_step=1e-5,
                                                               output_interval=0.01))
    c = s["step_control"]
    assert s["status"] == "completed" and c["steps_rejected"] > 0 and c["largest_step"] < 0.01


def test_the_controller_settings():
    c = StepControl(1e-6, 1e-5, 2, 200, 20)
    assert c.next(20, 0.0) == 40 and c.next(20, 1e6) == 4 and c.next(150, 0.0) == 200
    assert c.next(20, 4.0) == 8  # 0.9 / sqrt(4) = 0.45 x 20 = 9, down to even
    assert c.clamp(1) == 2
    assert error_norm([1.0, 2.0], [1.0, 2.0], 1e-6) == 0.0
    assert error_norm([0.0], [1e-6], 1e-6) == pytest.approx(1.0 / (1.0 + 1e-6))
    assert math.isnan(error_norm([0.0], [float("nan")], 1e-6))  # a NaN fails the step (not <= 1)


@pytest.mark.parametrize(("options", "expect"), [
    ({"tolerance": 0.0}, "tolerance 0.0 is invalid: expected a number > 0"),
    ({"tolerance": 1e-6, "min_step": 2e-3}, "the first step 0.001 s must lie between the minimum step 0.002 s"),
    ({"tolerance": 1e-6, "min_step": 3e-4, "step": 3e-4, "output_interval": 0.01},
     "with a tolerance, the run and the output interval (0.01 s) must be whole numbers of minimum steps (0.0003 s)"),
    ({"tolerance": 1e-6, "rates": {"B": 0.002}}, "error-controlled steps (a tolerance) and per-component rates"),
])
def test_bad_step_control_settings_are_refused(mass, tmp_path, options, expect):
    with pytest.raises(ValueError, match=re.escape(expect)):
        simulate(_two_masses(mass), tmp_path / "out", RunOptions(**options))
    assert not (tmp_path / "out").exists()


def test_fmus_that_cannot_save_their_state_are_refused_with_their_names(built_fmus, c_fmus, tmp_path):
    system = default_system(built_fmus)
    system.components["fault"] = Component("fault", c_fmus["fault"], {"mode": 0.0})
    system.connections.append(Connection("plant", "z", "fault", "u"))
    with pytest.raises(ValueError, match=r"cannot save their state: fault \(.*fault\.fmu\)$"):
        simulate(system, tmp_path, RunOptions(stop=0.1, tolerance=1e-6))
