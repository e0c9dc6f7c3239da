"""The verdict beyond the cost (issue 18 items 2, 6, 7; issue 19 item 4; docs/conventions.md).

* Unstable modes outside the data: the first-order bound on Re λ is checked against a textbook identity
  (the roll structure p' = L_p p + L_b b, whose eigenvalue is L_p itself, so its bound is L_p's) and
  against finite differences of the eigenvalues of the 13-state R-50 model (seed Fig. 4).
* Parameters the data do not determine: calibrated CR and I against the 20 % / 10 % guidelines, an
  absolute 5 ms guideline for delays, "not determined" (and JSON null) for an estimate at a bound.
* Advice for a fit that ran out of evaluations, from its cost trace.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from ident_synthetic import R50_BANDS, R50_PAIRS, noisy, r50_truth, responses_of

from minirotor.ident.accuracy import (
    CR_PERCENT_MAX,
    DELAY_CR_MAX,
    INSENSITIVITY_PERCENT_MAX,
    not_determined,
    parameter_accuracy,
)
from minirotor.ident.fit import FitOptions, fit_parameters
from minirotor.ident.response import FrequencyResponse
from minirotor.ident.verdict import BOUND_MULTIPLE, FALLING_MIN, UnstableMode, convergence_advice, unstable_modes
from minirotor.model import LinearModel, Parameter, ParameterSet, Preset

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
ROLL_PAIR = (("p", "lat"),)


def _roll_fit(lp: float, band: tuple[float, float], rng: np.random.Generator | None = None):
    """The TradHeli example's roll structure, truth L_p = ``lp``, fitted on p/lat over ``band``."""
    ex = Preset.from_file(EXAMPLES / "tradheli_x8_roll.toml")
    truth = ex.parameters.with_values(Lp=lp, Lb=380.0, tau_f=0.04, tau_lat=0.01)
    fr = FrequencyResponse.from_model(LinearModel.from_parameters(ex.structure, truth), np.geomspace(0.5, 60, 200))
    if rng is not None:
        fr = noisy(fr, rng)
    start = truth.with_values(Lp=1.2 * lp, Lb=350.0)
    return fit_parameters(ex.structure, [fr], start, options=FitOptions(pairs=ROLL_PAIR, bands={ROLL_PAIR[0]: band}),
                          warn=False)


def test_unstable_mode_below_the_band_is_named_with_the_bound_of_the_parameter_that_sets_it(rng):
    # p/lat = Lb Blat e^(-τs) / ((s - Lp)(τ_f s + 1)): the eigenvalues are Lp and -1/τ_f, so
    # ∂λ/∂Lp = 1 and ∂λ/∂(others) = 0; the bound on Re λ is Lp's calibrated Cramér–Rao bound exactly
    fit = _roll_fit(1.5, (3.0, 50.0), rng)
    acc = fit.accuracy
    (mode,) = unstable_modes(fit)
    i = acc.index("Lp")
    assert mode.eigenvalue.real == pytest.approx(fit.parameters.value("Lp"), rel=1e-9)
    assert mode.eigenvalue.imag == 0.0
    assert mode.real_bound == pytest.approx(float(acc.calibrated_cramer_rao[i]), rel=1e-9)
    assert mode.below_band and mode.bound_excludes_zero  # 1.5 ± 0.06 (measured), under 3 rad/s
    assert mode.band[0] == pytest.approx(3.0, rel=1e-6) and mode.band[1] == pytest.approx(50.0, rel=1e-6)
    assert mode.parameters == ("Lp",) and mode.states == ("p",)
    assert mode.doubling_time == pytest.approx(np.log(2) / mode.eigenvalue.real)
    text = mode.describe()
    assert "unstable mode λ = +1.5 1/s" in text and "below the fitted band (3-50 rad/s)" in text
    assert "set by Lp)" in text and f"± {mode.real_bound:.2g} 1/s (calibrated bound)" in text
    # the same data over a band that reaches the mode (from 1 rad/s): supported, nothing to say
    assert unstable_modes(_roll_fit(1.5, (1.0, 50.0), rng)) == ()


def test_an_unstable_mode_whose_bound_includes_zero_says_so(rng):
    fit = _roll_fit(0.02, (3.0, 50.0), rng)  # measured Lp = 0.029 ± 0.029 (calibrated: the sandwich bound, issue 19)
    (mode,) = unstable_modes(fit)
    assert mode.eigenvalue.real < BOUND_MULTIPLE * mode.real_bound and not mode.bound_excludes_zero
    assert "include zero, so the data cannot tell whether it is unstable" in mode.describe(("Lp",))
    assert "set by Lp (NOT DETERMINED)" in mode.describe(("Lp",))
    # within the band, only the bound can put a mode outside the data
    inside = UnstableMode(complex(0.2, 5.0), 0.15, (1.0, 40.0), False, ("Mu",), ("u", "q"))
    assert not inside.bound_excludes_zero and "below the fitted band" not in inside.describe()
    assert inside.to_dict()["eigenvalue"] == [0.2, 5.0] and inside.to_dict()["bound_excludes_zero"] is False


def test_eigenvalue_bound_agrees_with_finite_differences_on_the_r50_model(rng):
    # seed Fig. 4, 13 states: the slow translational mode of the R-50 (0.31 ± 0.09j 1/s) lies below
    # every band its flight test fits; σ(Re λ)² = gᵀ C g with g from finite differences of A's eigenvalues
    structure, truth = r50_truth()
    fit = fit_parameters(structure, [noisy(responses_of(structure, truth), rng)], truth,
                         options=FitOptions(pairs=R50_PAIRS, bands=R50_BANDS), warn=False)
    modes = unstable_modes(fit)
    assert len(modes) == 1
    mode = modes[0]
    assert mode.eigenvalue == pytest.approx(complex(0.3069, 0.0939), abs=0.01)  # the preset: 0.3069 ± 0.0939j
    assert mode.below_band and set(mode.states) == {"u", "v"}
    acc = fit.accuracy

    def nearest(params):
        mats = structure.matrices(params.values())
        lam = np.linalg.eigvals(np.linalg.solve(mats.M, mats.F))
        return lam[np.argmin(np.abs(lam - mode.eigenvalue))]

    g = []
    for n in acc.names:
        v = fit.parameters.value(n)
        h = 1e-6 * max(abs(v), 1e-3)
        g.append((nearest(fit.parameters.with_values(**{n: v + h})).real
                  - nearest(fit.parameters.with_values(**{n: v - h})).real) / (2 * h))
    g = np.array(g)
    scale = np.asarray(acc.calibrated_cramer_rao) / np.asarray(acc.cramer_rao)
    sigma = float(np.sqrt(g @ (np.asarray(acc.covariance) * np.outer(scale, scale)) @ g))
    assert mode.real_bound == pytest.approx(sigma, rel=1e-4)  # central differences, h = 1e-6 relative


def _accuracy(values, names, cost=None):
    """Independent columns: CR = I for every parameter; the calibration from a fit of 400 residuals."""
    jac = np.zeros((400, len(names)))
    for k in range(len(names)):
        jac[k, k] = 1.0
    return parameter_accuracy(jac, values, names, cost=400.0 * 0.01 if cost is None else cost)


def test_not_determined_follows_the_calibrated_guidelines_and_an_absolute_delay_bound():
    names = ("a", "b", "c", "tau_short", "tau_long", "e")
    probe = _accuracy(np.ones(len(names)), names)
    cal = np.asarray(probe.calibrated_cramer_rao)  # read through the library, whatever c and f are
    # a: calibrated CR 30 %; b: 5 %; c: 15 % (CR passes, I = CR fails 10 %); delays: 3 ms known to
    # ±0.4 × 3 ms (40 %, well determined in seconds) and one whose bound is 1.5 × the 5 ms guideline
    values = np.array([cal[0] / 0.30, cal[1] / 0.05, cal[2] / 0.15, 0.003, 0.02, 1.0])
    scale = np.ones(len(names))
    scale[3] = (0.4 * 0.003) / cal[3]
    scale[4] = 1.5 * DELAY_CR_MAX / cal[4]
    jac = np.zeros((400, len(names)))
    for k in range(len(names)):
        jac[k, k] = 1.0 / scale[k]
    acc = parameter_accuracy(jac, values, names, cost=4.0)
    params = ParameterSet([Parameter(n, float(v), "s" if n.startswith("tau") else "1", lower=0.0 if n == "e" else
                                     -np.inf) for n, v in zip(names, values, strict=True)])
    params = params.with_values(e=0.0)  # e stopped at its lower bound
    acc = replace(acc, values=np.array([params.value(n) for n in names]))
    why = not_determined(acc, params, delays={"tau_short", "tau_long"})
    assert set(why) == {"a", "c", "tau_long", "e"}
    assert why["a"].startswith(f"calibrated CR 30 % > {CR_PERCENT_MAX:g} %")
    assert why["c"] == f"calibrated I 15 % > {INSENSITIVITY_PERCENT_MAX:g} %"
    assert why["tau_long"] == f"calibrated CR 7.5 ms > {1e3 * DELAY_CR_MAX:g} ms"
    assert why["e"].startswith("at its bound 0")


def test_a_parameter_at_a_bound_prints_not_determined_and_null(rng, no_huge_percentages):
    from ident_synthetic import longitudinal_structure
    from ident_synthetic import noisy as noisy_

    structure, truth = longitudinal_structure()
    fr = noisy_(responses_of(structure, truth, omega=np.geomspace(0.3, 30, 200)), rng)
    start = truth.with_values(Mq=-4.0).bound("Mq", upper=-3.5)  # the truth, -3, lies beyond the bound
    fit = fit_parameters(structure, fr, start, warn=False)
    assert fit.parameters.value("Mq") == pytest.approx(-3.5, rel=1e-9)
    assert fit.not_determined()["Mq"] == "at its bound -3.5: the minimum lies at or beyond it"
    row = next(line for line in fit.summary().splitlines() if line.strip().startswith("Mq "))
    assert "not determined" in row and "NOT DETERMINED" in row and "+/-" not in row
    data = json.loads(json.dumps(fit.to_dict()))
    mq = data["parameters"]["Mq"]
    assert mq["cramer_rao"] is None and mq["cramer_rao_percent"] is None and mq["insensitivity_percent"] is None
    assert mq["determined"] is False and mq["not_determined_because"].startswith("at its bound")
    mlon = data["parameters"]["Mlon"]
    assert mlon["determined"] is True and mlon["not_determined_because"] is None
    assert "NOT DETERMINED" in fit.to_preset().parameters["Mq"].note
    no_huge_percentages(fit.summary(), "the fit's summary")


def test_a_delay_that_goes_to_zero_prints_no_meaningless_percentage(no_huge_percentages):
    # the TradHeli roll structure with a true delay of 0: the estimate runs to its bound 0 (issue 18:
    # "I = 6.49e+41 %", "τ_lat = 3.06e-47 s with CR 7.71e+45 %")
    ex = Preset.from_file(EXAMPLES / "tradheli_x8_roll.toml")
    truth = ex.parameters.with_values(Lp=-2.0, Lb=380.0, tau_f=0.04, tau_lat=0.0)
    fr = FrequencyResponse.from_model(LinearModel.from_parameters(ex.structure, truth), np.geomspace(0.5, 60, 200))
    fit = fit_parameters(ex.structure, [fr], truth.with_values(tau_lat=0.01, Lb=350.0),
                         options=FitOptions(pairs=ROLL_PAIR), warn=False)
    assert fit.parameters.value("tau_lat") < 1e-6
    text = fit.summary()
    row = next(line for line in text.splitlines() if line.strip().startswith("tau_lat "))
    if fit.parameters.value("tau_lat") <= 1e-9:  # at its bound: the bound is printed, and no bound
        assert row.split()[1] == "0" and "not determined" in row
    no_huge_percentages(text, "the fit's summary")
    no_huge_percentages(json.dumps(fit.to_dict()), "the fit's JSON")


def test_advice_raises_the_limit_only_while_the_cost_falls():
    structure, truth = r50_truth()
    fit = fit_parameters(structure, [responses_of(structure, truth)], truth,
                         options=FitOptions(pairs=R50_PAIRS[:4], max_evaluations=3), warn=False)
    n = 100
    falling = replace(fit, cost_trace=np.linspace(2.0, 1.0, n))  # 1 -> 0.8 % per evaluation at the end
    assert "still falling" in convergence_advice(falling) and "raise --max-evaluations" in convergence_advice(falling)
    # a fall of less than FALLING_MIN over the last fifth: flat; far from an acceptable fit -> a nearer start
    flat = np.concatenate([np.linspace(3000.0, 1600.0, 80), 1600.0 * (1 - 0.5 * FALLING_MIN * np.linspace(0, 1, 20))])
    big = replace(fit, cost_trace=flat, pair_costs=np.full(fit.pair_costs.shape, 1600.0))
    advice = convergence_advice(big)
    assert "stopped falling" in advice and "raise" not in advice
    assert "minirotor scale PRESET --factor N --law mach -o start.toml" in advice and "--start start.toml" in advice
    # flat at an acceptable cost: more evaluations would not change it
    small = replace(fit, cost_trace=np.full(n, 0.5), pair_costs=np.full(fit.pair_costs.shape, 0.5))
    assert "hardly change" in convergence_advice(small) and "scale" not in convergence_advice(small)
    # too short a trace to judge: the plain advice
    assert convergence_advice(replace(fit, cost_trace=np.ones(3))).startswith("raise --max-evaluations")
    assert fit.cost_trace.size == fit.n_evaluations  # recorded by the fit: J_ave of every evaluation


def test_the_verdict_names_what_is_not_determined_and_the_unstable_mode(rng, tmp_path):
    # issue 19 item 4 and issue 18 item 2 through identify: L_p = +0.02 1/s seen only from 3 rad/s up
    # (measured: L_p 0.029, calibrated CR 100 %): trustworthy for the other parameters, L_p NOT
    # DETERMINED, its unstable mode a caution (not a reason: hover models are unstable)
    from minirotor.ident.pipeline import PipelineOptions, identify

    ex = Preset.from_file(EXAMPLES / "tradheli_x8_roll.toml")
    truth = ex.parameters.with_values(Lp=0.02, Lb=380.0, tau_f=0.04, tau_lat=0.01)
    fr = noisy(FrequencyResponse.from_model(LinearModel.from_parameters(ex.structure, truth),
                                            np.geomspace(0.5, 60, 200)), rng)
    result = identify([fr], ex.structure, truth.with_values(Lp=0.1, Lb=350.0),
                      options=PipelineOptions(pairs=ROLL_PAIR, bands={ROLL_PAIR[0]: (3.0, 50.0)}, reduce=False))
    assert result.trustworthy and result.reasons == ()
    assert result.not_determined == ("Lp",)
    assert result.not_determined_reasons["Lp"].startswith("calibrated CR ")
    (mode,) = result.unstable_modes
    assert result.headline() == (f"trustworthy: converged, J_ave = {result.fit.average_cost:.4g} over 1 pairs, "
                                 "4 free parameters, 1 NOT DETERMINED (Lp); unstable outside the data: "
                                 f"λ = {mode.value_text} 1/s; the verdict holds for the other 3")
    assert mode.parameters == ("Lp",) and mode.below_band and not mode.bound_excludes_zero
    lines = result.verdict_lines()
    assert lines[1] == f"not determined: Lp: {result.not_determined_reasons['Lp']}"
    assert lines[2].startswith("caution: unstable mode λ = +0.0") and "set by Lp (NOT DETERMINED)" in lines[2]
    data = json.loads(json.dumps(result.to_dict()))
    assert data["not_determined"] == {"Lp": result.not_determined_reasons["Lp"]}
    assert data["parameters"]["Lp"]["determined"] is False and data["parameters"]["Lb"]["determined"] is True
    assert data["unstable_modes"][0]["below_band"] is True and data["unstable_modes"][0]["parameters"] == ["Lp"]
    assert data["headline"] == result.headline() and data["trustworthy"] is True
    # the written model's notes carry the verdict (what a later reader of the TOML file sees)
    notes = result.notes()
    assert notes.startswith(result.headline()) and "not determined: Lp" in notes and "unstable mode" in notes
    preset = result.fit.to_preset()
    assert "NOT DETERMINED" in preset.parameters["Lp"].note and "NOT DETERMINED" not in preset.parameters["Lb"].note
    assert "NOT DETERMINED by the data: Lp" in preset.notes
