"""Unit conversions the controller design owns (issue 20 item 2): property tests with hypothesis."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from minirotor import units

finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)
positive = st.floats(min_value=1e-3, max_value=1e4, allow_nan=False)


@given(finite)
def test_deg_rad_round_trip(x):
    rad, unit = units.to_si(x, "deg")
    assert unit == "rad"
    assert float(units.deg(rad)) == np_approx(x)
    assert float(rad) == np_approx(x * math.pi / 180)


@given(finite)
def test_gyro_deg_per_s_to_rad_per_s(x):
    rad, unit = units.to_si(x, "deg/s")  # SIDD.Gx, RATE.R are logged in deg/s
    assert unit == "rad/s"
    assert float(rad) == np_approx(math.radians(x))


@given(positive)
def test_hz_rad_s_round_trip(f):
    w = float(units.hz_to_rad_s(f))
    assert w == np_approx(2 * math.pi * f)
    assert float(units.rad_s_to_hz(w)) == np_approx(f)


@given(finite)
def test_cdeg_deg_rad(x):
    rad, _ = units.to_si(x, "cdeg")  # H_CYC_MAX
    assert float(units.deg(rad)) == np_approx(x / 100)
    acc, unit = units.to_si(x, "cdeg/s^2")  # ATC_ACCEL_R_MAX before PR #32192
    assert unit == "rad/s^2" and float(acc) == np_approx(math.radians(x / 100))
    assert units.CDEG * 100 == np_approx(units.DEG)


@given(positive)
def test_unconverted_gyro_units_are_caught(rate_deg_s):
    """Feeding deg/s where rad/s is expected scales every gain by 180/pi: 35.2 dB, never within rounding."""
    good = float(units.to_si(rate_deg_s, "deg/s")[0])
    assert abs(20 * math.log10(rate_deg_s / good) - 20 * math.log10(180 / math.pi)) < 1e-9
    assert abs(20 * math.log10(rate_deg_s / good)) > 35.0


def np_approx(x: float):
    import pytest

    return pytest.approx(x, rel=1e-12, abs=1e-300)


def test_np_import_used():
    assert np.isclose(units.HZ, 2 * math.pi)
