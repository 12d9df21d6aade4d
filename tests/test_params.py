"""Parameter dataclasses: the paper's defaults, and invalid values refused with a clear message."""

from __future__ import annotations

import dataclasses
import math

import pytest

from fmus.core.fields import coerce, describe, with_changes
from fmus.core.params import ControllerParams, MissionParams, PlantParams


def test_defaults_are_the_papers_values():
    p, c = PlantParams(), ControllerParams()
    assert (p.m, p.g, p.l, p.r, p.A1c, p.A1s) == (0.8, 9.81, 0.5, 0.1, 1.5, 1.5)
    assert (p.Ixx, p.Iyy, p.Izz, p.Cf, p.Cq) == (1.5e-3, 1.5e-3, 1.5e-3, 1.2459e-6, 3.29e-11)
    assert p.k_w == pytest.approx(math.pi / 30.0, rel=1e-15)
    assert (c.lam1, c.lam2, c.lam3, c.lam4) == (5e-5, 4e-5, 5e-5, 2e-3)
    assert (c.c1, c.c2, c.c3, c.c4, c.c5, c.c6, c.c7, c.c8) == (2.7, 2.5, 6, 5.5, 6, 5, 3, 2)
    assert (c.K_ux, c.K_uy, c.K_bth, c.K_bph) == (0.6, 0.9, 0.5, 0.8)
    assert (c.c_ux, c.c_uy, c.c_bth, c.c_bph) == (16, 15, 16, 22)
    assert (c.Gamma1, c.Gamma2, c.filter_wn, c.filter_zeta) == (7e-5, 7e-5, 100.0, 0.9)


@pytest.mark.parametrize("cls", [PlantParams, ControllerParams, MissionParams])
def test_every_field_has_unit_and_description(cls):
    for name, meta in describe(cls).items():
        assert "unit" in meta and meta["description"], name
        if meta["type"] is float:
            assert meta["unit"], f"{cls.__name__}.{name} has no unit"


@pytest.mark.parametrize(
    ("cls", "name", "value", "expect"),
    [
        (PlantParams, "m", 0.0, "PlantParams.m = 0.0 kg is invalid: expected > 0 kg"),
        (PlantParams, "m", -0.8, "PlantParams.m = -0.8 kg is invalid: expected > 0 kg"),
        (PlantParams, "Ixx", 0.0, "PlantParams.Ixx = 0.0 kg.m2 is invalid"),
        (PlantParams, "Izz", -1e-3, "PlantParams.Izz = -0.001 kg.m2 is invalid"),
        (PlantParams, "Cf", 0.0, "PlantParams.Cf = 0.0 N/rpm2 is invalid"),
        (PlantParams, "r", -0.1, "PlantParams.r = -0.1 m is invalid"),
        (PlantParams, "m", math.nan, "PlantParams.m = nan kg is invalid: expected a finite number"),
        (PlantParams, "g", math.inf, "PlantParams.g = inf m/s2 is invalid: expected a finite number"),
        (PlantParams, "m", "heavy", "PlantParams.m = 'heavy' kg is invalid: expected a real number"),
        (PlantParams, "A1c", -1.0, "PlantParams.A1c = -1.0 1 is invalid: expected >= 0"),
        (PlantParams, "flap_omega", "max", "expected one of rms, mean, per_rotor"),
        (PlantParams, "flap_on", 1, "PlantParams.flap_on = 1 is invalid: expected a boolean"),
        (ControllerParams, "m", -1.0, "ControllerParams.m = -1.0 kg is invalid"),
        (ControllerParams, "filter_wn", 0.0, "ControllerParams.filter_wn = 0.0 rad/s is invalid"),
        (ControllerParams, "Gamma1", -7e-5, "ControllerParams.Gamma1 = -7e-05 s2/m2 is invalid"),
        (MissionParams, "circle_radius", 0.0, "MissionParams.circle_radius = 0.0 m is invalid"),
        (MissionParams, "climb_ramp", 6.0, "MissionParams.climb_ramp = 6.0 s is invalid: expected <= climb_time/2"),
        (MissionParams, "psi", 2.0, "MissionParams.psi = 2.0 rad is invalid: expected >= -1.5 and <= 1.5 rad"),
    ],
)
def test_invalid_values_are_refused(cls, name, value, expect):
    with pytest.raises(ValueError) as info:
        cls(**{name: value})
    assert expect in str(info.value)


def test_params_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        PlantParams().m = 1.0  # type: ignore[misc]


def test_text_settings_are_coerced_and_validated():
    p = with_changes(PlantParams(), {"m": "1.2", "flap_on": "false", "flap_omega": "mean"})
    assert (p.m, p.flap_on, p.flap_omega) == (1.2, False, "mean")
    with pytest.raises(ValueError, match=r"PlantParams.m = -2.0 kg is invalid"):
        with_changes(PlantParams(), {"m": "-2"})
    with pytest.raises(ValueError, match=r"PlantParams.m: 'abc' is not a number \(unit kg\)"):
        coerce(PlantParams, "m", "abc")
    with pytest.raises(ValueError, match=r"PlantParams.flap_on: 'maybe' is not a boolean"):
        coerce(PlantParams, "flap_on", "maybe")
    with pytest.raises(KeyError, match=r"PlantParams has no parameter 'mass'; known parameters: A1c"):
        coerce(PlantParams, "mass", "1")
