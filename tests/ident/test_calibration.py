"""Calibrated Cramér–Rao bounds per angular parameter (issue 19 item 3): the identity the bound obeys,
and the measured factors it uses (validation/bound_coverage.py, docs/conventions.md)."""

import numpy as np
import pytest

from minirotor.ident.accuracy import (
    CRAMER_RAO_CORRELATION_FACTOR,
    CRAMER_RAO_FACTORS,
    CRAMER_RAO_FLOOR,
    calibration_multiples,
    parameter_accuracy,
)

# c_i: the 96 % quantile of |θ̂ − θ|/(s·CR), halved, over 110 fits of flight tests of validation/independent_sim.py
# (20 each baseline, faster rotor, 5 % noise, 10 each 20 ms and 40 ms servos; docs/conventions.md)
MEASURED = {"Lb": 2.65, "Ma": 3.3, "tau_f": 1.85, "tau_s": 2.55, "Ac": 3.6, "Bd": 2.7,
            "Alon": 1.9, "Blat": 1.6, "Clon": 2.35, "Dlat": 2.05}


def test_the_factors_are_the_measured_ones():
    assert CRAMER_RAO_FACTORS == MEASURED
    assert set(CRAMER_RAO_FACTORS) == set(MEASURED)  # the ten excited angular parameters of Table 1


def test_each_parameter_gets_its_own_factor_and_the_floor_holds():
    # S = diag(1, 1, 1) over 3 parameters plus 5 zero rows: CR = 1 each; m = 8, n = 3, J = 5·s² -> s given
    names = ["Alon", "Ac", "Xu"]
    jac = np.vstack([np.eye(3), np.zeros((5, 3))])
    for s in (0.2, 0.01):
        acc = parameter_accuracy(jac, [1.0, 1.0, 1.0], names, cost=5 * s**2)
        assert acc.residual_std == pytest.approx(s, rel=1e-12)
        expected = [max(MEASURED["Alon"] * s, CRAMER_RAO_FLOOR), max(MEASURED["Ac"] * s, CRAMER_RAO_FLOOR),
                    max(CRAMER_RAO_CORRELATION_FACTOR * s, CRAMER_RAO_FLOOR)]  # Xu: the generic c
        np.testing.assert_allclose(acc.calibrated_cramer_rao, expected, rtol=0.03)
        np.testing.assert_allclose(acc.calibration_multiples, calibration_multiples(names, s), rtol=1e-15)
    # at s = 0.01 every bound is the floor: never below what the data support at low J
    assert np.all(calibration_multiples(names, 0.01) == CRAMER_RAO_FLOOR)


def test_unknown_residual_level_gives_no_number():
    acc = parameter_accuracy(np.eye(2), [1.0, 2.0], ["Lb", "Ma"])
    assert np.all(np.isnan(acc.calibrated_cramer_rao))
