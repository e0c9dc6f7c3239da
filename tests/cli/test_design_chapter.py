"""The "Control design" chapter in ``minirotor report`` and ``identify --report`` with ``--design`` (issue 20
item 10): the same chapter ``design --report`` writes, with the design's real margins, its figure files,
escaped like the rest of the report; the options refused by name when incomplete."""

from __future__ import annotations

import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import minirotor as mr
from minirotor.cli import main
from minirotor.control import design_controller
from minirotor.model import Preset

FIGURES = ("design-loop_roll.png", "design-loop_pitch.png", "design-loop_yaw.png", "design-sensitivity.png",
           "design-responses.png")


def _margin_rows(design) -> list[str]:
    """Each axis's row of the summary's margin table as the chapter prints it (3 significant figures)."""
    rows = []
    for axis, ev in design.coupled.evaluation.axes.items():
        m = ev.coupled
        rows.append(f"{axis}  {m.gain_margin_db:.3g}  {math.degrees(m.phase_margin):.3g}  {m.crossover:.3g}")
    return rows


def _squeezed(text: str) -> str:
    return " ".join(text.split())


@pytest.fixture(scope="module")
def vehicle_with_design(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report-design") / "rep"
    code = main(["report", "r50-hover", "-o", str(folder), "--design", "ardupilot-heli", "--mixer-gain", "5",
                 "--quiet"])
    assert code == 0
    return folder


def test_vehicle_report_has_the_chapter_with_the_real_margins(vehicle_with_design):
    html = (vehicle_with_design / "index.html").read_text(encoding="utf-8")
    assert 'id="control-design"' in html and html.count(">Control design<") >= 1
    d = design_controller(mr.load_preset("r50-hover").model(), target="ardupilot-heli", mixer_gain=5.0)
    assert d.feasible and "meets every constraint" in html
    flat = _squeezed(html)
    for row in _margin_rows(d):  # the margins of the design itself, to the printed digits
        assert _squeezed(row) in flat, row
    g = d.controller.gains["roll"].to_dict()
    assert f"{g['P']:.4g}" in html and f"{g['ANG_P']:.4g}" in html
    for name in FIGURES:
        png = vehicle_with_design / "figures" / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    md = (vehicle_with_design / "report.md").read_text(encoding="utf-8")
    assert "Control design" in md and "figures/design-loop_roll.png" in md
    # the vehicle report's own chapters are still there, before the design
    assert html.index("Control design</h2>") > html.index("<h2")


def test_the_chapter_escapes_what_it_shows():
    from minirotor.report.control import design_chapter
    from minirotor.report.document import render_html

    d = design_controller(mr.load_preset("r50-hover").model(), target="px4", mixer_gain=5.0, axes=["roll"])
    d = replace(d, notes=("<script>alert(1)</script> & co",))
    page = render_html("t", [design_chapter(d)])
    assert "<script>alert(1)</script>" not in page
    assert "&lt;script&gt;alert(1)&lt;/script&gt; &amp; co" in page


@pytest.fixture(scope="module")
def identified_with_design(tmp_path_factory):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "ident"))
    from ident_synthetic import longitudinal_structure, responses_of

    folder = tmp_path_factory.mktemp("identify-design")
    structure, truth = longitudinal_structure()
    truth = truth.with_values(Mu=0.1)
    Preset("long3", "3-state test model", structure,
           truth.with_values(Mu=0.08, Mq=-2.5, Mlon=20.0, Xu=-0.2, Xlon=2.4)).write(folder / "start.toml")
    csv = responses_of(structure, truth, omega=np.geomspace(0.5, 20, 191)).to_csv(folder / "fr.csv")
    code = main(["identify", str(csv), "--responses", "--start", str(folder / "start.toml"), "-o",
                 str(folder / "id.toml"), "--report", str(folder / "rep"), "--design", "px4", "--mixer-gain", "1",
                 "--quiet"])
    assert code == 0
    return folder


def test_identify_report_has_the_chapter_of_the_identified_model(identified_with_design):
    folder = identified_with_design
    html = (folder / "rep" / "index.html").read_text(encoding="utf-8")
    assert 'id="control-design"' in html
    model = Preset.from_file(folder / "id.toml").model()
    d = design_controller(model, target="px4", mixer_gain=1.0, axes=["pitch"])
    flat = _squeezed(html)
    for row in _margin_rows(d):
        assert _squeezed(row) in flat, row
    assert "robust: 256 draws" in html  # over the fit's own calibrated covariance
    for name in ("design-loop_pitch.png", "design-sensitivity.png", "design-responses.png", "design-robust.png"):
        assert (folder / "rep" / "figures" / name).stat().st_size > 1000, name
    # the identification report's own chapters come first
    assert html.index("Pair selection") < html.index("Control design</h2>")


@pytest.mark.parametrize("argv, words", [
    (["report", "r50-hover", "--design", "px4"], ["--design px4 needs --mixer-gain"]),
    (["report", "r50-hover", "--mixer-gain", "5"], ["--mixer-gain 5", "give --design"]),
    (["identify", "x.csv", "--responses", "--start", "r50-hover", "--design", "px4", "--mixer-gain", "1"],
     ["--design px4 adds a chapter", "--report DIR"]),
])
def test_incomplete_design_options_exit_2_by_name(tmp_path, capsys, argv, words):
    (tmp_path / "x.csv").write_text("")
    argv = [a if a != "x.csv" else str(tmp_path / "x.csv") for a in argv]
    assert main([*argv, "-o", str(tmp_path / "out")] if argv[0] == "report" else argv) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err, (w, err)
    assert not (tmp_path / "out").exists()



@pytest.mark.parametrize("k", ["-2", "0", "1e-300", "nan", "inf"])
@pytest.mark.parametrize("verb", [["design", "r50-hover", "--target", "px4", "-o", "{tmp}/d"],
                                  ["report", "r50-hover", "--design", "px4", "-o", "{tmp}/r"],
                                  ["fleet", "{tmp}/x.csv", "--start", "r50-hover", "-o", "{tmp}/t.csv",
                                   "--design", "px4"]])
def test_a_mixer_gain_that_is_not_positive_and_finite_exits_2_before_any_work(tmp_path, capsys, verb, k):
    """A negative gain designed a loop the coupled check found unstable while its margins looked fine, and
    1e-300 crashed after the fit: every verb refuses them first (control.plant.mixer_gain_error)."""
    (tmp_path / "x.csv").write_text("time,lat,p\n0,0,0\n")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in verb] + ["--mixer-gain", k]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "mixer gain" in err and ("positive" in err or "finite" in err or "expected 1e-06" in err)
    assert not any(tmp_path.glob("[drt]*"))  # nothing written


def test_fit_tf_refuses_a_plot_name_that_is_no_figure_or_the_json_before_fitting(tmp_path, capsys):
    resp = tmp_path / "r.csv"
    resp.write_text("x\n")  # never read: the names are refused first
    assert main(["fit-tf", str(resp), "--pair", "p/lat", "--order", "1/3", "--plot", str(tmp_path / "f.txt")]) == 2
    assert ".txt is no figure format" in capsys.readouterr().err
    same = str(tmp_path / "same.png")
    assert main(["fit-tf", str(resp), "--pair", "p/lat", "--order", "1/3", "--plot", same, "-o", same]) == 2
    assert "name one file" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]
