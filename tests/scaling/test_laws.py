"""Scaling laws (Table 4) and the scale laws of the rotor characteristics the seed states (Eqs. 18-29)."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.scaling import CONSTANT_ROTOR_SPEED, FROUDE, MACH, ScalingLaw, law, scaled_characteristics
from minirotor.scaling.laws import SEED_TABLE4, TABLE4_QUANTITIES
from minirotor.scaling.performance import thrust_to_weight_curve


@pytest.mark.parametrize("quantity", TABLE4_QUANTITIES)
def test_table4_exponents_follow_from_the_rotor_speed_law(quantity):
    froude, mach = SEED_TABLE4[quantity]
    assert FROUDE.exponent(quantity) == froude
    assert MACH.exponent(quantity) == mach


def test_general_law_interpolates_froude_and_mach():
    assert ScalingLaw.general(0.5).exponent("frequency") == FROUDE.exponent("frequency")
    k = ScalingLaw.general(0.75)
    assert k.exponent("time constant") == -0.75
    assert k.exponent("speed") == -0.25
    assert k.thrust_to_weight_exponent == 0.5


def test_law_lookup_and_errors():
    assert law("Mach") is MACH and law(FROUDE) is FROUDE and law("rotor-speed") is CONSTANT_ROTOR_SPEED
    with pytest.raises(ValueError, match="unknown scaling law 'reynolds'"):
        law("reynolds")
    with pytest.raises(ValueError, match="unknown quantity"):
        MACH.exponent("colour")
    with pytest.raises(ValueError, match="positive"):
        MACH.factor("length", -2.0)
    with pytest.raises(ValueError, match="finite"):
        ScalingLaw.general(float("nan"))


N = np.array([0.25, 0.5, 1.0, 2.0, 4.0])


def _ratio(name, scaling_law, key):
    c = scaled_characteristics(name, scaling_law, N)
    ref = scaled_characteristics(name, scaling_law, 1.0)
    return np.asarray(getattr(c, key)) / float(getattr(ref, key))


# (characteristic, Froude exponent, Mach exponent): seed text after Eqs. 23, 24, 25, 27, 29 and Table 6
SEED_SCALE_LAWS = [
    ("froude_number", 0.0, 1.0),  # F = Omega^2 R / g: equal for Froude models (Eq. 17)
    ("tip_mach", 0.5 - 1.0, 0.0),  # equal tip speed for Mach models (Eq. 20)
    ("thrust_coefficient", 0.0, -1.0),  # "unchanged by scale ... c_T ~ 1/N"
    ("disc_loading", -1.0, -1.0),  # DL ~ 1/N
    ("induced_velocity", -0.5, -0.5),  # Eq. 24
    ("induced_power", -3.5, -3.5),  # P_i ~ 1/N^(7/2)
    ("inflow_ratio", 0.0, -0.5),  # Eq. 25
    ("tip_reynolds", -1.5, -1.0),  # Re ~ 1/N^(3/2) Froude, 1/N Mach
    ("thrust_max", -3.0, -2.0),  # Eq. 27
    ("thrust_to_weight_max", 0.0, 1.0),  # (T/W)_max ~ N for Mach
]


@pytest.mark.parametrize(("key", "froude", "mach"), SEED_SCALE_LAWS)
def test_characteristics_scale_as_the_seed_states(key, froude, mach):
    # exact power laws: relative tolerance 1e-12 is floating-point rounding only
    np.testing.assert_allclose(_ratio("R-50", FROUDE, key), N**froude, rtol=1e-12)
    np.testing.assert_allclose(_ratio("R-50", MACH, key), N**mach, rtol=1e-12)


def test_climb_velocity_scales_as_eq29():
    from minirotor.scaling import max_climb_velocity

    theta = 0.15
    for lw, e in ((FROUDE, -0.5), (MACH, 0.0)):
        w = max_climb_velocity(89.0 * N ** lw.exponent("frequency"), 1.52 / N, theta)
        np.testing.assert_allclose(w / w[2], N**e, rtol=1e-12)
    assert float(max_climb_velocity(89.0, 1.52, theta)) == pytest.approx(-4 / 3 * 135.28 * theta)


def test_fig11_curves_pass_through_the_xcells():
    # Mach-scaling the R-50s to N = 2 lands within 10 % of the X-Cells' T_max/W (3.64 and 2.14), while the
    # Froude curve stays at the R-50 value: the seed's reading of Fig. 11.
    assert float(thrust_to_weight_curve(1.75, MACH, 2.0)) == pytest.approx(3.64, rel=0.10)
    assert float(thrust_to_weight_curve(1.12, MACH, 2.0)) == pytest.approx(2.14, rel=0.10)
    assert float(thrust_to_weight_curve(1.75, FROUDE, 2.0)) == 1.75
    assert float(thrust_to_weight_curve(1.75, CONSTANT_ROTOR_SPEED, 2.0)) == pytest.approx(0.875)


def test_characteristics_broadcast_over_a_grid_of_designs():
    from minirotor.scaling import rotor_characteristics

    w = np.array([[400.0], [600.0], [800.0]])
    r = np.array([1.0, 1.5, 2.0, 2.5])
    c = rotor_characteristics(w, r, 90.0, blade_area=0.3, chord=0.1, blade_loading_max=0.1, reference_radius=1.52)
    for key, value in c.to_dict().items():
        if value is not None:
            assert value.shape == (3, 4), key
            assert not value.flags.writeable, key
    # each element equals the scalar computation
    one = rotor_characteristics(600.0, 2.0, 90.0, blade_area=0.3, chord=0.1, blade_loading_max=0.1)
    assert c.thrust_to_weight_max[1, 2] == pytest.approx(float(one.thrust_to_weight_max), rel=1e-15)
    assert c.climb_velocity_max is None
    with pytest.raises(ValueError, match="radius must be positive"):
        rotor_characteristics(400.0, [1.0, -1.0], 90.0)
