"""Calibrated Cramér–Rao bounds per angular parameter (issue 19 item 3): the identity the bound obeys,
and the measured factors it uses (validation/bound_coverage.py, docs/conventions.md)."""

import numpy as np

from minirotor.ident.accuracy import (
    CRAMER_RAO_CORRELATION_FACTOR,
    CRAMER_RAO_FACTORS,
    CRAMER_RAO_FLOOR,
    CRAMER_RAO_HAC_FACTOR,
    calibration_multiples,
    hac_factors,
    parameter_accuracy,
)

# c_i: the 96 % quantile of |θ̂ − θ|/CR^HAC (the Newey–West sandwich bound, L = 2), halved, rounded to 0.05, over
# the calibration set of validation/servo_study.py (seeds 101-114, 2 random vehicles and the R-50 each: 42 fits each
# of the baseline, the faster rotor and 5 % noise); checked on seeds 201-214 (docs/conventions.md)
MEASURED = {"Lb": 2.65, "Ma": 1.9, "tau_f": 1.55, "tau_s": 1.55, "Ac": 1.9, "Bd": 2.5,
            "Alon": 1.3, "Blat": 1.4, "Clon": 1.4, "Dlat": 1.5}
MEASURED_POOLED = 2.0


def test_the_factors_are_the_measured_ones():
    assert CRAMER_RAO_FACTORS == MEASURED
    assert set(CRAMER_RAO_FACTORS) == set(MEASURED)  # the ten excited angular parameters of Table 1
    assert CRAMER_RAO_HAC_FACTOR == MEASURED_POOLED
    np.testing.assert_array_equal(hac_factors(["Lb", "Xu"]), [MEASURED["Lb"], MEASURED_POOLED])


def test_each_parameter_gets_its_own_factor_and_the_floor_holds():
    # S = diag(1, 1, 1) over 3 points of one pair (magnitude rows) plus their 3 phase rows at 0: CR = 1 each, and
    # the score of point k is r_k alone; residuals 0.2·(1, −1, 1) on the magnitudes
    names = ["Alon", "Ac", "Xu"]
    jac = np.vstack([np.eye(3), np.zeros((3, 3))])
    for scale in (0.2, 0.001):
        r = np.concatenate([scale * np.array([1.0, -1.0, 1.0]), np.zeros(3)])
        acc = parameter_accuracy(jac, [1.0, 1.0, 1.0], names, cost=float(r @ r), residuals=r, pair_points=[3])
        # Ω = Σ w_|k−l| g_k g_lᵀ: diagonal r_k², H = I, so CR^HAC_i = |r_i| = scale
        np.testing.assert_allclose(acc.robust_cramer_rao, scale, rtol=1e-12)
        expected = [max(MEASURED["Alon"] * scale, CRAMER_RAO_FLOOR), max(MEASURED["Ac"] * scale, CRAMER_RAO_FLOOR),
                    max(MEASURED_POOLED * scale, CRAMER_RAO_FLOOR)]  # Xu: the pooled c
        np.testing.assert_allclose(acc.calibrated_cramer_rao, expected, rtol=1e-12)
    # at residuals of 0.001 every bound is the floor: never below what the data support at low J
    np.testing.assert_array_equal(acc.calibrated_cramer_rao, CRAMER_RAO_FLOOR)


def test_without_the_residuals_the_bound_is_the_residual_level_one():
    names = ["Alon", "Xu"]
    jac = np.vstack([np.eye(2), np.zeros((5, 2))])
    acc = parameter_accuracy(jac, [1.0, 1.0], names, cost=5 * 0.2**2)
    assert acc.robust_cramer_rao is None
    np.testing.assert_allclose(acc.calibrated_cramer_rao, max(CRAMER_RAO_CORRELATION_FACTOR * 0.2, CRAMER_RAO_FLOOR),
                               rtol=0.03)
    np.testing.assert_allclose(acc.calibration_multiples, calibration_multiples(names, acc.residual_std), rtol=1e-15)


def test_unknown_residual_level_gives_no_number():
    acc = parameter_accuracy(np.eye(2), [1.0, 2.0], ["Lb", "Ma"])
    assert np.all(np.isnan(acc.calibrated_cramer_rao))


def test_a_parameter_without_a_finite_bound_has_an_infinite_calibrated_one():
    jac = np.vstack([np.column_stack([np.ones(4), np.ones(4)]), np.zeros((4, 2))])  # two identical columns
    r = np.concatenate([0.1 * np.arange(4.0), np.zeros(4)])
    acc = parameter_accuracy(jac, [1.0, 1.0], ["Lb", "Ma"], cost=float(r @ r), residuals=r, pair_points=[4])
    assert np.all(np.isinf(acc.cramer_rao)) and np.all(np.isinf(acc.calibrated_cramer_rao))
