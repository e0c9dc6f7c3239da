"""Quasi-steady reduction (Eqs. 9-12) and general residualisation of the flapping states."""

from __future__ import annotations

import math

import numpy as np
import pytest

from minirotor.errors import ModelError
from minirotor.model import LinearModel, load_preset
from minirotor.qualities import flying_qualities
from minirotor.qualities.bandwidth import bandwidth
from minirotor.qualities.quasisteady import departure_frequency, quasi_steady_model, residualize


@pytest.fixture(scope="module")
def r50_preset():
    return load_preset("r50-hover")


@pytest.fixture(scope="module")
def r50_model(r50_preset):
    return r50_preset.model()


def db(x):
    return 20.0 * np.log10(np.abs(x))


def test_residualised_r50_roll_matches_full_model_below_1_rad_s(r50_model):
    # Issue 3 acceptance: within 0.5 dB at and below 1 rad/s (measured: 0.16 dB at most).
    reduced = residualize(r50_model)
    assert reduced.states == ("u", "v", "p", "q", "phi", "theta", "w", "r", "rfb")
    w = np.geomspace(0.01, 1.0, 200)
    ratio = (reduced.frequency_response(w, ["p"], ["lat"]) / r50_model.frequency_response(w, ["p"], ["lat"]))
    assert np.max(np.abs(db(ratio))) < 0.5
    assert np.max(np.abs(np.degrees(np.angle(ratio)))) < 5.0


def test_residualisation_keeps_the_dc_gain(r50_model):
    # Singular perturbation preserves the steady state exactly: -C A^-1 B + D is unchanged.
    reduced = residualize(r50_model)
    np.testing.assert_allclose(reduced.dc_gain(), r50_model.dc_gain(), rtol=1e-8, atol=1e-10)


def test_residualisation_of_a_two_state_system_is_textbook():
    # x1' = -x1 + x2, x2' = -100 x2 + 100 u  ->  x2 = u, x1' = -x1 + u (fast pole removed)
    model = LinearModel(np.array([[-1.0, 1.0], [0.0, -100.0]]), np.array([[0.0], [100.0]]), np.eye(2),
                        np.zeros((2, 1)), ("x1", "x2"), ("u",), ("x1", "x2"), (0.03,))
    reduced = residualize(model, ["x2"])
    np.testing.assert_allclose(reduced.A, [[-1.0]])
    np.testing.assert_allclose(reduced.B, [[1.0]])
    np.testing.assert_allclose(reduced.C, [[1.0], [0.0]])
    np.testing.assert_allclose(reduced.D, [[0.0], [1.0]])  # the fast state becomes algebraic, x2 = u
    assert reduced.delays == (0.03,)


def test_eq12_model_gain_is_the_rate_sensitivity_and_pole_the_damping(r50_preset):
    q = quasi_steady_model(r50_preset)
    fq = flying_qualities(r50_preset)
    assert q.dc_gain()[0, 0] == pytest.approx(fq.roll.rate_sensitivity, rel=1e-12)  # Eq. 15 = 0.577
    assert q.dc_gain()[1, 1] == pytest.approx(fq.pitch.rate_sensitivity, rel=1e-12)
    assert q.A[0, 0] == pytest.approx(fq.roll.damping, rel=1e-12)  # Eq. 13 = -47.7 1/s
    assert q.B[0, 0] == pytest.approx(fq.roll.control_sensitivity, rel=1e-12)  # Eq. 14
    assert q.A[0, 1] == q.A[1, 0] == q.B[0, 1] == q.B[1, 0] == 0.0  # off-axis terms dropped
    bare = quasi_steady_model(r50_preset, stabilizer=False)
    assert bare.dc_gain()[0, 0] == pytest.approx(fq.roll_bare.rate_sensitivity, rel=1e-12)


def test_eq12_ads33_phase_bandwidth_is_the_inverse_time_constant(r50_preset):
    # first order p = K/(s + 1/tau_p): the attitude phase -90 - atan(w tau_p) is -135 deg at w = 1/tau_p
    q = quasi_steady_model(r50_preset)
    w = np.geomspace(0.1, 1000.0, 2000)
    bw = bandwidth(w, q.frequency_response(w, ["p"], ["lat"])[0, 0])
    assert bw.omega_bw_phase == pytest.approx(1.0 / flying_qualities(r50_preset).roll.time_constant, rel=1e-5)
    assert math.isnan(bw.omega_180)  # a first-order rate response never reaches -180 deg of attitude


def test_quasi_steady_models_part_near_the_stabilizer_bar(r50_model, r50_preset):
    # The stabilizer bar (1/tau_s = 2.9 rad/s) is not fast: both reductions part from the full model
    # (1 dB or 10 deg) between 1 and 1/tau_s, below the rotor-fuselage mode (8.4 rad/s).
    w = np.geomspace(0.1, 100.0, 600)
    for reduced in (residualize(r50_model), quasi_steady_model(r50_preset)):
        for output, inp in (("p", "lat"), ("q", "lon")):
            departs = departure_frequency(r50_model, reduced, output, inp, omega=w)
            assert 1.0 < departs < 1.0 / 0.34, (reduced.name, output, departs)


def test_departure_reports_no_agreement(r50_model):
    scaled = LinearModel(r50_model.A, 10 * r50_model.B, r50_model.C, r50_model.D, r50_model.states,
                         r50_model.inputs, r50_model.outputs, r50_model.delays, "x10")
    with pytest.raises(ValueError, match="never agrees"):
        departure_frequency(r50_model, scaled, "p", "lat", omega=np.geomspace(0.1, 10, 50))
    assert math.isnan(departure_frequency(r50_model, r50_model, "p", "lat", omega=np.geomspace(0.1, 10, 50)))


def test_bad_fast_states_are_rejected(r50_model):
    with pytest.raises(ModelError, match="zz"):
        residualize(r50_model, ["a", "zz"])
    with pytest.raises(ModelError, match="duplicates"):
        residualize(r50_model, ["a", "a"])
    with pytest.raises(ModelError, match="singular"):
        residualize(r50_model, ["phi"])  # an integrator (phi' = p) has no steady state


def test_residualisation_equals_python_control_matchdc(r50_model):
    # python-control's modred(method="matchdc") is the same singular perturbation.
    import warnings

    import control

    sys = control.ss(r50_model.A, r50_model.B, r50_model.C, r50_model.D)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # "System is unstable": the R-50 hover is
        ref = control.modred(sys, [r50_model.states.index(s) for s in "abcd"], method="matchdc")
    ours = residualize(r50_model)
    for a, b in ((ours.A, ref.A), (ours.B, ref.B), (ours.C, ref.C), (ours.D, ref.D)):
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-12)
