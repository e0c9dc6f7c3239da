"""Command-line gaps a first-time user meets (issue 10): each option does what its help says.

Inputs are small (the 5-state roll preset of examples/, 60 s records at 20 Hz, 10 s doublets) so the
file runs in seconds.  The bad-input side of each option is a row of tests/cli/test_cli_bad_input.py.
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from minirotor.cli import main
from minirotor.flight.io import read_csv

ROLL = Path(__file__).resolve().parents[2] / "examples" / "r50_roll.toml"


@pytest.fixture(scope="module")
def chirp(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 60 s, 20 Hz chirp on lat with the roll model's exact outputs."""
    from minirotor.flight.io import write_csv
    from minirotor.flight.record import FlightRecord
    from minirotor.model import Preset

    d = tmp_path_factory.mktemp("newcomer")
    model = Preset.from_file(ROLL).model()
    t = np.arange(1200) / 20.0
    lat = 0.05 * np.sin(0.5 * t + 0.3 * t**2)
    sim = model.simulate(t, lat[None, :])
    return write_csv(FlightRecord(t, {"lat": lat, **{o: sim.output(o) for o in ("p", "phi")}}, name="chirp"),
                     d / "chirp.csv")


# ---------------------------------------------------------------------------------- --window T0:T1
def test_parse_window_ends():
    from minirotor.cli._records import parse_window

    assert parse_window("30:90") == (30.0, 90.0)
    assert parse_window("30:") == (30.0, math.inf) and parse_window(":90") == (-math.inf, 90.0)
    assert parse_window(None) is None


def test_frequency_window_uses_only_the_slice(chirp, tmp_path, capsys):
    out = tmp_path / "r.csv"
    assert main(["frequency", str(chirp), "--window", "10:50", "--band", "2", "20", "--windows", "4", "8",
                 "--n-omega", "10", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    # 10 <= t < 50 at 20 Hz: 800 samples = 40.0 s (the whole record is 60.0 s)
    assert "1 records, 40.0 s" in err, err


def test_verify_window_cuts_every_record(chirp, tmp_path, capsys):
    assert main(["verify", str(ROLL), str(chirp), "--window", ":20", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    (rec,) = doc["records"]
    # the exact outputs of the model itself: a perfect match on the slice too
    assert rec["j_rms"] == pytest.approx(0.0, abs=1e-6)
    assert main(["verify", str(ROLL), str(chirp), "--window", "20:", "--quiet"]) == 0
    capsys.readouterr()


def test_window_records_keeps_the_samples_inside():
    from minirotor.cli._records import window_records
    from minirotor.flight.record import FlightRecord

    rec = FlightRecord(np.arange(100) / 10.0, {"p": np.arange(100.0)}, name="r")
    (cut,), outside = window_records([rec], (2.0, 3.0))
    assert cut.time[0] == pytest.approx(2.0) and cut.time[-1] == pytest.approx(2.9) and len(cut) == 10
    assert cut["p"][0] == 20.0 and cut.metadata["window_s"] == pytest.approx([2.0, 2.9]) and outside == []
    late = FlightRecord(50.0 + np.arange(100) / 10.0, {"p": np.zeros(100)}, name="late")
    kept, outside = window_records([rec, late], (2.0, 3.0), ["a.csv", "b.csv"])
    assert len(kept) == 1 and outside == ["b.csv"]  # a record outside the window is left out by name


# --------------------------------------------------------------------------------- --unit FIELD=UNIT
def _pid_log(tmp_path: Path) -> Path:
    """PIDR.Act dimensionless ('-') in FMTU, as ArduPlane logs it (deg/s in fact)."""
    from minirotor.flight.dfwrite import DataFlashWriter

    w = DataFlashWriter()
    w.define("PIDR", 90, "Qff", "TimeUS,Tar,Act", "s--", "F00")
    for k in range(50):
        w.msg("PIDR", 10_000 * k, 0.0, 57.29577951308232 * np.sin(0.1 * k))
    return w.write(tmp_path / "pid.bin")


def test_unit_mismatch_error_gives_the_command_line_fix(tmp_path, capsys):
    log = _pid_log(tmp_path)
    code = main(["frequency", str(log), "--signal", "p=PIDR.Act", "--inputs", "lat", "-o", str(tmp_path / "r.csv")])
    err = capsys.readouterr().err
    assert code == 2 and "--unit PIDR.Act=deg/s" in err and "units={" not in err, err
    # the fix it names works: the unit error is gone (what is left: the log has no input signal)
    code = main(["frequency", str(log), "--signal", "p=PIDR.Act", "--unit", "PIDR.Act=deg/s", "--inputs", "lat",
                 "-o", str(tmp_path / "r.csv")])
    err = capsys.readouterr().err
    assert code == 2 and "no record holds the input 'lat'" in err and "PIDR.Act" not in err, err


def test_unit_option_converts_to_si(tmp_path):
    from minirotor.cli._records import read_records

    ((_, rec),) = read_records([str(_pid_log(tmp_path))], None, ["p=PIDR.Act"], ["PIDR.Act=deg/s"])
    # 57.29...deg/s * sin(0.1 k) is sin(0.1 k) rad/s; float32 storage: rel 1e-6
    assert rec.units["p"] == "rad/s"
    assert rec["p"][:10] == pytest.approx(np.sin(0.1 * np.arange(10)), rel=1e-6, abs=1e-7)


# --------------------------------------------------------------------------------------- simulate
def test_simulate_all_axes_honours_the_manoeuvre(tmp_path, capsys):
    out = tmp_path / "doublets"
    assert main(["simulate", "r50-hover", "--axis", "all", "--manoeuvre", "doublet", "--fs", "50",
                 "--quiet", "-o", str(out)]) == 0
    names = sorted(p.stem for p in out.glob("*.csv"))
    assert names == ["doublet_col_1", "doublet_lat_1", "doublet_lon_1", "doublet_ped_1"]
    assert all(read_csv(p).metadata["manoeuvre"] == "doublet" for p in out.glob("*.csv"))


def test_simulate_index_is_the_record_number_and_metadata_counts_from_zero(tmp_path, capsys):
    path = tmp_path / "s.csv"
    assert main(["simulate", str(ROLL), "--axis", "lat", "--index", "2", "--duration", "40", "--fs", "50",
                 "--quiet", "-o", str(path)]) == 0
    rec = read_csv(path)
    assert rec.name == "sweep_lat_2" and rec.metadata["index"] == 1  # as the help says
    assert main(["simulate", "r50-hover", "--help"]) == 0
    assert "metadata 'index' counts from 0" in " ".join(capsys.readouterr().out.split())


# ------------------------------------------------------------------------------------------ scale -o
def test_scale_writes_the_scaled_model(tmp_path, capsys):
    path = tmp_path / "r50x2.toml"
    assert main(["scale", "R-50", "--factor", "2", "--law", "mach", "-o", str(path)]) == 0
    assert f"wrote the scaled model {path}" in capsys.readouterr().out
    data = tomllib.loads(path.read_text())
    # Mach scaling N = 2: L_b [1/s^2] x N^2 (seed Table 4): 166 -> 664; tau_f [s] x N^-1: 0.046 -> 0.023
    assert data["parameters"]["Lb"]["value"] == pytest.approx(664.0)
    assert data["parameters"]["tau_f"]["value"] == pytest.approx(0.023)
    # the written file is a preset the other verbs read
    assert main(["qualities", str(path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc  # a flying-qualities report of the scaled model


# ------------------------------------------------------------------------------- simulate --format bin
def test_simulate_bin_writes_a_systemid_log_the_log_verbs_read(tmp_path, capsys):
    from minirotor.flight.systemid import read_sysid

    path = tmp_path / "copter_sysid.bin"
    assert main(["simulate", "r50-hover", "--format", "bin", "--seed", "1", "--json", "-o", str(path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["log"]["plant"] == {"Lb": 166.0, "Ma": 82.6, "tau_f": 0.046, "Blat": 0.07, "Alon": 0.05}
    roll, pitch = read_sysid(path)
    assert (roll.name, pitch.name) == ("sysid0_mix_roll", "sysid1_mix_pitch")
    assert roll.fs == pytest.approx(400.0) and roll.names == ("lat", "p", "chirp")
    assert main(["inspect", str(path), "--json"]) == 0
    assert len(json.loads(capsys.readouterr().out)["segments"]) == 2


# ---------------------------------------------------------------------- frequency --plot / --plot-all
def test_frequency_plots_only_coherent_pairs_unless_plot_all(tmp_path, capsys):
    from minirotor.flight.io import write_csv
    from minirotor.flight.record import FlightRecord
    from minirotor.model import Preset

    model = Preset.from_file(ROLL).model()
    t = np.arange(1200) / 20.0
    lat = 0.05 * np.sin(0.5 * t + 0.3 * t**2)
    p = model.simulate(t, lat[None, :]).output("p")
    q = np.random.default_rng(0).standard_normal(t.size)  # unrelated to lat: γ² stays far below 0.6
    path = write_csv(FlightRecord(t, {"lat": lat, "p": p, "q": q}, name="mixed"), tmp_path / "mixed.csv")
    argv = ["frequency", str(path), "--band", "2", "20", "--windows", "6", "12", "--n-omega", "20", "--json",
            "--force", "-o", str(tmp_path / "r.csv")]
    assert main([*argv, "--plot", str(tmp_path / "coherent")]) == 0
    doc = json.loads(capsys.readouterr().out)
    coherence = {r["output"]: r["max_coherence"] for r in doc["pairs"]}
    assert coherence["p"] > 0.99 and coherence["q"] < 0.6  # the premise of the test
    assert [Path(f).name for f in doc["plots"]] == ["bode_p_lat.png"]
    assert main([*argv, "--plot", str(tmp_path / "all"), "--plot-all"]) == 0
    assert sorted(Path(f).name for f in json.loads(capsys.readouterr().out)["plots"]) == [
        "bode_p_lat.png", "bode_q_lat.png"]
    # --plot-grid: one figure for the input, a column of (magnitude, phase, coherence) per plotted output
    assert main([*argv, "--plot", str(tmp_path / "grid"), "--plot-grid", "--plot-all"]) == 0
    (grid,) = json.loads(capsys.readouterr().out)["plots"]
    assert Path(grid).name == "bode_lat.png"
    from PIL import Image

    width, height = Image.open(grid).size
    assert width == pytest.approx(2 * 3.6 * 90, abs=2) and height == pytest.approx(5.2 * 90, abs=2)


# --------------------------------------------------------------- caveats, bandwidth limits, vehicle names
def test_physics_prints_the_seed_caveat_where_the_prediction_does_not_match(capsys):
    assert main(["physics", "xcell-hover"]) == 0
    out = capsys.readouterr().out
    assert "724.9" in out  # Eq. 6 with seed Table 2: (112 + 77 x 0.24) / 0.18 = 725 against the flown 320
    assert "caveat: The lab data (seed Table 2) are not from the X-Cell configuration that was flown" in out
    assert main(["physics", "r50-hover"]) == 0
    assert "caveat" not in capsys.readouterr().out  # the R-50's lab data are its own
    assert main(["physics", "xcell-hover", "--json"]) == 0
    assert "Lb 725" in json.loads(capsys.readouterr().out)["caveats"][0]


def test_preset_caveats_round_trip(tmp_path):
    from minirotor.model import Preset, load_preset

    xcell = load_preset("xcell-hover")
    path = tmp_path / "x.toml"
    path.write_text(xcell.to_toml(), encoding="utf-8")
    assert Preset.from_file(path).caveats == xcell.caveats and len(xcell.caveats) == 1
    assert load_preset("r50-hover").caveats == ()


def test_qualities_shows_both_bandwidth_limits_and_says_which_sets_it(capsys):
    assert main(["qualities", "r50-hover"]) == 0
    out = capsys.readouterr().out
    assert "BW phase [rad/s]" in out and "BW gain [rad/s]" in out
    row = next(line for line in out.splitlines() if line.strip().startswith("p/lat"))
    cells = row.split()
    # p/lat: phase bandwidth 11.16, gain bandwidth 1.751 -> the bandwidth is the smaller, gain-limited
    assert cells[4:8] == ["11.16", "1.751", "1.751", "gain"]
    assert "'gain' means the 6 dB margin is reached first" in out


def test_tables_say_which_configuration_each_vehicle_is(capsys):
    assert main(["tables"]) == 0
    out = capsys.readouterr().out
    assert "R-50        Yamaha R-50, nominal (empty) weight, W = 431 N" in out
    assert "CMU R-50    Yamaha R-50, CMU instrumented weight, W = 667 N" in out


def test_qualities_compare_plots_one_figure_per_pair_with_both_models(tmp_path, capsys):
    folder = tmp_path / "plots"
    assert main(["qualities", "r50-hover", "--compare", "xcell-hover", "--plot", str(folder), "--quiet"]) == 0
    capsys.readouterr()
    assert sorted(p.name for p in folder.glob("*.png")) == [
        "r50-hover-quasi-steady.png", "r50-hover-vs-xcell-hover-p-lat.png", "r50-hover-vs-xcell-hover-q-lon.png",
        "xcell-hover-quasi-steady.png"]
    from minirotor.model import load_preset
    from minirotor.plotting.qualities import compared_rate_responses_plot

    fig = compared_rate_responses_plot(load_preset("r50-hover").model(), load_preset("xcell-hover").model(),
                                       pairs=[("p", "lat")])
    mag = fig.axes[0]
    labels = [line.get_label() for line in mag.get_lines()]
    assert "r50-hover p/lat" in labels and "xcell-hover p/lat" in labels
    # the two rate-sensitivity labels sit on opposite sides of their markers: never on each other
    offsets = sorted(t.xyann[1] for t in mag.texts)
    assert offsets == [-14, 6]


def test_quasi_steady_figure_cites_figs_8_9_only_for_their_pairs():
    from minirotor.model import load_preset
    from minirotor.plotting.qualities import quasi_steady_plot
    from minirotor.qualities import residualize

    model = load_preset("r50-hover").model()
    reduced = residualize(model, name="residualised")
    angular = quasi_steady_plot(model, [reduced], pairs=[("p", "lat"), ("q", "lon")])
    other = quasi_steady_plot(model, [reduced], pairs=[("r", "ped"), ("az", "col")])
    assert "seed Figs. 8-9" in angular._suptitle.get_text()
    assert "seed Figs. 8-9" not in other._suptitle.get_text() and "r/ped, az/col" in other._suptitle.get_text()


def test_simulate_all_axes_flies_the_axes_the_model_has_with_a_line_per_record(tmp_path, capsys):
    out = tmp_path / "flight"
    assert main(["simulate", str(ROLL), "--axis", "all", "--sweeps", "1", "--fs", "50", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert sorted(p.stem for p in out.glob("*.csv")) == ["3211_lat_1", "doublet_lat_1", "sweep_lat_1"]
    assert "[1/3] flew sweep_lat_1 (96 s)" in err and "[3/3] flew 3211_lat_1 (16 s)" in err


# ------------------------------------------------------------------------------- identification report
def test_identification_report_has_the_box_the_contents_and_small_figures(tmp_path, capsys):
    import re

    from minirotor.ident.response import FrequencyResponse
    from minirotor.model import Preset

    model = Preset.from_file(ROLL).model()
    FrequencyResponse.from_model(model, np.geomspace(1.0, 20.0, 30), outputs=("p", "phi")).to_csv(
        tmp_path / "resp.csv")
    assert main(["identify", str(tmp_path / "resp.csv"), "--responses", "--start", str(ROLL), "--no-reduce",
                 "--report", str(tmp_path / "rep"), "--quiet"]) == 0
    capsys.readouterr()
    page = (tmp_path / "rep" / "index.html").read_text(encoding="utf-8")
    # the lead box (with the guidelines inside it) comes before the contents, the contents before the
    # first section (tests/browser checks the rendered page)
    box = page.find("data-lead=")
    assert 0 < box < page.find('class="guidelines"') < page.index("<nav") < page.index("<h2", page.index("<nav"))
    anchors = re.findall(r'<a href="#([\w-]+)">', page)
    assert anchors and all(f'id="{a}"' in page for a in anchors)  # every contents entry leads somewhere
    pngs = re.findall(r"data:image/png;base64,([A-Za-z0-9+/=]+)", page)
    assert pngs and max(len(p) * 3 // 4 for p in pngs) < 120_000  # palette PNGs: ~40-80 kB each
