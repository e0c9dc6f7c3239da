"""``minirotor simulate`` and ``minirotor frequency``: files, JSON, plots, exit codes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from minirotor.cli import main
from minirotor.flight.io import read_csv
from minirotor.ident.response import FrequencyResponse


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sweeps")
    paths = []
    for index in (1, 2):
        path = folder / f"sweep_lat_{index}.csv"
        assert main(["simulate", "r50-hover", "--axis", "lat", "--manoeuvre", "sweep", "--index", str(index),
                     "--quiet", "-o", str(path)]) == 0
        paths.append(path)
    return paths


def test_simulate_writes_a_canonical_record(sweeps, capsys):
    rec = read_csv(sweeps[0])
    assert rec.name == "sweep_lat_1" and rec.fs == pytest.approx(100.0) and rec.duration == pytest.approx(96.0)
    assert rec.metadata["axis"] == "lat" and rec.metadata["snr_db"] == 30.0
    assert main(["simulate", "r50-hover", "--axis", "col", "--manoeuvre", "doublet", "--json", "-o",
                 str(sweeps[0].with_name("d.parquet"))]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["records"][0]["name"] == "doublet_col_1" and out["records"][0]["samples"] == 1600


def test_frequency_writes_responses_json_and_plots(sweeps, tmp_path, capsys):
    out = tmp_path / "responses.csv"
    code = main(["frequency", *map(str, sweeps), "--inputs", "lat", "--outputs", "p", "phi",
                 "--band", "1", "20", "--n-omega", "60", "-o", str(out), "--plot", str(tmp_path / "png"), "--json"])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    fr = FrequencyResponse.from_csv(out)
    assert fr.H.shape == (2, 1, 60) and fr.method == "composite-conditioned"
    assert data["counts"] == {"siso": 2 * 5 * 2, "miso": 10, "composite": 2}
    p_lat = next(r for r in data["pairs"] if r["output"] == "p" and r["input"] == "lat")
    assert p_lat["fraction_coherent"] > 0.9
    assert sorted(p.split("/")[-1] for p in data["plots"]) == ["bode_p_lat.png", "bode_phi_lat.png"]


def test_frequency_text_table_and_usage_errors(sweeps, tmp_path, capsys):
    out = tmp_path / "r.csv"
    assert main(["frequency", str(sweeps[0]), "--inputs", "lat", "--outputs", "p", "--band", "1", "20",
                 "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "max γ²" in text and "lat" in text
    assert main(["frequency", str(sweeps[0]), "--outputs", "p", "--windows", "500", "-o", str(out), "--force"]) == 2
    assert "longer than the shortest record" in capsys.readouterr().err
    assert main(["frequency", str(tmp_path / "nope.csv"), "-o", str(out)]) == 2


def test_off_axis_inputs_of_a_single_axis_test_warn_poor_conditioning(sweeps, tmp_path):
    """In lateral sweeps the other inputs are only the pilot's feedback: they cannot be separated."""
    from minirotor.errors import PoorConditioningWarning

    with pytest.warns(PoorConditioningWarning, match="'ped' on 100 %"):
        main(["frequency", str(sweeps[0]), "--outputs", "p", "--band", "1", "40", "--quiet",
              "-o", str(tmp_path / "r.csv")])


def test_frequency_rejects_an_input_without_excitation(tmp_path, capsys):
    t = np.arange(3000) * 0.01
    path = tmp_path / "flat.csv"
    path.write_text("time,lat,ped,p\n" + "\n".join(f"{a:.2f},{0.5 * np.sin(3 * a):.6f},0.1,{np.cos(a):.6f}" for a in t))
    assert main(["frequency", str(path), "--outputs", "p", "-o", str(tmp_path / "r.csv")]) == 2
    assert "input 'ped' has no excitation" in capsys.readouterr().err


def test_simulate_all_axes_writes_sweeps_and_verification_records(tmp_path, capsys):
    folder = tmp_path / "test"
    assert main(["simulate", "xcell-hover", "--axis", "all", "--sweeps", "1", "--seed", "3", "--json",
                 "-o", str(folder)]) == 0
    names = [r["name"] for r in json.loads(capsys.readouterr().out)["records"]]
    assert names == [f"sweep_{a}_1" for a in ("lat", "lon", "ped", "col")] + [
        f"{m}_{a}_1" for a in ("lat", "lon", "ped", "col") for m in ("doublet", "3211")]
    assert sorted(p.name for p in folder.iterdir()) == sorted(f"{n}.csv" for n in names)
    assert main(["simulate", "xcell-hover", "--axis", "all", "--sweeps", "4", "-o", str(folder)]) == 2
