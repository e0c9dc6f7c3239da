"""Third catalogue, the first hour (docs/bad-inputs.md rows 87-92): what a new user tries in the first hour.

Each test is one surprise of issue 21 that no longer happens: the guide's pyulog recipe on the real PX4
log, ``--fill-gaps`` on a canonical CSV, defaults in ``--help``, the same preset names for every verb,
an identified model's own title, the option ``agility`` blames, a file that shadows a built-in name.
"""

from __future__ import annotations

import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest

from minirotor.cli import build_parser, main
from minirotor.errors import DataGapWarning, NameShadowWarning, RecordError, WindowWarning
from minirotor.flight.record import FlightRecord

ROOT = Path(__file__).resolve().parents[2]
ROLL = ROOT / "examples" / "r50_roll.toml"


def test_row87_the_pyulog_recipe_reads_the_real_px4_log_with_resample(real_data):
    pd = pytest.importorskip("pandas")
    pyulog = pytest.importorskip("pyulog")
    log = pyulog.ULog(str(real_data / "px4_s250_quad_flight.ulg"))
    gyro = next(d for d in log.data_list if d.name == "sensor_gyro")
    frame = pd.DataFrame({"timestamp": gyro.data["timestamp"], "p": gyro.data["x"], "q": gyro.data["y"]})
    with pytest.raises(RecordError, match="not uniformly sampled"):  # jittered stamps: refused as they are
        FlightRecord.from_dataframe(frame, time="timestamp", time_unit="us")
    with pytest.warns(DataGapWarning, match="33.6 ms at t=20.472 s"):  # the log's one 7-step dropout, named
        rec = FlightRecord.from_dataframe(frame, time="timestamp", time_unit="us", resample=True)
    t = (gyro.data["timestamp"] - gyro.data["timestamp"][0]) * 1e-6
    median = float(np.median(np.diff(t)))
    assert rec.fs == pytest.approx(1 / median, rel=1e-9)  # the median rate of the log (208.3 Hz)
    assert rec.duration == pytest.approx(t[-1], abs=2 * median)
    # away from the dropout the spline passes through the logged samples (to float rounding of the time base)
    k = np.searchsorted(rec.time, 10.0)
    j = int(np.argmin(np.abs(t - rec.time[k])))
    assert abs(rec.time[k] - t[j]) < 0.5 * median
    with pytest.raises(RecordError, match="resample=-5"):
        FlightRecord.from_dataframe(frame, time="timestamp", time_unit="us", resample=-5)


def test_row88_fill_gaps_applies_to_a_canonical_csv(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", str(ROLL), "--fs", "50", "--duration", "30", "--manoeuvre", "doublet", "--quiet",
                 "-o", "d.csv"]) == 0
    lines = Path("d.csv").read_text().splitlines(keepends=True)
    head = [x for x in lines if x.startswith("#") or x.startswith("time")]
    data = [x for x in lines if x not in head]
    Path("gap.csv").write_text("".join(head + data[:300] + data[400:]))  # 100 samples (2 s) missing
    assert main(["frequency", "gap.csv", "-o", "r.csv", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "step 2.02 s at sample 300" in err and "np.float64" not in err  # a number, not a numpy repr
    with pytest.warns((DataGapWarning, WindowWarning)) as record:  # the short record warns of its windows
        assert main(["frequency", "gap.csv", "-o", "r.csv", "--quiet", "--fill-gaps"]) == 0
    gap = [str(w.message) for w in record if w.category is DataGapWarning]
    assert gap and "1 gap(s) longer than 4 median steps, the longest 2.02 s from t=5.98 s" in gap[0]
    from minirotor.flight.readers import read_flight_records
    from minirotor.flight.resample import gap_policy

    with gap_policy("fill"), pytest.warns(DataGapWarning, match="--fill-gaps"):
        rec = read_flight_records("gap.csv")[0]
    assert rec.dt == pytest.approx(0.02, rel=1e-12) and len(rec) == len(data)  # the table's own rate, every row


def test_row89_help_shows_defaults_not_python_names():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for verb, p in sub.choices.items():
        text = p.format_help()
        for python_name in ("PipelineOptions", "J_AVE_RISE_MAX", "F_REMOVE_MAX", "(default minirotor."):
            assert python_name not in text, (verb, python_name)
    from minirotor.ident.pipeline import PipelineOptions
    from minirotor.ident.reduction import F_REMOVE_MAX, J_AVE_RISE_MAX

    identify = " ".join(sub.choices["identify"].format_help().split())
    assert f"(default {J_AVE_RISE_MAX:g})" in identify and f"(default {F_REMOVE_MAX:g};" in identify
    lo, hi = PipelineOptions().band
    assert f"(default {lo:g} {hi:g})" in identify  # the numbers the help prints are the code's


@pytest.mark.parametrize("verb", [["model"], ["physics"], ["qualities"], ["report", "-o", "rep", "--quiet"],
                                  ["simulate", "--quiet", "-o", "s.csv", "--manoeuvre", "doublet"]])
def test_row90_a_vehicle_name_works_for_every_verb_that_takes_a_model(tmp_path, monkeypatch, capsys, verb):
    monkeypatch.chdir(tmp_path)
    assert main([verb[0], "R-50", *verb[1:]]) == 0  # as `scale R-50`: the vehicle's preset, r50-hover
    out = capsys.readouterr().out
    if verb[0] == "model":
        assert "Yamaha R-50" in out
    assert main(["model", "nosuch"]) == 2
    assert "or a shipped vehicle that names one" in capsys.readouterr().err


def test_row91_a_file_named_like_a_built_in_preset_does_not_replace_it(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    Path("xcell-hover").write_text(ROLL.read_text())  # the roll-only model, named like the X-Cell preset
    with pytest.warns(NameShadowWarning, match=r"give ./xcell-hover to read it"):
        assert main(["model", "xcell-hover", "--json"]) == 0
    assert '"lon"' in capsys.readouterr().out  # the built-in X-Cell (four inputs), not the roll-only file
    assert main(["model", "./xcell-hover", "--json"]) == 0
    assert '"lon"' not in capsys.readouterr().out


def test_row92_agility_blames_the_thrust_to_weight_ratio(capsys):
    assert main(["agility", "R-50", "--thrust-to-weight", "1.0"]) == 2
    err = capsys.readouterr().err
    assert "--thrust-to-weight 1:" in err and "cannot turn" in err and "--speed" not in err


@pytest.mark.slow
def test_row93_an_identified_model_has_its_own_title(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", str(ROLL), "--fs", "50", "--quiet", "-o", "sweep.csv"]) == 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(["identify", "sweep.csv", "--start", str(ROLL), "--no-reduce", "--plain-fit", "--quiet",
                     "-o", "id.toml"]) == 0
    title = tomllib.loads(Path("id.toml").read_text())["preset"]["title"]
    start = tomllib.loads(ROLL.read_text())["preset"]["title"]
    assert title != start and title.startswith("identified from sweep.csv (start: Yamaha R-50, roll axis")
