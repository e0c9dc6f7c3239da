"""Angular flying qualities: seed Table 7 from the Table 1 parameters, Table 3's scaling columns."""

from __future__ import annotations

import math

import pytest

from minirotor.errors import ParameterError
from minirotor.qualities import (
    METRICS,
    axis_qualities,
    compare_qualities,
    flying_qualities,
    scaling_ratio,
    stiffness_ratio,
)


def printed(value: float, text: str) -> str:
    """``value`` formatted with as many decimals as the seed printed ``text`` (the printed precision)."""
    decimals = len(text.split(".")[1]) if "." in text else 0
    return format(value, f".{decimals}f")


@pytest.fixture
def table7(r50, xcell, r50_physical, xcell_physical):
    r50 = flying_qualities(r50, physical=r50_physical, name="R-50")
    xcell = flying_qualities(xcell, physical=xcell_physical, name="X-Cell")
    return compare_qualities(r50, xcell, scale_factor=2.0)  # N = 2: Table 5


# Seed Table 7, as printed: metric -> (R-50 w/, X-Cell w/, R-50 w/o, X-Cell w/o, ratio, Froude, Mach)
TABLE7 = {
    "damping": ("-48", "-98", "-7.6", "-17", "2.0", "1.4", "2"),
    "control_sensitivity": ("27.5", "175", "11.5", "134", "6.4", "2", "4"),
    "rate_sensitivity": ("0.58", "1.8", "1.5", "8.1", "3.1", "1.4", "2"),
    "time_constant": ("0.021", "0.010", "0.13", "0.06", "0.48", "0.7", "0.5"),
}
# Two printed entries do not follow from Table 1 at their printed precision; both are tested below.
KNOWN_MISPRINTS = {("control_sensitivity", 2), ("time_constant", 4)}


@pytest.mark.parametrize("metric", list(TABLE7))
def test_table7_is_reproduced_to_printed_precision(table7, metric):
    row = table7.row(metric)
    computed = (row.reference, row.model, row.reference_bare, row.model_bare, row.ratio, row.froude, row.mach)
    for column, (value, text) in enumerate(zip(computed, TABLE7[metric], strict=True)):
        if (metric, column) in KNOWN_MISPRINTS:
            continue
        assert printed(value, text) == text, (metric, column, value)


def test_table7_rsp_control_sensitivity_without_bar_is_11_6_not_the_printed_11_5(table7):
    # Eq. 14 without the bar is L_b B_lat = 166 x 0.07 = 11.62 rad/s^2, which prints as 11.6.  Table 7's
    # 11.5 would need B_lat = 0.0693 (or L_b = 164): within B_lat's one printed figure (0.065-0.075),
    # so the seed probably used an unrounded B_lat (the 1999 source's 0.1398/2 = 0.0699 still gives 11.6).
    row = table7.row("control_sensitivity")
    assert row.reference_bare == pytest.approx(166.0 * 0.07, rel=1e-12)
    assert printed(row.reference_bare, "11.5") == "11.6"
    assert abs(row.reference_bare - 11.5) / 11.5 < 0.011  # a 1 % difference, not a formula change


def test_table7_time_constant_row_follows_eq16_and_its_ratio_uses_rounded_entries(table7):
    # Every time constant of Table 7 is Eq. 16 literally, tau_p = [L_b (tau_f + B_d tau_s)]^-1 =
    # 1/|(L_p)_e|: 1/47.71 = 0.0210, 1/97.6 = 0.0102, 1/7.636 = 0.131, 1/16.64 = 0.0601 (the last printed
    # with one figure, 0.06).  The ratio column is not: the exact ratio is 1/2.046 = 0.489 (it must be the
    # reciprocal of the damping ratio), which prints 0.49; the seed's 0.48 is the ratio of its rounded
    # entries, 0.010/0.021 = 0.476.  (The seed writes this time constant tau_p, the symbol ADS-33 uses
    # for the phase delay; minirotor calls them time_constant and phase_delay.)
    row = table7.row("time_constant")
    damping = table7.row("damping")
    for tau, lp in ((row.reference, damping.reference), (row.model, damping.model),
                    (row.reference_bare, damping.reference_bare), (row.model_bare, damping.model_bare)):
        assert tau == pytest.approx(-1.0 / lp, rel=1e-12)
    assert row.ratio == pytest.approx(1.0 / damping.ratio, rel=1e-12)
    assert printed(row.ratio, "0.48") == "0.49"
    assert printed(0.010 / 0.021, "0.48") == "0.48"


def test_tau_ratio_and_stiffness_ratio_match_the_seed(table7):
    r50, xcell = table7.reference, table7.model
    assert printed(r50.tau_ratio, "7.4") == "7.4"  # seed text after Eq. 8: 7.4 Yamaha
    assert printed(xcell.tau_ratio, "4.2") == "4.2"  # and 4.2 X-Cell
    assert printed(r50.stiffness_ratio, "1.2") == "1.2"  # Table 2, last row
    assert printed(xcell.stiffness_ratio, "6.1") == "6.1"
    # Table 2's ratio column prints 5.3 for this row, which neither the exact ratio (4.99) nor the
    # ratio of the rounded entries (6.1/1.2 = 5.08) gives; the row values themselves are right.
    assert printed(xcell.stiffness_ratio / r50.stiffness_ratio, "5.0") == "5.0"


def test_rate_sensitivity_is_control_over_damping_and_tau_is_inverse_damping():
    # Eq. 15 is the ratio of Eqs. 14 and 13; Eq. 16 the inverse of Eq. 13 (first-order Eq. 12).
    q = axis_qualities(204.0, 0.052, 0.53, bar_gain=1.15, tau_s=0.22, bar_cyclic=0.11, axis="pitch")
    assert q.rate_sensitivity == pytest.approx(q.control_sensitivity / -q.damping, rel=1e-12)
    assert q.time_constant == pytest.approx(-1.0 / q.damping, rel=1e-12)
    assert q.damping == pytest.approx(-204.0 * (0.052 + 1.15 * 0.22), rel=1e-12)
    assert q.control_sensitivity == pytest.approx(204.0 * (0.53 + 1.15 * 0.11), rel=1e-12)


def test_pitch_axis_uses_the_longitudinal_symbols(r50):
    fq = flying_qualities(r50)
    assert fq.pitch.damping == pytest.approx(-82.6 * (0.046 + 0.644 * 0.34), rel=1e-12)
    assert fq.pitch.control_sensitivity == pytest.approx(82.6 * (0.05 + 0.644 * 0.13), rel=1e-12)
    assert fq.pitch_bare.rate_sensitivity == pytest.approx(0.05 / 0.046, rel=1e-12)
    assert math.isnan(fq.stiffness_ratio)  # no physical data given


def test_stabilizer_bar_tames_damping_and_rate_sensitivity(r50):
    # Seed, after Table 7: the bar's "taming" effect.  Damping grows by L_b B_d tau_s (Eq. 13).
    fq = flying_qualities(r50)
    assert fq.roll.damping - fq.roll_bare.damping == pytest.approx(-166.0 * 0.71 * 0.34, rel=1e-12)
    assert fq.roll.rate_sensitivity < fq.roll_bare.rate_sensitivity


@pytest.mark.parametrize(
    ("k", "froude", "mach"), [(-1, math.sqrt(2), 2.0), (-2, 2.0, 4.0), (1, 2**-0.5, 0.5)]
)
def test_scaling_ratio_follows_table3(k, froude, mach):
    assert scaling_ratio(k, 2.0, "froude") == pytest.approx(froude, rel=1e-12)
    assert scaling_ratio(k, 2.0, "mach") == pytest.approx(mach, rel=1e-12)


def test_metric_time_exponents_match_their_units():
    assert {k: v[2] for k, v in METRICS.items()} == {
        "damping": -1, "control_sensitivity": -2, "rate_sensitivity": -1, "time_constant": 1}


def test_vehicle_without_stabilizer_bar_has_no_with_bar_column_and_says_why(r50):
    # issue 18 item 1: a quantity the structure cannot give is absent with the reason, not a copy
    bare = {k: r50[k] for k in ("Lb", "Ma", "tau_f", "Blat", "Alon")}
    fq = flying_qualities(bare)
    assert not fq.has_stabilizer and fq.roll is None and fq.pitch is None and math.isnan(fq.tau_ratio)
    assert fq.roll_bare.damping == pytest.approx(-r50["Lb"] * r50["tau_f"], rel=1e-12)  # Table 3, without
    assert "no stabilizer-bar state (d)" in fq.absent["roll"] and "(c)" in fq.absent["pitch"]
    text = fq.summary()
    assert "Roll with bar: absent: the model has no stabilizer-bar state (d)" in text
    d = fq.to_dict()
    assert d["roll"] is None and "stabilizer-bar" in d["absent"]["roll"]
    with pytest.raises(ParameterError, match="Roll with bar qualities .* absent: the model has no stabilizer-bar"):
        fq.axis("roll")


def test_partial_stabilizer_bar_parameters_are_rejected(r50):
    params = dict(r50)
    del params["Dlat"]
    with pytest.raises(ParameterError, match="Dlat"):
        flying_qualities(params)


def test_missing_parameter_is_named(r50):
    params = dict(r50)
    del params["Lb"]
    with pytest.raises(ParameterError, match="Lb"):
        flying_qualities(params)


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan])
def test_bad_values_are_rejected(bad):
    with pytest.raises(ValueError, match="spring"):
        axis_qualities(bad, 0.046, 0.07)
    with pytest.raises(ValueError, match="scale_factor"):
        scaling_ratio(1, bad, "mach")
    with pytest.raises(ValueError, match="height"):
        stiffness_ratio(471.0, 680.0, bad)


def test_summary_has_table7_layout(table7):
    text = table7.summary()
    assert "R-50 w/" in text and "X-Cell w/o" in text and "Froude" in text and "Mach" in text
    assert "-47.7" in text and "175" in text and "0.707" in text
    md = table7.summary("markdown")
    assert md.count("\n|") == 6  # header, rule, four metrics
    with pytest.raises(ValueError, match="format"):
        table7.summary("html")  # type: ignore[arg-type]
    assert table7.to_dict()["rows"][1]["model"] == pytest.approx(320 * (0.42 + 1.15 * 0.11))


def test_presets_give_the_same_qualities_as_table1(r50, xcell):
    from minirotor.model import load_preset

    for preset_name, table1 in (("r50-hover", r50), ("xcell-hover", xcell)):
        preset = load_preset(preset_name)
        from_preset = flying_qualities(preset)
        assert from_preset.name == preset_name
        assert from_preset.roll == flying_qualities(table1).roll
        assert from_preset.pitch == flying_qualities(table1).pitch
        assert not math.isnan(from_preset.stiffness_ratio)  # k_beta, T, h from the preset's physical data
        assert flying_qualities(preset.parameters).roll == from_preset.roll  # a ParameterSet works too


def test_non_numeric_values_are_rejected_by_name(r50):
    with pytest.raises(ParameterError, match="'T'"):
        flying_qualities(r50, physical={"T": "heavy", "h": 0.57, "k_beta": 471.0})
    with pytest.raises(TypeError, match="ParameterSet"):
        flying_qualities([1.0, 2.0])
