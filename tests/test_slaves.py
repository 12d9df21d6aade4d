"""The FMU slaves in-process (no build): FMI bookkeeping, checks, state, and agreement with the core."""

from __future__ import annotations

import dataclasses
import json
import math

import pytest
from pythonfmu.enums import Fmi2Status

from fmus.controller_slave import QuadController
from fmus.core import plant
from fmus.core.integrators import rk4_step
from fmus.core.layout import (
    CONTROLLER_OUTPUTS,
    CONTROLLER_STATE,
    PLANT_INPUTS,
    PLANT_OUTPUTS,
    PLANT_STATE,
    REFERENCE,
    WIND,
)
from fmus.core.params import ControllerParams, MissionParams, PlantParams
from fmus.core.trajectory import Mission
from fmus.core.wind import WindParams
from fmus.plant_slave import HOVER_RPM, QuadPlant
from fmus.trajectory_slave import QuadTrajectory
from fmus.wind_slave import QuadWind

CLASSES = [QuadPlant, QuadController, QuadTrajectory, QuadWind]


def ready(cls, **params):
    s = cls(instance_name="unit")
    s.setup_experiment(0.0)
    s.enter_initialization_mode()
    for name, value in params.items():
        setter = {float: s.set_real, str: s.set_string, bool: s.set_boolean, int: s.set_integer}[type(value)]
        setter([s.vr[name]], [value])
    s.exit_initialization_mode()
    return s


def messages(s):
    return [m.msg for m in s.log_queue]


def _fields(cls) -> int:
    return len(dataclasses.fields(cls))


# from the layouts: outputs are the signals (plus the state and one der_<state> per state where the
# component integrates one), parameters every parameter field, one <state>_start per state, and
# max_step (the trajectory has its waypoint table instead)
NP, NC = len(PLANT_STATE), len(CONTROLLER_STATE)


@pytest.mark.parametrize(("cls", "counts"), [
    (QuadPlant, {"input": len(PLANT_INPUTS) + len(WIND), "output": NP + len(PLANT_OUTPUTS) + NP,
                 "parameter": _fields(PlantParams) + NP + 1}),
    (QuadController, {"input": NP + len(REFERENCE), "output": len(CONTROLLER_OUTPUTS) + NC,
                      "parameter": _fields(ControllerParams) + NC + 1}),
    (QuadTrajectory, {"input": 0, "output": len(REFERENCE), "parameter": _fields(MissionParams) + 1}),
    (QuadWind, {"input": 0, "output": len(WIND), "parameter": _fields(WindParams)}),
])
def test_variables(cls, counts):
    s = cls(instance_name="unit")
    for causality, n in counts.items():
        assert sum(v.causality == causality for v in s.specs) == n
    assert all(v.description for v in s.specs)
    assert all(v.unit for v in s.specs if v.kind == "Real")
    assert len({v.name for v in s.specs}) == len(s.specs)


def test_outputs_are_valid_after_initialisation():
    c = ready(QuadController)
    y = dict(zip(CONTROLLER_OUTPUTS.names, c.get_real(c.outputs[:len(CONTROLLER_OUTPUTS)]), strict=True))
    assert y["omega1"] == pytest.approx(HOVER_RPM, rel=1e-12) and y["U1"] == pytest.approx(0.8 * 9.81)
    p = ready(QuadPlant, z_start=2.5)
    assert p.get_real([p.vr["z"], p.vr["thrust"]]) == pytest.approx([2.5, 0.8 * 9.81], rel=1e-12)
    t = ready(QuadTrajectory)
    assert t.get_real(t.outputs) == list(Mission().reference(0.0))


def test_outputs_are_valid_during_initialisation_mode():
    c = QuadController(instance_name="unit")
    c.setup_experiment(0.0)
    c.enter_initialization_mode()
    c.set_real([c.vr["z_d"]], [0.1])
    assert c.get_real([c.vr["e_z"]]) == pytest.approx([0.1])


def test_plant_step_is_rk4_of_the_core():
    s = ready(QuadPlant, max_step=0.002)
    u = [HOVER_RPM + 3.0, HOVER_RPM, HOVER_RPM - 2.0, HOVER_RPM + 1.0, 1.5, -0.5, 0.25]  # speeds, then a wind
    s.set_real(s.inputs, u)
    x = [0.0] * 12
    p = PlantParams()
    for k in range(10):
        assert s.do_step(k * 0.01, 0.01)
        for j in range(5):
            x = rk4_step(lambda t, xx: plant.derivatives(t, xx, u, p), k * 0.01 + j * 0.002, x, 0.002)
    assert s.get_real(s.outputs[:12]) == x
    diag = s.get_real(s.outputs[12:18])
    assert diag == list(plant.outputs(0.0, x, u, p))
    assert s.get_real(s.outputs[18:]) == plant.derivatives(0.1, x, u, p)  # der_* at the current inputs


def test_controller_outputs_follow_inputs_without_a_step():
    c = ready(QuadController)
    before = c.get_real([c.vr["omega1"], c.vr["e_x"]])
    c.set_real([c.vr["x"], c.vr["z"]], [0.3, -0.1])
    after = c.get_real([c.vr["omega1"], c.vr["e_x"]])
    assert after[1] == pytest.approx(-0.3) and after[0] > before[0]


def test_trajectory_follows_the_mission_and_takes_waypoints():
    t = ready(QuadTrajectory)
    m = Mission()
    for k in range(200):
        assert t.do_step(k * 0.1, 0.1)
        assert t.get_real(t.outputs) == list(m.reference(k * 0.1 + 0.1))
    w = ready(QuadTrajectory, waypoints="0 0 0 0 0\n5 1 2 3 0\n")
    for _ in range(50):
        w.do_step(w._time, 0.1)
    assert w.get_real([w.vr[n] for n in ("x_d", "y_d", "z_d")]) == pytest.approx([1, 2, 3], abs=1e-12)


@pytest.mark.parametrize(("call", "expect"), [
    (lambda s: s.do_step(0.5, 0.01), "do_step at t = 0.5 s, expected the communication point t = 0.0 s"),
    (lambda s: s.do_step(0.0, 0.0), "do_step with step size 0.0 s at t = 0.0 s; expected > 0"),
    (lambda s: s.do_step(0.0, -0.1), "do_step with step size -0.1 s"),
])
def test_bad_do_step_is_refused_with_expected_and_actual(call, expect):
    s = ready(QuadPlant)
    assert call(s) is False
    assert any(expect in m for m in messages(s))
    assert s.log_queue[-1].status == Fmi2Status.error
    assert s.do_step(0.0, 0.01)  # still usable


def test_do_step_before_initialisation_is_refused():
    s = QuadPlant(instance_name="unit")
    assert s.do_step(0.0, 0.01) is False
    assert "initialise the FMU first" in messages(s)[-1]


@pytest.mark.parametrize(("cls", "name", "value", "expect"), [
    (QuadPlant, "m", -0.8, "parameter m = -0.8 kg is invalid: expected > 0 kg"),
    (QuadPlant, "Cf", math.nan, "parameter Cf = nan N/rpm2 is invalid: expected a finite number"),
    (QuadPlant, "max_step", 0.0, "parameter max_step = 0.0 s is invalid: expected > 0 s"),
    (QuadPlant, "flap_omega", "fast", "PlantParams.flap_omega = 'fast' is invalid: expected one of rms"),
    (QuadController, "filter_wn", -1.0, "parameter filter_wn = -1.0 rad/s is invalid"),
    (QuadTrajectory, "climb_ramp", 6.0, "MissionParams.climb_ramp = 6.0 s is invalid"),
    (QuadTrajectory, "waypoints", "0 0 0 0 0\n1 2 3\n", "waypoint table row 2 (line 2): expected 5 values"),
])
def test_invalid_parameters_fail_initialisation_with_their_name(cls, name, value, expect):
    with pytest.raises(ValueError):
        ready(cls, **{name: value})
    # the logged message is reached before the error leaves the slave
    s = cls(instance_name="unit")
    s.enter_initialization_mode()
    setter = {float: s.set_real, str: s.set_string}[type(value)]
    setter([s.vr[name]], [value])
    with pytest.raises(ValueError):
        s.exit_initialization_mode()
    assert any(expect in m and m.startswith("unit: initialisation failed") for m in messages(s)), messages(s)


@pytest.mark.parametrize(("call", "expect"), [
    (lambda s: s.set_real([s.vr["x"]], [1.0]), "cannot set x: it is an output"),
    (lambda s: s.set_real([s.vr["flap_on"]], [1.0]), "cannot set flap_on as Real: it is a Boolean variable"),
    (lambda s: s.set_real([999], [1.0]), "cannot set value reference 999: no such variable"),
    (lambda s: s.get_real([s.vr["flap_omega"]]), "cannot read flap_omega as Real: it is a String variable"),
    (lambda s: s.set_real([s.vr["m"]], [1.0]), "cannot set parameter m after initialisation"),
])
def test_bad_get_and_set_are_refused_with_the_variable_name(call, expect):
    s = ready(QuadPlant)
    with pytest.raises(ValueError, match="unit: "):
        call(s)
    assert expect in messages(s)[-1]


def test_log_messages_are_printf_safe():
    s = QuadPlant(instance_name="unit")
    s.log("throttle at 100% of %s")
    assert s.log_queue[-1].msg == "throttle at 100%% of %%s"


def _run(s, t0, n, h=0.01):
    out = []
    for k in range(n):
        assert s.do_step(t0 + k * h, h)
        out.append(s.get_real(s.outputs))
    return out


@pytest.mark.parametrize("cls", CLASSES)
def test_fmu_state_rollback_is_bit_identical(cls):
    s = ready(cls, **({"turbulence_W20": 7.72, "seed": 4} if cls is QuadWind else {}))
    if cls is QuadPlant:
        s.set_real(s.inputs, [HOVER_RPM + 5, HOVER_RPM - 5, HOVER_RPM + 2, HOVER_RPM, 2.0, 0.0, -1.0])
    if cls is QuadController:
        s.set_real([s.vr["x_d"], s.vr["z_d"], s.vr["psi"]], [0.5, 1.0, 1e-6])
    _run(s, 0.0, 20)
    saved = s._get_fmu_state()
    first = _run(s, 0.2, 30)
    s._set_fmu_state(saved)
    assert _run(s, 0.2, 30) == first
    fresh = cls(instance_name="other")
    fresh._set_fmu_state(cls._fmu_state_from_bytes(cls._fmu_state_to_bytes(saved)))
    assert _run(fresh, 0.2, 30) == first
    json.dumps(saved)  # serialisable as it is


def test_layouts_reach_the_slaves():
    p = QuadPlant(instance_name="u")
    assert [p.specs[i].name for i in p.inputs] == list(PLANT_INPUTS.names + WIND.names)
    assert [v.name for v in p.specs[7:25]] == list(PLANT_STATE.names + PLANT_OUTPUTS.names)
    c = QuadController(instance_name="u")
    assert [c.specs[i].name for i in c.inputs] == list(PLANT_STATE.names + REFERENCE.names)


def test_repeated_reads_and_writes_take_the_checked_plan_and_stay_correct():
    s = ready(QuadPlant, m=0.8)
    names = ["z", "x", "thrust", "der_z", "y"]  # out of order, a lazy der_* among them
    vrs = [s.vr[n] for n in names]
    first = s.get_real(list(vrs))
    assert s.get_real(list(vrs)) == first
    assert s.get_real(sorted(vrs)) == [first[names.index(n)] for n in sorted(names, key=s.vr.get)]
    inputs = list(s.inputs[:len(PLANT_INPUTS)])
    for k in range(3):
        s.set_real(list(inputs), [HOVER_RPM + k] * 4)  # contiguous: the slice path
        assert s.get_real(list(inputs)) == [HOVER_RPM + k] * 4
        s.do_step(0.01 * k, 0.01)
    s.set_real(list(inputs), [HOVER_RPM + 7] * 4)  # der_* follow the newest inputs
    x = s.get_real(s.outputs[:12])
    assert s.get_real([s.vr["der_z"]]) == [plant.derivatives(0.0, x, [HOVER_RPM + 7] * 4, s.params)[2]]
    s.set_real(list(reversed(inputs)), [1.0, 2.0, 3.0, 4.0])  # not contiguous: the element path
    assert s.get_real(list(inputs)) == [4.0, 3.0, 2.0, 1.0]


def test_a_plan_checked_in_initialisation_does_not_let_a_parameter_through_later():
    s = QuadPlant(instance_name="unit")
    s.setup_experiment(0.0)
    s.enter_initialization_mode()
    s.set_real([s.vr["m"]], [0.9])  # allowed now
    s.exit_initialization_mode()
    with pytest.raises(ValueError, match="cannot set parameter m after initialisation"):
        s.set_real([s.vr["m"]], [1.0])
    assert s.value("m") == 0.9
    with pytest.raises(ValueError, match="cannot set value reference 999"):
        s.set_real([s.vr["omega1"], 999], [1.0, 2.0])


def test_a_write_of_the_wrong_length_is_refused_and_changes_nothing():
    s = ready(QuadPlant)
    before = s.get_real(list(s.inputs))
    with pytest.raises(ValueError):
        s.set_real(list(s.inputs), [1.0, 2.0])
    assert s.get_real(list(s.inputs)) == before
    assert len(s._values) == len(s.specs)
