"""Structure reduction (docs/method.md §5.5; §8 test 6): a redundant parameter is flagged and removed."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from ident_synthetic import longitudinal_structure, noisy, responses_of

from minirotor.errors import AccuracyWarning
from minirotor.ident.fit import fit_parameters
from minirotor.ident.reduction import F_REMOVE_MAX, reduce_structure
from minirotor.model import Parameter

OMEGA = np.geomspace(0.3, 30, 200)


def test_redundant_parameter_flagged_and_removed(rng):
    structure, truth = longitudinal_structure(redundant=True)
    fr = noisy(responses_of(structure, truth, omega=OMEGA), rng)
    fit = fit_parameters(structure, fr, truth.with_values(Xq=0.05), warn=False)
    acc = fit.accuracy
    i = acc.index("Xq")
    # §8 test 6: the CR % and I % of the deliberately redundant parameter exceed 20 % and 10 %
    assert acc.cramer_rao_percent[i] > 20 and acc.insensitivity_percent[i] > 10
    lines = []
    reduced = reduce_structure(fit, progress=lines.append)
    first = reduced.reduction[0]
    assert first.parameter == "Xq" and first.reason == "insensitive" and first.accepted
    assert first.value == 0.0 and reduced.parameters.value("Xq") == 0.0
    assert "Xq" not in reduced.accuracy.names
    # J_ave rises by no more than "a few units" (§8 test 6); here the term carries only noise
    assert first.j_ave_after - first.j_ave_before < 1.0
    assert reduced.meets_guidelines
    assert lines and "Xq" in lines[0]
    assert "fix Xq = 0" in reduced.summary()


def test_correlated_parameter_removed_when_none_is_insensitive(rng):
    # two entries at one position, G[q,lon] = Mlon + Mlon2: only their sum is identifiable
    base, truth = longitudinal_structure()
    structure = base.with_entries(add=["G[q,lon] = Mlon2"])
    truth = truth.with_values(Mlon=20.0).add(Parameter("Mlon2", 5.0, "1/s^2"))
    fr = noisy(responses_of(structure, truth, omega=OMEGA), rng)
    fit = fit_parameters(structure, fr, truth, warn=False)
    assert np.isinf(fit.accuracy.cramer_rao[fit.accuracy.index("Mlon")])
    reduced = reduce_structure(fit)
    step = reduced.reduction[0]
    assert step.reason == "correlated" and step.parameter in ("Mlon", "Mlon2")
    other = "Mlon2" if step.parameter == "Mlon" else "Mlon"
    assert step.correlated_with == other
    total = reduced.parameters.value("Mlon") + reduced.parameters.value("Mlon2")
    assert total == pytest.approx(25.0, rel=0.02)  # the sum is what the data determine
    assert reduced.meets_guidelines


def test_rejected_step_is_undone_and_logged(rng):
    structure, truth = longitudinal_structure(redundant=True)
    fr = noisy(responses_of(structure, truth, omega=OMEGA), rng)
    fit = fit_parameters(structure, fr, truth.with_values(Xq=0.05), warn=False)
    # an allowance of -1 rejects every removal: the log shows the attempt, the fit is unchanged
    with pytest.warns(AccuracyWarning, match="Xq"):
        reduced = reduce_structure(fit, j_ave_rise_max=-1.0)
    assert len(reduced.reduction) == 1 and not reduced.reduction[0].accepted
    assert "Xq" in reduced.accuracy.names
    assert "REJECTED" in reduced.summary()


def test_significance_test_keeps_what_the_data_need_and_drops_noise(rng):
    # every parameter made a candidate (guidelines 0 %) and no allowance on J_ave: the partial F test
    # alone must drop the noise-only Xq (F ~ chi2_1, measured below 4) and keep every real term
    structure, truth = longitudinal_structure(redundant=True)
    fr = noisy(responses_of(structure, truth, omega=OMEGA), rng)
    fit = fit_parameters(structure, fr, truth.with_values(Xq=0.05), warn=False)
    reduced = reduce_structure(fit, cr_max=0.0, insensitivity_max=0.0, j_ave_rise_max=1e9, warn=False)
    accepted = [s for s in reduced.reduction if s.accepted]
    assert [s.parameter for s in accepted] == ["Xq"] and accepted[0].f_statistic < F_REMOVE_MAX
    rejected = [s for s in reduced.reduction if not s.accepted]
    assert {s.parameter for s in rejected} == set(truth.free_names) - {"Xq"}
    for s in rejected:
        assert s.rejected_because == "significant" and s.f_statistic > F_REMOVE_MAX
        assert "significant" in s.describe() and f"F = {s.f_statistic:.3g}" in s.describe()
    # without the test, the same loop removes real derivatives
    loose = reduce_structure(fit, cr_max=0.0, insensitivity_max=0.0, j_ave_rise_max=1e9, f_remove_max=None,
                             warn=False)
    assert len([s for s in loose.reduction if s.accepted]) > 1


def test_a_removal_that_makes_m_singular_is_logged_and_kept(monkeypatch):
    """A removal after which no model can be fitted (the TradHeli X8 fit drove τ_f to 3e-25 s, so even
    fixing it at its estimate leaves M singular) is rejected with the reason and the loop goes on."""
    import numpy as np

    import minirotor.ident.reduction as reduction
    from minirotor.errors import ModelError
    from minirotor.ident import FrequencyResponse, fit_parameters, reduce_structure
    from minirotor.model import LinearModel, ModelStructure, Parameter, ParameterSet

    structure = ModelStructure(
        ("p", "b"), ("lat",),
        ["F[p,b] = Lb", "M[b,b] = tau_f", "F[b,p] = -tau_f", "F[b,b] = -1", "G[b,lat] = Blat"],
        outputs=("p",),
    )
    truth = ParameterSet([Parameter("Lb", 166.0, "1/s^2"), Parameter("tau_f", 1e-4, "s", lower=0.0),
                          Parameter("Blat", 0.07, "rad")])
    omega = np.geomspace(0.5, 5.0, 60)  # far below 1/tau_f: the data cannot see tau_f
    fr = FrequencyResponse.from_model(LinearModel.from_parameters(structure, truth), omega)
    fit = fit_parameters(structure, [fr], truth.with_values(Lb=150.0, Blat=0.08), warn=False)
    real_fit = reduction.fit_cost_data

    def singular_without_tau_f(structure, start, *args, **kwargs):
        if not start["tau_f"].is_free:
            raise ModelError("M is singular at the start values (zero M parameters: ['tau_f'])")
        return real_fit(structure, start, *args, **kwargs)

    monkeypatch.setattr(reduction, "fit_cost_data", singular_without_tau_f)
    reduced = reduce_structure(fit, warn=False)
    steps = [s for s in reduced.reduction if s.parameter == "tau_f"]
    assert steps and not steps[0].accepted and steps[0].rejected_because.startswith("unfittable")
    assert "M is singular" in steps[0].describe() and "parameter kept" in steps[0].describe()
    assert "tau_f" in reduced.parameters.free_names


def _accuracy_of(covariance, values):
    """An Accuracy whose Gauss–Newton covariance is ``covariance`` (S = chol(C⁻¹)ᵀ, so SᵀS = C⁻¹)."""
    from minirotor.ident.accuracy import parameter_accuracy

    jac = np.linalg.cholesky(np.linalg.inv(np.asarray(covariance, dtype=float))).T
    return parameter_accuracy(jac, values, [f"p{k}" for k in range(len(values))])


def test_each_candidate_threshold_holds_on_both_sides():
    # docs/method.md §5.5: remove the most insensitive (I > 10 %), else the most correlated (CR > 20 %
    # with |rho| >= 0.9); the issue found "fix M_u = 0 (correlated, rho(L_u) = +0.759)"
    from types import SimpleNamespace

    from minirotor.ident.accuracy import HIGH_CORRELATION
    from minirotor.ident.reduction import _candidate

    def pick(cov, values):
        return _candidate(SimpleNamespace(accuracy=_accuracy_of(cov, values)), 20.0, 10.0, set())

    # independent parameters (CR = I = 1): I of 10.5 % is removed as insensitive, 9.5 % is not
    assert pick(np.eye(2), [100 / 10.5, 100.0]) == ("p0", "insensitive")
    assert pick(np.eye(2), [100 / 9.5, 100.0]) is None
    # CR 21 %, I = 21 % · sqrt(1 - rho²) < 10 %: correlated at rho = 0.91, not at 0.89
    for rho, expected in ((0.91, ("p0", "correlated")), (0.89, None)):
        acc = _accuracy_of([[1.0, rho], [rho, 1.0]], [100 / 21, 100.0])
        assert acc.cramer_rao_percent[0] == pytest.approx(21.0) and acc.insensitivity_percent[0] < 10.0
        assert (abs(acc.correlation[0, 1]) >= HIGH_CORRELATION) == (expected is not None)
        assert pick([[1.0, rho], [rho, 1.0]], [100 / 21, 100.0]) == expected
    # CR 25 % from two partners at rho = 0.7 each (multiple correlation 0.98, I = 3.5 %): no pair
    # reaches 0.9, so it is not a correlation the reduction may remove
    cov = [[1.0, 0.7, 0.7], [0.7, 1.0, 0.0], [0.7, 0.0, 1.0]]
    acc = _accuracy_of(cov, [4.0, 100.0, 100.0])
    assert acc.cramer_rao_percent[0] == pytest.approx(25.0) and acc.insensitivity_percent[0] < 10.0
    assert pick(cov, [4.0, 100.0, 100.0]) is None


def test_every_step_obeys_the_rise_and_f_thresholds_and_f_is_never_negative(rng):
    # every parameter a candidate: each step is accepted exactly when J_ave rose by at most 1.0 and
    # F <= 4 (docs/method.md §5.5), and the log says which threshold rejected it
    from minirotor.ident.reduction import J_AVE_RISE_MAX

    structure, truth = longitudinal_structure(redundant=True)
    fr = noisy(responses_of(structure, truth, omega=OMEGA), rng)
    fit = fit_parameters(structure, fr, truth.with_values(Xq=0.05), warn=False)
    reduced = reduce_structure(fit, cr_max=0.0, insensitivity_max=0.0, correlation_min=0.0, warn=False)
    assert len(reduced.reduction) == len(truth.free_names)
    for s in reduced.reduction:
        rise = s.j_ave_after - s.j_ave_before
        assert s.f_statistic >= 0.0
        assert s.accepted == (rise <= J_AVE_RISE_MAX and s.f_statistic <= F_REMOVE_MAX), s.describe()
        if not s.accepted:
            assert s.rejected_because == ("rise" if rise > J_AVE_RISE_MAX else "significant")


def test_a_refit_that_lowers_j_has_f_zero_and_says_why():
    from minirotor.ident.results import ReductionStep

    step = ReductionStep("Xq", "insensitive", 12.0, 30.0, "", float("nan"), 0.0, 1.50, 1.40, True, f_statistic=0.0)
    assert "F = 0 (J fell: the fit before had not reached its minimum)" in step.describe()
    same = replace(step, j_ave_after=1.50 * (1 - 1e-9))  # a fall within the optimiser's tolerance
    assert same.describe().endswith("F = 0")


def test_fit_statistics_describe_the_fit_they_belong_to(rng):
    # issue 18: "# evaluations = 2, time 2.91 s" described the refit's evaluations and the sum of times
    structure, truth = longitudinal_structure(redundant=True)
    fr = noisy(responses_of(structure, truth, omega=OMEGA), rng)
    fit = fit_parameters(structure, fr, truth.with_values(Xq=0.05), warn=False)
    reduced = reduce_structure(fit, warn=False)
    assert reduced.reduction[0].parameter == "Xq" and reduced.reduction[0].accepted
    full, refit = reduced.fits[0], reduced.fits[1]
    assert full.label == "full fit" and full.n_evaluations == fit.n_evaluations
    assert full.n_free == len(fit.accuracy.names) and full.j_ave == fit.average_cost
    assert refit.label == "refit 1: fix Xq = 0" and refit.outcome == "accepted" and refit.n_free == full.n_free - 1
    assert reduced.refit_of == len(reduced.reduction) == 1
    assert reduced.n_evaluations == refit.n_evaluations  # its own count, not a sum (elapsed times are left out)
    assert reduced.total_evaluations == full.n_evaluations + refit.n_evaluations
    text = reduced.summary()
    assert "fit                 = the refit of reduction step 1" in text
    assert f"# evaluations       = {refit.n_evaluations}\n" in text + "\n"
    assert "[[Fits]]" in text and "full fit" in text
    data = reduced.to_dict()
    assert data["evaluations"] == refit.n_evaluations and data["refit_of_reduction_step"] == 1
    assert [f["fit"] for f in data["fits"]] == ["full fit", "refit 1: fix Xq = 0"]
    assert fit.summary().count("fit                 = the full fit") == 1 and fit.fits == ()
