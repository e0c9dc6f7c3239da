"""Simulated flight tests (flight/simulate.py)."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.errors import ModelError
from minirotor.flight.simulate import Turbulence, pilot_gains, simulate_flight_test, simulate_manoeuvre
from minirotor.ident.spectra import spectral_matrix
from minirotor.model import load_preset


@pytest.fixture(scope="module")
def r50():
    return load_preset("r50-hover").model()


def test_same_seed_gives_the_same_record_and_another_seed_other_noise(r50):
    a = simulate_manoeuvre(r50, "lat", seed=4, duration=40.0)
    b = simulate_manoeuvre(r50, "lat", seed=4, duration=40.0)
    c = simulate_manoeuvre(r50, "lat", seed=5, duration=40.0)
    for name in a.names:
        np.testing.assert_array_equal(a[name], b[name])
    assert not np.array_equal(a["p"], c["p"])
    np.testing.assert_array_equal(a["lat"], c["lat"])  # noise is on the outputs only


def test_sensor_noise_has_the_requested_signal_to_noise_ratio(r50):
    clean = simulate_manoeuvre(r50, "lon", duration=60.0, snr_db=np.inf)
    noisy = simulate_manoeuvre(r50, "lon", duration=60.0, snr_db=20.0)
    for name in ("q", "theta", "az"):
        noise = noisy[name] - clean[name]
        signal = clean[name] - clean[name].mean()
        ratio_db = 20 * np.log10(np.std(signal) / np.std(noise))
        assert ratio_db == pytest.approx(20.0, abs=0.3)  # 6000 samples: std of the std ≈ 1 %


def test_pilot_holds_the_unstable_hover_near_trim_with_correlated_inputs(r50):
    """R-50 hover has eigenvalues +0.31 ± 0.09j; open loop it would grow e^36 over a 116 s sweep."""
    assert max(np.linalg.eigvals(r50.A).real) == pytest.approx(0.307, abs=0.005)
    rec = simulate_manoeuvre(r50, "lat", index=2)  # the 110 s sweep
    assert rec.duration == pytest.approx(116.0)
    assert np.max(np.abs(rec["phi"])) < np.radians(5)
    assert np.max(np.abs(rec["theta"])) < np.radians(2)
    assert np.max(np.abs(rec["u"])) < 1.0 and np.max(np.abs(rec["v"])) < 2.0  # [m/s]
    # the off-axis inputs are the pilot's feedback: non-zero and coherent with the swept input
    s = spectral_matrix(
        [rec.detrend().matrix(["lat", "lon", "ped"])],
        rec.dt,
        20.0,
        np.geomspace(1.0, 20.0, 30),
        channels=("lat", "lon", "ped"),
    )
    assert np.std(rec["lon"]) > 0.1 * np.std(rec["lat"])
    assert np.max(s.coherence()[0, 1]) > 0.5
    k = pilot_gains(r50)
    assert np.all(k[:, [r50.states.index(x) for x in ("a", "b", "c", "d", "rfb")]] == 0)


def test_actuator_delay_shifts_the_recorded_input(r50):
    rec = simulate_manoeuvre(r50, "ped", "doublet", snr_db=np.inf, actuator_delay=0.05, lead=3.0)
    k0 = 300  # the doublet starts at t = 3 s; the actuator follows 5 samples later
    ped = rec["ped"]
    assert abs(ped[k0 + 4]) < 1e-12
    assert ped[k0 + 5] == pytest.approx(0.10)
    with pytest.raises(ModelError, match="multiple of the sample interval"):
        simulate_manoeuvre(r50, "ped", "doublet", actuator_delay=0.015)


def test_verification_manoeuvres_and_the_whole_plan(r50):
    recs = simulate_flight_test(r50, axes=("col",), sweeps_per_axis=2, verification=True)
    assert [r.name for r in recs] == ["sweep_col_1", "sweep_col_2", "doublet_col_1", "3211_col_1"]
    m = recs[3]["col"]
    start = round(3.0 * recs[3].fs)
    # 3-2-1-1 with unit width 0.75 s: + for 2.25 s, - for 1.5 s, + 0.75 s, - 0.75 s (plus feedback)
    assert np.mean(m[start + 10 : start + 200]) > 0.04 and np.mean(m[start + 240 : start + 360]) < -0.04
    assert set(recs[0].names) >= {
        "lat",
        "lon",
        "ped",
        "col",
        "u",
        "v",
        "w",
        "p",
        "q",
        "r",
        "phi",
        "theta",
        "ax",
        "ay",
        "az",
    }
    with pytest.raises(ModelError, match="axis 'yaw'"):
        simulate_manoeuvre(r50, "yaw")


def test_dryden_gusts_have_the_requested_intensity(rng):
    gust = Turbulence(sigma=0.8, length=10.0, airspeed=2.0).sample(400_000, 0.01, rng)
    # ∫Φ dω = σ² by construction; 4000 s ≈ 800 correlation times (L/V = 5 s) → std within ~5 %
    np.testing.assert_allclose(np.std(gust, axis=1), 0.8, rtol=0.1)


def test_turbulence_disturbs_the_flight(r50):
    calm = simulate_manoeuvre(r50, "lat", duration=40.0, snr_db=np.inf)
    gusty = simulate_manoeuvre(r50, "lat", duration=40.0, snr_db=np.inf, turbulence=Turbulence())
    assert np.std(gusty["v"] - calm["v"]) > 0.02  # σ = 0.5 m/s gusts, pilot holding v
    assert gusty.metadata["turbulence"]["sigma"] == 0.5


def test_pilot_loop_is_checked_for_stability_before_flying(r50):
    """Both presets are held with the default 0.22 s loop delay; an airframe made unstable by +2 1/s
    on every mode (time to double 0.35 s) cannot be held through that delay, and is refused."""
    from minirotor.flight.simulate import closed_loop_radius
    from minirotor.model import LinearModel

    xcell = load_preset("xcell-hover").model()
    for model in (r50, xcell):
        assert closed_loop_radius(model, pilot_gains(model), 0.01, 22) < 0.996  # ≈ 2 s loop time constant
    wild = LinearModel(r50.A + 2.0 * np.eye(13), r50.B, r50.C, r50.D, r50.states, r50.inputs, r50.outputs,
                       name="r50+2")
    assert closed_loop_radius(wild, pilot_gains(wild), 0.01, 22) > 1.02
    with pytest.raises(ModelError, match="cannot hold model r50\\+2"):
        simulate_manoeuvre(wild, "lat", duration=40.0)
