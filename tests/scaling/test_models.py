"""Scaled models: the R-50 hover preset at scale N (Table 3's scaling columns, Table 7's ratios)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from minirotor.model import LinearModel, load_preset
from minirotor.scaling import FROUDE, MACH, ScalingLaw, scale_parameters, scale_preset

# Exponent of N by unit, written out from Table 4 (lengths 1/N, times N^-1/2 Froude, N^-1 Mach), not
# computed by the code under test: (Froude, Mach).
EXPECTED_BY_UNIT = {
    "1": (0.0, 0.0),
    "rad": (0.0, 0.0),
    "s": (-0.5, -1.0),
    "1/s": (0.5, 1.0),
    "1/s^2": (1.0, 2.0),
    "m/s": (-0.5, 0.0),
    "m/s^2": (0.0, 1.0),
    "rad/(m*s)": (1.5, 2.0),
}


@pytest.fixture(scope="module")
def preset():
    return load_preset("r50-hover")


def flying_qualities(values):
    """Roll-axis FQs with stabilizer bar, seed Eqs. 13-16 (Table 3), from parameter values."""
    lb, tf, ts, bd = values["Lb"], values["tau_f"], values["tau_s"], values["Bd"]
    blat, dlat = values["Blat"], values["Dlat"]
    damping = -lb * (tf + bd * ts)
    control = lb * (blat + bd * dlat)
    return np.array([damping, control, (blat + bd * dlat) / (tf + bd * ts), 1.0 / (lb * (tf + bd * ts))])


@pytest.mark.parametrize(
    ("scaling_law", "ratios"),
    [(MACH, (2.0, 4.0, 2.0, 0.5)), (FROUDE, (math.sqrt(2), 2.0, math.sqrt(2), 1 / math.sqrt(2)))],
)
def test_flying_quality_ratios_at_n2(preset, scaling_law, ratios):
    # Table 7's scaling columns (Froude 1.4, 2, 1.4, 0.7; Mach 2, 4, 2, 0.5), printed to 1-2 figures;
    # the exponents are exact, so the check is to floating-point rounding (1e-12).
    s = scale_parameters(preset.parameters, scaling_law, 2.0)
    got = flying_qualities(s.parameters.values()) / flying_qualities(preset.parameters.values())
    np.testing.assert_allclose(got, ratios, rtol=1e-12)
    np.testing.assert_allclose(np.round(got, 1), np.round(ratios, 1))


@pytest.mark.parametrize("scaling_law", [FROUDE, MACH])
def test_every_scaled_derivative_has_the_exponent_its_unit_implies(preset, scaling_law):
    n = 2.0
    s = scale_parameters(preset.parameters, scaling_law, n)
    column = 0 if scaling_law is FROUDE else 1
    checked = 0
    for name in preset.parameters.names:
        p, q = preset.parameters[name], s.parameters[name]
        expected = 0.0 if name in ("g", "Xa", "Yb") else EXPECTED_BY_UNIT[p.unit][column]
        assert s.exponents[name] == expected, name
        if p.value != 0.0:
            assert math.log(q.value / p.value) / math.log(n) == pytest.approx(expected, abs=1e-12), name
            checked += 1
        assert "scaling, N = 2" in q.source
    assert checked >= 35  # the 40-odd non-zero parameters of the preset are all examined


def test_trim_constants_hold_at_minus_and_plus_g(preset):
    s = scale_parameters(preset.parameters, MACH, 2.0)
    assert s.held == ("Xa", "Yb", "g")
    assert s.parameters.value("Xa") == -9.81 and s.parameters.value("Yb") == 9.81
    # scaled by their unit instead (hold=()), Mach makes them N g: thrust N times the weight in trim
    free = scale_parameters(preset.parameters, MACH, 2.0, hold=())
    assert free.parameters.value("Xa") == pytest.approx(-2 * 9.81)
    with pytest.raises(ValueError, match="not parameters of the set"):
        scale_parameters(preset.parameters, MACH, 2.0, hold=("Xq",))


def _eigenvalues(model: LinearModel) -> np.ndarray:
    ev = np.linalg.eigvals(model.A)
    return ev[np.lexsort((ev.imag, ev.real))]


def test_froude_scaled_model_is_dynamically_similar(preset):
    # Under Froude scaling g maps to itself, so the scaled model is the prototype in a time base
    # sqrt(N) faster: every eigenvalue times sqrt(N) (1e-9 relative: eigenvalue round-off).
    n = 3.0
    _, model = scale_preset(preset, FROUDE, n)
    np.testing.assert_allclose(_eigenvalues(model), math.sqrt(n) * _eigenvalues(preset.model()), rtol=1e-9)


def test_mach_scaled_model_is_not_similar_because_g_does_not_scale(preset):
    # Scaling g too (hold=()) would give eigenvalues exactly N times the prototype's; with g held (the
    # physical case) the low-frequency modes, which involve g, depart from that.
    n = 2.0
    proto = _eigenvalues(preset.model())
    _, unphysical = scale_preset(preset, MACH, n, hold=())
    np.testing.assert_allclose(_eigenvalues(unphysical), n * proto, rtol=1e-9)
    _, physical = scale_preset(preset, MACH, n)
    assert not np.allclose(_eigenvalues(physical), n * proto, rtol=1e-3)


def test_scale_model_from_structure_and_parameters(preset):
    from minirotor.model import hover_structure
    from minirotor.scaling import scale_model

    sp, model = scale_model(hover_structure(), preset.parameters, MACH, 2.0)
    _, same = scale_preset(preset, MACH, 2.0)
    np.testing.assert_allclose(model.A, same.A, rtol=0, atol=0)
    assert sp.ratio("tau_f") == 0.5


def test_general_law_and_bad_scale(preset):
    s = scale_parameters(preset.parameters, ScalingLaw.general(0.75), 2.0)
    assert s.ratio("Lb") == pytest.approx(2**1.5)
    with pytest.raises(ValueError, match="positive"):
        scale_parameters(preset.parameters, MACH, 0.0)


def test_predict_at_scale_bundles_vehicle_characteristics_and_model():
    from minirotor.scaling import predict_at_scale

    s = predict_at_scale("CMU R-50", MACH, 2.0)
    assert s.preset.name == "r50-hover"
    assert s.ratio("tip_mach") == pytest.approx(1.0) and s.ratio("thrust_coefficient") == pytest.approx(0.5)
    assert math.isnan(s.ratio("climb_velocity_max"))  # no collective range in the file: not computed
    np.testing.assert_allclose(np.linalg.eigvals(s.model().A).size, 13)
    text = s.summary()
    assert "Mach law" in text and "T_max/W" in text and "Lb" in text
    assert s.summary("markdown").splitlines()[0].startswith("### ")
    none = predict_at_scale("UH-1H", FROUDE, 0.5)
    assert none.parameters is None
    with pytest.raises(ValueError, match="no model preset"):
        none.model()
    with pytest.raises(ValueError, match="unknown characteristic"):
        s.ratio("colour")


def test_cli_scale_reports_flying_quality_ratios(capsys):
    import json

    from minirotor.cli import main

    assert main(["scale", "R-50", "--factor", "2", "--law", "mach", "--json"]) == 0
    fq = json.loads(capsys.readouterr().out)["model"]["flying_qualities"]
    got = {r["metric"]: r["scaled"] / r["prototype"] for r in fq if r["stabilizer"]}
    assert got == pytest.approx(
        {"damping": 2.0, "control_sensitivity": 4.0, "rate_sensitivity": 2.0, "time_constant": 0.5}, rel=1e-12
    )


@pytest.mark.parametrize(("scaling_law", "column"), [(MACH, "mach"), (FROUDE, "froude")])
def test_scaled_preset_flying_qualities_match_table3_expectations_via_the_qualities_layer(preset, scaling_law, column):
    # minirotor.qualities' own Table 3 expectations (its compare_qualities columns) against the
    # flying qualities of the scaled preset, with and without the stabilizer bar; exact to round-off.
    from minirotor.qualities import compare_qualities, flying_qualities

    s = scale_parameters(preset.parameters, scaling_law, 2.0)
    cmp = compare_qualities(flying_qualities(preset.parameters), flying_qualities(s.parameters), scale_factor=2.0)
    for row in cmp.rows:
        expected = getattr(row, column)
        assert row.ratio == pytest.approx(expected, rel=1e-12), row.metric
        assert row.model_bare / row.reference_bare == pytest.approx(expected, rel=1e-12), row.metric
