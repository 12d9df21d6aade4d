"""Plant: hover trim, free fall, flapping force, and the hover Jacobian against the closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmus.core import plant
from fmus.core.layout import PLANT_STATE
from fmus.core.params import PlantParams

from .conftest import HOVER_RPM, jacobian

IX = PLANT_STATE.index


def hover_speed(p: PlantParams) -> float:
    return math.sqrt(p.m * p.g / (4.0 * p.Cf))


def test_hover_trim_balances_gravity(plant_params):
    assert hover_speed(plant_params) == pytest.approx(HOVER_RPM, abs=5e-5)
    dx = plant.derivatives(0.0, [1.0, -2.0, 3.0, 0, 0, 0.3, 0, 0, 0, 0, 0, 0], [HOVER_RPM] * 4, plant_params)
    np.testing.assert_allclose(dx, 0.0, atol=1e-7)  # 1254.8965 is rounded to 0.1 mrpm
    dx = plant.derivatives(0.0, [0.0] * 12, [hover_speed(plant_params)] * 4, plant_params)
    np.testing.assert_allclose(dx, 0.0, atol=1e-14)


def test_zero_rotor_speed_is_free_fall(plant_params):
    x = [0, 0, 5, 0.1, -0.2, 0.3, 1.0, -1.0, 2.0, 0, 0, 0]
    dx = plant.derivatives(0.0, x, [0.0] * 4, plant_params)
    np.testing.assert_allclose(dx[6:], [0, 0, -9.81, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(dx[:6], x[6:], atol=0)


def test_negative_speeds_are_clipped_and_counted(plant_params):
    u = [-100.0, HOVER_RPM, -5.0, HOVER_RPM]
    dx = plant.derivatives(0.0, [0.0] * 12, u, plant_params)
    dx0 = plant.derivatives(0.0, [0.0] * 12, [0.0, HOVER_RPM, 0.0, HOVER_RPM], plant_params)
    assert dx == dx0
    y = dict(zip(("beta", "beta_perp", "mu", "alpha", "thrust", "clipped"),
                 plant.outputs(0.0, [0.0] * 12, u, plant_params), strict=True))
    assert y["clipped"] == 2
    assert y["thrust"] == pytest.approx(2 * plant_params.Cf * HOVER_RPM**2, rel=1e-14)


@pytest.mark.parametrize("mode", ["rms", "mean", "per_rotor"])
def test_flapping_force_opposes_velocity_and_vanishes_at_rest(mode):
    p = PlantParams(flap_omega=mode)
    rng = np.random.default_rng(11)
    for vx, vy in rng.normal(size=(50, 2)):
        x = [0, 0, 0, 0, 0, 0, vx, vy, 0, 0, 0, 0]
        a = plant.derivatives(0.0, x, [HOVER_RPM] * 4, p)
        drag = np.array(a[6:8])  # level attitude: horizontal acceleration is the flapping force / m
        v = np.array([vx, vy])
        assert drag @ v < 0.0
        # with A1c = A1s the force acts at 45 degrees to the velocity
        cosang = drag @ v / (np.linalg.norm(drag) * np.linalg.norm(v))
        assert cosang == pytest.approx(-math.cos(math.pi / 4.0), abs=1e-12)
    a0 = plant.derivatives(0.0, [0.0] * 12, [HOVER_RPM] * 4, p)
    assert a0[6] == 0.0 and a0[7] == 0.0


def test_flapping_angles_follow_eq3(plant_params):
    v = 1.5
    y = plant.outputs(0.0, [0, 0, 0, 0, 0, 0, v, 0, 0, 0, 0, 0], [HOVER_RPM] * 4, plant_params)
    tip = plant_params.k_w * HOVER_RPM * plant_params.r  # 13.141 m/s
    assert tip == pytest.approx(13.141245, rel=1e-6)
    assert y[2] == pytest.approx(v / tip, rel=1e-12)
    assert y[0] == pytest.approx(-v / tip * 1.5, rel=1e-12) and y[1] == pytest.approx(y[0], rel=1e-12)
    assert y[3] == 0.0
    off = plant.outputs(0.0, [0, 0, 0, 0, 0, 0, v, 0, 0, 0, 0, 0], [HOVER_RPM] * 4, PlantParams(flap_on=False))
    assert off[0] == off[1] == 0.0 and off[2] == pytest.approx(y[2])


def _closed_form(p: PlantParams, kc: float, psi0: float = 0.0):
    g = p.g
    a = np.zeros((12, 12))
    for i in range(6):
        a[i, i + 6] = 1.0
    a[6, 3], a[6, 4] = g * math.sin(psi0), g * math.cos(psi0)
    a[7, 3], a[7, 4] = -g * math.cos(psi0), g * math.sin(psi0)
    a[6, 6], a[6, 7], a[7, 6], a[7, 7] = -kc, -kc, kc, -kc  # A1c = A1s
    return a


@pytest.mark.parametrize(
    ("k_w", "flap_on", "psi0", "kc"),
    [
        (math.pi / 30.0, True, 0.0, 1.119757),  # docs/model.md §2.5
        (1.0, True, 0.0, 0.117261),
        (math.pi / 30.0, False, 0.0, 0.0),
        (math.pi / 30.0, True, 0.7, 1.119757),
    ],
)
def test_hover_jacobian_matches_closed_form(k_w, flap_on, psi0, kc):
    p = PlantParams(k_w=k_w, flap_on=flap_on)
    w_h = hover_speed(p)
    x0 = [0.0] * 12
    x0[IX["psi"]] = psi0
    a = jacobian(lambda x: plant.derivatives(0.0, x, [w_h] * 4, p), x0)
    kc_exact = 2 * p.A1c * math.sqrt(p.Cf * p.g) / (p.k_w * math.sqrt(p.m) * p.r) if flap_on else 0.0
    assert kc_exact == pytest.approx(kc, abs=5e-7)  # the notes print 6 decimals
    np.testing.assert_allclose(a, _closed_form(p, kc_exact, psi0), rtol=1e-6, atol=1e-9)
    if flap_on:
        assert -a[6, 6] == pytest.approx(kc_exact, rel=1e-6)
        eig = np.sort_complex(np.linalg.eigvals(a))
        np.testing.assert_allclose(eig[:2], [-kc_exact - 1j * kc_exact, -kc_exact + 1j * kc_exact], rtol=1e-6)


def test_hover_input_jacobian_matches_closed_form(plant_params):
    p = plant_params
    w_h = hover_speed(p)
    b = jacobian(lambda w: plant.derivatives(0.0, [0.0] * 12, w, p), [w_h] * 4)
    assert np.all(b[:8] == 0.0)
    # docs/model.md §2.5, rows for rotor speeds in rpm
    np.testing.assert_allclose(b[8], [3.908689e-3] * 4, rtol=1e-6)
    np.testing.assert_allclose(b[9], 7.370294e-1 * np.array([1, -1, -1, 1]), rtol=1e-6)
    np.testing.assert_allclose(b[10], 7.370294e-1 * np.array([-1, -1, 1, 1]), rtol=1e-6)
    np.testing.assert_allclose(b[11], 5.504813e-5 * np.array([1, -1, 1, -1]), rtol=1e-6)
    # and in U1..U4: B(9,1) = 1/m, B(10,2) = l/(sqrt2 Ixx), B(12,4) = 1/Izz
    assert b[8, 0] / (2 * w_h * p.Cf) == pytest.approx(1.25, rel=1e-9)
    assert b[9, 0] / (2 * w_h * p.Cf) == pytest.approx(235.702261, rel=1e-8)
    assert b[11, 0] / (2 * w_h * p.Cq) == pytest.approx(666.666667, rel=1e-8)


@pytest.mark.parametrize("mode", ["mean", "per_rotor"])
def test_flap_omega_options_agree_at_hover(mode):
    w_h = hover_speed(PlantParams())
    x0 = [0, 0, 0, 0.02, -0.01, 0.1, 0.5, -0.3, 0.1, 0, 0, 0]
    ref = plant.derivatives(0.0, x0, [w_h] * 4, PlantParams())
    alt = plant.derivatives(0.0, x0, [w_h] * 4, PlantParams(flap_omega=mode))
    np.testing.assert_allclose(alt, ref, rtol=1e-12, atol=1e-15)
