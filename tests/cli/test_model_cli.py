"""``minirotor model`` and the first ``demo``: output, JSON, exit codes."""

import json

import numpy as np

from minirotor.cli import main


def test_model_json_has_labelled_matrices_and_modes(capsys):
    assert main(["model", "r50-hover", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["states"][:6] == ["u", "v", "p", "q", "phi", "theta"]
    assert data["inputs"] == ["lat", "lon", "ped", "col"]
    for key in ("M", "F", "G", "A", "B"):
        assert key in data
    A = np.array(data["A"])
    assert A.shape == (13, 13)
    assert data["parameters"]["Lb"]["value"] == 166.0
    real = sorted(m["eigenvalue"][0] for m in data["modes"])
    assert real[0] == __import__("pytest").approx(-20.316, abs=2e-3)
    assert real[-1] == __import__("pytest").approx(0.307, abs=2e-3)


def test_model_text_shows_matrices(capsys):
    assert main(["model", "xcell-hover", "--matrices"]) == 0
    out = capsys.readouterr().out
    assert "Modes of A" in out and "tau_f" in out and "\n     M " in out


def test_model_unknown_name_exits_2(capsys):
    assert main(["model", "no-such-heli"]) == 2
    assert "built-in presets" in capsys.readouterr().err


def test_no_verb_exits_2(capsys):
    assert main([]) == 2
