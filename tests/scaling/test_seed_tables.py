"""Seed Tables 5 and 6 recomputed from the seed's own inputs (weight, radius, rotor speed).

Tolerance of every comparison: half a unit of the printed value's last significant digit, plus the
first-order effect of the rounding of the printed inputs (weight to its last digit, radius to
±0.005 m, rotor speed to ±0.5 rad/s) through the characteristic's power law.  Cells that cannot be
reproduced that way are listed in ``IRREPRODUCIBLE`` and each has a test showing why.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from minirotor.scaling import (
    SPEED_OF_SOUND,
    load_vehicle,
    speed_of_sound_bounds,
    vehicle_characteristics,
    vehicle_names,
)
from minirotor.scaling.rotor import (
    AIR_DENSITY,
    disc_loading,
    froude_number,
    induced_velocity,
    thrust_coefficient,
)

VEHICLES = ("UH-1H", "R22", "R-50", "CMU R-50", "X-Cell", "MIT X-Cell")
WEIGHT_HALF_UNIT = {"UH-1H": 5.0, "R22": 5.0, "R-50": 0.5, "CMU R-50": 0.5, "X-Cell": 0.05, "MIT X-Cell": 0.05}
RADIUS_HALF_UNIT = 0.005
SPEED_HALF_UNIT = 0.5

# characteristic -> elasticities (d ln f / d ln W, d ln R, d ln Omega)
ELASTICITY = {
    "froude_number": (0.0, 1.0, 2.0),
    "tip_mach": (0.0, 1.0, 1.0),
    "thrust_coefficient": (1.0, -4.0, -2.0),
    "disc_loading": (1.0, -2.0, 0.0),
    "induced_velocity": (0.5, -1.0, 0.0),
    "inflow_ratio": (0.5, -2.0, -1.0),
}

IRREPRODUCIBLE = {
    ("UH-1H", "disc_loading"): "printed 210 follows from the published radius 7.315 m, not the printed 7.24 m",
    ("R-50", "disc_loading"): "printed DL 57 and v_i 4.9 contradict Eq. 24 at rho = 1.225",
    ("X-Cell", "induced_velocity"): "printed DL 24 and v_i 3.0 contradict Eq. 24",
    ("MIT X-Cell", "induced_velocity"): "printed DL 42 and v_i 4.3 contradict Eq. 24",
    ("R22", "thrust_coefficient"): "printed R22 c_T, DL, v_i imply a weight of about 6,030-6,090 N, not 5,780 N",
    ("R22", "induced_velocity"): "as R22 c_T",
    ("R22", "inflow_ratio"): "R22 and R-50 lambda_i are swapped in the printed Table 6",
    ("R-50", "inflow_ratio"): "R22 and R-50 lambda_i are swapped in the printed Table 6",
}


def half_unit(printed: float) -> float:
    """Half a unit of the last significant digit of a printed value (trailing integer zeros not significant)."""
    mantissa, _, exp = format(printed, ".6e").partition("e")
    digits = mantissa.replace(".", "").rstrip("0") or "0"
    return 0.5 * 10.0 ** (int(exp) - (len(digits) - 1))


def input_tolerance(name: str, key: str, value: float) -> float:
    v = load_vehicle(name)
    ew, er, eo = ELASTICITY[key]
    rel = (
        abs(ew) * WEIGHT_HALF_UNIT[name] / v.weight
        + abs(er) * RADIUS_HALF_UNIT / v.radius
        + abs(eo) * SPEED_HALF_UNIT / v.rotor_speed
    )
    return rel * abs(value)


def test_half_unit_reads_printed_precision():
    assert half_unit(0.0028) == pytest.approx(5e-5)
    assert half_unit(210) == pytest.approx(5.0)
    assert half_unit(862) == pytest.approx(0.5)
    assert half_unit(8.8e6) == pytest.approx(5e4)
    assert half_unit(7.0) == pytest.approx(0.5)  # "7.0" prints as 7: the test is then looser, never tighter


def test_shipped_vehicles_are_the_six_of_table5_in_order():
    assert vehicle_names()[:6] == VEHICLES


CASES = [(n, k) for n in VEHICLES for k in ELASTICITY]


@pytest.mark.parametrize(("name", "key"), CASES)
def test_table5_and_table6_within_rounding_of_printed_values(name, key):
    printed = load_vehicle(name).printed[key]
    computed = float(getattr(vehicle_characteristics(name), key))
    tol = half_unit(printed) + input_tolerance(name, key, computed)
    if key == "induced_velocity":
        tol = 0.05 + input_tolerance(name, key, computed)  # v_i is printed to 0.1 m/s ("7.0")
    within = abs(computed - printed) <= tol
    if (name, key) in IRREPRODUCIBLE:
        assert not within, f"{name} {key} now reproduces: remove it from IRREPRODUCIBLE"
    else:
        assert within, f"{name} {key}: computed {computed:.5g}, printed {printed}, tolerance {tol:.3g}"


@pytest.mark.parametrize("name", VEHICLES)
def test_scale_ratio_against_the_r50(name):
    # N = R_R50 / R.  The seed prints 0.21 and 0.38 (half unit 0.005; the radius rounding adds far less,
    # 0.3 %); 1 and 2 are exact ratios of the printed radii (1.52 / 0.76), so they must hold to round-off.
    n = float(vehicle_characteristics(name, reference="R-50").scale_ratio)
    printed = load_vehicle(name).printed["scale_ratio"]
    if printed < 1:
        assert abs(n - printed) <= 0.005
    else:
        assert n == pytest.approx(printed, rel=1e-12)


def test_uh1h_froude_and_disc_loading_follow_the_published_24_ft_radius():
    # With R = 24 ft = 7.315 m (Bell's published value) the printed Froude 862 and DL 210 both come out
    # to the printed digit; with the printed 7.24 m DL is 216 (-> 220).
    r = 24 * 0.3048
    assert round(float(froude_number(34.0, r))) == 862
    assert round(float(disc_loading(35590.0, r)), -1) == 210
    assert round(float(disc_loading(35590.0, 7.24)), -1) == 220


@pytest.mark.parametrize(("name", "dl", "vi"), [("R-50", 57, 4.9), ("X-Cell", 24, 3.0), ("MIT X-Cell", 42, 4.3)])
def test_printed_disc_loading_and_induced_velocity_contradict_eq24(name, dl, vi):
    # Eq. 24 maps the printed DL interval to a v_i interval that misses the printed v_i interval:
    # no computation from one set of inputs can give both printed numbers.
    v_lo, v_hi = induced_velocity(np.array([dl - 0.5, dl + 0.5]), air_density=AIR_DENSITY)
    assert v_hi < vi - 0.05 or v_lo > vi + 0.05
    # and what minirotor computes from Table 5 matches one of the two
    c = vehicle_characteristics(name)
    assert abs(float(c.disc_loading) - dl) <= 0.5 + input_tolerance(name, "disc_loading", dl) or abs(
        float(c.induced_velocity) - vi
    ) <= 0.05 + input_tolerance(name, "induced_velocity", vi)


def test_r22_and_r50_inflow_ratios_are_swapped_in_table6():
    r22, r50 = load_vehicle("R22").printed, load_vehicle("R-50").printed
    # Eq. 25 on the seed's own printed c_T gives the other vehicle's printed lambda_i ...
    assert round(math.sqrt(r22["thrust_coefficient"] / 2), 3) == r50["inflow_ratio"] == 0.033
    assert round(math.sqrt(r50["thrust_coefficient"] / 2), 3) == r22["inflow_ratio"] == 0.037
    # ... and minirotor's lambda_i from Table 5 matches the other vehicle's printed value within the
    # usual tolerance (printed half unit plus input rounding)
    for name, other in (("R22", r50), ("R-50", r22)):
        computed = float(vehicle_characteristics(name).inflow_ratio)
        tol = half_unit(other["inflow_ratio"]) + input_tolerance(name, "inflow_ratio", computed)
        assert abs(computed - other["inflow_ratio"]) <= tol


def test_r22_printed_rotor_numbers_imply_a_heavier_vehicle():
    # The printed R22 c_T 0.0022, DL 120 and v_i 7.0 agree with each other (Eqs. 23, 24) but give a
    # weight of 6,030-6,090 N, beyond the rounding of the printed 5,780 N.
    r, om = 4.0, 53.0
    w_from_ct = 0.0022 * AIR_DENSITY * math.pi * r**2 * (om * r) ** 2
    w_from_vi = 2 * AIR_DENSITY * 7.0**2 * math.pi * r**2
    assert w_from_ct == pytest.approx(6088, rel=1e-3)
    assert w_from_vi == pytest.approx(6034, rel=1e-3)
    ct_lo = thrust_coefficient(w_from_vi, r, om)
    assert round(float(ct_lo), 4) == 0.0022 and round(float(disc_loading(w_from_vi, r)), -1) == 120
    assert min(w_from_ct, w_from_vi) - 5780 > 0.04 * 5780


def test_speed_of_sound_recovered_from_the_mach_column():
    names = VEHICLES
    v = [load_vehicle(n) for n in names]
    lo = np.array([(x.rotor_speed - SPEED_HALF_UNIT) * (x.radius - RADIUS_HALF_UNIT) for x in v])
    hi = np.array([(x.rotor_speed + SPEED_HALF_UNIT) * (x.radius + RADIUS_HALF_UNIT) for x in v])
    mach = np.array([x.printed["tip_mach"] for x in v])
    a_lo, a_hi, a_ls = speed_of_sound_bounds(lo, hi, mach)
    assert (round(a_lo, 1), round(a_hi, 1)) == (330.3, 335.5)
    assert a_ls == pytest.approx(331.8, abs=0.05)
    assert a_lo <= SPEED_OF_SOUND <= a_hi
    assert not a_lo <= 340.3 <= a_hi  # the ISA sea-level value does not fit the table
    # without input rounding no single speed of sound fits all six printed values (UH-1H vs R22)
    mid = np.array([x.rotor_speed * x.radius for x in v])
    a_lo0, a_hi0, _ = speed_of_sound_bounds(mid, mid, mach)
    assert a_lo0 > a_hi0


def test_thrust_to_weight_of_instrumented_vehicles_from_heave_acceleration():
    # Eq. 28 alone (no blade data): a_z,max 11 and 21 m/s^2 give the printed 1.12 and 2.14 of Table 5
    for name in ("CMU R-50", "MIT X-Cell"):
        v = load_vehicle(name)
        assert round(v["heave_acceleration_max"] / 9.81, 2) == v.printed["thrust_to_weight_max"]
        assert round(float(vehicle_characteristics(v).thrust_to_weight_max), 2) == v.printed["thrust_to_weight_max"]


@pytest.mark.parametrize(("name", "printed_limit"), [("CMU R-50", 0.1), ("MIT X-Cell", 0.09)])
def test_recovered_blade_loading_limit_rounds_to_the_seed_text(name, printed_limit):
    # (c_T/sigma)_max = T_max / (rho A_b (Omega R)^2) with T_max from Eq. 28 and A_b from the empty vehicle
    v = load_vehicle(name)
    t_max = v.weight * v["heave_acceleration_max"] / 9.81
    limit = t_max / (AIR_DENSITY * v["blade_area"] * (v.rotor_speed * v.radius) ** 2)
    assert limit == pytest.approx(v["blade_loading_max"], rel=1e-3)
    assert round(limit, 2 if printed_limit < 0.1 else 1) == printed_limit


@pytest.mark.parametrize("name", ["UH-1H", "R22", "R-50", "X-Cell"])
def test_empty_vehicle_thrust_to_weight_by_construction_of_the_derived_blade_area(name):
    # The blade areas are backed out of these printed values (labelled derived): this checks the files
    # against their stated derivation, not the physics.
    v = load_vehicle(name)
    assert "blade_area" in v.derived
    assert float(vehicle_characteristics(v).thrust_to_weight_max) == pytest.approx(
        v.printed["thrust_to_weight_max"], abs=half_unit(v.printed["thrust_to_weight_max"])
    )


def test_empty_and_instrumented_xcell_share_one_maximum_thrust_but_r50s_do_not():
    # X-Cell 3.64 x 44.5 N and MIT 2.14 x 75.6 N overlap within rounding: one rotor, one T_max.
    def interval(name):
        v = load_vehicle(name)
        tw, h = v.printed["thrust_to_weight_max"], half_unit(v.printed["thrust_to_weight_max"])
        dw = WEIGHT_HALF_UNIT[name]
        return (tw - h) * (v.weight - dw), (tw + h) * (v.weight + dw)

    x, mit = interval("X-Cell"), interval("MIT X-Cell")
    assert max(x[0], mit[0]) <= min(x[1], mit[1])
    # R-50 1.75 x 431 N and CMU 1.12 x 667 N do not overlap: the empty R-50 used (c_T/sigma)_max = 0.1
    # exactly while CMU's measured value is 0.0992 (printed 0.1); their ratio is the T_max ratio.
    r, cmu = interval("R-50"), interval("CMU R-50")
    assert max(r[0], cmu[0]) > min(r[1], cmu[1])
    ratio = float(vehicle_characteristics("R-50").thrust_max / vehicle_characteristics("CMU R-50").thrust_max)
    assert ratio == pytest.approx(0.1 / load_vehicle("CMU R-50")["blade_loading_max"], rel=1e-3)


@pytest.mark.parametrize("name", VEHICLES)
def test_derived_blade_area_and_chord_imply_two_blades(name):
    # A_b / (c R) is the blade count; the seed says all four types have two blades.  Tolerance 8 %:
    # (c_T/sigma)_max is printed to one figure (0.1, 0.09: up to 5 %) and Omega to +-0.5 rad/s (A_b ~ Omega^-2).
    v = load_vehicle(name)
    assert v["blade_area"] / (v["chord"] * v.radius) == pytest.approx(2.0, rel=0.08)


@pytest.mark.parametrize(("name", "chord_low", "chord_high"), [("UH-1H", 0.525, 0.535), ("X-Cell", 0.058, 0.060)])
def test_tip_reynolds_from_published_chords(name, chord_low, chord_high):
    # Independent check of Re_tip (ISA rho, mu) with chords from outside the seed
    v = load_vehicle(name)
    re = float(vehicle_characteristics(v).tip_reynolds)
    printed = v.printed["tip_reynolds"]
    rel = SPEED_HALF_UNIT / v.rotor_speed + RADIUS_HALF_UNIT / v.radius + (chord_high - chord_low) / 2 / v["chord"]
    assert abs(re - printed) <= half_unit(printed) + rel * re


def test_r22_manual_chord_cannot_give_the_printed_reynolds_number():
    # R22 flight manual: 7.2 in inboard, 7.7 in outboard; both give Re_tip < 2.9e6 against the printed 3.1e6,
    # so the R22 chord in the file is derived from Table 6 (and labelled so).
    from minirotor.scaling.rotor import tip_reynolds

    re = tip_reynolds(53.5, 4.005, np.array([7.2, 7.7]) * 0.0254)
    assert np.all(re < 3.05e6 - 0.1e6)
    assert "chord" in load_vehicle("R22").derived


def test_vehicle_files_mark_exactly_the_irreproducible_cells():
    marked = {
        (n, k)
        for n in VEHICLES
        for k, note in load_vehicle(n).printed_notes.items()
        if note.startswith(("not reproducible", "printed R22 and R-50 values are swapped"))
    }
    assert marked == set(IRREPRODUCIBLE)
