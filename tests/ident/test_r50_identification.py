"""The simulated R-50 flight test identified as ``minirotor demo`` does it: pairs, reduction, accuracy.

Measured on seed 1 (the demo's): every one of the 33 free derivatives within 1.03 Cramér–Rao bounds of
the truth (B_d the largest) when fitted from the truth on the library's 19 selected pairs (J_ave 0.614;
0.89 with the demo's former 0.6 rad/s floor); the reduction loop proposes Nv, Mu and Nr (I or CR %
above the guidelines) and rejects all three with F ≈ 650–1250 (limit 4).
Before the F test the absolute allowance of 1 unit of J_ave accepted Mu and Nr, which dragged Xu to
−43 %, Lu to +34 % and Nrfb to −100 % (7.8 CR bounds).
"""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.flight.simulate import simulate_flight_test
from minirotor.ident.fit import FitOptions, fit_parameters
from minirotor.ident.frespid import estimate_frequency_responses
from minirotor.ident.pipeline import excited_outputs
from minirotor.ident.reduction import F_REMOVE_MAX, reduce_structure
from minirotor.ident.selection import select_pairs, trusted_omega_min
from minirotor.model import load_preset

FIT_OUTPUTS = ("u", "v", "p", "q", "r", "ax", "ay", "az")
"""Rates, velocities and accelerometers: φ, θ and w carry the information of p, q and a_z."""

INPUTS = ("lat", "lon", "ped", "col")
OUTPUTS = ("u", "v", "w", "p", "q", "r", "phi", "theta", "ax", "ay", "az")


@pytest.fixture(scope="module")
def r50_fit():
    preset = load_preset("r50-hover")
    records = simulate_flight_test(preset.model(), seed=1)
    fr = estimate_frequency_responses(records, INPUTS, OUTPUTS, band=(0.3, 40.0))
    omega_min, _ = trusted_omega_min(fr)  # 5 periods of the 48 s window: 0.654 rad/s
    bands = select_pairs(fr, outputs=preset.structure.outputs, inputs=INPUTS, omega_min=omega_min).bands
    truth = preset.parameters.fix("Kr")  # only Kr·Nrfb is identifiable: r_fb is not measured
    fit = fit_parameters(preset.structure, fr, truth, options=FitOptions(pairs=tuple(bands), bands=bands), warn=False)
    return preset, truth, fr, bands, fit


def _errors_in_cr(fit, truth):
    acc = fit.accuracy
    return {n: abs(fit.parameters.value(n) - truth.value(n)) / acc.cramer_rao[acc.index(n)] for n in acc.names}


@pytest.mark.slow
def test_pairs_are_the_coherent_ones_each_over_its_own_band(r50_fit):
    _, _, fr, bands, _ = r50_fit
    # heave and the accelerometers on the cyclic axes are in (Za, Zb act there: az/lat peaks at +4 dB)
    # (r/lon left: its coherent run above the flagged 4.8-6.5 rad/s stretch spans 0.92 octave, issue 14)
    for pair in (("az", "lat"), ("az", "lon"), ("u", "lat"), ("ay", "lon"), ("az", "ped")):
        assert pair in bands
    # no pedal or collective pair to a lateral/longitudinal output: γ² = 0 there (no path in the model)
    assert {o for o, i in bands if i in ("ped", "col")} == {"r", "az"}
    # 19 pairs with the leakage-corrected composite and its bias flags (issue 14): v/lon became coherent
    # above its flagged points (0.76-2.7 rad/s), r/lon lost its octave to flagged points near 5-6.5 rad/s
    assert all(o in FIT_OUTPUTS for o, _ in bands) and len(bands) == 19 and ("v", "lon") in bands
    assert ("r", "lon") not in bands
    for (out, inp), (lo, hi) in bands.items():
        _, g2 = fr.pair(out, inp)
        inside = (fr.omega >= lo) & (fr.omega <= hi)
        assert np.all(g2[inside] >= 0.6) and hi / lo >= 2.0, (out, inp)
    omega_min, _ = trusted_omega_min(fr)
    assert excited_outputs([fr], "ped", omega_min=omega_min) == ("w", "r", "az")
    assert excited_outputs([fr], "lat", omega_min=omega_min) == OUTPUTS


@pytest.mark.slow
def test_fit_from_the_truth_stays_within_two_cramer_rao_bounds(r50_fit):
    # with the az pairs of the cyclic axes in, nothing pulls the angular parameters away: the data and
    # the model agree (estimated vs exact responses within 0.5 dB mean on every coherent pair)
    _, truth, _, _, fit = r50_fit
    errors = _errors_in_cr(fit, truth)
    assert len(errors) == 33
    assert max(errors.values()) < 2.0, max(errors, key=errors.get)
    assert fit.average_cost < 2.0  # measured 0.614


@pytest.mark.slow
def test_reduction_keeps_the_derivatives_the_data_need(r50_fit):
    _, truth, _, _, fit = r50_fit
    reduced = reduce_structure(fit, warn=False)
    assert reduced.reduction, "the guidelines flag Nv, Za, Nr: the loop must try them"
    assert not any(s.accepted for s in reduced.reduction)
    assert {s.parameter for s in reduced.reduction} >= {"Nv", "Nr"}
    for s in reduced.reduction:
        assert s.f_statistic > 50 * F_REMOVE_MAX and s.rejected_because in ("rise", "significant")
        assert "REJECTED" in s.describe() and "F = " in s.describe()
    assert max(_errors_in_cr(reduced, truth).values()) < 2.0
    # the absolute allowance alone (the old rule) removes a derivative the data need (Mu on the
    # responses before issue 14, Nr since: the F test rejects both with F > 200)
    loose = reduce_structure(fit, warn=False, f_remove_max=None)
    assert {"Mu", "Nr"} & {s.parameter for s in loose.reduction if s.accepted}


@pytest.mark.slow
def test_identified_preset_carries_the_physical_data(r50_fit):
    from minirotor.qualities import flying_qualities

    preset, _, _, _, fit = r50_fit
    identified = fit.to_preset(name="r50-identified", physical=preset.physical)
    assert dict(identified.physical) == dict(preset.physical)
    summary = flying_qualities(identified).summary()
    # seed Table 3: k_β/(T h) = 471/(680·0.57) = 1.22 for the R-50
    assert "k_beta/(T h) = 1.22" in summary
    assert not fit.to_preset().physical


@pytest.mark.slow
def test_twenty_perturbed_starts_reach_the_same_minimum_on_the_demo_pairs(r50_fit):
    # ±30 % on every free parameter (the demo's start): 20/20 at J_ave = 0.8876 on the former bands
    preset, truth, fr, bands, fit = r50_fit
    options = FitOptions(pairs=tuple(bands), bands=bands)
    reached = 0
    for k in range(20):
        rng = np.random.default_rng(100 + k)
        theta = truth.vector()
        start = truth.with_vector(theta * (1 + rng.uniform(-0.3, 0.3, theta.size)))
        other = fit_parameters(preset.structure, fr, start, options=options, warn=False)
        reached += abs(other.average_cost - fit.average_cost) < 1e-3 * fit.average_cost
    assert reached >= 19


@pytest.mark.slow
def test_another_vehicles_preset_as_start_is_flagged_not_trustworthy(r50_fit):
    # issue 13: the X-Cell preset as the start for R-50 data stopped at J_ave 1595 and printed
    # "converged".  The X-Cell differs from the R-50 in every derivative (all Mach-scaled, N = 2), beyond
    # the x0.5-x2 angular range that robust_fit is validated on.  Measured with robust_fit: its final
    # fit runs out of evaluations at J_ave 1583 (a ConvergenceWarning); the verdict says NOT TRUSTWORTHY,
    # did not converge, with the pairs that dominate J, and the reduction is skipped.
    from minirotor.errors import ConvergenceWarning
    from minirotor.ident.pipeline import identify

    _, _, fr, _, _ = r50_fit
    xcell = load_preset("xcell-hover")
    with pytest.warns(ConvergenceWarning, match="stopped falling") as caught:
        result = identify([fr], xcell.structure, xcell.parameters.fix("Kr"))
    assert not result.trustworthy and not result.converged and result.fit.average_cost > 100
    # issue 18 item 7: the cost had stopped falling far from an acceptable fit (measured: J_ave 1585 ->
    # 1585 over the last 88 evaluations), so the advice is a nearer start, with the command that makes
    # one, and not more evaluations (ten times the budget moved J_ave from 1583 to 1582)
    advice = result.reasons[0]
    assert "minirotor scale PRESET --factor N --law mach -o start.toml" in advice and "raise" not in advice
    assert all("raise --max-evaluations" not in str(w.message) for w in caught)
    assert any(r.startswith("J_ave = ") and "dominate J" in r for r in result.reasons)
    assert result.fit.reduction == () and "reduction skipped" in result.reduction_note
    assert any(r.startswith("the optimiser did not converge") for r in result.reasons)
    head = result.summary().splitlines()[2]
    assert head.startswith("    NOT TRUSTWORTHY: did NOT converge, J_ave = ")
    assert result.to_dict()["trustworthy"] is False
