"""Structure reduction (docs/method.md §5.5; §8 test 6): a redundant parameter is flagged and removed."""

from __future__ import annotations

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
