"""The sandwich (Newey–West) Cramér–Rao bound of minirotor.ident.hac (issue 19): the formula term by term,
pairs independent, and what it is for (residuals correlated along frequency widen it; independent ones
give the residual-variance bound)."""

import numpy as np
import pytest

from minirotor.errors import IdentificationError
from minirotor.ident.accuracy import CRAMER_RAO_FLOOR, hac_factors, parameter_accuracy
from minirotor.ident.hac import HAC_BANDWIDTH, newey_west_covariance, point_scores


def _direct(x, r, counts, bandwidth):
    """Ω of one parameter written out as a double sum (the module docstring's formula)."""
    g = x * r
    total, start = 0.0, 0
    for k in counts:
        gp = g[start:start + k]
        start += k
        for i in range(k):
            for j in range(k):
                lag = abs(i - j)
                if lag <= bandwidth:
                    total += (1.0 - lag / (bandwidth + 1.0)) * gp[i] * gp[j]
    return total


def test_the_covariance_is_the_bartlett_weighted_sum_within_each_pair():
    rng = np.random.default_rng(3)
    x, r = rng.standard_normal(17), rng.standard_normal(17)
    for bandwidth in (0, 1, 2, 5):
        omega = newey_west_covariance((x * r)[:, None], [7, 10], bandwidth)
        assert omega[0, 0] == pytest.approx(_direct(x, r, [7, 10], bandwidth), rel=1e-12)
    # one pair of 17 points is not two pairs: the products across the boundary now count
    assert newey_west_covariance((x * r)[:, None], [17], 2)[0, 0] == pytest.approx(_direct(x, r, [17], 2), rel=1e-12)
    assert newey_west_covariance((x * r)[:, None], [17], 2)[0, 0] != pytest.approx(_direct(x, r, [7, 10], 2))


def test_point_scores_add_the_magnitude_and_phase_residuals_of_a_point():
    jac = np.array([[1.0, 0.0], [2.0, 1.0], [3.0, -1.0], [0.5, 4.0]])  # 2 points: magnitude rows, then phase
    r = np.array([1.0, -2.0, 0.5, 1.5])
    np.testing.assert_allclose(point_scores(jac, r, 2), [[1.0 + 1.5, 0.0 - 0.5], [-4.0 + 0.75, -2.0 + 6.0]])
    with pytest.raises(IdentificationError, match="2 × 3"):
        point_scores(jac, r, 3)
    with pytest.raises(IdentificationError, match="do not split"):
        newey_west_covariance(np.ones((4, 1)), [3, 2])


def _regression(magnitude, phase):
    """y = a + b·t at the points of one pair, fitted on the magnitude residuals (the phase rows of the
    Jacobian are 0, their residuals the given noise): the Jacobian and the residuals at the optimum."""
    t = np.linspace(-1.0, 1.0, magnitude.size)
    x = np.column_stack([np.ones_like(t), t])
    beta, *_ = np.linalg.lstsq(x, magnitude, rcond=None)
    jac = np.vstack([-x, np.zeros_like(x)])              # r = data − model: ∂r/∂θ = −∂model/∂θ
    return jac, np.concatenate([magnitude - x @ beta, phase])


def test_independent_residuals_give_the_residual_variance_bound_and_correlated_ones_a_wider_one():
    rng = np.random.default_rng(11)
    points = 1000
    jac, r = _regression(0.1 * rng.standard_normal(points), 0.1 * rng.standard_normal(points))
    acc = parameter_accuracy(jac, [0.0, 0.0], ["a", "b"], cost=float(r @ r), residuals=r, pair_points=[points])
    # independent residuals of one variance: the sandwich is s·CR to its sampling error (≈ 1/sqrt(1000),
    # 3 %, plus the same for s); 10 % is three of those
    np.testing.assert_allclose(acc.robust_cramer_rao, acc.residual_std * acc.cramer_rao, rtol=0.10)
    # AR(1) residuals with ρ = 0.5 along the points: the variance of the estimate grows by (1 + ρ)/(1 − ρ) = 3,
    # of which Bartlett weights with L = 2 catch 1 + 2(⅔ρ + ⅓ρ²) = 1.83: the sandwich is sqrt(1.83) = 1.35 × s·CR
    # (±0.1: the sampling error above)
    e = np.empty(points)
    e[0] = rng.standard_normal()
    for k in range(1, points):
        e[k] = 0.5 * e[k - 1] + np.sqrt(1 - 0.25) * rng.standard_normal()
    jac, r = _regression(0.1 * e, 0.1 * rng.standard_normal(points))
    acc = parameter_accuracy(jac, [0.0, 0.0], ["a", "b"], cost=float(r @ r), residuals=r, pair_points=[points])
    assert HAC_BANDWIDTH == 2
    ratio = acc.robust_cramer_rao[0] / (acc.residual_std * acc.cramer_rao[0])
    assert ratio == pytest.approx(np.sqrt(1.0 + 2.0 * (2 / 3 * 0.5 + 1 / 3 * 0.25)), abs=0.1)
    # as 40 pairs of 25 points the few products across the pair boundaries drop out: nearly the same
    split = parameter_accuracy(jac, [0.0, 0.0], ["a", "b"], cost=float(r @ r), residuals=r, pair_points=[25] * 40)
    assert split.robust_cramer_rao[0] == pytest.approx(acc.robust_cramer_rao[0], rel=0.05)


def test_the_calibrated_bound_is_the_factor_times_the_sandwich_never_below_the_floor():
    rng = np.random.default_rng(5)
    names = ["Lb", "Dlat", "Xu"]
    jac = rng.standard_normal((80, 3))
    for scale in (1.0, 1e-4):
        r = scale * rng.standard_normal(80)
        acc = parameter_accuracy(jac, [1.0, 1.0, 1.0], names, cost=float(r @ r), residuals=r, pair_points=[15, 25])
        expected = np.maximum(hac_factors(names) * acc.robust_cramer_rao, CRAMER_RAO_FLOOR * acc.cramer_rao)
        np.testing.assert_allclose(acc.calibrated_cramer_rao, expected, rtol=1e-12)
        np.testing.assert_allclose(acc.calibration_multiples, expected / acc.cramer_rao, rtol=1e-12)
        # the Hessian convention changes the plain bound, not the calibrated one
        full = parameter_accuracy(jac, [1.0, 1.0, 1.0], names, cost=float(r @ r), residuals=r,
                                  pair_points=[15, 25], convention="full")
        np.testing.assert_allclose(full.calibrated_cramer_rao, acc.calibrated_cramer_rao, rtol=1e-10)
    # at residuals 10⁻⁴ of the noise above the sandwich is negligible: the floor holds, f·CR
    np.testing.assert_allclose(acc.calibrated_cramer_rao, CRAMER_RAO_FLOOR * acc.cramer_rao, rtol=1e-12)
    with pytest.raises(IdentificationError, match="both"):
        parameter_accuracy(jac, [1.0, 1.0, 1.0], names, cost=1.0, residuals=r)
