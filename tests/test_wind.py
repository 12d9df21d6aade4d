"""Wind: the plant in moving air, and the wind component's steady wind, gust and Dryden turbulence.

The turbulence is checked against MIL-F-8785C's figures, not against its own output: its standard
deviation and mean over a long run, its power spectrum against the Dryden spectrum, the scale
lengths and intensities against the standard's formulas worked by hand.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import welch

from cosim.hosts import run_fmusim
from fmus.core import plant, wind
from fmus.core.params import PlantParams
from fmus.core.wind import WindParams

from .conftest import HOVER_RPM

LIGHT = 7.72  # m/s: W20 = 15 knots, MIL-F-8785C's light turbulence


def series(p: WindParams, h: float, n: int) -> np.ndarray:
    """The wind [m/s] at ``t = k h`` for k = 0 .. n - 1, as the wind FMU computes it (its core)."""
    c = wind.constants(p, h)
    s = wind.initial_state(c)
    out = np.empty((n, 3))
    for k in range(n):
        out[k] = wind.velocity(c, k * h, s)
        s = wind.advance(c, s, k + 1)
    return out


# ------------------------------------------------------------------------------------ the plant in wind
@pytest.mark.parametrize("flap_omega", ["rms", "mean", "per_rotor"])
def test_a_vehicle_at_rest_in_wind_feels_what_one_moving_against_still_air_feels(flap_omega):
    """Galilean invariance: at rest in a steady wind w, the flapping angles and every force are those of the
    same vehicle moving at -w in still air."""
    p = PlantParams(flap_omega=flap_omega)
    rng = np.random.default_rng(5)
    worst = 0.0
    for _ in range(50):
        attitude = rng.normal(0.0, 0.4, 3).tolist()
        rates = rng.normal(0.0, 0.5, 3).tolist()
        w = rng.normal(0.0, 4.0, 3).tolist()
        speeds = (HOVER_RPM * rng.uniform(0.8, 1.2, 4)).tolist()
        at_rest = [0.0, 0.0, 1.0, *attitude, 0.0, 0.0, 0.0, *rates]
        moving = [0.0, 0.0, 1.0, *attitude, -w[0], -w[1], -w[2], *rates]
        in_wind = plant.derivatives(0.0, at_rest, speeds + w, p)
        in_still_air = plant.derivatives(0.0, moving, speeds, p)
        # the kinematic rows differ (one moves); the forces and moments, rows 6 to 11, are the same
        worst = max(worst, float(np.max(np.abs(np.subtract(in_wind[6:], in_still_air[6:])))))
        assert plant.outputs(0.0, at_rest, speeds + w, p) == pytest.approx(
            plant.outputs(0.0, moving, speeds, p), rel=1e-12, abs=1e-12)
    print(f"largest difference of the accelerations: {worst:.3g} m/s2")
    assert worst <= 1e-12


def test_still_air_is_the_plant_without_wind_to_the_bit():
    rng = np.random.default_rng(1)
    for _ in range(100):
        x = rng.normal(0.0, 1.0, 12).tolist()
        speeds = (HOVER_RPM * rng.uniform(0.5, 1.5, 4)).tolist()
        assert plant.derivatives(0.0, x, speeds + [0.0, 0.0, 0.0], PlantParams()) == plant.derivatives(
            0.0, x, speeds, PlantParams())


def test_a_headwind_tilts_the_flapping_back_as_forward_flight_does():
    """A wind from ahead (along -x_B) is the apparent velocity +u: beta = -mu A1c < 0, drag along -x."""
    x = [0.0] * 12
    speeds = [HOVER_RPM] * 4
    beta, beta_perp, mu, alpha, thrust, _ = plant.outputs(0.0, x, speeds + [-3.0, 0.0, 0.0], PlantParams())
    vtip = HOVER_RPM * math.pi / 30.0 * 0.1
    assert mu == pytest.approx(3.0 / vtip, rel=1e-12) and alpha == 0.0
    assert beta == pytest.approx(-mu * 1.5, rel=1e-12) and beta_perp == pytest.approx(-mu * 1.5, rel=1e-12)
    dx = plant.derivatives(0.0, x, speeds + [-3.0, 0.0, 0.0], PlantParams())
    assert dx[6] == pytest.approx(-thrust / vtip * 1.5 * 3.0 / 0.8, rel=1e-12)  # eq 5 with u = 3 m/s


# ------------------------------------------------------------------------------------ the wind component
def test_the_dryden_figures_are_the_standards_at_a_worked_altitude():
    """h = 100 ft: L_u = 100/(0.177 + 0.0823)^1.2 ft, sigma_u = 0.1 W20/(0.2593)^0.4, L_w = 100 ft."""
    d = wind.dryden(WindParams(turbulence_W20=LIGHT, altitude=100 * 0.3048))
    assert d.L_w == pytest.approx(30.48, rel=1e-12)
    assert d.L_u == d.L_v == pytest.approx(100 / 0.2593**1.2 * 0.3048, rel=1e-12)  # 1.3e2 m
    assert d.sigma_w == pytest.approx(0.772, rel=1e-12)
    assert d.sigma_u == d.sigma_v == pytest.approx(0.772 / 0.2593**0.4, rel=1e-12)
    low, high = wind.dryden(WindParams(altitude=0.5)), wind.dryden(WindParams(altitude=2000.0))
    assert (low.altitude_ft, high.altitude_ft) == (10.0, 1000.0)  # the low-altitude model's range
    assert wind.dryden(WindParams(airspeed=0.0)).airspeed == wind.AIRSPEED_FLOOR


LONG = WindParams(turbulence_W20=LIGHT, altitude=30.0, airspeed=15.0, seed=7)  # L_u = 152 m, L_w = 30 m


@pytest.fixture(scope="module")
def long_run() -> np.ndarray:
    """5,000 s of :data:`LONG`'s turbulence at 10 ms (about 20 s to compute)."""
    return series(LONG, 0.01, 500_000)


def test_over_5000_s_the_turbulence_has_the_standards_deviation_and_no_mean(long_run):
    """5,000 s at 10 ms: per axis, the standard deviation within 12 % of sigma and the mean within 0.15 sigma."""
    d = wind.dryden(LONG)
    w = long_run
    sigma = np.array([d.sigma_u, d.sigma_v, d.sigma_w])
    ratio, mean = w.std(axis=0) / sigma, w.mean(axis=0) / sigma
    print(f"std/sigma per axis {np.round(ratio, 4)}, mean/sigma {np.round(mean, 4)}")
    assert np.all(np.abs(ratio - 1.0) <= 0.12) and np.all(np.abs(mean) <= 0.15)


def dryden_psd(f: np.ndarray, sigma: float, L: float, V: float, first_order: bool) -> np.ndarray:
    """MIL-F-8785C's one-sided spectra in temporal frequency, per Hz: ``2 pi Phi(omega)``, omega = 2 pi f."""
    s = L * 2.0 * np.pi * f / V
    if first_order:
        phi = sigma**2 * 2.0 * L / (np.pi * V) / (1.0 + s**2)
    else:
        phi = sigma**2 * L / (np.pi * V) * (1.0 + 3.0 * s**2) / (1.0 + s**2) ** 2
    return 2.0 * np.pi * phi


SPECTRUM_BAND = (0.04, 5.12)  # Hz: seven octaves, from 2.5 times u's corner (0.016 Hz) to a tenth of Nyquist
SPECTRUM_TOLERANCE = 0.15  # the octave means of Welch's estimate within 15 % of the Dryden spectrum
# Below the band Welch's 164 s segments hold too few periods to estimate; near Nyquist (50 Hz) the sampled
# turbulence carries the aliases of the continuous spectrum, as an exact discretisation must (+34 % at 20-40 Hz).


def test_the_turbulence_has_the_dryden_spectrum(long_run):
    """Welch's estimate, averaged over octaves of the band, against the Dryden spectrum of each axis."""
    d = wind.dryden(LONG)
    h = 0.01
    w = long_run
    worst = 0.0
    for axis, (sigma, L, first) in enumerate(((d.sigma_u, d.L_u, True), (d.sigma_v, d.L_v, False),
                                              (d.sigma_w, d.L_w, False))):
        f, pxx = welch(w[:, axis], fs=1.0 / h, nperseg=2**14)
        model = dryden_psd(f, sigma, L, d.airspeed, first)
        lo = SPECTRUM_BAND[0]
        while lo < SPECTRUM_BAND[1]:
            band = (f >= lo) & (f < 2 * lo)
            err = abs(pxx[band].mean() / model[band].mean() - 1.0)
            worst = max(worst, err)
            assert err <= SPECTRUM_TOLERANCE, ("uvw"[axis], lo, err)
            lo *= 2
    print(f"largest octave difference from the Dryden spectrum over {SPECTRUM_BAND} Hz: {worst:.3f}")


def test_the_gust_is_one_minus_cosine_to_the_bit():
    p = WindParams(mean_x=1.0, gust_start=2.0, gust_length=3.0, gust_x=4.0, gust_y=-2.0, gust_z=0.5)
    w = series(p, 0.01, 700)
    t = [k * 0.01 for k in range(700)]
    shape = np.array([0.5 * (1.0 - math.cos(2.0 * math.pi * ((tk - 2.0) / 3.0))) if 2.0 < tk < 5.0 else 0.0
                      for tk in t])
    assert np.array_equal(w[:, 0], 1.0 + shape * 4.0) and np.array_equal(w[:, 1], shape * -2.0)
    assert np.array_equal(w[:, 2], shape * 0.5)
    assert w[350, 0] == pytest.approx(5.0, abs=1e-12)  # the peak, mid-gust


def test_a_seed_is_a_series_and_another_seed_another():
    p = WindParams(turbulence_W20=LIGHT, seed=3)
    a, b = series(p, 0.01, 2000), series(p, 0.01, 2000)
    c = series(WindParams(turbulence_W20=LIGHT, seed=4), 0.01, 2000)
    assert np.array_equal(a, b)
    assert np.all(np.abs(a - c).max(axis=0) > 0.1)
    assert np.corrcoef(a[:, 2], c[:, 2])[0, 1] < 0.5


def test_the_normals_are_standard():
    """The counter-based generator: mean 0, variance 1, no skew, kurtosis 3 over 200,000 draws."""
    z = np.array([wind.normal(wind.mix32(9), n) for n in range(200_000)])
    assert abs(z.mean()) < 0.01 and abs(z.std() - 1.0) < 0.01
    assert abs((z**3).mean()) < 0.03 and abs((z**4).mean() - 3.0) < 0.06
    assert abs(np.corrcoef(z[:-1], z[1:])[0, 1]) < 0.01


def test_wind_parameters_are_checked():
    with pytest.raises(ValueError, match=r"WindParams\.gust_length = 0\.0 s is invalid"):
        WindParams(gust_length=0.0)
    with pytest.raises(ValueError, match=r"WindParams\.seed = 1\.5 is invalid: expected an integer"):
        WindParams(seed=1.5)
    with pytest.raises(ValueError, match=r"turbulence_W20 = -1\.0 m/s is invalid"):
        WindParams(turbulence_W20=-1.0)


# ------------------------------------------------------------------------------------ the wind FMUs
TURBULENT = {"turbulence_W20": LIGHT, "seed": 5, "mean_x": 2.0}


def test_the_wind_fmu_gives_the_same_turbulence_in_fmusim_fmi2_and_fmi3(built_fmus, built_fmus3, fmusim):
    """The same seed gives the same series in another host and in either FMI version, equal to the core's."""
    two = run_fmusim(fmusim, built_fmus["wind"], 2.0, 0.01, start=TURBULENT)
    three = run_fmusim(fmusim, built_fmus3["wind"], 2.0, 0.01, start=TURBULENT)
    assert two.returncode == 0 and three.returncode == 0, two.log[-2000:] + three.log[-2000:]
    core = series(WindParams(**TURBULENT), 0.01, 201)
    for run in (two, three):
        got = np.array([[r[run.columns.index(n)] for n in ("w_x", "w_y", "w_z")] for r in run.rows])
        assert got.shape == core.shape
        # fmusim's step is its own arithmetic's 0.01, which may differ from 0.01 in the last bits
        np.testing.assert_allclose(got, core, rtol=1e-12, atol=1e-13)
    assert two.rows == three.rows


def test_a_rollback_replays_the_same_turbulence(built_fmus):
    """get/set FMU state: the steps after a restored state give the same wind as the first time."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(built_fmus["wind"])
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(built_fmus["wind"]),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="wind")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["turbulence_W20"]], [LIGHT])
    fmu.setInteger([vr["seed"]], [8])
    fmu.exitInitializationMode()
    outs = [vr["w_x"], vr["w_y"], vr["w_z"]]
    for k in range(10):
        fmu.doStep(k * 0.01, 0.01)
    state = fmu.getFMUstate()
    first = []
    for k in range(10, 20):
        fmu.doStep(k * 0.01, 0.01)
        first.append(fmu.getReal(outs))
    fmu.setFMUstate(state)
    again = []
    for k in range(10, 20):
        fmu.doStep(k * 0.01, 0.01)
        again.append(fmu.getReal(outs))
    fmu.terminate()
    fmu.freeInstance()
    assert first == again
    assert np.allclose(first, series(WindParams(turbulence_W20=LIGHT, seed=8), 0.01, 21)[11:], rtol=0, atol=0)


def test_a_third_party_wind_fmu_in_km_per_hour_takes_the_wind_components_place(built_fmus, tmp_path):
    """A hand-written C FMU (other names, km/h, a compass bearing) swapped in through an SSP file flies the
    mission as our wind component does with the same steady wind."""
    from cosim import RunOptions, read_ssp, simulate, write_ssp
    from cosim.quadrotor import MISSION, default_system
    from cosim.system.model import Component, Connection

    from .c_fmus import build_c_fmu

    breeze = build_c_fmu("breeze", tmp_path)
    ours = default_system(built_fmus)
    ours.components["wind"].parameters.update({"mean_x": 2.0})  # 2 m/s towards world x
    theirs = default_system(built_fmus)
    theirs.components["wind"] = Component("wind", breeze, {"speed": 7.2, "bearing": 90.0})  # 7.2 km/h east
    theirs.connections = [c for c in theirs.connections if c.src != "wind"] + [
        Connection("wind", a, "plant", b) for a, b in (("east", "w_x"), ("north", "w_y"), ("up", "w_z"))]
    theirs, _ = read_ssp(write_ssp(theirs, tmp_path / "breeze.ssp"))
    runs = {}
    for tag, system in (("ours", ours), ("theirs", theirs)):
        s = simulate(system, tmp_path / tag, RunOptions(stop=8.0, step=1e-3, observers=(MISSION,)))
        assert s["status"] == "completed", s["message"]
        runs[tag] = s
    assert any("converted from km/h to m/s" in n for n in runs["theirs"]["notes"]), runs["theirs"]["notes"]
    a, b = (runs[t]["mission"]["max_abs_error"] for t in ("ours", "theirs"))
    assert a["x"] > 0.01  # the wind moves the vehicle: 2 m/s of drag on the climb
    for axis in "xyz":
        assert b[axis] == pytest.approx(a[axis], rel=1e-9, abs=1e-12)


def test_the_linear_rms_prediction_is_its_spectral_integral_and_its_lyapunov_solution():
    """Two independent computations of the linear loop's RMS error in Dryden turbulence agree."""
    from cosim.quadrotor.gusts import predicted_rms, wind_to_error

    pred = predicted_rms(WindParams(turbulence_W20=LIGHT))
    for axis in "xy":
        assert pred.integral[axis] == pytest.approx(pred.lyapunov[axis], rel=1e-4)
        assert 0.01 < pred.lyapunov[axis] < 0.1  # centimetres in light turbulence at hover
    T = wind_to_error()
    # a slow wind along x moves the vehicle (the drag over the loop's stiffness); the integrators remove a
    # steady one at last (zero gain at zero frequency); the vertical wind has no linear path to the height
    slow = np.abs(T(0.1j))
    assert slow[0, 0] > 1e-3 and abs(T.dcgain()[0, 0]) < 1e-9 and slow[2, 2] < 1e-9


def test_the_run_plots_show_the_wind_when_it_blows(tmp_path):
    from cosim.quadrotor.plots import plot_run

    t = np.arange(0.0, 1.0, 0.1)
    head = ["time", "plant.phi", "plant.theta", "wind.w_x", "wind.w_y", "wind.w_z"]
    for tag, gust in (("still", 0.0), ("gusty", 2.0)):
        rows = np.column_stack([t, 0 * t, 0 * t, gust * np.sin(t), 0 * t, 0 * t])
        (tmp_path / tag).mkdir()
        path = tmp_path / tag / "results.csv"
        path.write_text(",".join(head) + "\n" + "\n".join(",".join(repr(float(v)) for v in r) for r in rows) + "\n")
        names = {p.name for p in plot_run(path, tmp_path / tag)}
        assert names == ({"attitude.png", "wind.png"} if gust else {"attitude.png"}), names
