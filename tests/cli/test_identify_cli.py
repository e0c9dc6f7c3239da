"""``minirotor identify``, ``verify`` and ``demo``: exit codes, outputs, files, real data."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from minirotor.cli import main
from minirotor.flight.io import write_csv
from minirotor.model import Preset

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def long3_files(tmp_path_factory):
    """A 3-state model file, its noisy sweep records and a doublet record (SI canonical CSV)."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "ident"))
    from ident_synthetic import longitudinal_structure

    from minirotor.flight.record import FlightRecord
    from minirotor.model import LinearModel
    from minirotor.model.manoeuvres import doublet, frequency_sweep

    folder = tmp_path_factory.mktemp("long3")
    structure, truth = longitudinal_structure()
    truth = truth.with_values(Mu=0.1)  # a stable phugoid (-0.094 ± 0.55j): open-loop sweeps stay stationary
    Preset("long3", "3-state test model", structure, truth).write(folder / "truth.toml")
    Preset("long3", "3-state test model", structure,
           truth.with_values(Mu=0.08, Mq=-2.5, Mlon=20.0, Xu=-0.2, Xlon=2.4)).write(folder / "start.toml")
    model = LinearModel.from_parameters(structure, truth)
    rng = np.random.default_rng(5)
    t = np.arange(0.0, 90.0, 0.005)  # 200 Hz: the ZOH half-sample lag is 0.14° per rad/s
    paths = []
    for k in range(2):
        lon = frequency_sweep(t, amplitude=0.02, omega_min=0.8, omega_max=15.0, duration=90.0)
        lon = lon + 0.002 * rng.standard_normal(t.size)
        y = model.simulate(t, lon[None, :]).outputs
        sig = {"lon": lon, **{n: y[i] + 1e-3 * np.std(y[i]) * rng.standard_normal(t.size)
                              for i, n in enumerate(model.outputs)}}
        paths.append(write_csv(FlightRecord(t, sig, name=f"sweep_{k}"), folder / f"sweep_{k}.csv"))
    td = np.arange(0.0, 10.0, 0.02)
    lon = doublet(td, amplitude=0.05, start=1.0, pulse_width=1.0)
    y = model.simulate(td, lon[None, :]).outputs
    check = write_csv(FlightRecord(td, {"lon": lon, **dict(zip(model.outputs, y, strict=True))}, name="doublet"),
                      folder / "doublet.csv")
    return folder, paths, check, truth


def test_identify_writes_model_and_report(long3_files, capsys):
    folder, paths, _, truth = long3_files
    out = folder / "identified.toml"
    code = main(["identify", *map(str, paths), "--start", str(folder / "start.toml"), "-o", str(out),
                 "--report", str(folder / "rep"), "--quiet", "--band-all", "1.0", "15"])
    assert code == 0
    text = capsys.readouterr().out
    assert "[[Parameters]]" in text and "J_ave" in text
    model = Preset.from_file(out)
    for name in ("Mlon", "Mq"):  # on-axis pitch dynamics to a few per cent from 2 sweeps (1-15 rad/s)
        assert model.parameters.value(name) == pytest.approx(truth.value(name), rel=0.05), name
    html = (folder / "rep" / "index.html").read_text(encoding="utf-8")
    assert len(html) > 20_000
    # the verdict and the selection open the report, before the fit's own statistics
    assert html.index('id="verdict"') < html.index("Pair selection") < html.index("Fit Statistics")
    assert "trustworthy: converged" in html


def test_identify_json_and_progress(long3_files, capsys):
    folder, paths, _, _ = long3_files
    code = main(["identify", *map(str, paths), "--start", str(folder / "start.toml"), "--json", "--no-reduce",
                 "--band-all", "1.0", "15"])
    assert code == 0
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert data["j_ave"] < 50 and set(data["parameters"]) == {"Xu", "Xlon", "Mu", "Mq", "Mlon"}
    assert "fitting 5 free parameters" in captured.err and data["reduction"] == []


def test_identify_bad_input_is_exit_2(long3_files, capsys):
    folder, paths, _, _ = long3_files
    assert main(["identify", str(paths[0]), "--start", "no-such-preset"]) == 2
    assert "no-such-preset" in capsys.readouterr().err
    assert main(["identify", str(paths[0]), "--start", str(folder / "start.toml"), "--band", "q-lon=1:2"]) == 2
    assert "OUT/IN=LO:HI" in capsys.readouterr().err


def test_verify_reports_j_rms_and_tic(long3_files, capsys):
    folder, _, check, _ = long3_files
    assert main(["verify", str(folder / "truth.toml"), str(check), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    rec = data["records"][0]
    assert rec["j_rms"] < 1e-6 and max(rec["tic"].values()) < 1e-6  # the true model, noise-free doublet
    assert main(["verify", str(folder / "start.toml"), str(check)]) == 0
    text = capsys.readouterr().out
    assert "J_rms" in text and "TIC" in text


@pytest.mark.realdata
def test_identify_tradheli_roll_example_header_command(real_data, tmp_path, capsys, no_huge_percentages):
    # Done-when (issue 13): the header command of examples/tradheli_x8_roll.toml, run verbatim, gives a
    # physically plausible model: positive time constants below 1 s, finite CR bounds, trustworthy.
    # Issue 18's done-when: its verdict names the unstable L_p = +1.74 1/s, below the fitted 3-50 rad/s,
    # and issue 19 item 4: L_p is NOT DETERMINED (calibrated CR 30 %, I 28 %).
    path = real_data / "tradheli_x8_roll_mixer_chirp.csv"
    if not path.exists():
        pytest.skip(f"{path} not found")
    header = (EXAMPLES / "tradheli_x8_roll.toml").read_text(encoding="utf-8")
    assert "--band-all 1 60 --band p/lat=3:50 -o x8-roll.toml" in header
    out = tmp_path / "x8.toml"
    code = main(["identify", str(path), "--start", str(EXAMPLES / "tradheli_x8_roll.toml"),
                 "--mapping", str(EXAMPLES / "tradheli_x8_roll_mapping.toml"), "--band-all", "1", "60",
                 "--band", "p/lat=3:50", "--json", "-o", str(out)])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    # measured: J_ave 45.2 (one pair, 40 points), tau_f 0.0389 s (CR 6.8 %), Lb 367 (CR 3.2 %); the
    # reduction removes tau_lat (F ≈ 0) and keeps Lp (F = 96)
    assert data["trustworthy"] and data["converged"] and data["untrustworthy_because"] == []
    assert data["j_ave"] == pytest.approx(45.22, rel=0.01)  # 1 %: the fit is deterministic; BLAS rounding
    p = data["parameters"]
    assert 0 < p["tau_f"]["value"] < 1.0 and p["tau_f"]["value"] == pytest.approx(0.0389, rel=0.02)
    assert all(np.isfinite(v["cramer_rao"]) and v["cramer_rao_percent"] < 20 for v in p.values())
    written = Preset.from_file(out)
    assert written.parameters.value("Lb") == pytest.approx(p["Lb"]["value"])
    # the unstable roll mode is named, with its eigenvalue, its bound and the band (a caution: the data
    # do not reach 1.74 rad/s, so the fit cannot vouch for the sign the structure extrapolates)
    (mode,) = data["unstable_modes"]
    assert mode["eigenvalue"][0] == pytest.approx(p["Lp"]["value"], rel=1e-9) and mode["eigenvalue"][1] == 0.0
    assert p["Lp"]["value"] == pytest.approx(1.74, rel=0.02) and mode["parameters"] == ["Lp"]
    assert mode["below_band"] and mode["fitted_band"][0] == pytest.approx(3.0, rel=1e-3)
    assert mode["real_part_bound_calibrated"] == pytest.approx(p["Lp"]["cramer_rao_calibrated"], rel=1e-9)
    caution = next(c for c in data["cautions"] if c.startswith("unstable mode"))
    assert "λ = +1.74 1/s" in caution and "below the fitted band (3-50 rad/s)" in caution
    assert "Lp" in data["not_determined"] and p["Lp"]["determined"] is False and p["Lb"]["determined"] is True
    assert "NOT DETERMINED (Lp" in data["headline"] and data["headline"].startswith("trustworthy: converged")
    assert "unstable mode λ = +1.74 1/s" in written.notes and "not determined: Lp" in written.notes
    assert "NOT DETERMINED" in written.parameters["Lp"].note
    # the same command as a user sees it: no meaningless number anywhere in its output
    text_out = tmp_path / "x8-text.toml"
    assert main(["identify", str(path), "--start", str(EXAMPLES / "tradheli_x8_roll.toml"), "--mapping",
                 str(EXAMPLES / "tradheli_x8_roll_mapping.toml"), "--band-all", "1", "60", "--band", "p/lat=3:50",
                 "-o", str(text_out)]) == 0
    captured = capsys.readouterr()
    no_huge_percentages(captured.out + captured.err, "the TradHeli example's identify")
    assert "caution: unstable mode λ = +1.74 1/s" in captured.out


@pytest.mark.realdata
def test_identify_tradheli_default_selection_leaves_out_the_flagged_feedback_band(real_data, capsys):
    # The same example with the default selection.  Below about 3 rad/s the roll-mixer signal carries
    # the rate loop's feedback; with the old composite the default band began at 1.5 rad/s and the
    # result was NOT TRUSTWORTHY (J_ave 356).  The bias flags of issue 14 mark those points, so the
    # selection starts above them (measured 3.81-60 rad/s) and the fit is trustworthy (J_ave 16.4,
    # tau_f 0.0438 s), within 15 % of the hand-chosen 3-50 rad/s band's tau_f 0.0389 s.
    path = real_data / "tradheli_x8_roll_mixer_chirp.csv"
    if not path.exists():
        pytest.skip(f"{path} not found")
    code = main(["identify", str(path), "--start", str(EXAMPLES / "tradheli_x8_roll.toml"),
                 "--mapping", str(EXAMPLES / "tradheli_x8_roll_mapping.toml"), "--band-all", "1", "60", "--json"])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert data["trustworthy"] and data["converged"]
    # L_p = +0.79 1/s here, still below the band: named, and not determined (calibrated CR 49 %)
    assert [m["parameters"] for m in data["unstable_modes"]] == [["Lp"]] and "Lp" in data["not_determined"]
    lo, hi = data["selection"]["fitted"]["p/lat"]
    assert 3.0 <= lo <= 4.5 and hi >= 40.0  # starts above the feedback band, ends near the grid's top
    assert data["j_ave"] <= 50
    tau_f = data["parameters"]["tau_f"]["value"]
    assert 0.0 < tau_f < 1.0 and tau_f == pytest.approx(0.0389, rel=0.15)


@pytest.mark.slow
def test_demo_prints_no_meaningless_numbers_and_the_readme_shows_its_verdict(capsys, no_huge_percentages):
    # issue 18's done-when: no printed number above 1e6 % (the demo printed "I = 2.08e+41 %" for the
    # delays its reduction removed, and F = -3.48e-06)
    assert main(["demo", "--no-report"]) == 0
    captured = capsys.readouterr()
    no_huge_percentages(captured.out + captured.err, "minirotor demo")
    assert ", F = -" not in captured.out
    verdict = captured.out.split("[[Verdict]]\n")[1].split("[[")[0].splitlines()
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    for line in verdict:  # the README's excerpt of the verdict is the demo's verdict
        assert line.strip()[:120] in readme, line


@pytest.mark.slow
def test_demo_recovers_table1_parameters(demo_run):
    # Done-when: every Table 1 angular parameter within 10 % and 3 CR bounds, J_ave <= 50, VERIFY reported
    folder, data = demo_run  # the demo run once a session (tests/conftest.py; the browser tests render it)
    assert data["table1_recovered"] and data["j_ave"] <= 50
    # the library's pipeline: trustworthy, the four delays freed (true 0) and removed by the reduction
    assert data["trustworthy"] and data["converged"] and data["untrustworthy_because"] == []
    # every free parameter determined (calibrated bounds within the guidelines), and the R-50's slow
    # unstable mode (truth 0.3069 ± 0.0939j, seed Fig. 4 model) named as a caution: below the band
    assert data["not_determined"] == {}
    (mode,) = data["unstable_modes"]
    assert mode["below_band"] and mode["bound_excludes_zero"] and set(mode["states"]) == {"u", "v"}
    assert abs(mode["eigenvalue"][0] - 0.3069) <= 3 * mode["real_part_bound_calibrated"]
    assert mode["eigenvalue"][1] == pytest.approx(0.0939, abs=0.01)
    assert [c.startswith("unstable mode λ = +0.3") for c in data["cautions"]] == [True]
    assert data["freed_delays"] == ["tau_lat", "tau_lon", "tau_ped", "tau_col"]
    assert {s.split(" = ")[0].removeprefix("fix ") for s in data["reduction"] if "REJECTED" not in s} == {
        "tau_lat", "tau_lon", "tau_ped", "tau_col"}
    table1 = [r for r in data["parameters"] if r["table1"]]
    assert len(table1) == 14
    for r in table1:
        assert abs(r["error_percent"]) <= 10 and r["error_in_cr"] <= 3, r["name"]
    # every derivative the flight test excites within 3 CR bounds (measured: 33 free, largest 1.02, Lb);
    # before, the reduction removed Za, Zb, Zr, Mu, Nr and left Nrfb -100 % (7.8 CR), Xu -43 % (5.3 CR)
    for r in data["parameters"]:
        if r["free"]:
            assert r["error_in_cr"] <= 3, r["name"]
        else:
            assert r["removed_because"], r["name"]  # a removal is logged with its reason
    assert all(r["free"] for r in data["parameters"] if r["name"] in ("Za", "Zb", "Zr", "Nr", "Mu", "Nrfb"))
    # heave couplings are fitted through the accelerometer on the cyclic axes
    assert {"az/lat", "az/lon", "az/ped", "az/col"} <= set(data["fitted_pairs"])
    # VERIFY: TIC <= 0.3 on every output the manoeuvre excites (measured: at most 0.06); before, heave
    # (w, az) was not predicted on the cyclic and pedal manoeuvres (TIC 0.7-1.0)
    assert data["largest_excited_tic"] <= 0.3
    assert data["excited_outputs"]["doublet_ped_1"] == ["w", "r", "az"]
    assert "w" in data["excited_outputs"]["doublet_lat_1"] and "az" in data["excited_outputs"]["3211_lon_1"]
    assert len(data["verification"]) == 8 and all(v["j_rms"] < 2 for v in data["verification"])
    html = (folder / "index.html").read_text()
    assert "Identified against true parameters" in html and "Time-domain verification" in html
    assert "Angular flying qualities" in html and "Outputs each verification manoeuvre excites" in html
    # the identified model carries the preset's physical data: k_beta/(T h) = 471/(680*0.57) = 1.22 (Table 3)
    assert data["qualities"]["stiffness_ratio"] == pytest.approx(471.0 / (680.0 * 0.57), rel=1e-3)
    # the README's excerpt of the demo's output is the demo's output
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    assert f"J_ave = {data['j_ave']:.4g} over {len(data['fitted_pairs'])} pairs" in readme
    lb = next(r for r in data["parameters"] if r["name"] == "Lb")
    assert f"{lb['identified']:.4g}" in readme and f"{lb['error_in_cr']:.3g}" in readme


def test_identify_from_frequency_response_files(long3_files, tmp_path, capsys):
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "ident"))
    from ident_synthetic import responses_of

    folder, _, _, truth = long3_files
    start = Preset.from_file(folder / "start.toml")
    path = responses_of(start.structure, truth, omega=np.geomspace(0.5, 20, 191)).to_csv(tmp_path / "fr.csv")
    code = main(["identify", str(path), "--responses", "--start", str(folder / "start.toml"), "--json", "--quiet",
                 "--hessian", "full"])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert data["hessian_convention"] == "full" and data["j_ave"] < 1e-3  # exact responses, exact grid
    assert data["parameters"]["Mlon"]["value"] == pytest.approx(25.0, rel=1e-4)
