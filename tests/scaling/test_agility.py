"""The seed's worked manoeuvre numbers (Maneuvering and Flight Operations; Eqs. 28, 30)."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.scaling import (
    FROUDE,
    MACH,
    acceleration_max,
    agility,
    bank_angle_max,
    manoeuvre_scaling,
    thrust_to_weight_from_heave,
    time_to_displacement,
    time_to_velocity_change,
    turn_radius_min,
    turn_space,
)

G = 9.81


def test_thrust_to_weight_from_heave_acceleration_eq28():
    # a_z,max 21 and 11 m/s^2 (Fig. 10) -> 2.1 and 1.1 (the seed's two figures)
    assert np.round(thrust_to_weight_from_heave([21.0, 11.0]), 1).tolist() == [2.1, 1.1]


def test_bank_angles_62_and_25_degrees():
    # the seed uses the rounded L = 2.1 and 1.1; printed to the degree
    assert np.round(np.degrees(bank_angle_max([2.1, 1.1]))).tolist() == [62.0, 25.0]


def test_minimum_turn_radius_at_5_m_s():
    # Eq. 30 with g explicit: 1.4 m (X-Cell) and 5.6 m, printed to 0.1 m
    r = turn_radius_min(5.0, np.array([2.1, 1.1]), gravity=G)
    assert np.round(r, 1).tolist() == [1.4, 5.6]
    # "about four times more space ... to execute a 180-deg turn"
    s = turn_space(5.0, np.array([2.1, 1.1]))
    assert s[1] / s[0] == pytest.approx(4.0, rel=0.05)


def test_rectilinear_acceleration_189g_and_05g():
    # 1.89 g needs the unrounded a_z,max / g = 2.14 (2.1 would give 1.85 g); 0.5 g is printed to one figure
    lbar = thrust_to_weight_from_heave(np.array([21.0, 11.0]), gravity=G)
    a_g = acceleration_max(lbar, gravity=G) / G
    assert round(float(a_g[0]), 2) == 1.89
    assert round(float(a_g[1]), 1) == 0.5
    assert round(float(acceleration_max(2.1) / G), 2) == 1.85


def test_turn_identity_lsinphi_is_sqrt_l2_minus_1():
    lbar = np.linspace(1.01, 4.0, 50)
    np.testing.assert_allclose(lbar * np.sin(bank_angle_max(lbar)), np.sqrt(lbar**2 - 1), rtol=1e-12)


def test_agility_result_holds_the_worked_numbers():
    a = agility(2.1, [5.0, 10.0])
    assert round(np.degrees(a.bank_angle)) == 62
    assert a.turn_radius[1] / a.turn_radius[0] == pytest.approx(4.0)  # v^2
    assert a.turn_time[0] == pytest.approx(np.pi * a.turn_radius[0] / 5.0)
    assert not a.turn_radius.flags.writeable
    with pytest.raises(ValueError, match="at least 1"):
        agility(0.9, 5.0)
    with pytest.raises(ValueError, match="speed"):
        agility(2.0, -1.0)


def test_manoeuvre_time_scale_laws():
    # Mach: a ~ N, time to velocity change ~ 1/N, to displacement ~ 1/sqrt(N); Froude: no variation.
    m, f = manoeuvre_scaling(MACH), manoeuvre_scaling(FROUDE)
    assert (m.acceleration, m.time_to_velocity_change, m.time_to_displacement) == (1.0, -1.0, -0.5)
    assert (f.acceleration, f.time_to_velocity_change, f.time_to_displacement) == (0.0, 0.0, 0.0)
    # angular: N^2 and N per unit cyclic; attitude-change time 1/N and 1/sqrt(N)
    assert (m.angular_acceleration, m.time_to_attitude_change) == (2.0, -1.0)
    assert (f.angular_acceleration, f.time_to_attitude_change) == (1.0, -0.5)
    # the kinematics behind them
    n = 4.0
    assert time_to_velocity_change(3.0, 2.0 * n) / time_to_velocity_change(3.0, 2.0) == pytest.approx(n**-1)
    assert time_to_displacement(10.0, 2.0 * n) / time_to_displacement(10.0, 2.0) == pytest.approx(n**-0.5)
