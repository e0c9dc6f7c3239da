"""Flight-record CSV/Parquet I/O and column mappings (flight/io.py)."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.errors import LogFormatError, RecordError
from minirotor.flight.io import ColumnMapping, read_csv, read_parquet, read_record, write_csv, write_parquet
from minirotor.flight.record import FlightRecord


def _record(rng, n=500):
    t = 0.25 + np.arange(n) * 0.01
    sig = {
        "lat": 0.1 * rng.standard_normal(n),
        "p": rng.standard_normal(n),
        "az": rng.standard_normal(n),
        "rpm_main": 150 + rng.standard_normal(n),
    }
    return FlightRecord(t, sig, {"rpm_main": "rad/s"}, {"axis": "lat", "snr_db": 30.0}, name="sweep_lat_1")


def test_canonical_csv_round_trip_is_exact(rng, tmp_path):
    rec = _record(rng)
    back = read_csv(write_csv(rec, tmp_path / "r.csv"))
    assert back.name == "sweep_lat_1"
    assert back.names == rec.names
    np.testing.assert_array_equal(back.time, rec.time)
    for n in rec.names:
        np.testing.assert_array_equal(back[n], rec[n])
    assert back.units["rpm_main"] == "rad/s"
    assert back.metadata["axis"] == "lat"
    assert (tmp_path / "r.csv").read_text().splitlines()[2] == "time,lat,p,az,rpm_main [rad/s]"


def test_parquet_round_trip_is_exact(rng, tmp_path):
    rec = _record(rng)
    back = read_record(write_parquet(rec, tmp_path / "r.parquet"))
    for n in rec.names:
        np.testing.assert_array_equal(back[n], rec[n])
    assert back.units == rec.units and back.name == rec.name and back.metadata["snr_db"] == 30.0
    assert read_parquet(tmp_path / "r.parquet").dt == pytest.approx(0.01)


def test_header_units_are_converted_to_si(tmp_path):
    path = tmp_path / "deg.csv"
    path.write_text("time [ms],p [deg/s],theta [deg],lat [%]\n0,180,90,50\n10,-180,45,-50\n20,0,0,0\n")
    rec = read_csv(path)
    np.testing.assert_allclose(rec.time, [0.0, 0.01, 0.02])
    np.testing.assert_allclose(rec["p"], [np.pi, -np.pi, 0.0])
    np.testing.assert_allclose(rec["theta"], [np.pi / 2, np.pi / 4, 0.0])
    np.testing.assert_allclose(rec["lat"], [0.5, -0.5, 0.0])


def test_mapping_reads_a_headerless_log_and_resamples_on_request(tmp_path):
    t = np.arange(400) * 0.01 + 0.0025
    t[200:] += 0.00015  # a 1.5 % long step at row 200 (a logging clock glitch)
    path = tmp_path / "chirp.csv"
    np.savetxt(path, np.column_stack([t, np.sin(t), 10 * np.cos(t)]), delimiter=",")
    toml = tmp_path / "map.toml"
    toml.write_text(
        'header = false\n[columns]\ntime = { column = 0, unit = "s" }\n'
        'lat = { column = 1, unit = "1" }\np = { column = 2, unit = "deg/s" }\n'
    )
    with pytest.raises(RecordError, match='not uniformly sampled.*resample = "linear"'):
        read_csv(path, mapping=toml)
    toml.write_text(toml.read_text().replace("header = false", 'header = false\nresample = "linear"'))
    rec = read_csv(path, mapping=toml)
    assert rec.metadata["resampled"]["method"] == "linear"
    np.testing.assert_allclose(rec["p"], np.radians(10 * np.cos(rec.time)), atol=1e-5)
    with pytest.raises(RecordError, match="maps to column 5 but the file has 3"):
        read_csv(path, mapping=ColumnMapping({"time": _col(0), "p": _col(5, "deg/s")}, header=False))


def _col(j, unit="s"):
    from minirotor.flight.io import Column

    return Column(j, unit)


def test_bad_files_raise_errors_naming_the_problem(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time,p\n0,1\n0.01,nan\n0.02,1\n")
    with pytest.raises(RecordError, match="'p' is not finite at row 1"):
        read_csv(bad)
    bad.write_text("time,p\n0,1\n0.02,1\n0.01,1\n")
    with pytest.raises(RecordError, match="not strictly increasing"):
        read_csv(bad)
    bad.write_text("time,p\n0,1\n0.01,1\n0.03,1\n0.04,1\n")
    with pytest.raises(RecordError, match="not uniformly sampled"):
        read_csv(bad)
    bad.write_text("time,rpm\n0,1\n0.01,1\n")
    with pytest.raises(RecordError, match="'rpm' is not canonical and has no unit"):
        read_csv(bad)
    bad.write_text("time,p [furlong/s]\n0,1\n0.01,1\n")
    with pytest.raises(ValueError, match="'furlong/s' cannot be converted"):
        read_csv(bad)
    bad.write_text("time,p\n0,1,2\n")
    with pytest.raises(LogFormatError, match="header has 2 columns but the rows have 3"):
        read_csv(bad)
    with pytest.raises(RecordError, match="no 'time' column"):
        ColumnMapping({"p": _col(1, "rad/s")}, header=False)
    with pytest.raises(FileNotFoundError):
        read_record(tmp_path / "missing.csv")
