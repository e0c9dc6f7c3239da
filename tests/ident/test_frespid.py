"""The FRESPID → MISOSA → COMPOSITE pipeline (docs/method.md §8 tests 2 and 10, bad records)."""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.signal

from minirotor.errors import EstimationError, RecordError, WindowWarning
from minirotor.flight.record import FlightRecord
from minirotor.ident.frespid import estimate_frequency_responses, spectral_database
from minirotor.ident.windows import choose_windows

FS = 100.0
WN, ZETA, TAU = 6.0, 0.3, 0.05
WINDOWS = (10.0, 20.0, 30.0, 45.0, 60.0)


def _plant(omega):
    s = 1j * omega
    return WN**2 / (s**2 + 2 * ZETA * WN * s + WN**2) * np.exp(-s * TAU)


@pytest.fixture(scope="module")
def sweep_record():
    """§8 test 2: ω_n = 6 rad/s, ζ = 0.3, 0.05 s delay, 270 s log sweep 0.05–3 Hz, 2 % output noise."""
    rng = np.random.default_rng(7)
    t = np.arange(int(270 * FS)) / FS
    x = scipy.signal.chirp(t, 0.05, t[-1], 3.0, method="logarithmic")
    y = scipy.signal.lsim(([WN**2], [1, 2 * ZETA * WN, WN**2]), x, t)[1]
    lag = round(TAU * FS)
    y = np.concatenate([np.zeros(lag), y[:-lag]])
    y = y + 0.02 * np.std(y) * rng.standard_normal(y.size)
    return FlightRecord(t, {"x": x, "y": y}, {"x": "1", "y": "1"}, name="sweep")


def test_composite_matches_the_known_plant_and_removes_short_window_bias(sweep_record):
    band = (0.5, 15.0)  # inside the sweep (0.31–18.8 rad/s)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", WindowWarning)  # 60 s fits 4.5 times in 270 s (guideline 5)
        fr = estimate_frequency_responses(sweep_record, ["x"], ["y"], windows=WINDOWS, band=band)
        db = spectral_database(sweep_record, ["x"], ["y"], windows=WINDOWS, band=band)
    exact = _plant(fr.omega)
    H, g2 = fr.pair("y", "x")
    good = g2 >= 0.6
    assert good.mean() > 0.95
    err_db = 20 * np.log10(np.abs(H / exact))
    err_deg = np.degrees(np.angle(H / exact))
    assert np.max(np.abs(err_db[good])) < 0.5  # §8 test 2 tolerance
    assert np.max(np.abs(err_deg[good])) < 3.0
    # the 10 s window is biased low at the resonance (§2: -0.33 dB measured), the composite is not
    k = np.argmin(np.abs(fr.omega - WN))
    short, g2_short = db.siso(0).pair("y", "x")
    bias_short = 20 * np.log10(np.abs(short[k] / exact[k]))
    assert -0.45 < bias_short < -0.2
    assert g2_short[k] == pytest.approx(0.953, abs=0.01)  # §2: γ² at the peak 0.953 (10 s)
    assert abs(err_db[k]) < 0.1
    assert fr.method == "composite-conditioned"
    assert fr.provenance["windows"] == list(WINDOWS)


def test_bookkeeping_counts_840_180_36():
    """§0 / §8 test 10: 4 records (one per axis), 4 controls, 9 outputs, 5 windows."""
    rng = np.random.default_rng(3)
    t = np.arange(6000) / FS
    inputs = ("lat", "lon", "ped", "col")
    outputs = ("u", "v", "w", "p", "q", "r", "phi", "theta", "az")
    records = []
    for axis in range(4):
        sig = {n: 0.1 * rng.standard_normal(t.size) * (1.0 if i == axis else 0.3) for i, n in enumerate(inputs)}
        for j, o in enumerate(outputs):
            sig[o] = sig[inputs[j % 4]] + 0.02 * rng.standard_normal(t.size)
        records.append(FlightRecord(t, sig, name=f"sweep_{inputs[axis]}"))
    fr = estimate_frequency_responses(records, inputs, outputs, windows=(2, 4, 6, 8, 10), band=(4.0, 60.0),
                                      n_omega=40)
    assert fr.provenance["counts"] == {"siso": 840, "miso": 180, "composite": 36}
    assert fr.H.shape == (9, 4, 40)
    # y = x_k + noise with independent inputs: the conditioned response is 1 to each own input, 0 else
    expected = np.array([[1.0 if i == j % 4 else 0.0 for i in range(4)] for j in range(9)])
    np.testing.assert_allclose(np.abs(fr.H).mean(axis=-1), expected, atol=0.08)


def test_window_guidelines_choose_five_windows():
    """§2: T_min = 20 cycles of ω_max, T_max = min(T_shortest/2, T_total/5), evenly spread."""
    w = choose_windows([90.0, 90.0, 90.0], 12.566)
    assert len(w) == 5
    assert w[0] == pytest.approx(20 * 2 * np.pi / 12.566)
    assert w[-1] == pytest.approx(45.0)
    assert choose_windows([100.0], 20.0)[-1] == pytest.approx(20.0)
    with pytest.raises(EstimationError, match="records too short"):
        choose_windows([10.0], 1.0)


def _record(n=3000, **overrides):
    rng = np.random.default_rng(1)
    t = np.arange(n) / FS
    sig = {"lat": rng.standard_normal(n), "p": rng.standard_normal(n)}
    sig.update(overrides)
    return FlightRecord(t, sig)


def test_bad_records_raise_errors_that_name_the_problem():
    t = np.arange(3000) / FS
    with pytest.raises(RecordError, match="'p' is not finite at sample 5"):
        FlightRecord(t, {"p": np.where(np.arange(3000) == 5, np.nan, 1.0)})
    with pytest.raises(RecordError, match="not strictly increasing"):
        FlightRecord(t[::-1], {"p": np.zeros(3000)})
    jitter = t.copy()
    jitter[100:] += 0.003
    with pytest.raises(RecordError, match="not uniformly sampled"):
        FlightRecord(jitter, {"p": np.zeros(3000)})
    with pytest.raises(EstimationError, match="window 40 s is longer than the shortest record"):
        estimate_frequency_responses(_record(), ["lat"], ["p"], windows=[5, 40])
    with pytest.raises(EstimationError, match="input 'lat' has no excitation"):
        estimate_frequency_responses(_record(lat=np.full(3000, 0.2)), ["lat"], ["p"])
    with pytest.raises(RecordError, match="signal 'q' is not in record"):
        estimate_frequency_responses(_record(), ["lat"], ["q"])
    with pytest.raises(EstimationError, match="Nyquist"):
        estimate_frequency_responses(_record(), ["lat"], ["p"], band=(1.0, 400.0), windows=[5])


def test_band_below_the_longest_window_warns(sweep_record):
    with pytest.warns(WindowWarning, match="only the longest window"):
        estimate_frequency_responses(sweep_record, ["x"], ["y"], windows=(10.0, 20.0), band=(0.2, 10.0),
                                     n_omega=50)


def test_per_record_siso_responses_of_the_database(sweep_record):
    """The SISO part of the database per record: each half of the sweep on its own and pooled."""
    half = len(sweep_record) // 2
    first = FlightRecord(sweep_record.time[:half], {k: v[:half] for k, v in sweep_record.signals.items()},
                         sweep_record.units, name="a")
    second = FlightRecord(sweep_record.time[half:], {k: v[half:] for k, v in sweep_record.signals.items()},
                          sweep_record.units, name="b")
    db = spectral_database([first, second], ["x"], ["y"], windows=(10.0, 20.0), band=(2.0, 15.0), n_omega=30)
    assert db.counts == {"siso": 2 * 2 * 1, "miso": 2, "composite": 1}
    assert db.spectra[0].record_independent == pytest.approx((13.5, 13.5))
    pooled = db.siso(0)
    a, b = db.siso(0, record=0), db.siso(0, record=1)
    n = db.spectra[0].n_segments
    # the pooled cross-spectrum is the segment-weighted mean of the records' (Gxx is common here)
    # the log sweep reaches 2.4 rad/s at half time: only the second record is coherent above it
    upper = pooled.omega >= 4.0
    assert np.median(b.coherence[0, 0][upper]) > 0.95 > 0.5 > np.median(a.coherence[0, 0][upper])
    assert np.all(np.isfinite(a.H)) and np.all(np.isfinite(b.H))
    np.testing.assert_allclose(db.spectra[0].G, (n[0] * db.spectra[0].record_G[0] + n[1] * db.spectra[0].record_G[1])
                               / sum(n), rtol=1e-12)
    exact = _plant(pooled.omega)
    assert np.max(np.abs(20 * np.log10(np.abs(pooled.pair("y", "x")[0] / exact)))) < 0.5


def _roll_chirp(real_data):
    from minirotor.flight.io import read_csv

    path = real_data / "tradheli_x8_roll_mixer_chirp.csv"
    if not path.exists():
        pytest.skip(f"{path} not found")
    mapping = Path(__file__).resolve().parents[2] / "examples" / "tradheli_x8_roll_mapping.toml"
    return read_csv(path, mapping=mapping)


@pytest.mark.realdata
def test_real_roll_chirp_phase_is_anchored_and_composite_coherence_follows_its_windows(real_data):
    """Issue 14 on the ArduPilot TradHeli roll chirp: the roll-rate phase is on its physical branch,
    −180…0° over 2–20 rad/s (measured −169…−106°; unwrapping from the first frequency read +232…+252°);
    the composite coherence is within 0.01 of the best single window's wherever that window is fully
    admitted (≥ 3 cycles) and γ² ≥ 0.6, over 0.6–40 rad/s (measured 0.000; the weighted fit alone was up
    to 0.075 below it, the short windows' coherence being diluted by segments without excitation), and
    never above the most coherent window that is admitted at all."""
    chirp = _roll_chirp(real_data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", WindowWarning)  # 106 s cannot reach 0.3 rad/s: flagged below
        fr = estimate_frequency_responses(chirp, ["lat"], ["p"])
        db = spectral_database(chirp, ["lat"], ["p"], windows=fr.provenance["windows"])
    w = fr.omega
    band = (w >= 2.0) & (w <= 20.0)
    phase = np.degrees(fr.phase()[0, 0])
    assert np.all((phase[band] > -180.0) & (phase[band] < 0.0))
    from minirotor.ident.composite import admission
    from minirotor.ident.windows import lowest_frequency

    a = admission(w, np.array([lowest_frequency(t) for t in fr.provenance["windows"]]))
    g2 = np.stack([db.miso(k).coherence[0, 0] for k in range(len(fr.provenance["windows"]))])
    best = np.max(np.where(a >= 1.0, g2, 0.0), axis=0)
    band = (w >= 0.6) & (w <= 40.0) & (best >= 0.6)
    assert band.sum() > 100
    assert np.all(fr.coherence[0, 0][band] >= best[band] - 0.01)
    assert np.all(fr.coherence[0, 0][band] <= np.max(np.where(a > 0, g2, 0.0), axis=0)[band] + 1e-3)
    # below 2 cycles of the longest window (0.59 rad/s) every point is flagged
    assert np.all(fr.biased[0, 0][w < 0.59])


@pytest.mark.slow
def test_lightly_damped_mode_and_unstable_slow_mode_on_the_simulator():
    """Issue 14 done-when on minirotor's simulator (validation/fr_accuracy.py prints the full table):
    the R-50 with a stiffer, slower rotor (Lb 250, Ma 124.4, τ_f 0.11 s, τ_s 0.5 s) has a roll mode at
    15.9 rad/s with ζ = 0.094 and keeps the unstable slow mode (0.19 rad/s).  Three sweeps per axis,
    pilot in the loop, 30 dB SNR.  p/lat, q/lon, r/ped, az/col are within 0.5 dB / 3° of the exact
    response at every γ² ≥ 0.6 point within ±20 % of the mode (measured 0.08 dB / 0.5°); below 1 rad/s
    every γ² ≥ 0.6 point of the 44 pairs more than 1 dB / 5° off is flagged (measured 27 of 27), and
    the on-axis pairs there are not flagged wholesale (measured none)."""
    from minirotor.flight.simulate import simulate_flight_test
    from minirotor.ident.response import FrequencyResponse
    from minirotor.model import load_preset

    preset = load_preset("r50-hover")
    model = preset.with_parameters(preset.parameters.with_values(tau_s=0.5, tau_f=0.11, Lb=250.0, Ma=124.4)).model()
    mode = min((m for m in model.modes() if m.is_oscillatory and 10 < m.frequency < 20), key=lambda m: m.damping)
    assert mode.frequency == pytest.approx(15.9, abs=0.1) and mode.damping == pytest.approx(0.094, abs=0.005)
    inputs, outputs = ("lat", "lon", "ped", "col"), ("u", "v", "w", "p", "q", "r", "phi", "theta", "ax", "ay", "az")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", WindowWarning)
        fr = estimate_frequency_responses(simulate_flight_test(model, seed=3), inputs, outputs)
    exact = FrequencyResponse.from_model(model, fr.omega, outputs=outputs, inputs=inputs)
    ratio = fr.H / exact.H
    dmag, dph = np.abs(20 * np.log10(np.abs(ratio))), np.abs(np.degrees(np.angle(ratio)))
    w = fr.omega
    near = (w >= 0.8 * mode.frequency) & (w <= 1.2 * mode.frequency)
    for o, i in (("p", "lat"), ("q", "lon"), ("r", "ped"), ("az", "col")):
        j, k = outputs.index(o), inputs.index(i)
        sel = near & (fr.coherence[j, k] >= 0.6)
        assert sel.sum() >= 10
        assert dmag[j, k][sel].max() < 0.5 and dph[j, k][sel].max() < 3.0, (o, i)
        low = (w < 1.0) & (fr.coherence[j, k] >= 0.6)
        assert fr.biased[j, k][low].mean() < 0.1, (o, i)
    low = (w < 1.0)[None, None, :] & (fr.coherence >= 0.6)
    off = low & ((dmag > 1.0) | (dph > 5.0))
    assert off.sum() > 0  # the check has something to catch
    assert not np.any(off & ~fr.biased)


def test_the_database_is_the_same_with_one_thread_or_several(sweep_record, monkeypatch):
    """The records' segment passes run in threads, one per core (frespid._record_threads): each record
    whole in one thread, so the database is bit for bit the one a single thread computes (two records,
    leakage regressors of order 2 in the short windows)."""
    import minirotor.ident.frespid as frespid

    records = [sweep_record, sweep_record.segment(0.0, 0.8 * sweep_record.duration)]
    several = spectral_database(records, ("x",), ("y",), windows=(4.0, 9.0, 20.0), n_omega=60)
    monkeypatch.setattr(frespid.os, "cpu_count", lambda: 1)
    one = spectral_database(records, ("x",), ("y",), windows=(4.0, 9.0, 20.0), n_omega=60)
    assert [s.leakage_order for s in one.spectra][0] > 0
    for a, b in zip(one.spectra, several.spectra, strict=True):
        assert np.array_equal(a.record_G, b.record_G) and np.array_equal(a.G, b.G)
    for a, b in zip(one.conditioned, several.conditioned, strict=True):
        assert np.array_equal(a.H, b.H, equal_nan=True)


def test_record_threads_only_from_the_main_thread():
    """A caller that runs estimates side by side (a fleet worker, an executor thread) gets no more threads."""
    import threading

    from minirotor.ident.frespid import _record_threads

    seen = []

    def probe():
        with _record_threads(4) as executor:
            seen.append(executor)

    worker = threading.Thread(target=probe)
    worker.start()
    worker.join(10)
    probe()
    assert seen[0] is None
    assert (seen[1] is not None) == ((os.cpu_count() or 1) >= 2)


def test_no_record_threads_inside_a_process_pool_worker_entry():
    """A fleet's process-pool worker runs its entries in its main thread: engine._on_worker turns the
    record threads off there (no_record_threads), and they come back after it."""
    from minirotor.fleets.engine import _on_worker
    from minirotor.ident.frespid import _record_threads

    def probe(_):
        with _record_threads(4) as executor:
            return executor

    assert _on_worker(probe, None) is None
    with _record_threads(4) as executor:
        assert (executor is not None) == ((os.cpu_count() or 1) >= 2)
