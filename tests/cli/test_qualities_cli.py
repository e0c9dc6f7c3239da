"""``minirotor qualities`` and ``minirotor physics``: output, JSON, plots, exit codes."""

from __future__ import annotations

import json

import pytest

from minirotor.cli import main


def test_qualities_text_shows_table3_metrics_and_bandwidths(capsys):
    assert main(["qualities", "r50-hover"]) == 0
    out = capsys.readouterr().out
    assert "Effective damping" in out and "-47.7" in out and "0.577" in out  # Table 7, R-50 column
    assert "p/lat" in out and "q/lon" in out and "ADS-33" in out


def test_qualities_compare_gives_table7_in_json(capsys):
    assert main(["qualities", "r50-hover", "--compare", "xcell-hover", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    rows = {r["metric"]: r for r in data["comparison"]["rows"]}
    assert data["comparison"]["scale_factor"] == pytest.approx(2.0)  # R 1.52 / 0.76 m (Table 5)
    assert f"{rows['control_sensitivity']['ratio']:.1f}" == "6.4"  # Table 7 ratio column
    assert f"{rows['damping']['mach']:.0f}" == "2"
    vehicle = data["vehicles"][1]
    assert vehicle["qualities"]["name"] == "xcell-hover"
    assert f"{vehicle['qualities']['stiffness_ratio']:.1f}" == "6.1"  # Table 2
    p_lat = vehicle["frequency"][0]
    assert p_lat["output"] == "p" and p_lat["ads33"]["omega_bw"] > 0


def test_qualities_plot_writes_pngs(tmp_path, capsys):
    assert main(["qualities", "xcell-hover", "--plot", str(tmp_path), "--quiet"]) == 0
    for kind in ("quasi-steady", "rate-responses"):
        png = tmp_path / f"xcell-hover-{kind}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_qualities_scale_factor_override_and_unknown_model(capsys):
    assert main(["qualities", "r50-hover", "--compare", "xcell-hover", "--scale-factor", "4", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["comparison"]["rows"][1]["froude"] == pytest.approx(4.0)
    assert main(["qualities", "no-such-heli"]) == 2
    assert "built-in presets" in capsys.readouterr().err


def test_physics_text_and_json(capsys):
    assert main(["physics", "r50-hover"]) == 0
    out = capsys.readouterr().out
    assert "143.6" in out and "Eq. 6" in out and "K_c not given" in out
    assert main(["physics", "r50-hover", "--mixer-gain", "13.6", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    rows = {r["symbol"]: r for r in data["rows"]}
    assert rows["Ac"]["predicted"] == pytest.approx(0.68)  # Table 1 parenthesis, Eq. 4
    assert f"{rows['Bd']['predicted']:.2f}" == "0.95"
    assert rows["tau_f"]["predicted"] == pytest.approx(16 / (3.8 * 89))


COMPARED = ("r50-hover-quasi-steady.png", "xcell-hover-quasi-steady.png", "r50-hover-vs-xcell-hover-p-lat.png",
            "r50-hover-vs-xcell-hover-q-lon.png")


def test_qualities_compare_plot_refuses_an_existing_png_and_writes_none(tmp_path, capsys):
    """An existing PNG is refused without --force, before any figure is drawn; nothing else is written."""
    folder = tmp_path / "plots"
    folder.mkdir()
    (folder / COMPARED[2]).write_bytes(b"my own figure")
    assert main(["qualities", "r50-hover", "--compare", "xcell-hover", "--plot", str(folder), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"--plot '{folder / COMPARED[2]}' exists; refusing to overwrite it; give --force" in err
    assert sorted(p.name for p in folder.iterdir()) == [COMPARED[2]]
    assert (folder / COMPARED[2]).read_bytes() == b"my own figure"
    assert main(["qualities", "r50-hover", "--compare", "xcell-hover", "--plot", str(folder), "--quiet",
                 "--force"]) == 0
    assert sorted(p.name for p in folder.iterdir()) == sorted(COMPARED)
    assert (folder / COMPARED[2]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_qualities_compare_plot_with_a_directory_in_the_way_leaves_no_png(tmp_path, capsys):
    folder = tmp_path / "plots"
    (folder / COMPARED[3]).mkdir(parents=True)
    assert main(["qualities", "r50-hover", "--compare", "xcell-hover", "--plot", str(folder), "--quiet",
                 "--force"]) == 2
    assert f"'{folder / COMPARED[3]}' is a directory; expected a file name" in capsys.readouterr().err
    assert [p.name for p in folder.iterdir()] == [COMPARED[3]]  # the other three PNGs are not written
