"""Parameter files: the ArduPilot .param round-trips through pymavlink, the PX4 .params through a five-column
reader; only changed parameters; names at most 16 characters; the VFF/FF rename (issue 20 item 8)."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.control.params import (NAME_MAX, ardupilot_names, changed, px4_names, read_params,
                                      write_ardupilot_params, write_px4_params)
from minirotor.errors import ArgumentError

VALUES = {"ATC_RAT_RLL_P": 0.0123456789, "ATC_RAT_RLL_FF": 0.2806395, "ATC_ANG_RLL_P": 4.5, "ATC_INPUT_TC": 0.15,
          "ATC_RAT_YAW_I": 0.6}


def test_ardupilot_param_round_trips_through_pymavlink(tmp_path):
    mavparm = pytest.importorskip("pymavlink.mavparm")
    path = write_ardupilot_params(tmp_path / "design.param", VALUES)
    text = path.read_text()
    assert all("," in line and len(line.split(",")[0]) <= NAME_MAX for line in text.splitlines())
    p = mavparm.MAVParmDict()
    p.load(str(path))
    assert set(p.keys()) == set(VALUES)
    for k, v in VALUES.items():
        assert p[k] == pytest.approx(float(np.float32(v)), rel=1e-6)  # 7 significant digits of the float32
    assert read_params(path) == pytest.approx({k: float(np.float32(v)) for k, v in VALUES.items()}, rel=1e-6)


def _five_columns(path):
    rows = {}
    for line in path.read_text().splitlines():
        if line.startswith("#"):
            continue
        cols = line.split("\t")
        assert len(cols) == 5
        vehicle, component, name, value, kind = cols
        assert (vehicle, component, kind) == ("1", "1", "9")  # MAV_PARAM_TYPE_REAL32
        rows[name] = float(value)
    return rows


def test_px4_params_round_trip_through_a_five_column_reader(tmp_path):
    values = {"MC_ROLLRATE_P": 0.15, "MC_ROLLRATE_I": 0.2, "MC_RR_INT_LIM": 0.3, "MC_ROLL_P": 6.5}
    path = write_px4_params(tmp_path / "design.params", values)
    assert path.read_text().startswith("# Onboard parameters for Vehicle 1")
    assert _five_columns(path) == pytest.approx(values, rel=1e-7)
    assert read_params(path) == pytest.approx(values, rel=1e-7)


def test_only_changed_parameters_are_kept():
    current = {"ATC_RAT_RLL_P": float(np.float32(0.0123456789)), "ATC_ANG_RLL_P": 4.5, "ATC_INPUT_TC": 0.2}
    out = changed(VALUES, current)
    assert set(out) == {"ATC_RAT_RLL_FF", "ATC_INPUT_TC", "ATC_RAT_YAW_I"}
    assert changed(VALUES, None) == VALUES


def test_names_fit_sixteen_characters_and_the_vff_rename():
    for axis in ("roll", "pitch", "yaw"):
        for version in ("4.2", "4.6"):
            assert all(len(n) <= NAME_MAX for n in ardupilot_names(axis, version).values())
        assert all(len(n) <= NAME_MAX for n in px4_names(axis).values())
    assert ardupilot_names("roll", "4.2")["FF"] == "ATC_RAT_RLL_VFF"
    assert ardupilot_names("pitch", "4.3")["FF"] == "ATC_RAT_PIT_FF"
    assert px4_names("pitch")["INT_LIM"] == "MC_PR_INT_LIM"
    with pytest.raises(ArgumentError, match="longer than 16"):
        write_ardupilot_params("unused.param", {"ATC_RAT_RLL_TOO_LONG": 1.0})


def test_reader_accepts_both_ardupilot_forms_and_refuses_garbage(tmp_path):
    f = tmp_path / "current.parm"
    f.write_text("# saved\nSCHED_LOOP_RATE 300\nINS_GYRO_FILTER,40 # Hz\n\nATC_RAT_RLL_P\t0.05\n")
    assert read_params(f) == {"SCHED_LOOP_RATE": 300.0, "INS_GYRO_FILTER": 40.0, "ATC_RAT_RLL_P": 0.05}
    f.write_text("ATC_RAT_RLL_P,abc\n")
    with pytest.raises(ArgumentError, match="not a number"):
        read_params(f)
    f.write_text("A B C\n")
    with pytest.raises(ArgumentError, match="expected NAME,VALUE"):
        read_params(f)
