"""Accuracy maths (docs/method.md §5.4; §8 test 7): CR bounds, insensitivities, correlation, conventions."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.ident.accuracy import parameter_accuracy

MEASURED_C = 2.9  # own Monte Carlo 93.8-97.8 %, independent simulator 91.8 % within ±2 (docs/conventions.md)
MEASURED_FLOOR = 0.12  # at 40 dB the errors scatter 0.13 CR whatever s (docs/conventions.md)


def _jacobian_with_hessian():
    # S with SᵀS = [[4, 2], [2, 2]]: C = H⁻¹ = [[0.5, -0.5], [-0.5, 1]]
    return np.array([[2.0, 1.0], [0.0, 1.0]])


def test_hand_computed_two_parameter_case():
    acc = parameter_accuracy(_jacobian_with_hessian(), [1.0, 2.0], ["a", "b"])
    np.testing.assert_allclose(acc.hessian, [[4, 2], [2, 2]])
    np.testing.assert_allclose(acc.cramer_rao, [np.sqrt(0.5), 1.0], rtol=1e-12)
    np.testing.assert_allclose(acc.insensitivity, [0.5, np.sqrt(0.5)], rtol=1e-12)
    assert acc.correlation[0, 1] == pytest.approx(-0.5 / np.sqrt(0.5), rel=1e-12)
    np.testing.assert_allclose(acc.cramer_rao_percent, [100 * np.sqrt(0.5), 50.0], rtol=1e-12)
    np.testing.assert_allclose(acc.insensitivity_percent, [50.0, 100 * np.sqrt(0.5) / 2], rtol=1e-12)


def test_insensitivity_never_exceeds_cramer_rao(rng):
    for _ in range(50):
        s = rng.normal(size=(40, 6)) @ np.diag(rng.uniform(0.01, 10, 6))
        acc = parameter_accuracy(s, rng.uniform(0.5, 2, 6), list("abcdef"))
        assert np.all(acc.insensitivity <= acc.cramer_rao * (1 + 1e-12))


def test_conventions_scale_bounds_by_known_factors():
    s = _jacobian_with_hessian()
    half = parameter_accuracy(s, [1.0, 2.0], ["a", "b"])
    full = parameter_accuracy(s, [1.0, 2.0], ["a", "b"], convention="full")
    np.testing.assert_allclose(full.cramer_rao, half.cramer_rao / np.sqrt(2), rtol=1e-12)
    s3 = np.vstack([s, [[1.0, 0.0]]])  # m = 3, n = 2: s² = J/(m − n) = J
    base = parameter_accuracy(s3, [1.0, 2.0], ["a", "b"])
    rv = parameter_accuracy(s3, [1.0, 2.0], ["a", "b"], cost=4.0, convention="residual-variance")
    np.testing.assert_allclose(rv.cramer_rao, 2.0 * base.cramer_rao, rtol=1e-12)
    with pytest.raises(ValueError, match="cost"):
        parameter_accuracy(s3, [1.0, 2.0], ["a", "b"], convention="residual-variance")


def test_redundant_direction_gives_infinite_bound_not_a_number():
    col = np.linspace(1, 2, 10)
    s = np.stack([col, 2 * col, np.cos(col)], axis=1)  # a and b enter only as a + 2b
    acc = parameter_accuracy(s, [1.0, 1.0, 1.0], ["a", "b", "c"])
    assert np.isinf(acc.cramer_rao[0]) and np.isinf(acc.cramer_rao[1])
    assert np.isfinite(acc.cramer_rao[2])
    assert np.all(np.isfinite(acc.insensitivity))
    assert any("CR" in f for f in acc.failures())


def test_strong_correlation_reported():
    x = np.linspace(0, 1, 30)
    s = np.stack([x, x + 1e-3 * np.sin(20 * x), np.cos(5 * x)], axis=1)
    acc = parameter_accuracy(s, [1.0, 1.0, 1.0], ["a", "b", "c"])
    pairs = acc.strong_correlations()
    assert pairs[0][:2] == ("a", "b") and abs(pairs[0][2]) > 0.99
    assert acc.max_correlation("a")[0] == "b"


def test_calibrated_bounds_are_c_times_the_residual_std_times_the_cramer_rao_bounds():
    # identity: calibrated CR = c·s·CR with s = sqrt(J / (m − n)); here m = 4 residuals, n = 2, J = 8 → s = 2
    from minirotor.ident.accuracy import CRAMER_RAO_CORRELATION_FACTOR as c
    from minirotor.ident.accuracy import CRAMER_RAO_FLOOR

    assert c == MEASURED_C and CRAMER_RAO_FLOOR == MEASURED_FLOOR
    s4 = np.vstack([_jacobian_with_hessian(), [[0.0, 0.0], [0.0, 0.0]]])  # SᵀS unchanged: CR = [√0.5, 1]
    acc = parameter_accuracy(s4, [1.0, 2.0], ["a", "b"], cost=8.0)
    assert acc.n_residuals == 4 and acc.cost == 8.0
    assert acc.residual_std == pytest.approx(2.0, rel=1e-15)
    np.testing.assert_allclose(acc.calibrated_cramer_rao, [c * 2 * np.sqrt(0.5), c * 2], rtol=1e-12)
    np.testing.assert_allclose(acc.calibrated_cramer_rao_percent, [100 * c * 2 * np.sqrt(0.5), 100 * c], rtol=1e-12)
    np.testing.assert_allclose(acc.cramer_rao, [np.sqrt(0.5), 1.0], rtol=1e-12)  # the plain bounds stay
    # the calibrated bound does not depend on the Hessian convention (each CR is brought back to Gauss–Newton)
    for convention in ("full", "residual-variance"):
        other = parameter_accuracy(s4, [1.0, 2.0], ["a", "b"], cost=8.0, convention=convention)
        np.testing.assert_allclose(other.calibrated_cramer_rao, acc.calibrated_cramer_rao, rtol=1e-12)
    # it scales with the data: 100 × the residual level (J × 10⁴) widens it 100 ×, the plain bound not at all
    noisy = parameter_accuracy(s4, [1.0, 2.0], ["a", "b"], cost=8.0e4)
    np.testing.assert_allclose(noisy.calibrated_cramer_rao, 100 * acc.calibrated_cramer_rao, rtol=1e-12)
    np.testing.assert_allclose(noisy.cramer_rao, acc.cramer_rao, rtol=1e-12)


def test_calibrated_bounds_never_fall_below_the_floor():
    # c·s = 2.9·sqrt(1e-4/2) = 0.021 < f = 0.12: the bound is f·CR, not c·s·CR
    s4 = np.vstack([_jacobian_with_hessian(), [[0.0, 0.0], [0.0, 0.0]]])
    acc = parameter_accuracy(s4, [1.0, 2.0], ["a", "b"], cost=1e-4)
    assert MEASURED_C * acc.residual_std < MEASURED_FLOOR
    assert acc.calibration_multiple == MEASURED_FLOOR
    np.testing.assert_allclose(acc.calibrated_cramer_rao, [MEASURED_FLOOR * np.sqrt(0.5), MEASURED_FLOOR], rtol=1e-12)


def test_calibrated_bounds_are_nan_without_the_cost():
    # no J, no residual level: nothing to scale by, so no number is guessed
    acc = parameter_accuracy(_jacobian_with_hessian(), [1.0, 2.0], ["a", "b"])
    assert np.isnan(acc.residual_std) and np.all(np.isnan(acc.calibrated_cramer_rao))
    # m = n: no residual degree of freedom either
    assert np.isnan(parameter_accuracy(_jacobian_with_hessian(), [1.0, 2.0], ["a", "b"], cost=1.0).residual_std)
