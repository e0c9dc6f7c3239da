"""``minirotor fit-tf``: a transfer-function fit of one pair of a responses CSV (issue 20 item 9)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from minirotor.cli import main
from minirotor.ident.response import FrequencyResponse
from minirotor.ident.tfexpr import Expression

FORM = "K*exp(-tau*s)/(s^2+2*zeta*w*s+w^2)"
TRUTH = {"K": 500.0, "tau": 0.04, "zeta": 0.4, "w": 9.0}


@pytest.fixture
def responses(tmp_path):
    """A two-pair CSV: p/lat from the known function with 3 % seeded noise, q/lat pure noise."""
    rng = np.random.default_rng(7)
    omega = np.geomspace(0.5, 40.0, 120)
    h = Expression(FORM).evaluate(1j * omega, TRUTH)[0] * np.exp(0.03 * (rng.standard_normal(120)
                                                                      + 1j * rng.standard_normal(120)))
    H = np.stack([h, rng.standard_normal(120) + 1j * rng.standard_normal(120)])[:, None]
    g2 = np.stack([np.full(120, 0.95), np.full(120, 0.1)])[:, None]
    fr = FrequencyResponse(omega, H, g2, np.full(H.shape, 0.03), ("p", "q"), ("lat",))
    return fr.to_csv(tmp_path / "fr.csv", units={"p": "rad/s", "q": "rad/s", "lat": "1"})


def test_form_fit_prints_the_verdict_and_recovers_the_function(responses, tmp_path, capsys):
    png = tmp_path / "fit.png"
    code = main(["fit-tf", str(responses), "--pair", "p/lat", "--form", FORM, "--json", "--plot", str(png)])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert data["trustworthy"] and data["pair"] == "p/lat" and data["form"] == FORM
    for name, true in TRUTH.items():  # 3 % noise: within 3 % (measured < 1 %)
        assert data["parameters"][name]["value"] == pytest.approx(true, rel=0.03)
    assert data["delay_s"] == pytest.approx(0.04, rel=0.03) and png.stat().st_size > 20_000
    # the same again, refused without --force, the plot unchanged
    before = png.read_bytes()
    assert main(["fit-tf", str(responses), "--pair", "p/lat", "--form", FORM, "--plot", str(png)]) == 2
    assert png.read_bytes() == before


def test_order_fit_text_output(responses, capsys):
    assert main(["fit-tf", str(responses), "--pair", "p/lat", "--order", "0/2", "--quiet"]) == 0
    assert main(["fit-tf", str(responses), "--pair", "p/lat", "--order", "0/2"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("trustworthy: J = ") and "(b0)/(s^2+a1*s+a0)*exp(-tau*s)" in out and "delay" in out


@pytest.mark.parametrize("extra, message", [
    (["--form", "K*(s+"], "found the end"),
    (["--order", "2"], "expected N/M"),
    (["--order", "3/2"], "numerator order exceeds"),
    (["--form", FORM, "--start", "tau"], "expected NAME=VALUE"),
    (["--form", FORM, "--fix", "tau=abc"], "'abc' is not a number"),
    (["--form", FORM, "--no-delay"], "--no-delay applies to --order"),
    (["--form", FORM, "--start", "q=1"], r"start names \['q'\]"),
])
def test_bad_requests_exit_2_naming_the_value(responses, capsys, extra, message):
    assert main(["fit-tf", str(responses), "--pair", "p/lat", *extra]) == 2
    assert __import__("re").search(message, capsys.readouterr().err)


def test_an_incoherent_pair_and_a_missing_pair_are_named(responses, capsys):
    assert main(["fit-tf", str(responses), "--pair", "q/lat", "--form", FORM]) == 2
    assert "fewer than two trusted points" in capsys.readouterr().err
    assert main(["fit-tf", str(responses), "--form", FORM]) == 2
    assert "name the pair" in capsys.readouterr().err
    assert main(["fit-tf", str(responses), "--pair", "r/lat", "--form", FORM]) == 2
    assert "output 'r' is not in the response" in capsys.readouterr().err
