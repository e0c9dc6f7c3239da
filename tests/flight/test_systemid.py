"""ArduPilot SystemID: the exact chirp, test segments, and the round trip of a simulated sweep."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from minirotor.errors import RecordError
from minirotor.flight.sysid_log import DELAY, FS, SETTINGS, plant_response, write_sysid_log
from minirotor.flight.systemid import AXES, ardupilot_chirp, find_segments, read_sysid
from minirotor.units import DEG

CHIRP = dict(
    magnitude=2.0,
    f_start_hz=0.5,
    f_stop_hz=8.0,
    t_record=20.0,
    t_fade_in=4.0,
    t_fade_out=2.0,
    t_const_freq=4.0,
)


def test_chirp_matches_the_c_formula_at_chosen_times():
    # values worked by hand from ModeSystemId::waveform (mode_systemid.cpp) for the CHIRP settings
    w_min, w_max = 2 * np.pi * 0.5, 2 * np.pi * 8.0
    b = np.log(w_max / w_min)
    t = np.array([-1.0, 1.0, 4.0, 10.0, 19.0, 20.0, 21.0])
    out, omega = ardupilot_chirp(t, **CHIRP)
    fade_in_1 = 0.5 - 0.5 * np.cos(np.pi * 1.0 / 4.0)
    expected = [
        0.0,
        fade_in_1 * 2.0 * np.sin(w_min * 1.0 - w_min * 4.0),
        1.0 * 2.0 * np.sin(w_min * 4.0 - w_min * 4.0),  # window is 1 at the end of the fade-in
        2.0 * np.sin(w_min * 16.0 / b * (np.exp(b * 6.0 / 16.0) - 1)),
        (0.5 - 0.5 * np.cos(np.pi * 1.0 / 2.0 + np.pi))
        * 2.0
        * np.sin(w_min * 16.0 / b * (np.exp(b * 15.0 / 16.0) - 1)),
        0.0,  # the fade-out window reaches 0 at t_record
        0.0,
    ]
    np.testing.assert_allclose(out, expected, atol=1e-12)
    np.testing.assert_allclose(omega[[1, 2, 5, 6]], [w_min, w_min, w_max, w_max], rtol=1e-12)


def test_chirp_frequency_is_the_derivative_of_its_phase():
    t = np.linspace(4.0, 20.0, 160001)
    w_min, b = 2 * np.pi * 0.5, np.log(16.0)
    phase = w_min * 16.0 / b * (np.exp(b * (t - 4.0) / 16.0) - 1)
    _, omega = ardupilot_chirp(t, **CHIRP)
    np.testing.assert_allclose(np.gradient(phase, t)[1:-1], omega[1:-1], rtol=1e-6)


def test_chirp_rejects_impossible_settings():
    with pytest.raises(ValueError, match="const_freq < record"):
        ardupilot_chirp(np.zeros(3), **{**CHIRP, "t_const_freq": 30.0})


@pytest.fixture(scope="module")
def sysid_log(tmp_path_factory):
    path = tmp_path_factory.mktemp("sysid") / "sysid.bin"
    truth = write_sysid_log(path, np.random.default_rng(20040101))
    return path, truth


def test_segments_are_found_with_their_settings(sysid_log):
    path, truth = sysid_log
    segments = find_segments(path)
    assert [s.axis_name for s in segments] == ["mix_roll", "mix_pitch"]
    for seg, sim in zip(segments, truth.segments, strict=True):
        assert seg.axis == sim["axis"]
        assert seg.start == pytest.approx(sim["start"], abs=1e-6) and seg.stop == pytest.approx(
            sim["stop"], abs=1e-6
        )
        assert seg.rate_hz == pytest.approx(FS, rel=1e-9)
        assert seg.magnitude == pytest.approx(SETTINGS["magnitude"], rel=1e-7)  # float32 in the log
        assert seg.t_const_freq == pytest.approx(
            2 / SETTINGS["f_start_hz"], rel=1e-6
        )  # two cycles of f_start
        # the waveform is non-zero over (DELAY, DELAY + t_record] of waveform time: t_record long
        # (the fade-out window is 0 at t_record itself, so the last non-zero sample is up to 2 steps before)
        assert seg.duration == pytest.approx(SETTINGS["t_record"], abs=3 / FS)


def test_records_recover_the_simulated_input_output_and_chirp(sysid_log):
    path, truth = sysid_log
    records = read_sysid(path)
    assert [r.name for r in records] == ["sysid0_mix_roll", "sysid1_mix_pitch"]
    for rec, sim, (u, y) in zip(records, truth.segments, (("lat", "p"), ("lon", "q")), strict=True):
        assert rec.names == (u, y, "chirp") and rec.fs == pytest.approx(FS, rel=1e-9)
        # SIDD (output, chirp) is sampled on the base exactly; compare sample for sample (float32 logging)
        idx = np.searchsorted(sim["time"], rec.time - 1e-7)
        np.testing.assert_allclose(rec[y], sim["y"][idx], atol=1e-5 * np.abs(sim["y"]).max())
        np.testing.assert_allclose(rec["chirp"], sim["chirp"][idx], atol=1e-7)
        # RATE is logged 150 us (0.06 step) later and the spline evaluates it on the SIDD times.  u holds
        # white gyro noise fed back through Kp, which no interpolation can shift exactly: 2 % of its range.
        # Ignoring the RATE time stamps (a whole-step error) would be off by ~20 % at 12 Hz.
        np.testing.assert_allclose(rec[u], sim["u"][idx], atol=0.02 * np.abs(sim["u"]).max())
        assert rec.metadata["sysid"]["axis"] == sim["axis"]


def test_round_trip_roll_response_matches_the_model_where_coherent(sysid_log):
    # H1 estimate p/lat from the record (Welch, Hann, 80 % overlap as docs/method.md §3) against the exact
    # plant.  Within 1 dB and 5 deg wherever gamma^2 >= 0.6 (issue 7); a timing error of the RATE
    # resampling (150 us offset) would show as phase, a unit error as magnitude.
    path, truth = sysid_log
    rec = read_sysid(path, segments=[0])[0].detrend()
    nper = int(5 * FS)  # 5 s windows: ~36 at 80 % overlap, random error < 1 dB at gamma^2 = 0.6
    f, pxy = scipy.signal.csd(rec["lat"], rec["p"], fs=FS, nperseg=nper, noverlap=int(0.8 * nper))
    _, pxx = scipy.signal.welch(rec["lat"], fs=FS, nperseg=nper, noverlap=int(0.8 * nper))
    _, coh = scipy.signal.coherence(rec["lat"], rec["p"], fs=FS, nperseg=nper, noverlap=int(0.8 * nper))
    band = (f >= SETTINGS["f_start_hz"]) & (f <= SETTINGS["f_stop_hz"]) & (coh >= 0.6)
    assert band.sum() >= 40  # 0.3-12 Hz at 0.2 Hz resolution: most of the swept band is coherent
    h = pxy[band] / pxx[band]
    seg = truth.segments[0]
    model = plant_response(seg["gain"], seg["coupling"], 2 * np.pi * f[band])
    assert np.max(np.abs(20 * np.log10(np.abs(h / model)))) < 1.0
    assert np.max(np.abs(np.angle(h / model))) < 5 * DEG


def test_round_trip_through_frespid_matches_the_model_within_1_db_and_5_deg(sysid_log):
    # the acceptance test: the simulated SystemID log, read back and put through minirotor's
    # FRESPID -> COMPOSITE chain (five windows chosen by the docs/method.md §2 guidelines, 80 % overlap):
    # the roll response p/lat matches the simulated plant within 1 dB and 5 deg wherever gamma^2 >= 0.6.
    # Measured: 197 of 200 points coherent, worst 0.72 dB and 4.3 deg, both near 11 Hz at the top of
    # the sweep (where the exponential chirp dwells least: random error, not bias).
    from minirotor.ident.frespid import estimate_frequency_responses

    path, truth = sysid_log
    rec = read_sysid(path, segments=[0])[0]
    band = (2 * np.pi * SETTINGS["f_start_hz"], 2 * np.pi * SETTINGS["f_stop_hz"])
    fr = estimate_frequency_responses(rec, ["lat"], ["p"], band=band)
    h, coherence = fr.pair("p", "lat")
    ok = coherence >= 0.6
    assert ok.sum() >= 0.9 * ok.size
    seg = truth.segments[0]
    ratio = h[ok] / plant_response(seg["gain"], seg["coupling"], fr.omega[ok])
    assert np.max(np.abs(20 * np.log10(np.abs(ratio)))) < 1.0
    assert np.max(np.abs(np.angle(ratio))) < 5 * DEG


def test_chosen_input_and_output_fields(sysid_log):
    path, _ = sysid_log
    rec = read_sysid(path, input="lat=RATE.ROut", output="roll_rate=RATE.R", segments=[0])[0]
    assert rec.names == ("lat", "roll_rate", "chirp") and rec.units["roll_rate"] == "rad/s"
    with pytest.raises(RecordError, match="no message 'IMU'"):
        read_sysid(path, output="IMU.GyrX")


def test_a_log_without_sysid_has_no_segments(tmp_path):
    from minirotor.flight.dfwrite import DataFlashWriter

    w = DataFlashWriter()
    w.define("ATT", 71, "Qcc", "TimeUS,Roll,Pitch", "sdd", "FBB")
    for k in range(10):
        w.msg("ATT", 1000 * k, 0, 0)
    path = w.write(tmp_path / "plain.bin")
    assert find_segments(path) == ()
    with pytest.raises(RecordError, match="no SystemID test"):
        read_sysid(path)


def test_every_axis_has_its_default_fields():
    assert {a.input for a in AXES.values()} == {"RATE.ROut", "RATE.POut", "RATE.YOut", "RATE.AOut"}
    assert AXES[10].output == "SIDD.Gx" and AXES[13].output_name == "az"
    assert DELAY == 1.0


def test_a_test_without_sids_is_found_with_an_unknown_axis(tmp_path):
    from minirotor.flight.dfwrite import DataFlashWriter

    w = DataFlashWriter()
    w.define("SIDS", 65, "QBfffffff", "TimeUS,Ax,Mag,FSt,FSp,TFin,TC,TR,TFout", "s--ssssss", "F--------")
    w.define("SIDD", 66, "Qfffffffff", "TimeUS,Time,Targ,F,Gx,Gy,Gz,Ax,Ay,Az", "ss-zkkkooo", "F---------")
    w.msg("SIDS", 900, 8, 10.0, 1.0, 5.0, 1.0, 2.0, 10.0, 1.0)
    for start in (1000, 5_000_000):  # two runs, 4 s apart; only the first has a SIDS
        for k in range(1, 400):
            w.msg("SIDD", start + 2500 * k, 0.0025 * k, np.sin(0.05 * k), 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -9.8)
    segments = find_segments(w.write(tmp_path / "two.bin"))
    assert [(s.axis, s.axis_name) for s in segments] == [(8, "rate_pitch"), (0, "unknown")]
    with pytest.raises(RecordError, match="axis is unknown; give the input field"):
        read_sysid(tmp_path / "two.bin", segments=[1])
