"""Controller: trim at hover, the error dynamics the backstepping design promises, the estimator's
Lyapunov cancellation, and the hover poles against the ideal design and the command-filter limit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmus.core import controller, plant
from fmus.core.closed_loop import ClosedLoop
from fmus.core.layout import CONTROLLER_OUTPUTS, CONTROLLER_STATE, PLANT_OUTPUTS
from fmus.core.params import ControllerParams, PlantParams
from fmus.core.trajectory import WaypointTrajectory

from .conftest import HOVER_RPM, jacobian

OUT = CONTROLLER_OUTPUTS.index
CS = CONTROLLER_STATE.index


def hover_inputs(z=4.0, psi=0.0):
    x = [1.0, -2.0, z, 0.0, 0.0, psi, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    ref = [1.0, 0.0, 0.0, -2.0, 0.0, 0.0, z, 0.0, 0.0, psi, 0.0, 0.0]
    return x + ref


@pytest.mark.parametrize("psi", [0.0, 0.6])
def test_hover_trim(controller_params, psi):
    dxc, y = controller.evaluate(0.0, controller.initial_state(), hover_inputs(psi=psi), controller_params)
    np.testing.assert_allclose(dxc, 0.0, atol=1e-12)
    np.testing.assert_allclose(y[OUT["U1"]:OUT["U4"] + 1], [0.8 * 9.81, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(y[:4], [HOVER_RPM] * 4, atol=5e-5)
    assert y[OUT["saturated"]] == 0.0


def test_singular_points_raise_with_the_vanishing_quantity(controller_params):
    u = hover_inputs()
    u[4] = math.pi / 2  # thrust axis horizontal
    with pytest.raises(ZeroDivisionError, match=r"cos\(theta\)cos\(phi\)"):
        controller.evaluate(0.0, controller.initial_state(), u, controller_params)


def _random_case(rng):
    # yaw errors stay tiny: Cq/Cf = 2.6e-5 m makes any sizeable yaw torque saturate the mixer
    x = np.concatenate([rng.uniform(-3, 3, 3), rng.uniform(-0.15, 0.15, 2), rng.uniform(-0.5, 0.5, 1),
                        rng.uniform(-2, 2, 3), rng.uniform(-0.3, 0.3, 2), rng.uniform(-1e-6, 1e-6, 1)])
    ref = np.array([x[0] + rng.uniform(-0.2, 0.2), x[6] + rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3),
                    x[1] + rng.uniform(-0.2, 0.2), x[7] + rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3),
                    x[2] + rng.uniform(-0.2, 0.2), x[8] + rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3),
                    x[5] + rng.uniform(-1e-6, 1e-6), 0.0, 0.0])
    xc = np.zeros(len(CONTROLLER_STATE))
    xc[:4] = rng.uniform(-0.5, 0.5, 4)
    xc[4:6] = rng.uniform(-0.05, 0.05, 2)
    xc[6:] = rng.uniform(-0.05, 0.05, 8)
    return x.tolist(), ref.tolist(), xc.tolist()


def _regressors(x):
    """phi_x, phi_y, phi_z of eq 8, from the rotation matrix built with numpy."""
    c, s = np.cos, np.sin
    phi, th, psi = x[3:6]
    rx = np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
    ry = np.array([[c(th), 0, s(th)], [0, 1, 0], [-s(th), 0, c(th)]])
    rz = np.array([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
    r = rz @ ry @ rx
    ub, vb, _ = r.T @ np.array(x[6:9])
    a = math.atan2(vb, ub)
    return [np.array([r[k, 0] * c(a) + r[k, 1] * s(a), r[k, 0] * s(a) - r[k, 1] * c(a)]) for k in range(3)]


def _error_dynamics(x, ref, xc, cp, pp):
    """Errors, their time derivatives from the true plant, and the raw virtual controls."""
    dxc, y = controller.evaluate(0.0, xc, x + ref, cp)
    assert y[OUT["saturated"]] == 0.0
    dx = plant.derivatives(0.0, x, y[:4], pp)
    flap = plant.outputs(0.0, x, y[:4], pp)
    xi = np.array([flap[PLANT_OUTPUTS.index["beta"]], flap[PLANT_OUTPUTS.index["beta_perp"]]])
    U1 = y[OUT["U1"]]
    wn, zeta = cp.filter_wn, cp.filter_zeta
    raw = {}
    for name, col in (("ux", "f_ux"), ("uy", "f_uy")):
        q1, q2 = xc[CS[col]], xc[CS[col + "_dot"]]
        raw[name] = q1 + (dxc[CS[col + "_dot"]] + 2 * zeta * wn * q2) / wn**2
    chans = {}
    for axis, (ip, iv, lam, c_a, c_b, integral) in {
        "x": (0, 6, cp.lam2, cp.c3, cp.c4, xc[CS["I3"]]),
        "y": (1, 7, cp.lam3, cp.c5, cp.c6, xc[CS["I5"]]),
        "z": (2, 8, cp.lam1, cp.c1, cp.c2, xc[CS["I1"]]),
    }.items():
        pd, vd, ad = ref[3 * ip:3 * ip + 3]
        e_a = pd - x[ip]
        e_b = vd + lam * integral + c_a * e_a - x[iv]
        de_a = vd - x[iv]
        de_b = ad + lam * e_a + c_a * de_a - dx[iv]
        chans[axis] = (e_a, e_b, de_b, c_b)
    return chans, xi, U1, raw, dxc


@pytest.mark.parametrize("seed", range(20))
def test_backstepping_error_dynamics(seed):
    """With the true flapping angles xi, e2' = -e1 - c2 e2 - (U1/m) phi_z^T (xi - xi_hat), and
    likewise for x and y plus the thrust-direction error (U1/m)(beta_u - u)."""
    rng = np.random.default_rng(seed)
    x, ref, xc = _random_case(rng)
    pp, cp = PlantParams(), ControllerParams()
    chans, xi, U1, raw, _ = _error_dynamics(x, ref, xc, cp, pp)
    xi_t = xi - np.array(xc[4:6])
    phx, phy, phz = _regressors(x)
    r13 = math.cos(x[5]) * math.sin(x[4]) * math.cos(x[3]) + math.sin(x[5]) * math.sin(x[3])
    r23 = math.sin(x[5]) * math.sin(x[4]) * math.cos(x[3]) - math.cos(x[5]) * math.sin(x[3])
    thrust_dir = {"x": raw["ux"] - r13, "y": raw["uy"] - r23, "z": 0.0}
    for axis, ph in (("x", phx), ("y", phy), ("z", phz)):
        e_a, e_b, de_b, c_b = chans[axis]
        expect = -e_a - c_b * e_b - U1 / pp.m * (ph @ xi_t) + U1 / pp.m * thrust_dir[axis]
        assert de_b == pytest.approx(expect, rel=1e-9, abs=1e-9), axis


@pytest.mark.parametrize("seed", range(10))
def test_estimator_cancels_the_parameter_error_terms(seed):
    """Corrected eq 27: in V = ... + xi~^T Gamma^-1 xi~ / 2 every term in xi~ cancels (xi constant)."""
    rng = np.random.default_rng(100 + seed)
    x, ref, xc = _random_case(rng)
    cp = ControllerParams(Gamma1=3e-3, Gamma2=5e-3)
    chans, xi, U1, _, dxc = _error_dynamics(x, ref, xc, cp, PlantParams())
    xi_t = xi - np.array(xc[4:6])
    phx, phy, phz = _regressors(x)
    cross = -U1 / cp.m * sum(chans[a][1] * (ph @ xi_t) for a, ph in (("x", phx), ("y", phy), ("z", phz)))
    dxi_t = -np.array(dxc[4:6])  # xi constant: d/dt xi~ = -d/dt xi_hat
    adapt = xi_t @ (dxi_t / np.array([cp.Gamma1, cp.Gamma2]))
    assert cross + adapt == pytest.approx(0.0, abs=1e-12 * (abs(cross) + 1e-12) + 1e-14)
    assert abs(cross) > 1e-6  # the check is not vacuous


def _hover_poles(cp: ControllerParams) -> np.ndarray:
    """Poles of the closed loop linearised at hover (estimator states left out: Gamma = 0)."""
    hold = WaypointTrajectory([0.0, 1.0], [0, 0], [0, 0], [4, 4], [0, 0])
    loop = ClosedLoop(PlantParams(), cp, hold)
    z0 = loop.initial_state([0, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0])
    a = jacobian(lambda z: loop.derivatives(5.0, z), z0)
    keep = [i for i in range(len(z0)) if i not in (12 + CS["beta_hat"], 12 + CS["beta_perp_hat"])]
    return np.linalg.eigvals(a[np.ix_(keep, keep)])


def test_hover_poles_contain_the_ideal_altitude_and_yaw_dynamics():
    cp = ControllerParams(Gamma1=0.0, Gamma2=0.0)
    poles = _hover_poles(cp)
    for lam, c_a, c_b in ((cp.lam1, cp.c1, cp.c2), (cp.lam4, cp.c7, cp.c8)):
        ideal = np.linalg.eigvals(np.array([[0, 1, 0], [-lam, -c_a, 1], [0, -1, -c_b]]))
        for p in ideal:
            assert np.min(np.abs(poles - p)) < 1e-6 * max(1.0, abs(p)), p
    assert np.max(poles.real) < 0.0


def test_command_filter_stability_limit_matches_the_notes():
    """docs/model.md §3.1: with zeta = 0.9 the hover loop loses stability below wn = 53.9 rad/s."""
    def unstable(wn):
        return np.max(_hover_poles(ControllerParams(Gamma1=0.0, Gamma2=0.0, filter_wn=wn)).real) > 0.0

    assert not unstable(100.0) and unstable(50.0)
    lo, hi = 50.0, 100.0
    while hi - lo > 0.01:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if unstable(mid) else (lo, mid)
    assert hi == pytest.approx(53.9, abs=0.1)
