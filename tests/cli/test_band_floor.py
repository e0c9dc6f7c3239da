"""The lowest trusted frequency bounds the automatic band of a pair chosen by hand; a --band below it warns."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from minirotor.cli import main
from minirotor.errors import WindowWarning

ROLL = Path(__file__).resolve().parents[2] / "examples" / "r50_roll.toml"


@pytest.fixture
def resp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    from minirotor.ident.response import FrequencyResponse
    from minirotor.model import Preset

    monkeypatch.chdir(tmp_path)
    model = Preset.from_file(ROLL).model()
    # exact responses, γ² = 1 at 12 points from 1 to 20 rad/s
    return FrequencyResponse.from_model(model, np.geomspace(1.0, 20.0, 12), outputs=("p", "phi")).to_csv("r.csv")


BASE = ["identify", "--responses", "r.csv", "--start", str(ROLL), "--no-reduce", "--plain-fit", "--json",
        "--quiet", "--max-evaluations", "20"]


def test_the_automatic_band_of_a_hand_chosen_pair_starts_at_the_floor(resp, capsys):
    # a floor of 15 rad/s leaves p/lat less than one octave: the rules exclude it, --pairs fits it anyway,
    # over its points at or above 15 rad/s only (the grid point 15.23 rad/s), never from 1 rad/s
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=Warning)  # a 20-evaluation fit does not converge: beside the point
        assert main([*BASE, "--pairs", "p/lat", "--omega-min", "15"]) == 0
    lo, hi = json.loads(capsys.readouterr().out)["selection"]["fitted"]["p/lat"]
    assert lo == pytest.approx(15.2319, abs=1e-4) and hi == pytest.approx(20.0)


def test_a_band_below_the_floor_warns_naming_the_floor(resp, capsys):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert main([*BASE, "--pairs", "p/lat", "--omega-min", "3", "--band", "p/lat=1:20"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["selection"]["fitted"]["p/lat"] == [1.0, 20.0]  # the user's band is kept
    floor = [str(w.message) for w in caught if issubclass(w.category, WindowWarning)]
    assert floor == ["the band of p/lat starts at 1 rad/s, below the lowest trusted frequency, 3 rad/s (given): "
                     "its points below carry the longest window's low-frequency bias"]
    assert any(w["category"] == "WindowWarning" and "below the lowest trusted frequency" in w["message"]
               for w in doc["warnings"])
