"""``minirotor inspect``: text and JSON descriptions of real and simulated logs, exit codes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from minirotor.cli import main
from minirotor.flight.sysid_log import write_sysid_log


@pytest.fixture(scope="module")
def sysid_log(tmp_path_factory):
    path = tmp_path_factory.mktemp("cli") / "sysid.bin"
    write_sysid_log(path, np.random.default_rng(20040101))
    return path


def test_inspect_lists_the_systemid_tests(sysid_log, capsys):
    assert main(["inspect", str(sysid_log)]) == 0
    out = capsys.readouterr().out
    assert "SystemID tests: 2" in out and "mix_roll" in out and "mix_pitch" in out
    assert "SIDD  41334" in out


def test_inspect_json_is_machine_readable(sysid_log, capsys):
    assert main(["inspect", str(sysid_log), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [s["axis_name"] for s in data["segments"]] == ["mix_roll", "mix_pitch"]
    sidd = next(m for m in data["messages"] if m["name"] == "SIDD")
    assert sidd["rate_hz"] == pytest.approx(400.0) and sidd["gaps"] == 1  # the pause between the tests


@pytest.mark.realdata
@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("px4_s250_quad_flight.ulg", ("PX4 ULog", "sensor_gyro", "208.3")),
        ("px4_bench_disarmed.ulg", ("PX4 ULog", "sensor_combined", "250")),
        ("arduplane_short.bin", ("ArduPlane V3.8.2", "IMU", "SystemID tests: none")),
        ("arduplane_bench_49s.bin", ("ArduPilot DataFlash", "ATT", "SystemID tests: none")),
    ],
)
def test_inspect_describes_each_real_log(real_data, capsys, name, expected):
    assert main(["inspect", str(real_data / name)]) == 0
    out = capsys.readouterr().out
    for text in expected:
        assert text in out


def test_inspect_of_a_missing_or_bad_file_exits_2(tmp_path, capsys):
    assert main(["inspect", str(tmp_path / "none.bin")]) == 2
    bad = tmp_path / "bad.ulg"
    bad.write_bytes(b"not a log")
    assert main(["inspect", str(bad), "--json"]) == 2
    assert json.loads(capsys.readouterr().out)["error"] == "LogFormatError"


@pytest.mark.realdata
def test_inspect_describes_a_csv_record_through_its_mapping(real_data, tmp_path, capsys):
    mapping = tmp_path / "x8.toml"
    mapping.write_text(
        'header = false\nresample = "linear"\n[columns]\ntime = { column = 0, unit = "s" }\n'
        'lat = { column = 1, unit = "1" }\np = { column = 2, unit = "deg/s" }\n'
    )
    path = real_data / "tradheli_x8_roll_mixer_chirp.csv"
    assert main(["inspect", str(path), "--mapping", str(mapping), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [m["name"] for m in data["messages"]] == ["lat", "p"]
    assert data["messages"][1]["count"] == 10649 and data["messages"][1]["units"] == ["rad/s"]
    assert data["messages"][0]["rate_hz"] == pytest.approx(100.0, rel=1e-3)  # README: 100 Hz, 106.5 s
    assert data["duration"] == pytest.approx(106.5, abs=0.1)
