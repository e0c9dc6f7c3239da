"""``frequency``, ``identify`` and ``verify`` read .bin and .ulg logs directly (issue 7, item 6).

The log is the simulated ArduCopter SystemID flight of :mod:`minirotor.flight.sysid_log` (mixer roll then mixer pitch,
R-50 rotor-body dynamics of the seed's Fig. 4: Lb 166 1/s², tau_f 0.046 s, Blat 0.14 rad).
"""

from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest

from minirotor.cli import main
from minirotor.errors import DataGapWarning, LogFormatError, RecordError, WindowWarning
from minirotor.flight.readers import group_records, read_flight_records, select_records
from minirotor.flight.sysid_log import BLAT, LB, SETTINGS, TAU_F, plant_response, write_sysid_log
from minirotor.ident.response import FrequencyResponse
from minirotor.units import DEG

# The simulated plant (minirotor.flight.sysid_log.plant): p' = Lb b, tau_f b' = -b - tau_f p + Blat lat, output p.
ROLL_TOML = """
[preset]
name = "sim-roll"
[structure]
name = "roll"
states = ["p", "b"]
inputs = ["lat"]
outputs = ["p"]
entries = ["F[p,b] = Lb", "M[b,b] = tau_f", "F[b,p] = -tau_f", "F[b,b] = -1", "G[b,lat] = Blat"]
[parameters]
Lb = { value = 120.0, unit = "1/s^2", lower = 0.0 }
tau_f = { value = 0.07, unit = "s", lower = 0.0 }
Blat = { value = 0.2, unit = "rad" }
"""


BAND = [f"{2 * np.pi * SETTINGS['f_start_hz']:.4f}", f"{2 * np.pi * SETTINGS['f_stop_hz']:.4f}"]  # [rad/s]


@pytest.fixture(scope="module")
def sysid_log(tmp_path_factory):
    path = tmp_path_factory.mktemp("verbs") / "SIM.bin"
    write_sysid_log(path, np.random.default_rng(20040101))
    return path


@pytest.fixture(scope="module")
def identified(sysid_log, tmp_path_factory):
    folder = tmp_path_factory.mktemp("ident")
    start = folder / "roll.toml"
    start.write_text(ROLL_TOML)
    out = folder / "identified.toml"
    # the hand-chosen band starts below 5 periods of the 8 s window (3.93 rad/s): kept, with a warning
    with pytest.warns(WindowWarning, match="below the lowest trusted frequency, 5 periods of the longest window"):
        code = main(["identify", str(sysid_log), "--start", str(start), "--no-reduce", "--band-all", *BAND,
                     "--band", f"p/lat={BAND[0]}:{BAND[1]}", "--quiet", "--json", "-o", str(out)])
    return code, out


def test_a_systemid_log_gives_one_record_per_test_with_canonical_names(sysid_log):
    records = read_flight_records(sysid_log)
    assert [(r.name, r.names) for r in records] == [
        ("sysid0_mix_roll", ("lat", "p", "chirp")),
        ("sysid1_mix_pitch", ("lon", "q", "chirp")),
    ]
    assert records[0].units["p"] == "rad/s" and records[0].units["lat"] == "1"
    assert records[0].metadata["input_source"].startswith("SystemID test")


def test_frequency_on_a_systemid_log_matches_the_model_within_1_db_and_5_deg(sysid_log, tmp_path, capsys):
    # default inputs: those of the first test (roll, lat); the pitch test lacks lat and is left out.
    # Same acceptance as the library round trip (test_systemid): 1 dB / 5 deg where gamma^2 >= 0.6.
    out = tmp_path / "r.csv"
    assert main(["frequency", str(sysid_log), "-o", str(out), "--band", *BAND]) == 0
    captured = capsys.readouterr()
    assert "left out SIM.bin:sysid1_mix_pitch" in captured.err
    fr = FrequencyResponse.from_csv(out)
    assert fr.inputs == ("lat",) and fr.outputs == ("p",)  # the injected chirp is not an output
    h, coherence = fr.pair("p", "lat")
    ok = coherence >= 0.6
    assert ok.sum() >= 0.9 * ok.size
    ratio = h[ok] / plant_response(LB, BLAT, fr.omega[ok])
    assert np.max(np.abs(20 * np.log10(np.abs(ratio)))) < 1.0
    assert np.max(np.abs(np.angle(ratio))) < 5 * DEG


def test_frequency_of_the_pitch_test_by_its_input(sysid_log, tmp_path, capsys):
    out = tmp_path / "q.csv"
    assert main(["frequency", str(sysid_log), "--inputs", "lon", "-o", str(out), "--json", "--band", *BAND]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["records"] == ["sysid1_mix_pitch"] and data["left_out"] == ["SIM.bin:sysid0_mix_roll"]
    assert FrequencyResponse.from_csv(out).outputs == ("q",)


def test_identify_on_a_systemid_log_recovers_the_roll_parameters(identified):
    # the fit sees the zero-order-hold response (about half a 2.5 ms step of delay, no delay parameter):
    # 5 % on each of the three free parameters (the seed prints them to 2-3 figures).
    code, out = identified
    assert code == 0
    values = {k: v["value"] for k, v in tomllib.loads(out.read_text())["parameters"].items()}
    assert values["Lb"] == pytest.approx(LB, rel=0.05)
    assert values["tau_f"] == pytest.approx(TAU_F, rel=0.05)
    assert values["Blat"] == pytest.approx(BLAT, rel=0.05)


def test_verify_on_a_systemid_log(identified, sysid_log, capsys):
    _, model = identified
    capsys.readouterr()
    assert main(["verify", str(model), str(sysid_log), "--json"]) == 0
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert len(data["records"]) == 1  # the roll test; the pitch test has no lat
    assert data["records"][0]["j_rms"] < 1.0  # the guideline J_rms <= 1-2 (docs/method.md §6)
    assert "left out SIM.bin:sysid1_mix_pitch" in captured.err


def test_a_requested_signal_missing_from_every_record_exits_2_naming_it(sysid_log, tmp_path, capsys):
    assert main(["frequency", str(sysid_log), "--inputs", "col", "-o", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err
    assert "no record holds the input 'col'" in err
    assert "sysid0_mix_roll holds lat, p, chirp" in err and "sysid1_mix_pitch holds lon, q, chirp" in err


@pytest.mark.realdata
def test_frequency_of_a_log_without_inputs_exits_2_naming_them(real_data, tmp_path, capsys):
    # the S250 flight logs no actuator topic (only sensor_gyro/accel, setpoints, status)
    path = real_data / "px4_s250_quad_flight.ulg"
    with pytest.warns(DataGapWarning, match="33.6 ms at t=20.472 s"):  # the log's one dropout, reported
        assert main(["frequency", str(path), "-o", str(tmp_path / "r.csv"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "no input signal (lat, lon, ped, col) in any record" in err
    assert "holds p, q, r, ax, ay, az" in err
    assert "actuator_controls_0.control[0]" in err and "vehicle_torque_setpoint.xyz[0]" in err
    assert not (tmp_path / "r.csv").exists()


@pytest.mark.realdata
def test_an_arduplane_log_gives_servo_inputs_as_fractions(real_data):
    # arduplane_short.bin has no RATE; SERVO1/2/4_FUNCTION = 4/19/21 (aileron, elevator, rudder)
    (rec,) = read_flight_records(real_data / "arduplane_short.bin")
    assert {"lat", "lon", "ped", "p", "q", "r"} <= set(rec.names)
    norm = rec.metadata["input_normalisation"]
    assert norm["lat"]["source"] == "PARM SERVO1_MIN/TRIM/MAX" and norm["ped"]["source"] == "PARM SERVO4_MIN/TRIM/MAX"
    assert "RCOU.C2" in rec.metadata["input_source"]
    for name in ("lat", "lon", "ped"):
        assert rec.units[name] == "1" and np.all(np.abs(rec[name]) <= 1.0)


def test_log_options_and_suffixes_are_checked(sysid_log, tmp_path):
    with pytest.raises(LogFormatError, match=r"unknown log suffix '.txt'"):
        read_flight_records(tmp_path / "flight.txt")
    with pytest.raises(TypeError, match="mapping= applies to CSV tables"):
        read_flight_records(sysid_log, mapping="m.toml")
    # --signal adds a field to every record of a log
    records = read_flight_records(sysid_log, signals={"roll_rate": "RATE.R"})
    assert all("roll_rate" in r.signals for r in records)
    out = str(tmp_path / "x.csv")
    assert main(["frequency", str(sysid_log), "--signal", "oops", "-o", out]) == 2
    assert main(["frequency", str(sysid_log), "--mapping", "m.toml", "-o", out]) == 2  # a usage error, exit 2


def test_select_and_group_records(sysid_log):
    records = read_flight_records(sysid_log)
    assert [r.name for r in select_records(records, ["lon"], ["q"])] == ["sysid1_mix_pitch"]
    with pytest.raises(RecordError, match="no single record holds all of"):
        select_records(records, ["lat"], ["q"])
    groups = group_records(records, ["lat", "lon"], ["p", "q"])
    assert [(i, o, [r.name for r in g]) for i, o, g in groups] == [
        (("lat",), ("p",), ["sysid0_mix_roll"]),
        (("lon",), ("q",), ["sysid1_mix_pitch"]),
    ]
