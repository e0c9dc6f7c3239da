"""Flying qualities of a model with one angular axis (docs/guide.md §1's roll-only model).

Eqs. 13-16 of the roll axis use only L_b, tau_f, B_lat and the bar's B_d, tau_s, D_lat, so a model
without the pitch states must still give Table 3's roll column, and say that the pitch axis is missing.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from minirotor.cli import main
from minirotor.errors import ParameterError
from minirotor.qualities import flying_qualities

ROLL_TOML = (Path(__file__).resolve().parents[2] / "examples" / "r50_roll.toml").read_text(encoding="utf-8")

ROLL_SYMBOLS = ("Lb", "tau_f", "tau_s", "Bd", "Blat", "Dlat")


@pytest.fixture
def roll_file(tmp_path):
    path = tmp_path / "roll.toml"
    path.write_text(ROLL_TOML)
    return path


def test_roll_only_parameters_give_the_roll_column_of_table7(r50):
    fq = flying_qualities({k: r50[k] for k in ROLL_SYMBOLS})
    full = flying_qualities(r50)
    assert fq.axes == ("roll",)
    assert fq.roll == full.roll and fq.roll_bare == full.roll_bare  # the pitch symbols play no part
    # Table 7, R-50 with the bar: -47.7 1/s, 27.5 rad/s^2, 0.58 rad/s (3 printed figures: rel 1e-3)
    assert fq.roll.damping == pytest.approx(-47.7, rel=1e-3)
    assert fq.roll.control_sensitivity == pytest.approx(27.5, rel=2e-3)
    assert fq.pitch is None and fq.pitch_bare is None
    assert "Ma" in fq.missing["pitch"] and "Clon" in fq.missing["pitch"]
    assert fq.tau_ratio == pytest.approx(0.34 / 0.046, rel=1e-12)


def test_missing_axis_is_named_in_summary_and_dict_and_is_an_error_to_ask_for(r50):
    fq = flying_qualities({k: r50[k] for k in ROLL_SYMBOLS}, name="roll only")
    text = fq.summary()
    assert "Roll bare" in text and "Pitch" not in text.splitlines()[2]  # header row has no pitch columns
    assert "pitch axis not computed" in text and "Alon, Ma, Ac, Clon" in text
    d = fq.to_dict()
    assert d["pitch"] is None and "Ma" in d["missing"]["pitch"] and d["roll"]["damping"] == fq.roll.damping
    with pytest.raises(ParameterError, match="pitch axis of roll only was not computed.*Ma"):
        fq.axis("pitch")
    with pytest.raises(ParameterError, match="pitch axis was asked for"):
        flying_qualities({k: r50[k] for k in ROLL_SYMBOLS}, axes=("roll", "pitch"))
    with pytest.raises(TypeError):
        fq.missing["roll"] = "x"  # read-only mapping


def test_pitch_only_and_no_axis(r50):
    pitch = flying_qualities({k: r50[k] for k in ("Ma", "tau_f", "tau_s", "Ac", "Alon", "Clon")})
    assert pitch.axes == ("pitch",) and pitch.pitch == flying_qualities(r50).pitch
    with pytest.raises(ParameterError, match="no angular axis"):
        flying_qualities({"tau_f": 0.046})


def test_partial_axis_is_still_an_error(r50):
    params = {k: r50[k] for k in ROLL_SYMBOLS} | {"Ma": 82.6, "Alon": 0.05}  # pitch without its bar terms
    with pytest.raises(ParameterError, match=r"\['Ac', 'Clon'\] are missing"):
        flying_qualities(params)


def test_qualities_verb_on_a_roll_only_model(roll_file, capsys):
    assert main(["qualities", str(roll_file)]) == 0
    out = capsys.readouterr().out
    assert "-47.7" in out and "pitch axis not computed" in out and "p/lat" in out and "q/lon" not in out
    assert main(["qualities", str(roll_file), "--json"]) == 0
    vehicle = json.loads(capsys.readouterr().out)["vehicles"][0]
    # a model file has a structure: the pitch axis is missing because the model has no q state
    assert vehicle["qualities"]["pitch"] is None and "no q state" in vehicle["qualities"]["missing"]["pitch"]
    assert [(m["output"], m["input"]) for m in vehicle["frequency"]] == [("p", "lat")]


def test_report_verb_on_a_roll_only_model_shows_the_roll_qualities(roll_file, tmp_path, capsys):
    out_dir = tmp_path / "report"
    assert main(["report", str(roll_file), "-o", str(out_dir)]) == 0
    md = (out_dir / "report.md").read_text()
    assert "| Metric | Unit | Roll | Roll bare |" in md and "| Effective damping | 1/s | -47.7 | -7.64 |" in md
    assert "no pitch flying qualities (Table 3)" in md
