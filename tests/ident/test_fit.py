"""DERIVID fit (docs/method.md §5.1–5.3; §8 tests 6–7): exact Jacobian, recovery, multi-start."""

from __future__ import annotations

import numpy as np
import pytest
from ident_synthetic import (
    R50_BANDS,
    R50_PAIRS,
    longitudinal_structure,
    noisy,
    perturbed,
    r50_truth,
    responses_of,
)

from minirotor.errors import AccuracyWarning, IdentificationError, ModelError
from minirotor.ident.cost import cost_data
from minirotor.ident.fit import FitOptions, ModelResponse, fit_parameters
from minirotor.model import LinearModel

R50_OPTIONS = FitOptions(pairs=R50_PAIRS, bands=R50_BANDS, n_points=20)
"""20 points per pair: on the grid of the noise-free responses, so that the fit is exact (no interpolation)."""


def _central_jacobian(ev: ModelResponse, theta: np.ndarray, rel: float = 1e-6) -> np.ndarray:
    cols = []
    for k in range(theta.size):
        h = rel * max(abs(theta[k]), 1e-3)
        tp, tm = theta.copy(), theta.copy()
        tp[k] += h
        tm[k] -= h
        cols.append((ev.residuals(tp) - ev.residuals(tm)) / (2 * h))
    return np.stack(cols, axis=1)


def test_exact_jacobian_matches_finite_differences_with_ties_and_delays(rng):
    structure, truth = r50_truth()
    params = truth.tie("tau_s", to="tau_f").tie("tau_lon", to="tau_lat")  # ties act through two entries each
    data = cost_data([responses_of(structure, truth)], pairs=R50_PAIRS, bands=R50_BANDS)
    start = perturbed(params, rng)
    ev = ModelResponse(structure, start, data)
    theta = start.vector()
    _, jac = ev.jacobian(theta)
    fd = _central_jacobian(ev, theta)
    # central differences at relative step 1e-6 carry ~1e-9 relative truncation/rounding error; the
    # exact Jacobian must agree to 1e-6 of the largest entry
    assert np.max(np.abs(jac - fd)) < 1e-6 * np.max(np.abs(fd))
    assert "tau_s" not in ev.free and "tau_lon" not in ev.free


def test_r50_parameters_recovered_from_perturbed_start(rng):
    structure, truth = r50_truth()
    fr = responses_of(structure, truth)
    fit = fit_parameters(structure, fr, perturbed(truth, rng), options=R50_OPTIONS, warn=False)
    assert len(fit.accuracy.names) == 35 and fit.data.n_pairs == 12
    # noise-free data sampled exactly at the grid points: J_ave ≈ 0 and every parameter to 1e-4
    assert fit.average_cost < 1e-4
    est, true = fit.parameters.values(), truth.values()
    for name in truth.free_names:
        assert est[name] == pytest.approx(true[name], rel=1e-4), name
    for name in ("g", "Xa", "Yb", "Lw", "Kr", "tau_ped"):  # fixed parameters untouched
        assert est[name] == true[name]


def test_hessian_gauss_newton_matches_finite_difference_hessian():
    # §8 test 7: at the optimum of noise-free data ½∂²J/∂θ² (differences of the exact gradient 2Sᵀr)
    # equals SᵀS to < 1 %
    structure, truth = r50_truth()
    fit = fit_parameters(structure, responses_of(structure, truth), truth, options=R50_OPTIONS, warn=False)
    ev = ModelResponse(structure, fit.parameters, fit.data)
    theta = fit.parameters.vector()
    def grad(th):
        r, s = ev.jacobian(th)
        return 2 * s.T @ r
    cols = []
    for k in range(theta.size):
        h = 1e-5 * abs(theta[k])
        tp, tm = theta.copy(), theta.copy()
        tp[k] += h
        tm[k] -= h
        cols.append((grad(tp) - grad(tm)) / (2 * h))
    h_fd = 0.5 * np.stack(cols, axis=1)
    h_fd = 0.5 * (h_fd + h_fd.T)
    h_gn = fit.accuracy.hessian
    d = np.sqrt(np.diag(h_gn))
    scaled_err = np.abs(h_fd - h_gn) / np.outer(d, d)  # relative to the diagonal scale of each entry
    assert np.max(scaled_err) < 0.01
    np.testing.assert_allclose(np.diag(h_fd), np.diag(h_gn), rtol=0.01)


def test_unstable_model_converges_without_stability_constraint(rng):
    # §8 test 6: the 3-state hover model has one unstable root; no constraint keeps it from being found
    structure, truth = longitudinal_structure()
    model = LinearModel.from_parameters(structure, truth)
    assert np.sum(model.eigenvalues().real > 0) >= 1
    fr = noisy(responses_of(structure, truth, omega=np.geomspace(0.3, 30, 200)), rng)
    fit = fit_parameters(structure, fr, perturbed(truth, rng), warn=False)
    unstable = fit.model.eigenvalues().real > 0
    assert np.any(unstable)
    est = fit.parameters.values()
    acc = fit.accuracy
    for name in truth.free_names:  # within 3 CR bounds of the truth (2 % magnitude, 1° phase noise)
        assert abs(est[name] - truth.value(name)) < 3 * acc.cramer_rao[acc.index(name)], name
    assert fit.average_cost < 5  # 2 % / 1° noise costs ≈ 0.17² + 0.13²·... per point, J_ave ~ 1


def test_bounds_respected_and_ties_followed(rng):
    structure, truth = longitudinal_structure()
    fr = responses_of(structure, truth, omega=np.geomspace(0.3, 30, 200))
    start = truth.with_values(Mlon=10.0).bound("Mlon", lower=0.0, upper=20.0)
    fit = fit_parameters(structure, fr, start, warn=False)
    assert fit.parameters.value("Mlon") <= 20.0 + 1e-12
    assert fit.parameters.value("Mlon") == pytest.approx(20.0, abs=1e-6)  # the bound is active


def test_multistart_keeps_every_start_cost(rng):
    structure, truth = longitudinal_structure()
    fr = responses_of(structure, truth, omega=np.geomspace(0.3, 30, 200))
    fit = fit_parameters(structure, fr, perturbed(truth, rng), options=FitOptions(n_starts=4, seed=3), warn=False)
    assert fit.start_costs.shape == (4,)
    assert fit.average_cost == pytest.approx(np.min(fit.start_costs), abs=1e-9)


def test_guideline_failure_warns(rng):
    structure, truth = longitudinal_structure(redundant=True)
    fr = noisy(responses_of(structure, truth, omega=np.geomspace(0.3, 30, 200)), rng)
    with pytest.warns(AccuracyWarning, match="Xq"):
        fit_parameters(structure, fr, truth.with_values(Xq=0.01))


def test_bad_setups_are_refused(rng):
    structure, truth = longitudinal_structure()
    fr = responses_of(structure, truth, omega=np.geomspace(0.3, 30, 200))
    with pytest.raises(IdentificationError, match="no free parameter"):
        fit_parameters(structure, fr, truth.fix(*truth.free_names))
    with pytest.raises(IdentificationError, match="not in the frequency responses"):
        fit_parameters(structure, fr, truth, options=FitOptions(pairs=(("phi", "lon"),)))
    with pytest.raises(IdentificationError, match="no response from lon to u"):
        fit_parameters(structure, fr, truth.with_values(Xlon=0.0, Xu=0.0, g=0.0).fix("Xlon"),
                       options=FitOptions(pairs=(("u", "lon"),)))


def test_singular_mass_matrix_is_refused():
    structure, truth = r50_truth()
    fr = responses_of(structure, truth)
    with pytest.raises(ModelError, match="singular"):
        fit_parameters(structure, fr, truth.bound("tau_f", lower=0.0).with_values(tau_f=0.0).fix("tau_f"),
                       options=R50_OPTIONS)


@pytest.mark.slow
def test_twenty_random_starts_reach_the_same_minimum():
    # Done-when criterion: from 20 starts, every free parameter perturbed ±30 %, ≥ 19 reach one minimum
    # on noisy data (2 % magnitude, 1° phase errors, γ² = 0.9), so the common minimum is not the truth
    structure, truth = r50_truth()
    rng = np.random.default_rng(6)
    fr = noisy(responses_of(structure, truth), rng)
    finals = []
    for _ in range(20):
        fit = fit_parameters(structure, fr, perturbed(truth, rng), options=R50_OPTIONS, warn=False)
        finals.append((fit.average_cost, fit.parameters.vector()))
    best_j, best_theta = min(finals, key=lambda f: f[0])
    same = [j < best_j + 1e-3 and np.allclose(th, best_theta, rtol=1e-3) for j, th in finals]
    assert sum(same) >= 19, [round(j, 3) for j, _ in finals]


def test_pair_costs_equal_the_cost_of_each_pair(rng):
    structure, truth = longitudinal_structure()
    fr = noisy(responses_of(structure, truth, omega=np.geomspace(0.3, 30, 200)), rng)
    fit = fit_parameters(structure, fr, truth, warn=False)
    direct = [p.cost(t) for p, t in zip(fit.data.pairs, fit.model_responses, strict=True)]
    np.testing.assert_allclose(fit.pair_costs, direct, rtol=1e-12)
    assert fit.average_cost == pytest.approx(np.mean(direct), rel=1e-12)
