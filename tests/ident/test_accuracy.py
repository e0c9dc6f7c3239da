"""Accuracy maths (docs/method.md §5.4; §8 test 7): CR bounds, insensitivities, correlation, conventions."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.ident.accuracy import parameter_accuracy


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


def test_calibrated_bounds_scale_the_cramer_rao_bounds_by_the_measured_factor():
    # k = 0.15: ±2 k·CR covers 96 % of the Monte-Carlo errors of the default pipeline (validation/cr_calibration.py)
    from minirotor.ident.accuracy import CRAMER_RAO_CALIBRATION

    assert CRAMER_RAO_CALIBRATION == 0.15
    acc = parameter_accuracy(_jacobian_with_hessian(), [1.0, 2.0], ["a", "b"])
    np.testing.assert_allclose(acc.calibrated_cramer_rao, [0.15 * np.sqrt(0.5), 0.15], rtol=1e-12)
    np.testing.assert_allclose(acc.calibrated_cramer_rao_percent, [15 * np.sqrt(0.5), 7.5], rtol=1e-12)
    np.testing.assert_allclose(acc.cramer_rao, [np.sqrt(0.5), 1.0], rtol=1e-12)  # the plain bounds stay
