"""Input normalisation: PWM and stick units to fractions of full deflection, trim removed."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.errors import RecordError, SaturationWarning
from minirotor.flight.normalise import InputMapping, normalise_inputs, servo_mapping
from minirotor.flight.record import FlightRecord


def _record(raw):
    return FlightRecord(np.arange(len(raw)) * 0.01, {"lat": np.asarray(raw, float)}, {"lat": "1"})


def test_pwm_maps_piecewise_about_the_trim():
    m = InputMapping(1000.0, 1400.0, 2000.0)  # asymmetric trim, as ArduPilot's norm_input allows
    np.testing.assert_allclose(m.to_fraction([1000, 1200, 1400, 1700, 2000]), [-1, -0.5, 0, 0.5, 1])
    np.testing.assert_allclose(InputMapping(1000, 1500, 2000, reversed=True).to_fraction([1750]), [-0.5])


def test_normalised_record_keeps_its_mapping_in_metadata():
    rec = normalise_inputs(_record([1500, 1600, 1400, 1550]), {"lat": InputMapping(1100, 1500, 1900)})
    np.testing.assert_allclose(rec["lat"], [0, 0.25, -0.25, 0.125])
    meta = rec.metadata["input_normalisation"]["lat"]
    assert meta["trim"] == 1500 and meta["minimum"] == 1100 and meta["saturated_fraction"] == 0.0


def test_saturated_input_warns_with_its_share_and_time():
    raw = [1500, 1900, 1900, 1600]
    with pytest.warns(SaturationWarning, match=r"'lat' is at full deflection in 50 % .*t=0.01 s"):
        rec = normalise_inputs(_record(raw), {"lat": InputMapping(1100, 1500, 1900)})
    assert rec["lat"][1] == 1.0  # reported, not clipped or dropped


def test_mapping_from_the_log_parameters():
    params = {"SERVO2_MIN": 1000.0, "SERVO2_TRIM": 1520.0, "SERVO2_MAX": 2000.0, "SERVO2_REVERSED": 1.0}
    m = servo_mapping(params, 2)
    assert (m.minimum, m.trim, m.maximum, m.reversed) == (1000.0, 1520.0, 2000.0, True)
    assert "SERVO2" in m.source
    with pytest.raises(RecordError, match=r"SERVO3_MIN"):
        servo_mapping(params, 3)


@pytest.mark.parametrize("limits", [(1500, 1500, 2000), (2000, 1500, 1000), (np.nan, 1500, 2000)])
def test_impossible_mapping_is_refused(limits):
    with pytest.raises(RecordError, match="minimum < trim < maximum"):
        InputMapping(*limits)


@pytest.mark.realdata
def test_arduplane_servo_outputs_normalise_with_the_logs_own_trims(real_data):
    from minirotor.flight.dataflash import open_dataflash, read_dataflash

    log = open_dataflash(real_data / "arduplane_short.bin")
    rec = read_dataflash(log, {"lat": "RCOU.C1", "lon": "RCOU.C2"})  # PWM [us], read raw
    out = normalise_inputs(rec, {"lat": servo_mapping(log.params, 1), "lon": servo_mapping(log.params, 2)})
    m = servo_mapping(log.params, 1)
    np.testing.assert_allclose(out["lat"], m.to_fraction(rec["lat"]))
    assert np.all(np.abs(out["lat"]) <= 1) and out.units["lat"] == "1"


@pytest.mark.realdata
def test_arduplane_stick_inputs_use_the_rc_calibration(real_data):
    from minirotor.flight.dataflash import open_dataflash, read_dataflash

    log = open_dataflash(real_data / "arduplane_short.bin")
    rec = read_dataflash(log, {"lat": "RCIN.C1"})
    m = servo_mapping(log.params, 1, prefix="RC")
    assert m.trim == log.params["RC1_TRIM"] and m.source == "PARM RC1_MIN/TRIM/MAX"
    out = normalise_inputs(rec, {"lat": m})
    # the stick rests at its trim on the ground: within 2 % of full deflection (1-2 us of PWM noise)
    assert np.max(np.abs(out["lat"])) < 0.02


def test_pwm_fields_are_read_raw_for_normalisation(tmp_path):
    from minirotor.flight.dataflash import read_dataflash
    from minirotor.flight.dfwrite import DataFlashWriter

    w = DataFlashWriter()
    w.define("RCOU", 75, "QHH", "TimeUS,C1,C2", "sYY", "F--")  # 'Y': PWM pulse width [us]
    w.define("PARM", 64, "QNf", "TimeUS,Name,Value", "s--", "F--")
    for k, v in enumerate(("MIN", "TRIM", "MAX")):
        w.msg("PARM", k, f"SERVO1_{v}".encode(), (1100.0, 1500.0, 1900.0)[k])
    for k in range(50):
        w.msg("RCOU", 10_000 * (k + 1), 1500 + 4 * k, 1500)
    path = w.write(tmp_path / "pwm.bin")
    from minirotor.flight.dataflash import open_dataflash

    log = open_dataflash(path)
    rec = read_dataflash(log, {"lat": "RCOU.C1"})
    assert rec.units["lat"] == "1" and "PWM" in rec.metadata["resampling"]["lat"]["unit_from"]
    out = normalise_inputs(rec, {"lat": servo_mapping(log.params, 1)})
    np.testing.assert_allclose(out["lat"], (rec["lat"] - 1500) / 400)
    assert out["lat"][-1] == pytest.approx(4 * 49 / 400)
