"""CLI verbs of the scaling layer: tables, scale, agility (called through minirotor.cli.main)."""

from __future__ import annotations

import json

import pytest

from minirotor.cli import main


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_tables_json_has_tables_4_5_6_with_printed_values(capsys):
    out = _json(capsys, ["tables", "--json"])
    assert len(out["table4"]) == 12 and all(r["difference"] == 0 for r in out["table4"])
    t5 = {(r["row"], r["quantity"]): r for r in out["table5"]}
    assert len(t5) == 24
    r = t5[("MIT X-Cell", "thrust_to_weight_max")]
    assert round(r["computed"], 2) == r["printed"] == 2.14
    t6 = {(r["row"], r["quantity"]): r for r in out["table6"]}
    assert len(t6) == 30
    assert round(t6[("CMU R-50", "thrust_coefficient")]["computed"], 4) == 0.0041
    assert "swapped" in t6[("R22", "inflow_ratio")]["note"]
    assert out["constants"]["speed_of_sound_m_s"] == 332.0


def test_tables_text_and_plot(capsys, tmp_path):
    assert main(["tables", "--plot", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "Table 4" in text and "Table 5" in text and "Table 6" in text
    assert "MIT X-Cell" in text and "Re_tip" in text
    png = tmp_path / "fig11.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_scale_r50_by_mach_json(capsys):
    out = _json(capsys, ["scale", "R-50", "--factor", "2", "--law", "mach", "--json"])
    assert out["scaled_vehicle"]["radius"]["value"] == pytest.approx(0.76)
    assert out["scaled_vehicle"]["rotor_speed"]["value"] == pytest.approx(178.0)
    ch = out["characteristics"]
    assert ch["thrust_to_weight_max"]["scaled"] / ch["thrust_to_weight_max"]["prototype"] == pytest.approx(2.0)
    p = out["model"]["parameters"]
    assert p["Lb"]["scaled"] == pytest.approx(4 * 166.0) and p["tau_f"]["scaled"] == pytest.approx(0.023)
    assert out["model"]["held"] == ["Xa", "Yb", "g"]


def test_scale_general_law_and_no_model(capsys, tmp_path):
    out = _json(
        capsys,
        [
            "scale",
            "X-Cell",
            "--factor",
            "0.5",
            "--law",
            "rotor-speed",
            "--rotor-speed-exponent",
            "0.75",
            "--preset",
            "none",
            "--json",
            "--plot",
            str(tmp_path),
        ],
    )
    assert out["rotor_speed_exponent"] == 0.75 and "model" not in out
    assert out["scaled_vehicle"]["rotor_speed"]["value"] == pytest.approx(167.0 * 0.5**0.75)
    assert (tmp_path / "design_space.png").stat().st_size > 1000


def test_scale_text_output(capsys):
    assert main(["scale", "CMU R-50", "--factor", "2", "--law", "froude"]) == 0
    text = capsys.readouterr().out
    assert "Froude law" in text and "Modes of the scaled model" in text


@pytest.mark.parametrize(
    "argv",
    [
        ["scale", "R-50", "--factor", "-1"],
        ["scale", "Chinook", "--factor", "2"],
        ["scale", "R-50", "--factor", "2", "--law", "mach", "--rotor-speed-exponent", "0.3"],
        ["agility", "R-50", "--thrust-to-weight", "0.8"],
        ["agility", "R-50", "--speed", "0"],
    ],
)
def test_bad_input_exits_2_with_a_message(capsys, argv):
    assert main(argv) == 2
    assert "error" in capsys.readouterr().err


def test_agility_worked_numbers_json(capsys):
    # the seed's rounded L = 1.1 for the CMU R-50: 25 deg, 5.6 m at 5 m/s, 0.5 g
    out = _json(capsys, ["agility", "CMU R-50", "--speed", "5", "--thrust-to-weight", "1.1", "--json"])
    assert round(out["bank_angle_deg"]) == 25
    assert round(out["speeds"][0]["turn_radius_m"], 1) == 5.6
    assert round(out["acceleration_g"], 1) == 0.5
    # from the file's a_z,max = 21 m/s^2: 2.14 and 1.89 g
    out = _json(capsys, ["agility", "MIT X-Cell", "--json"])
    assert round(out["thrust_to_weight"], 2) == 2.14 and round(out["acceleration_g"], 2) == 1.89
    assert out["scaling_exponents"]["mach"]["time_to_velocity_change"] == -1.0


def test_agility_text_and_plot(capsys, tmp_path):
    assert main(["agility", "R22", "--speed", "5", "10", "--plot", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "Eq. 27" in text and "rho_min" in text
    assert (tmp_path / "turn_radius.png").stat().st_size > 1000


def test_tables_prints_table7_from_the_qualities_layer(capsys):
    out = _json(capsys, ["tables", "--json"])
    rows = {(r["row"], r["quantity"]): r for r in out["table7"]}
    assert len(rows) == 4 * 7  # four roll metrics x seven columns
    # the expected-ratio columns follow Table 3 exactly; the seed prints them to 1-2 figures
    for metric in ("damping", "control_sensitivity", "rate_sensitivity", "time_constant"):
        for law in ("Froude", "Mach"):
            r = rows[(metric, law)]
            assert round(r["computed"], 1) == pytest.approx(r["printed"], abs=1e-9)
    # identified-model columns (qualities layer): within 3 % of the printed 2-3 figures
    for key in [("damping", "R-50 w/"), ("control_sensitivity", "X-Cell w/"), ("rate_sensitivity", "ratio w/")]:
        assert rows[key]["computed"] == pytest.approx(rows[key]["printed"], rel=0.03)
