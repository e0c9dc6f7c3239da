"""Physical predictions of Table 1's parentheses from the Table 2 data (Eqs. 4, 6-8)."""

from __future__ import annotations

import itertools
import math

import pytest

from minirotor.qualities.physics import (
    flapping_spring,
    flapping_time_constant,
    lock_number,
    physical_predictions,
    stabilizer_coupling,
)


def interval(function, *printed: str) -> tuple[float, float]:
    """Range of ``function`` over the rounding intervals of its printed inputs (half a unit of the last
    printed digit each way; every function here is monotone in each input, so the corners suffice)."""
    def bounds(text):
        decimals = len(text.split(".")[1]) if "." in text else 0
        half = 0.5 * 10.0**-decimals
        return (float(text) - half, float(text) + half)

    values = [function(*corner) for corner in itertools.product(*map(bounds, printed))]
    return min(values), max(values)


def overlaps(a: tuple[float, float], b: tuple[float, float]) -> bool:
    return a[0] <= b[1] and b[0] <= a[1]


# Table 1's parentheses and their rounding intervals (L_b = 140 is printed to two figures).
PRINTED = {"Lb": (135.0, 145.0), "Ma": (84.15, 84.25), "tau_f": (0.0475, 0.0485), "tau_s": (0.375, 0.385)}


def test_lb_and_tau_f_follow_from_table2_within_input_rounding():
    # Eq. 6 with k_beta 471, T 680, h 0.57, I_xx 5.98: L_b = 858.6/5.98 = 143.6, range 143.2-143.9
    lb = interval(flapping_spring, "471", "680", "0.57", "5.98")
    assert overlaps(lb, PRINTED["Lb"]) and round(flapping_spring(471, 680, 0.57, 5.98), -1) == 140.0
    # Eq. 7 with gamma_f 3.8 (Table 2) and Omega 89 rad/s (Table 5): 16/338.2 = 0.0473, range
    # 0.0464-0.0482, which contains the printed 0.048
    tau_f = interval(flapping_time_constant, "3.8", "89")
    assert overlaps(tau_f, PRINTED["tau_f"])
    assert flapping_time_constant(3.8, 89.0) == pytest.approx(0.048, abs=0.001)


def test_ma_and_tau_s_printed_predictions_lie_outside_input_rounding():
    # Documented finding: M_a = (471 + 680 x 0.57)/9.99 = 85.9 (range 85.5-86.4 from the printed inputs),
    # 2.1 % above the printed 84.2; and tau_s = 16/(0.51 x 89) = 0.353 (range 0.347-0.358), 7 % below the
    # printed 0.38, which needs gamma_s Omega = 42 (gamma_s = 0.47 at 89 rad/s).  Table 2's data do
    # not give the seed's two numbers at their precision; we keep Eqs. 6-7 literal, and state the
    # tolerance these two meet: 2.5 % (M_a) and 8 % (tau_s).
    ma = interval(flapping_spring, "471", "680", "0.57", "9.99")
    tau_s = interval(flapping_time_constant, "0.51", "89")
    assert not overlaps(ma, PRINTED["Ma"]) and not overlaps(tau_s, PRINTED["tau_s"])
    assert flapping_spring(471, 680, 0.57, 9.99) == pytest.approx(84.2, rel=0.025)
    assert flapping_time_constant(0.51, 89.0) == pytest.approx(0.38, rel=0.08)


def test_one_mixer_gain_gives_both_ac_and_bd_as_the_seed_expects():
    # Eq. 4: the seed does not print K_c; A_c 0.68 / A_lon 0.05 gives K_c = 13.6 (full deflection/rad),
    # and the same gain (K_d = K_c, "K_d should be equal") gives B_d = B_lat K_d = 0.07 x 13.6 = 0.952,
    # the printed 0.95: one measured gearing reproduces both parentheses.
    k_c = 0.68 / 0.05
    assert f"{stabilizer_coupling(0.07, k_c):.2f}" == "0.95"
    assert stabilizer_coupling(0.05, k_c) == pytest.approx(0.68, rel=1e-12)


def test_r50_comparison_table(r50, r50_physical):
    physical = dict(r50_physical, K_c=13.6)  # K_c derived as above (not printed in the seed)
    table = physical_predictions(r50, physical=physical, name="R-50")
    assert [r.symbol for r in table.rows] == ["tau_f", "tau_s", "Lb", "Ma", "Ac", "Bd"]  # Table 1 order
    predicted = {r.symbol: r.predicted for r in table.rows}
    assert predicted["Lb"] == pytest.approx((471 + 680 * 0.57) / 5.98, rel=1e-12)
    assert predicted["tau_f"] == pytest.approx(16 / (3.8 * 89), rel=1e-12)
    assert predicted["Bd"] == pytest.approx(0.07 * 13.6, rel=1e-12)
    assert table.row("Lb").identified == 166.0
    assert table.row("Lb").relative_difference == pytest.approx(143.58 / 166 - 1, abs=1e-4)
    assert table.stiffness_ratio == pytest.approx(471 / (680 * 0.57), rel=1e-12)
    assert table.notes == ()
    text = table.summary()
    assert "Eq. 6" in text and "Eq. 7" in text and "Eq. 4" in text and "143.6" in text
    assert table.to_dict()["rows"][0]["symbol"] == "tau_f"


def test_missing_data_are_reported_not_dropped(r50):
    table = physical_predictions(r50, physical={"k_beta": 471.0, "T": 680.0, "h": 0.57, "Ixx": 5.98})
    assert [r.symbol for r in table.rows] == ["Lb"]
    joined = " ".join(table.notes)
    for symbol in ("Ma", "tau_f", "tau_s", "Ac", "Bd"):
        assert f"{symbol} not predicted" in joined
    with pytest.raises(KeyError, match="Ma"):
        table.row("Ma")


def test_lock_number_from_blade_data_feeds_eq7(r50):
    # Eq. 8 instead of a given gamma: chord c with c*c_alpha = gamma I_beta / (rho R^4) reproduces 3.8.
    c_alpha, R, I_beta = 5.7, 1.52, 1.18
    chord = 3.8 * I_beta / (1.225 * c_alpha * R**4)
    data = dict(chord=chord, lift_slope=c_alpha, R=R, I_beta=I_beta, Omega=89.0)
    table = physical_predictions(r50, physical=data)
    assert table.row("tau_f").predicted == pytest.approx(16 / (3.8 * 89), rel=1e-12)
    assert "Eq. 8" in table.row("tau_f").equation


def test_lock_number_of_a_uniform_blade():
    # Uniform blade hinged at the centre: I_beta = m R^3 / 3, so gamma = 3 rho c c_alpha R / m.
    m, R, c, a = 2.0, 1.5, 0.1, 5.7
    assert lock_number(c, a, R, m * R**3 / 3) == pytest.approx(3 * 1.225 * c * a * R / m, rel=1e-12)
    # an inboard cut-out r removes r^4 of the R^4 moment arm
    assert lock_number(c, a, R, 1.0, inner_radius=0.5) == pytest.approx(1.225 * c * a * (R**4 - 0.5**4))


def test_eq7_time_constant_and_eq6_spring():
    assert flapping_time_constant(2.0, 167.0) == pytest.approx(0.0479, abs=5e-5)  # X-Cell: 16/334
    assert flapping_spring(0.0, 680.0, 0.57, 5.98) == pytest.approx(680 * 0.57 / 5.98)  # teetering, no spring


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: flapping_spring(471, 680, 0.57, 0.0), "inertia"),
        (lambda: flapping_spring(-1, 680, 0.57, 5.98), "k_beta"),
        (lambda: flapping_time_constant(0.0, 89.0), "lock_number"),
        (lambda: lock_number(0.1, 5.7, 1.5, 1.0, inner_radius=2.0), "inner_radius"),
        (lambda: stabilizer_coupling(math.nan, 1.0), "finite"),
    ],
)
def test_bad_physical_values_are_rejected(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_preset_physical_data_give_the_same_predictions(r50, r50_physical):
    from minirotor.model import load_preset

    preset = load_preset("r50-hover")
    table = physical_predictions(preset)
    local = physical_predictions(r50, physical=r50_physical)
    assert table.name == "r50-hover"
    assert [(r.symbol, r.predicted) for r in table.rows] == [(r.symbol, r.predicted) for r in local.rows]
    assert any("K_c" in n for n in table.notes)  # the presets carry no mixer gain
