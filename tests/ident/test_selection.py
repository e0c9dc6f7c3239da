"""Pair and band selection (minirotor.ident.selection) on responses with known coherence runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from minirotor.ident.response import FrequencyResponse
from minirotor.ident.selection import TRUSTED_CYCLES, coherent_band, select_pairs, trusted_omega_min

OMEGA = np.geomspace(0.1, 100.0, 301)  # 100 points per decade


def _response(runs: dict[tuple[str, str], list[tuple[float, float]]], outputs=("p", "phi", "ay"), inputs=("lat",),
              windows=None):
    """γ² = 0.9 inside each (lo, hi) run of a pair, 0.3 elsewhere; H = 1/(s+1) everywhere."""
    n_o, n_i = len(outputs), len(inputs)
    g2 = np.full((n_o, n_i, OMEGA.size), 0.3)
    for (o, i), spans in runs.items():
        for lo, hi in spans:
            g2[outputs.index(o), inputs.index(i), (lo <= OMEGA) & (hi >= OMEGA)] = 0.9
    h = np.broadcast_to(1.0 / (1j * OMEGA + 1.0), (n_o, n_i, OMEGA.size))
    prov = {} if windows is None else {"windows": list(windows)}
    return FrequencyResponse(OMEGA, h, g2, np.full(g2.shape, 0.05), outputs, inputs, "test", prov)


def test_widest_run_is_the_band_and_short_runs_are_excluded_with_their_reason():
    fr = _response({("p", "lat"): [(0.3, 0.5), (1.0, 30.0)], ("ay", "lat"): [(2.0, 3.0)]})
    sel = select_pairs(fr)
    # the wider (in octaves) of the two runs, to the grid point: 1.0-30 rad/s within one grid step (2.3 %)
    lo, hi = sel.bands[("p", "lat")]
    assert lo == pytest.approx(1.0, rel=0.024) and hi == pytest.approx(30.0, rel=0.024)
    assert sel.pairs == (("p", "lat"),)
    # ay/lat: 2-3 rad/s is 0.58 octave, under the one-octave minimum
    assert "less than 1" in sel.excluded[("ay", "lat")] and "octave" in sel.excluded[("ay", "lat")]
    # phi = p/s: not independent of p
    assert sel.excluded[("phi", "lat")] == "phi carries the information of p (not independent)"
    assert sel.to_dict()["fitted"]["p/lat"] == [lo, hi]


def test_redundant_output_is_kept_when_its_twin_is_not_a_candidate():
    fr = _response({("phi", "lat"): [(0.5, 10.0)]})
    sel = select_pairs(fr, outputs=("phi", "ay"))  # p not among the outputs: phi is the roll information
    assert ("phi", "lat") in sel.bands


def test_omega_min_cuts_the_band_and_no_coherent_point_gives_a_reason():
    fr = _response({("p", "lat"): [(0.2, 20.0)]})
    lo, hi = select_pairs(fr, omega_min=0.8).bands[("p", "lat")]
    assert 0.8 <= lo < 0.8 * 1.024 and hi == pytest.approx(20.0, rel=0.024)
    band, why = coherent_band(fr, "ay", "lat")
    assert band is None and "best γ² 0.3" in why


def test_trusted_omega_min_is_five_periods_of_the_longest_window():
    fr = _response({}, windows=(3.0, 12.0, 48.0))
    w, rule = trusted_omega_min(fr)
    assert TRUSTED_CYCLES == 5.0
    assert w == pytest.approx(2 * math.pi * 5 / 48.0, rel=1e-12) and "48 s" in rule
    assert trusted_omega_min(_response({}))[0] == 0.0  # no windows known: every point trusted


def test_biased_flags_remove_points_from_the_band():
    fr = _response({("p", "lat"): [(0.5, 20.0)]})

    class Flagged:  # a response carrying FrequencyResponse.biased (the FR-accuracy estimate adds it)
        omega, outputs, inputs, pair = fr.omega, fr.outputs, fr.inputs, fr.pair
        biased = np.zeros(fr.H.shape, dtype=bool)

    Flagged.biased[0, 0, OMEGA < 2.0] = True
    lo, hi = coherent_band(Flagged, "p", "lat")[0]
    assert 2.0 <= lo < 2.0 * 1.024 and hi == pytest.approx(20.0, rel=0.024)
