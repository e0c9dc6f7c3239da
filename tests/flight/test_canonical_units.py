"""A field read as a canonical signal must carry (or be given) the signal's unit (docs/bad-inputs.md row 15).

The error is raised where the field, its unit in the log and the ``units=`` remedy are all known, so it
names them instead of only the record's signal ("canonical signal 'p' must be in 'rad/s', got '1'").
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from minirotor.errors import DataGapWarning, RecordError
from minirotor.flight.dataflash import read_dataflash
from minirotor.flight.dfwrite import DataFlashWriter
from minirotor.flight.readers import read_log


def _pid_log(tmp_path):
    """PIDR.Act dimensionless ('-') in FMTU, as ArduPlane logs it; ATT.Roll in degrees."""
    w = DataFlashWriter()
    w.define("PIDR", 90, "Qff", "TimeUS,Tar,Act", "s--", "F00")
    w.define("ATT", 71, "Qf", "TimeUS,Roll", "sd", "F0")
    for k in range(50):
        w.msg("PIDR", 10_000 * k, 0.0, 57.29577951308232 * np.sin(0.1 * k))  # deg/s, unlabelled
        w.msg("ATT", 10_000 * k, 1.0)
    return w.write(tmp_path / "pid.bin")


def test_unitless_field_as_canonical_signal_names_field_unit_and_fix(tmp_path):
    path = _pid_log(tmp_path)
    with pytest.raises(RecordError) as err:
        read_dataflash(path, {"p": "PIDR.Act"})
    text = str(err.value)
    assert "'PIDR.Act'" in text and "canonical signal 'p'" in text and "no unit in the log" in text
    assert "FMTU" in text and "'rad/s'" in text and "units={'PIDR.Act': 'deg/s'}" in text
    with pytest.raises(RecordError, match=r"'PIDR.Act'.*units=\{'PIDR.Act'"):
        read_log(path, {"p": "PIDR.Act"})  # the one entry point too


def test_the_fix_in_the_message_works(tmp_path):
    path = _pid_log(tmp_path)
    rec = read_dataflash(path, {"p": "PIDR.Act"}, units={"PIDR.Act": "deg/s"})
    assert rec.units["p"] == "rad/s"
    # 57.29...deg/s * sin(0.1 k) is sin(0.1 k) rad/s; float32 storage: rel 1e-6
    assert rec.signals["p"][:10] == pytest.approx(np.sin(0.1 * np.arange(10)), rel=1e-6, abs=1e-7)
    assert read_dataflash(path, {"p_raw": "PIDR.Act"}).units["p_raw"] == "1"  # a non-canonical name


def test_wrong_unit_in_log_or_given_is_named(tmp_path):
    path = _pid_log(tmp_path)
    with pytest.raises(RecordError, match=r"'ATT.Roll'.*unit 'deg' in the log \(FMTU\).*'rad' in SI.*map 'p'"):
        read_dataflash(path, {"p": "ATT.Roll"})
    with pytest.raises(RecordError, match=r"was given the unit 'm' \(units=\{'PIDR.Act': 'm'\}\)"):
        read_dataflash(path, {"p": "PIDR.Act"}, units={"PIDR.Act": "m"})


def test_real_arduplane_pidr_act(real_data):
    path = real_data / "arduplane_bench_49s.bin"
    with pytest.raises(RecordError, match=r"field 'PIDR.Act'.*no unit in the log.*units=\{'PIDR.Act': 'deg/s'\}"):
        read_log(path, {"p": "PIDR.Act"})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataGapWarning)  # the bench log's PIDR has gaps of 0.5-1.5 s
        rec = read_log(path, {"p": "PIDR.Act"}, units={"PIDR.Act": "deg/s"}, on_gap="fill")
    assert rec.units["p"] == "rad/s"


def test_real_ulog_field_by_px4_convention(real_data):
    path = real_data / "px4_s250_quad_flight.ulg"
    with pytest.raises(RecordError, match=r"'vehicle_rates_setpoint.thrust'.*unit '1' by PX4's field convention"):
        read_log(path, {"p": "vehicle_rates_setpoint.thrust"})
