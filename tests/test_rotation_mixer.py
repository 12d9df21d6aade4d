"""Rotation matrix and mixer: orthonormality, agreement with Rz Ry Rx, exact inversion of eq 7."""

from __future__ import annotations

import numpy as np
import pytest

from fmus.core.mixer import controls_from_speeds_sq, speeds_sq_from_controls
from fmus.core.params import PlantParams
from fmus.core.rotation import rotation


def _rz_ry_rx(phi, theta, psi):
    c, s = np.cos, np.sin
    rx = np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
    ry = np.array([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
    rz = np.array([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
    return rz @ ry @ rx


def test_rotation_is_orthonormal_with_unit_determinant():
    rng = np.random.default_rng(7)
    for phi, theta, psi in rng.uniform(-np.pi, np.pi, size=(200, 3)):
        r = np.array(rotation(phi, theta, psi)).reshape(3, 3)
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-14)
        assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-14)
        np.testing.assert_allclose(r, _rz_ry_rx(phi, theta, psi), atol=1e-14)


@pytest.mark.parametrize("p", [PlantParams(), PlantParams(Cf=2.2e-5, Cq=4e-7, l=0.25)], ids=["paper", "other"])
def test_mixer_and_eq7_invert_each_other(p):
    rng = np.random.default_rng(3)
    for w in rng.uniform(0.0, 4e6, size=(200, 4)):
        u = controls_from_speeds_sq(*w, p)
        np.testing.assert_allclose(speeds_sq_from_controls(*u, p), w, rtol=1e-12, atol=1e-6)
    for u in rng.uniform([0, -1, -1, -1e-4], [20, 1, 1, 1e-4], size=(200, 4)):
        w = speeds_sq_from_controls(*u, p)
        np.testing.assert_allclose(controls_from_speeds_sq(*w, p), u, rtol=1e-12, atol=1e-15)


def test_mixer_at_hover_gives_the_trim_speed():
    p = PlantParams()
    w = speeds_sq_from_controls(p.m * p.g, 0.0, 0.0, 0.0, p)
    np.testing.assert_allclose(w, [1.574765e6] * 4, rtol=1e-6)  # docs/model.md §2.5
    np.testing.assert_allclose(np.sqrt(w), [1254.8965] * 4, rtol=1e-7)


def test_rotor_signs_follow_the_x_layout():
    """Rotor 1 front left, 2 front right, 3 rear right, 4 rear left; 1 and 3 give +z torque."""
    p = PlantParams()
    _, roll, pitch, yaw = controls_from_speeds_sq(1.0, 0.0, 0.0, 0.0, p)
    assert roll > 0 and pitch < 0 and yaw > 0  # front-left rotor rolls right side down, pitches nose down
    _, roll, pitch, yaw = controls_from_speeds_sq(0.0, 0.0, 1.0, 0.0, p)
    assert roll < 0 and pitch > 0 and yaw > 0
