"""ArduPilot DataFlash reader: the two real logs, units from FMTU/UNIT/MULT, the legacy table, instances."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.errors import DataGapWarning, RecordError
from minirotor.flight.dataflash import open_dataflash, parse_field_spec, read_dataflash
from minirotor.flight.dfwrite import DataFlashWriter
from minirotor.units import DEG, G0


def _imu_log(tmp_path, *, with_units=True, n=200, fs=100.0):
    w = DataFlashWriter(with_units=with_units)
    # IMU with an instance field, ATT with centi-degree integers ('c' carries x0.01), CTUN with cm/s in an
    # int16 ('h', x0.01 only through FMTU's multiplier 'B')
    w.define("IMU", 70, "QBffffff", "TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ", "s#EEEooo", "F-000000")
    w.define("ATT", 71, "Qcc", "TimeUS,Roll,Pitch", "sdd", "FBB")
    w.define("CTUN", 72, "Qh", "TimeUS,CRt", "sn", "FB")
    t = np.arange(n) / fs
    for _k, tk in enumerate(t):
        us = int(1_000_000 + tk * 1e6)
        w.msg("IMU", us, 0, 0.1 * np.sin(2 * np.pi * tk), 0.0, 0.0, 0.0, 0.0, -9.81)
        w.msg("IMU", us + 300, 1, 99.0, 0.0, 0.0, 0.0, 0.0, -9.81)
        w.msg("ATT", us + 500, int(round(1234 * np.cos(2 * np.pi * tk))), -250)
        w.msg("CTUN", us + 700, 150)
    return w.write(tmp_path / "imu.bin"), t


def test_units_come_from_fmtu_unit_and_mult(tmp_path):
    path, t = _imu_log(tmp_path)
    rec = read_dataflash(
        path, {"p": "IMU.GyrX", "phi": "ATT.Roll", "theta": "ATT.Pitch", "climb": "CTUN.CRt"}
    )
    assert rec.units == {"p": "rad/s", "phi": "rad", "theta": "rad", "climb": "m/s"}
    assert rec.fs == pytest.approx(100.0, rel=1e-9)
    np.testing.assert_allclose(rec["theta"], -2.5 * DEG, rtol=1e-12)  # -250 cdeg
    np.testing.assert_allclose(rec["climb"], 1.5, rtol=1e-12)  # 150 cm/s
    # the grid starts at the latest first sample (CTUN, 700 us after IMU); compare with the truth there
    expected = 12.34 * DEG * np.cos(2 * np.pi * (rec.time - 1.0 - 500e-6))
    np.testing.assert_allclose(rec["phi"], expected, atol=0.006 * DEG)  # 0.5 cdeg rounding + spline
    assert rec.metadata["resampling"]["phi"]["unit_from"] == "FMTU: deg x 0.01"


def test_instance_zero_is_chosen_and_others_on_request(tmp_path):
    path, _ = _imu_log(tmp_path)
    log = open_dataflash(path)
    assert log.formats["IMU"].instance_field == "I"
    t0, p0, *_ = log.field("IMU.GyrX")
    t1, p1, *_ = log.field("IMU[1].GyrX")
    assert t0.size == t1.size == 200 and np.all(p1 == 99.0) and abs(p0).max() == pytest.approx(0.1, rel=1e-3)
    with pytest.raises(RecordError, match=r"instances \[0, 1\], not 2"):
        log.field("IMU[2].GyrX")


def test_legacy_log_without_fmtu_uses_the_documented_table(tmp_path):
    path, _ = _imu_log(tmp_path, with_units=False)
    rec = read_dataflash(path, {"phi": "ATT.Roll"})
    assert "no FMTU" in rec.metadata["resampling"]["phi"]["unit_from"]
    with pytest.raises(RecordError, match="'CTUN.CRt' has unit None.*cannot be converted"):
        read_dataflash(path, {"climb": "CTUN.CRt"})
    rec = read_dataflash(path, {"climb": "CTUN.CRt"}, units={"CTUN.CRt": "cm/s"})
    np.testing.assert_allclose(rec["climb"], 1.5)


def test_field_spec_syntax():
    assert parse_field_spec("IMU.GyrX") == ("IMU", None, "GyrX")
    assert parse_field_spec("IMU[2].AccZ") == ("IMU", 2, "AccZ")
    for bad in ("IMU", "IMU.", ".GyrX", "IMU[a].GyrX", "A.B.C"):
        with pytest.raises(ValueError, match="field spec"):
            parse_field_spec(bad)


@pytest.mark.realdata
def test_arduplane_short_log_reads_with_legacy_units(real_data):
    log = open_dataflash(real_data / "arduplane_short.bin")
    rec = read_dataflash(log)
    assert rec.names == ("p", "q", "r", "ax", "ay", "az", "phi", "theta", "psi")
    assert rec.fs == pytest.approx(24.85, abs=0.01)  # ATT, the slowest
    # the grid starts on ATT's first sample, where the spline returns the logged value: Roll is cdeg
    att = log.message("ATT")
    assert rec["phi"][0] == pytest.approx(att["Roll"][0] * 0.01 * DEG, rel=1e-12)
    # the specific force at rest has the magnitude of gravity (2 %: accelerometer bias and vibration)
    a = np.array([np.mean(rec[k]) for k in ("ax", "ay", "az")])
    assert np.linalg.norm(a) == pytest.approx(G0, rel=0.02)
    assert log.params["SERVO1_MIN"] == 1000.0 and len(log.params) == 809


@pytest.mark.realdata
def test_arduplane_bench_log_reads_and_reports_its_gaps(real_data):
    path = real_data / "arduplane_bench_49s.bin"
    # the 1.47 s dropout is 36.5 ATT steps (> FILL_STEPS_MAX = 25): refused unless asked to fill
    with pytest.raises(RecordError, match=r"the first in phi: 1.4707 s from t=3.82229 s"):
        read_dataflash(path)
    with pytest.warns(DataGapWarning, match=r"phi: 1471 ms at t=3.82"):
        rec = read_dataflash(path, on_gap="fill")
    assert rec.names == ("phi", "theta", "psi")  # no IMU or RATE messages in this log
    assert rec.duration == pytest.approx(48.9, abs=0.1)
    assert {g[0] for g in rec.metadata["gaps"]} == {"phi", "theta", "psi"}
    assert rec.metadata["resampling"]["psi"]["unwrapped"]  # heading 359 -> 0 deg does not jump
    assert np.max(np.abs(np.diff(rec["psi"]))) < np.pi
    log = open_dataflash(path)
    assert log.formats["ATT"].unit_label("Roll") == "deg" and log.formats["ATT"].scale("Roll") == 0.01
    with pytest.raises(RecordError, match="message 'IMU' does not occur"):
        read_dataflash(log, {"p": "IMU.GyrX"})


def test_missing_pymavlink_names_the_pip_command(tmp_path, monkeypatch):
    import sys

    from minirotor.errors import MissingDependencyError

    path, _ = _imu_log(tmp_path)
    monkeypatch.setitem(sys.modules, "pymavlink", None)  # makes "import pymavlink" fail
    with pytest.raises(MissingDependencyError, match="pip install pymavlink"):
        open_dataflash(path)


def test_read_log_dispatches_on_the_suffix(tmp_path):
    from minirotor.flight.readers import log_format, read_log

    path, _ = _imu_log(tmp_path)
    direct = read_dataflash(path, {"phi": "ATT.Roll"})
    via = read_log(path, {"phi": "ATT.Roll"})
    np.testing.assert_array_equal(via["phi"], direct["phi"])
    assert [log_format(p) for p in ("a.ULG", "b.bin", "c.csv", "d.parquet")] == [
        "ulog",
        "dataflash",
        "csv",
        "parquet",
    ]
    with pytest.raises(TypeError, match="mapping= applies to CSV tables"):
        read_log(path, mapping="columns.toml")


def test_message_table_lists_each_instance(tmp_path):
    from minirotor.flight.dataflash import message_table

    path, _ = _imu_log(tmp_path)
    rows = {r["name"]: r for r in message_table(open_dataflash(path))}
    assert rows["IMU[0]"]["count"] == rows["IMU[1]"]["count"] == 200
    assert rows["IMU[1]"]["rate_hz"] == pytest.approx(100.0) and rows["ATT"]["gaps"] == 0
    assert rows["ATT"]["units"] == ["s", "deg", "deg"]
