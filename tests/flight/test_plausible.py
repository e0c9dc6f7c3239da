"""Third catalogue, plausibility of what is read (docs/bad-inputs.md rows 94-97).

Degrees under SI headers, percent under fraction headers, milliseconds under a plain ``time`` header, an
input at full deflection, the same samples given twice under another name, format or time offset, and
Parquet columns whose type is not a number.  Each case asserts the warning or the exit code and the
message naming the value; the CLI cases also that no file was written.
"""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.cli import main
from minirotor.errors import RecordError, SaturationWarning, UnitPlausibilityWarning
from minirotor.flight.io import read_parquet, write_record
from minirotor.flight.readers import read_flight_records
from minirotor.flight.record import FlightRecord

T = np.arange(2000) / 50.0  # 40 s at 50 Hz


def _record(**changes: np.ndarray) -> FlightRecord:
    lat = 0.1 * np.sin(0.5 * T + 0.05 * T**2)
    signals = {"lat": lat, "p": 0.3 * np.sin(0.5 * T + 0.05 * T**2 - 0.4), "phi": 0.05 * np.cos(0.4 * T)}
    signals.update(changes)
    return FlightRecord(T, signals, name="chirp")


@pytest.mark.parametrize(("change", "words"), [
    ({"p": np.degrees(0.3 * 100 * np.sin(T))}, r"signal 'p' reaches .* rad/s .*beyond 20 rad/s; it is likely in "
                                                 r"deg/s: .*p = \{ column = \"p\", unit = \"deg/s\" \}"),
    ({"phi": np.degrees(0.2 * np.sin(T)) * 5}, r"signal 'phi' .*beyond 3.14 rad; it is likely in deg"),
    ({"lat": 40 * np.sin(T)}, r"signal 'lat' reaches .*\(a fraction of full deflection\).*likely in %: .*unit = \"%\""),
])
def test_row94_a_magnitude_impossible_in_its_unit_warns_with_the_likely_unit(tmp_path, change, words):
    path = write_record(_record(**change), tmp_path / "r.csv")
    with pytest.warns(UnitPlausibilityWarning, match=words):
        rec = read_flight_records(path)[0]
    name = next(iter(change))
    assert np.array_equal(rec[name], change[name])  # warned, never converted


def test_row94_time_in_ms_under_a_plain_time_header_warns(tmp_path):
    rec = _record()
    path = write_record(FlightRecord(rec.time * 1000, rec.signals, name="ms"), tmp_path / "ms.csv")
    with pytest.warns(UnitPlausibilityWarning, match=r"median time step is 20 s .*likely in ms: .*unit = \"ms\""):
        read_flight_records(path)


def test_row94_a_plausible_record_gives_no_warning(tmp_path, recwarn):
    read_flight_records(write_record(_record(), tmp_path / "ok.csv"))
    assert not [w for w in recwarn if issubclass(w.category, UnitPlausibilityWarning | SaturationWarning)]


def test_row95_an_input_at_full_deflection_is_reported_per_input_with_its_fraction_of_time(tmp_path):
    lat = np.clip(3 * np.sin(0.5 * T), -1, 1)  # at +-1 wherever |sin| >= 0.995 / 3
    expected = 100 * float(np.mean(np.abs(lat) >= 0.995))
    path = write_record(_record(lat=lat), tmp_path / "sat.csv")
    with pytest.warns(SaturationWarning, match=rf"input 'lat' is at full deflection .* in {expected:.3g} % of the "
                                                r"samples \(first at t="):
        read_flight_records(path)
    assert 70 < expected < 80  # arcsin: 1 - (2/pi) asin(0.995/3) = 0.785 of a sine's time


def test_row96_the_same_samples_twice_are_refused_across_names_formats_and_offsets(tmp_path, monkeypatch, capsys):
    pytest.importorskip("pyarrow")
    monkeypatch.chdir(tmp_path)
    rec = _record()
    write_record(rec, "a.csv")
    write_record(rec, "b.parquet")  # the same samples as Parquet
    write_record(FlightRecord(rec.time + 100.0, rec.signals, name="later"), "c.csv")  # shifted by 100 s
    for other in ("b.parquet", "c.csv"):
        assert main(["frequency", "a.csv", other, "-o", "r.csv", "--quiet"]) == 2
        err = capsys.readouterr().err
        assert f"FLIGHT '{other} (" in err and "holds the same samples as 'a.csv (chirp)'" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "b.parquet", "c.csv"]


def test_row97_parquet_columns_must_be_numbers_and_a_timestamp_time_is_read_in_seconds(tmp_path):
    pa = pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    t = np.arange(100) * 0.01
    pq.write_table(pa.table({"time": t, "lat": pa.array([True, False] * 50), "p": np.zeros(100)}), tmp_path / "b.pq")
    with pytest.raises(RecordError, match=r"Parquet column 'lat' has type bool; expected numbers"):
        read_parquet(tmp_path / "b.pq")
    ns = pa.array(np.round(t * 1e9).astype("int64") + 1_700_000_000 * 10**9).cast(pa.timestamp("ns"))
    pq.write_table(pa.table({"time": ns, "p": np.sin(t)}), tmp_path / "ts.pq")
    rec = read_parquet(tmp_path / "ts.pq")
    assert rec.time[0] == 0.0 and rec.dt == pytest.approx(0.01, rel=1e-9)  # seconds from the first stamp, not ns
    table = pa.table({"time": t, "p": np.zeros(100)}).replace_schema_metadata({"minirotor": "[1, 2]"})
    pq.write_table(table, tmp_path / "meta.pq")
    with pytest.raises(RecordError, match=r"metadata 'minirotor' is b'\[1, 2\]'; expected a JSON object"):
        read_parquet(tmp_path / "meta.pq")
