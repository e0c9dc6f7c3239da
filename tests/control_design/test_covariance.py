"""The robust draws' covariance from a fit (ParameterCovariance.from_accuracy): each parameter's own
calibration (issue 19 calibrates per parameter), the fit's correlations."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from minirotor.control import ParameterCovariance
from minirotor.errors import ArgumentError


def _accuracy(cal_over_cr: list[float]) -> SimpleNamespace:
    sd = np.array([2.0, 0.5, 0.01])
    rho = np.array([[1.0, 0.6, -0.3], [0.6, 1.0, 0.2], [-0.3, 0.2, 1.0]])
    cov = rho * np.outer(sd, sd)
    return SimpleNamespace(names=("Lb", "Ma", "tau_f"), values=np.array([160.0, 80.0, 0.05]), covariance=cov,
                           cramer_rao=sd, calibrated_cramer_rao=sd * np.array(cal_over_cr))


def test_each_parameter_keeps_its_own_calibrated_bound_and_the_fits_correlations() -> None:
    acc = _accuracy([1.0, 2.5, 1.6])
    c = ParameterCovariance.from_accuracy(acc)
    np.testing.assert_allclose(np.sqrt(np.diag(c.covariance)), acc.calibrated_cramer_rao, rtol=1e-14)
    corr = c.covariance / np.outer(np.sqrt(np.diag(c.covariance)), np.sqrt(np.diag(c.covariance)))
    np.testing.assert_allclose(corr, acc.covariance / np.outer(acc.cramer_rao, acc.cramer_rao), rtol=1e-14)


def test_a_parameter_without_a_finite_bound_takes_the_median_ratio() -> None:
    acc = _accuracy([1.0, 3.0, 2.0])
    acc.calibrated_cramer_rao[2] = np.nan
    c = ParameterCovariance.from_accuracy(acc)
    assert np.sqrt(c.covariance[2, 2]) == pytest.approx(2.0 * 0.01, rel=1e-14)  # median of 1.0 and 3.0
    acc.calibrated_cramer_rao[:] = np.nan
    with pytest.raises(ArgumentError, match="no finite calibrated Cramér–Rao bound"):
        ParameterCovariance.from_accuracy(acc)
