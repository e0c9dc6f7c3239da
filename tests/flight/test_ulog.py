"""PX4 ULog reader: the two real logs, units, attitude from quaternions, time stamps."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.errors import DataGapWarning, LogFormatError, RecordError
from minirotor.flight.ulog import field_unit, open_ulog, quaternion_to_euler, read_ulog
from minirotor.units import G0


def test_quaternion_to_euler_recovers_a_3_2_1_rotation():
    # q = q_z(psi) q_y(theta) q_x(phi) (Hamilton, scalar first), built independently of the code
    phi, theta, psi = 0.3, -0.2, 2.5
    cx, sx = np.cos(phi / 2), np.sin(phi / 2)
    cy, sy = np.cos(theta / 2), np.sin(theta / 2)
    cz, sz = np.cos(psi / 2), np.sin(psi / 2)
    q = np.array(
        [
            [cz * cy * cx + sz * sy * sx],
            [cz * cy * sx - sz * sy * cx],
            [cz * sy * cx + sz * cy * sx],
            [sz * cy * cx - cz * sy * sx],
        ]
    )
    roll, pitch, yaw = quaternion_to_euler(2.0 * q)  # not normalised: the function normalises
    np.testing.assert_allclose([roll[0], pitch[0], yaw[0]], [phi, theta, psi], atol=1e-12)


def test_px4_field_units_follow_px4_names():
    assert field_unit("sensor_combined", "gyro_rad[1]") == "rad/s"
    assert field_unit("some_topic", "accel_m_s2[0]") == "m/s^2"
    assert field_unit("some_topic", "speed_rad_s") == "rad/s"
    assert field_unit("some_topic", "temperature") is None


@pytest.mark.realdata
def test_s250_flight_is_read_at_the_gyro_rate_and_its_gap_reported(real_data):
    path = real_data / "px4_s250_quad_flight.ulg"
    with pytest.warns(DataGapWarning, match=r"33.6 ms at t=20.47"):
        rec = read_ulog(path)
    assert rec.names == ("p", "q", "r", "ax", "ay", "az")
    assert rec.fs == pytest.approx(208.333, rel=1e-4)  # sensor_gyro, 4.8 ms median step
    assert rec.duration == pytest.approx(46.1, abs=0.1)  # README: 46 s of flight
    # hover: the mean specific force along body z is -g (thrust balances weight) within 1 %
    assert np.mean(rec["az"]) == pytest.approx(-G0, rel=0.01)
    # after the gap, the log reads without a warning
    clean = read_ulog(path, start=20.6)
    assert clean.metadata["gaps"] == []
    assert clean.metadata["resampling"]["p"]["source"] == "sensor_gyro.x"


@pytest.mark.realdata
def test_bench_log_attitude_agrees_with_gravity_in_the_accelerometer(real_data):
    log = open_ulog(real_data / "px4_bench_disarmed.ulg")
    with pytest.warns(DataGapWarning):
        rec = read_ulog(log)
    assert set(rec.names) == {
        "p",
        "q",
        "r",
        "ax",
        "ay",
        "az",
        "phi",
        "theta",
        "psi",
        "lat",
        "lon",
        "ped",
        "col",
    }
    assert rec.fs == pytest.approx(50.0, rel=1e-3)  # actuator_controls_0 is the slowest selected topic
    assert rec.metadata["resampling"]["p"]["native_fs"] == pytest.approx(250.0, rel=1e-6)
    assert "anti_alias" in rec.metadata["resampling"]["p"]
    # at rest, specific force = gravity in body axes: ax = g sin(theta), ay = -g sin(phi) cos(theta).
    # Tolerance 0.1 m/s^2: a MEMS accelerometer's bias on a bench.
    phi, theta = np.mean(rec["phi"]), np.mean(rec["theta"])
    assert np.mean(rec["ax"]) == pytest.approx(G0 * np.sin(theta), abs=0.1)
    assert np.mean(rec["ay"]) == pytest.approx(-G0 * np.sin(phi) * np.cos(theta), abs=0.1)
    assert np.min(rec["col"]) >= 0 and np.max(np.abs(rec["lat"])) <= 1  # PX4 normalised commands
    assert len(rec.metadata["dropouts"]) == 4


@pytest.mark.realdata
def test_accelerometer_uses_its_own_relative_time_stamp(real_data):
    log = open_ulog(real_data / "px4_bench_disarmed.ulg")
    t, _, unit, notes = log.field("sensor_combined.accelerometer_m_s2[2]")
    assert unit == "m/s^2" and notes["time"] == "timestamp + accelerometer_timestamp_relative"
    np.testing.assert_allclose(t, log.time("sensor_combined"))  # relative stamp is 0 in this log


@pytest.mark.realdata
def test_unknown_topic_field_and_unit_are_named(real_data):
    log = open_ulog(real_data / "px4_bench_disarmed.ulg")
    with pytest.raises(RecordError, match="no topic 'vehicle_angular_velocity'"):
        read_ulog(log, {"p": "vehicle_angular_velocity.xyz[0]"})
    with pytest.raises(RecordError, match="no field 'gyro'"):
        read_ulog(log, {"p": "sensor_combined.gyro"})
    with pytest.raises(RecordError, match="unit of 'cpuload.load' is unknown"):
        read_ulog(log, {"load": "cpuload.load"})
    rec = read_ulog(log, {"load": "cpuload.load"}, units={"cpuload.load": "1"}, start=113, stop=150)
    assert rec.units["load"] == "1"


@pytest.mark.realdata
def test_a_dataflash_file_is_not_a_ulog(real_data):
    with pytest.raises(LogFormatError, match="not a PX4 ULog"):
        open_ulog(real_data / "arduplane_short.bin")


@pytest.mark.realdata
def test_missing_pyulog_names_the_pip_command(real_data, monkeypatch):
    import sys

    from minirotor.errors import MissingDependencyError

    monkeypatch.setitem(sys.modules, "pyulog", None)
    with pytest.raises(MissingDependencyError, match="pip install pyulog"):
        open_ulog(real_data / "px4_bench_disarmed.ulg")


@pytest.mark.realdata
def test_s250_rate_loop_tracks_its_set_point_through_the_reader_and_frespid(real_data):
    # gyro and rate set-point come from two topics with their own time stamps (both ~208 Hz); after
    # resampling, minirotor's FRESPID gives the closed-loop roll-rate response p / p_sp.  Inside the
    # loop's bandwidth a rate controller tracks its set-point: |H| within 1 dB of 0 dB over 4-12 rad/s
    # (measured -0.1 to +0.7 dB, gamma^2 >= 0.97), with a phase lag that grows with frequency (delay).
    from minirotor.ident.frespid import estimate_frequency_responses

    rec = read_ulog(
        real_data / "px4_s250_quad_flight.ulg",
        {"p": "sensor_gyro.x", "p_sp": "vehicle_rates_setpoint.roll"},
        start=20.6,  # after the 33.6 ms dropout at 20.47 s
    )
    fr = estimate_frequency_responses(rec, ["p_sp"], ["p"], band=(1.5, 60.0), n_omega=40)
    inside = (fr.omega >= 4.0) & (fr.omega <= 12.0)
    h, coherence = (x[inside] for x in fr.pair("p", "p_sp"))
    assert np.all(coherence >= 0.9)
    assert np.max(np.abs(20 * np.log10(np.abs(h)))) < 1.0
    phase = np.unwrap(np.angle(h))
    assert np.all(phase < 0) and phase[-1] < phase[0]  # a lag, growing with frequency
