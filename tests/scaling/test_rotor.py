"""Rotor aerodynamics identities (Eqs. 17, 23-27) on random designs."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.scaling import max_thrust, rotor_characteristics
from minirotor.scaling.rotor import (
    blade_loading,
    disc_area,
    froude_number,
    induced_velocity,
    inflow_ratio,
    thrust_coefficient,
    tip_mach,
    tip_speed,
)


@pytest.fixture
def designs(rng):
    n = 500
    radius = rng.uniform(0.2, 8.0, n)
    return {
        "weight": rng.uniform(10.0, 4e4, n),
        "radius": radius,
        "rotor_speed": rng.uniform(20.0, 250.0, n),
        "blade_area": rng.uniform(0.03, 0.12, n) * np.pi * radius**2,
    }


def test_eq25_two_forms_of_the_inflow_ratio_agree(designs):
    # lambda_i = v_i / (Omega R) = sqrt(c_T / 2): momentum theory, exact to round-off (1e-12)
    w, r, om = designs["weight"], designs["radius"], designs["rotor_speed"]
    vi = induced_velocity(w / disc_area(r))
    np.testing.assert_allclose(vi / tip_speed(om, r), inflow_ratio(thrust_coefficient(w, r, om)), rtol=1e-12)


def test_eq26_blade_loading_is_thrust_coefficient_over_solidity(designs):
    w, r, om, ab = designs["weight"], designs["radius"], designs["rotor_speed"], designs["blade_area"]
    sigma = ab / disc_area(r)
    np.testing.assert_allclose(blade_loading(w, ab, om, r), thrust_coefficient(w, r, om) / sigma, rtol=1e-12)


def test_eq27_thrust_at_the_blade_loading_limit(designs):
    # at T = T_max the hover blade loading equals (c_T/sigma)_max
    r, om, ab = designs["radius"], designs["rotor_speed"], designs["blade_area"]
    t_max = max_thrust(0.12, ab, om, r)
    np.testing.assert_allclose(blade_loading(t_max, ab, om, r), 0.12, rtol=1e-12)


def test_froude_and_mach_of_the_r50_by_hand():
    # F = (89 x 1.52)^2 / (1.52 x 9.81) and M = 135.28 / 332, computed by hand to 6 figures
    assert float(froude_number(89.0, 1.52)) == pytest.approx(1227.311, rel=1e-6)
    assert float(tip_mach(89.0, 1.52)) == pytest.approx(0.407470, rel=1e-5)
    assert float(froude_number(89.0, 1.52, gravity=9.80665)) == pytest.approx(1227.311 * 9.81 / 9.80665, rel=1e-6)


def test_induced_power_is_thrust_times_induced_velocity(designs):
    c = rotor_characteristics(designs["weight"], designs["radius"], designs["rotor_speed"])
    np.testing.assert_allclose(c.induced_power, designs["weight"] * c.induced_velocity, rtol=1e-15)
    # P_i = T^(3/2) / sqrt(2 rho A)
    a = disc_area(designs["radius"])
    np.testing.assert_allclose(c.induced_power, designs["weight"] ** 1.5 / np.sqrt(2 * 1.225 * a), rtol=1e-12)
