"""The catalogue of bad inputs (docs/bad-inputs.md): one test per row, named after the row.

Each bad input must give a clear error naming the value (or a warning of its own class) and, on the
command line, a non-zero exit code; never a silent wrong answer.
"""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from minirotor.cli import main
from minirotor.errors import (
    DataGapWarning,
    LogFormatError,
    ModelError,
    ParameterError,
    RecordError,
    SaturationWarning,
    UnstableModelWarning,
)
from minirotor.flight.dataflash import open_dataflash, read_dataflash
from minirotor.flight.dfwrite import DataFlashWriter
from minirotor.flight.normalise import InputMapping, normalise_inputs
from minirotor.flight.readers import describe_log, read_flight_records, read_log
from minirotor.flight.record import FlightRecord
from minirotor.flight.resample import RawSignal, resample
from minirotor.flight.systemid import read_sysid
from minirotor.flight.ulog import open_ulog
from minirotor.units import to_si


def _att_log(tmp_path, times_us, rolls=None, *, name="att.bin"):
    w = DataFlashWriter()
    w.define("ATT", 71, "Qff", "TimeUS,Roll,Pitch", "sdd", "F00")
    rolls = np.zeros(len(times_us)) if rolls is None else rolls
    for t, r in zip(times_us, rolls, strict=True):
        w.msg("ATT", int(t), float(r), 0.0)
    return w.write(tmp_path / name)


def _cli_fails(*argv):
    return main(list(argv)) == 2


# ------------------------------------------------------------------------------------------ files
def test_row01_empty_file(tmp_path):
    for suffix, opener in ((".bin", open_dataflash), (".ulg", open_ulog)):
        path = tmp_path / f"empty{suffix}"
        path.write_bytes(b"")
        with pytest.raises(LogFormatError, match="the file is empty"):
            opener(path)
        assert _cli_fails("inspect", str(path))


def test_row02_truncated_log(tmp_path):
    whole = _att_log(tmp_path, np.arange(100) * 10_000).read_bytes()
    cut = tmp_path / "cut.bin"
    cut.write_bytes(whole[:-7])  # the last message loses 7 of its 14 bytes
    log = open_dataflash(cut)
    assert log.count("ATT") == 99 and log.truncated_bytes == 19 - 7  # ATT is 19 bytes long
    assert any("truncated" in n for n in describe_log(cut).notes)
    cut.write_bytes(whole[:60])  # inside the first FMT: nothing left to read
    with pytest.raises(LogFormatError, match="no complete DataFlash message|not a readable"):
        open_dataflash(cut)
    assert _cli_fails("inspect", str(cut))


@pytest.mark.realdata
def test_row02_truncated_ulog(real_data, tmp_path):
    data = (real_data / "px4_bench_disarmed.ulg").read_bytes()
    cut = tmp_path / "cut.ulg"
    cut.write_bytes(data[: len(data) // 2])
    log = open_ulog(cut)  # the first half is readable and its end is where the data stop
    assert log.stop < 160 and "sensor_combined" in log.topics
    cut.write_bytes(data[:200])
    with pytest.raises(LogFormatError):
        open_ulog(cut)


def test_row03_wrong_format(tmp_path):
    text = tmp_path / "notes.bin"
    text.write_text("time,p\n0,1\n")
    with pytest.raises(LogFormatError, match="not an ArduPilot DataFlash log"):
        open_dataflash(text)
    ulog_named_bin = tmp_path / "fake.ulg"
    ulog_named_bin.write_bytes(b"\xa3\x95\x80" + bytes(86))
    with pytest.raises(LogFormatError, match="not a PX4 ULog"):
        open_ulog(ulog_named_bin)
    with pytest.raises(LogFormatError, match=r"unknown log suffix '.txt'"):
        read_log(tmp_path / "flight.txt")
    assert _cli_fails("inspect", str(text))


def test_row04_unknown_column(tmp_path):
    path = _att_log(tmp_path, np.arange(10) * 10_000)
    with pytest.raises(
        RecordError, match=r"message 'ATT' has no field 'Rol'; it has \['TimeUS', 'Roll', 'Pitch'\]"
    ):
        read_dataflash(path, {"phi": "ATT.Rol"})


def test_row05_missing_required_signal(tmp_path):
    # a SystemID test whose plant input (RATE.ROut) was not logged
    w = DataFlashWriter()
    w.define("SIDS", 65, "QBfffffff", "TimeUS,Ax,Mag,FSt,FSp,TFin,TC,TR,TFout", "s--ssssss", "F--------")
    w.define("SIDD", 66, "Qfffffffff", "TimeUS,Time,Targ,F,Gx,Gy,Gz,Ax,Ay,Az", "ss-zkkkooo", "F---------")
    w.msg("SIDS", 900, 10, 0.1, 1.0, 5.0, 1.0, 2.0, 10.0, 1.0)
    for k in range(1, 200):
        w.msg("SIDD", 1000 + 2500 * k, 0.0025 * k, 0.05 * np.sin(0.1 * k), 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -9.8)
    path = w.write(tmp_path / "sysid_no_rate.bin")
    with pytest.raises(RecordError, match="no message 'RATE' in the log"):
        read_sysid(path)


def test_row06_nan_or_inf(tmp_path):
    rolls = np.zeros(50)
    rolls[[20, 30]] = [np.nan, np.inf]
    path = _att_log(tmp_path, np.arange(50) * 10_000, rolls)
    with pytest.raises(
        RecordError, match=r"'phi' \(ATT.Roll\): 2 non-finite value\(s\), the first at t=0.2 s"
    ):
        read_dataflash(path, {"phi": "ATT.Roll"})
    with pytest.raises(RecordError, match="signal 'p' is not finite at sample 1"):
        FlightRecord(np.arange(3.0), {"p": [0.0, np.nan, 0.0]})


def test_row07_non_monotone_time(tmp_path):
    t = np.arange(50) * 10_000
    t[25] = t[23]  # steps back
    path = _att_log(tmp_path, t)
    with pytest.raises(
        RecordError, match=r"decreasing \(non-monotone\) time stamp at sample 25 \(t=0.24 s then t=0.23 s\)"
    ):
        read_dataflash(path, {"phi": "ATT.Roll"})


def test_row08_duplicated_timestamps(tmp_path):
    t = np.arange(50) * 10_000
    t[11] = t[10]
    path = _att_log(tmp_path, t)
    with pytest.raises(RecordError, match=r"duplicated time stamp at sample 11 \(t=0.1 s then t=0.1 s\)"):
        read_dataflash(path, {"phi": "ATT.Roll"})
    with pytest.raises(RecordError, match=r"not strictly increasing: duplicated time stamp at sample 2 \(t=0.1 s"):
        FlightRecord(np.array([0.0, 0.1, 0.1]), {"p": np.zeros(3)})


def test_row09_large_gaps(tmp_path):
    t = np.concatenate([np.arange(100), np.arange(150, 250)]) * 10_000
    path = _att_log(tmp_path, t)
    # 51 median steps > FILL_STEPS_MAX (25): refused by default, never smeared over
    with pytest.raises(RecordError, match=r"longer than 25 median steps, the first in phi: 0.51 s from t=0.99 s"):
        read_dataflash(path, {"phi": "ATT.Roll"})
    with pytest.warns(DataGapWarning, match=r"phi: 510 ms at t=0.99 s"):
        rec = read_dataflash(path, {"phi": "ATT.Roll"}, on_gap="fill")
    assert rec.metadata["gaps"] == [("phi", pytest.approx(0.99), pytest.approx(1.5))]
    with pytest.raises(RecordError, match="1 gap"):
        read_dataflash(path, {"phi": "ATT.Roll"}, on_gap="error")


def test_row10_non_uniform_sampling(rng):
    t = np.cumsum(rng.uniform(0.005, 0.015, 200))
    with pytest.raises(RecordError, match="not uniformly sampled.*resample the log first"):
        FlightRecord(t, {"p": np.sin(t)})
    rec = resample([RawSignal("p", t, np.sin(t), "rad/s")], fs=100.0)  # what resample is for
    np.testing.assert_allclose(rec["p"], np.sin(rec.time), atol=1e-6)


def test_row12_saturated_input():
    rec = FlightRecord(np.arange(5) * 0.02, {"lat": [1500, 1900, 1950, 1600, 1500]}, {"lat": "1"})
    with pytest.warns(SaturationWarning, match=r"'lat' is at full deflection in 40 %"):
        normalise_inputs(rec, {"lat": InputMapping(1100, 1500, 1900)})


def test_row14_mismatched_lengths():
    with pytest.raises(RecordError, match=r"signal 'q' has shape \(4,\), expected \(5,\)"):
        FlightRecord(np.arange(5.0), {"p": np.zeros(5), "q": np.zeros(4)})
    with pytest.raises(RecordError, match="4 values for 5 time stamps"):
        RawSignal("q", np.arange(5.0), np.zeros(4), "rad/s")


def test_row15_units_that_cannot_be_converted(tmp_path):
    w = DataFlashWriter()
    w.define("VIBE", 80, "Qf", "TimeUS,VibeX", "s?", "F?")  # '?' = unknown unit in the log
    for k in range(20):
        w.msg("VIBE", 10_000 * k, 0.1)
    path = w.write(tmp_path / "vibe.bin")
    with pytest.raises(
        RecordError, match=r"'VIBE.VibeX' has unit None in the log \(FMTU\).*cannot be converted"
    ):
        read_dataflash(path, {"vibe": "VIBE.VibeX"})
    with pytest.raises(ValueError, match="unit 'furlong' cannot be converted to SI"):
        to_si(1.0, "furlong")
    with pytest.raises(ValueError, match="unit 'furlong'"):
        read_dataflash(path, {"vibe": "VIBE.VibeX"}, units={"VIBE.VibeX": "furlong"})


# -------------------------------------------------------------------------------- model layer rows
def _preset_dict():
    from minirotor.model import load_preset

    return tomllib.loads(load_preset("r50-hover").to_toml())


def test_row16_model_file_with_unknown_parameter(tmp_path):
    from minirotor.model import Preset, load_preset

    data = _preset_dict()
    data["parameters"]["Lzz"] = {"value": 1.0}
    with pytest.raises(ParameterError, match=r"unknown parameters \['Lzz'\]"):
        Preset.from_dict(data)
    path = tmp_path / "bad.toml"
    text = load_preset("r50-hover").to_toml().replace("[physical]", 'Lzz = { value = 1.0 }\n\n[physical]')
    path.write_text(text)
    assert _cli_fails("model", str(path))


def test_row17_singular_mass_matrix_tau_zero():
    from minirotor.model import Preset

    data = _preset_dict()
    data["parameters"]["tau_f"]["value"] = 0.0
    # the presets bound the time constants below by 1 ms: a zero is refused as out of bounds ...
    with pytest.raises(ModelError, match=r"'tau_f' = 0.0 lies outside its bounds \[0.001, inf\]"):
        Preset.from_dict(data)
    data["parameters"]["tau_f"]["lower"] = 0.0  # ... and where a user's file allows it, M is singular
    with pytest.raises(ModelError, match=r"M is singular .*rows \['a', 'b'\] of M are zero"):
        Preset.from_dict(data).model()


def test_row18_unstable_model_in_simulation():
    from minirotor.model import load_preset

    model = load_preset("r50-hover").model()
    assert max(model.eigenvalues().real) > 0  # the bare R-50 hover model has an unstable mode
    time = np.arange(0, 60, 0.01)
    with pytest.warns(UnstableModelWarning, match="is unstable"):
        model.simulate(time, {"lat": np.zeros_like(time)})


def test_row19_a_fit_that_does_not_converge():
    from minirotor.errors import AccuracyWarning, ConvergenceWarning
    from minirotor.ident.fit import FitOptions, fit_parameters
    from minirotor.ident.response import FrequencyResponse
    from minirotor.model import load_preset

    preset = load_preset("r50-hover")
    omega = np.logspace(0, 1.5, 60)
    fr = FrequencyResponse.from_model(preset.model(), omega, outputs=["p", "q"], inputs=["lat", "lon"])
    start = preset.parameters.with_values(Lb=50.0, Ma=30.0)  # far from the true 166 and 82.6 1/s^2
    with (
        pytest.warns(AccuracyWarning),  # the unconverged estimates also fail the CR/I guidelines
        pytest.warns(ConvergenceWarning, match="least_squares stopped after 3 evaluations"),
    ):
        result = fit_parameters(preset.structure, fr, start, options=FitOptions(max_evaluations=3))
    assert result.parameters.value("Lb") != pytest.approx(166.0, rel=0.01)  # reported, not passed off


# ---------------------------------------------------------------------------- frequency layer rows
def _noise_record(rng, *, constant_input=False, duration=60.0):
    t = np.arange(0, duration, 0.01)
    lat = np.full(t.size, 0.1) if constant_input else 0.2 * rng.standard_normal(t.size)  # |lat| < 1.5
    return FlightRecord(t, {"lat": lat, "p": rng.standard_normal(t.size)}, name="noise")


def test_row11_constant_input(rng, tmp_path):
    from minirotor.errors import EstimationError
    from minirotor.flight.io import write_csv
    from minirotor.ident.frespid import estimate_frequency_responses

    rec = _noise_record(rng, constant_input=True)
    with pytest.raises(EstimationError, match="input 'lat' has no excitation"):
        estimate_frequency_responses(rec, ["lat"], ["p"])
    path = write_csv(rec, tmp_path / "constant.csv")
    out = tmp_path / "fr.csv"
    assert _cli_fails("frequency", str(path), "--inputs", "lat", "--outputs", "p", "-o", str(out))


def test_row13_record_shorter_than_the_analysis_window(rng, tmp_path):
    from minirotor.errors import EstimationError
    from minirotor.flight.io import write_csv
    from minirotor.ident.frespid import estimate_frequency_responses

    rec = _noise_record(rng, duration=30.0)
    with pytest.raises(EstimationError, match=r"window 45 s is longer than the shortest record \(30 s\)"):
        estimate_frequency_responses(rec, ["lat"], ["p"], windows=[45.0])
    path = write_csv(rec, tmp_path / "short.csv")
    out = tmp_path / "fr.csv"
    assert _cli_fails(
        "frequency", str(path), "--inputs", "lat", "--outputs", "p", "--windows", "45", "-o", str(out)
    )


def test_row20_all_coherence_below_threshold(rng):
    from minirotor.errors import LowCoherenceWarning
    from minirotor.flight.sysid_log import LB, plant_response
    from minirotor.ident.frespid import estimate_frequency_responses
    from minirotor.qualities.bandwidth import frequency_metrics

    # an output independent of the input: the estimate reports its low coherence, it does not hide it
    fr = estimate_frequency_responses(_noise_record(rng), ["lat"], ["p"], band=(1.1, 40.0))
    _, coherence = fr.pair("p", "lat")
    assert np.all(coherence < 0.6)
    # metrics read from a response with that coherence are each flagged (the response itself is the
    # rotor-body roll model, so that every metric exists: Lb = 166 1/s^2, tau_f = 0.046 s)
    response = plant_response(LB, 1.0, fr.omega)
    with pytest.warns(LowCoherenceWarning, match=r"p/lat: .* where the coherence is 0\.\d\d < 0.6"):
        metrics = frequency_metrics((fr.omega, response, coherence), "p", "lat")
    assert len(metrics.notes) == 5  # every metric is flagged


def test_row21_log_without_the_requested_inputs(tmp_path, capsys):
    # an ArduPilot log with IMU and attitude but no RATE and no RCOU: read, but no input to analyse
    w = DataFlashWriter()
    w.define("IMU", 72, "Qfff", "TimeUS,GyrX,GyrY,GyrZ", "sEEE", "F000")
    for k in range(400):
        w.msg("IMU", 2500 * k, np.sin(0.01 * k), 0.0, 0.0)
    path = w.write(tmp_path / "no_inputs.bin")
    (rec,) = read_flight_records(path)
    assert rec.names == ("p", "q", "r")
    assert "RATE.ROut or RCOU.Cn of SERVOn_FUNCTION=4" in rec.metadata["input_source"]
    out = tmp_path / "fr.csv"
    assert _cli_fails("frequency", str(path), "-o", str(out))
    err = capsys.readouterr().err
    assert "no input signal (lat, lon, ped, col) in any record; no_inputs holds p, q, r" in err
    # a named input that is in no record: named, with what the log holds
    assert _cli_fails("frequency", str(path), "--inputs", "lat", "--outputs", "p", "-o", str(out))
    assert "no record holds the input 'lat'; no_inputs holds p, q, r" in capsys.readouterr().err
    assert _cli_fails("identify", str(path), "--start", "r50-hover")
    assert "no record holds one of the inputs ['lat', 'lon', 'ped', 'col']" in capsys.readouterr().err
    assert not out.exists()
