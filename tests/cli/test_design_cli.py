"""``minirotor design``: writes design.json and the parameter file, refuses without --force, exit 1 when the
constraints are not met (and then no parameter file)."""

from __future__ import annotations

import json

import pytest

from minirotor.cli import main

pytestmark = pytest.mark.slow


def test_design_writes_json_and_param_and_refuses_existing(tmp_path, capsys):
    out = tmp_path / "d"
    current = tmp_path / "current.param"
    current.write_text("SCHED_LOOP_RATE,400\nATC_RAT_YAW_FLTE,2.5\n")
    argv = ["design", "r50-hover", "--target", "ardupilot-heli", "--mixer-gain", "5", "--axes", "roll",
            "--params", str(current), "-o", str(out), "--json", "--quiet"]
    assert main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["feasible"] is True
    exported = result["exported"]["parameters"]
    assert set(exported) == {"ATC_RAT_RLL_P", "ATC_RAT_RLL_I", "ATC_RAT_RLL_D", "ATC_RAT_RLL_FF", "ATC_ANG_RLL_P",
                             "ATC_INPUT_TC"}
    text = (out / "design.param").read_text()
    assert sorted(line.split(",")[0] for line in text.splitlines()) == sorted(exported)
    saved = json.loads((out / "design.json").read_text())
    roll = saved["coupled"]["axes"]["roll"]["loop_at_a_time"]
    assert roll["phase_margin_deg"] >= 45 and abs(roll["gain_margin_db"]) >= 6
    assert roll["crossover_rad_s"] > 0 and roll["gain_margin_frequency_rad_s"] > 0
    assert main(argv) == 2  # exists: refused without --force
    assert "exists" in capsys.readouterr().err
    assert main([*argv, "--force"]) == 0


def test_infeasible_design_exits_1_and_writes_no_parameter_file(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    spec.write_text("[spec]\nphase_margin_deg = 89.0\ngain_margin_db = 30.0\n")
    out = tmp_path / "d"
    code = main(["design", "r50-hover", "--target", "ardupilot-heli", "--mixer-gain", "5", "--axes", "roll",
                 "--spec", str(spec), "-o", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 1
    assert "no parameter file written" in err and "short by" in err
    assert not (out / "design.param").exists()
    assert json.loads((out / "design.json").read_text())["feasible"] is False


def test_bad_inputs_exit_2(tmp_path, capsys):
    base = ["design", "r50-hover", "--target", "px4", "-o", str(tmp_path / "d")]
    assert main(base) == 2  # --mixer-gain is required
    assert main([*base, "--mixer-gain", "0"]) == 2
    assert "mixer gain" in capsys.readouterr().err
    spec = tmp_path / "s.toml"
    spec.write_text("[spec]\nphase_margin = 45\n")
    assert main([*base, "--mixer-gain", "1", "--spec", str(spec)]) == 2
    assert "unknown spec keys" in capsys.readouterr().err
