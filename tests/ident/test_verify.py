"""VERIFY maths (docs/method.md §6; §8 test 8): bias and shift recovered, J_rms and TIC by hand."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from minirotor.ident.verify import estimate_offsets, rms_cost, theil_inequality, unit_weights
from minirotor.units import DEG


def test_rms_cost_and_tic_match_hand_computation():
    y = np.array([[1.0, -1.0, 1.0, -1.0]])
    yh = np.array([[0.5, -0.5, 0.5, -0.5]])
    assert rms_cost(y, yh) == pytest.approx(0.5)  # every error is 0.5
    assert theil_inequality(y, yh)[0] == pytest.approx(0.5 / (1.0 + 0.5))
    # two outputs, weights 1 and 4: sqrt((4·0.25 + 4·4·0.25)/8) = sqrt(5/8)
    y2 = np.vstack([y, y])
    assert rms_cost(y2, np.vstack([yh, yh]), [1.0, 4.0]) == pytest.approx(np.sqrt(5 / 8))
    assert theil_inequality(y, y)[0] == 0.0 and theil_inequality(y, -y)[0] == pytest.approx(1.0)


def test_unit_weights_are_unity_in_degrees_and_feet():
    w = unit_weights(["rad/s", "m/s", "1"])
    assert w[0] == pytest.approx(1 / DEG**2)
    assert w[1] == pytest.approx(1 / 0.3048**2)
    assert w[2] == 1.0


def test_bias_and_reference_shift_recovered(rng):
    # a hand-made 2-input, 2-output first-order system on a doublet
    t = np.arange(0, 10, 0.01)
    a, b = [[-2.0, 0.0], [1.0, -0.5]], [[3.0, 0.0], [0.0, 1.0]]
    sys = scipy.signal.StateSpace(a, b, np.eye(2), np.zeros((2, 2)))
    u = np.stack([np.where((t > 1) & (t < 2), 0.1, 0.0) - np.where((t > 2) & (t < 3), 0.1, 0.0),
                  np.where((t > 5) & (t < 6), 0.05, 0.0)])
    _, y_sim, _ = scipy.signal.lsim(sys, u.T, t)
    steps = np.stack([scipy.signal.lsim(sys, np.stack([np.ones_like(t), 0 * t], 1), t)[1].T,
                      scipy.signal.lsim(sys, np.stack([0 * t, np.ones_like(t)], 1), t)[1].T])
    bias = np.array([0.02, -0.3])
    shift = np.array([0.004, -0.01])
    _, y_true, _ = scipy.signal.lsim(sys, (u + shift[:, None]).T, t)
    measured = y_true.T + bias[:, None]
    b, s, predicted = estimate_offsets(measured, y_sim.T, steps)
    np.testing.assert_allclose(b, bias, atol=1e-9)
    np.testing.assert_allclose(s, shift, atol=1e-9)
    assert rms_cost(measured, predicted) < 1e-9
    # with measurement noise the estimates stay within a few standard errors
    noisy = measured + rng.normal(scale=1e-3, size=measured.shape)
    b, s, _ = estimate_offsets(noisy, y_sim.T, steps)
    np.testing.assert_allclose(b, bias, atol=2e-4)
    np.testing.assert_allclose(s, shift, atol=2e-4)


def test_bias_only_when_no_step_responses():
    y = np.array([[1.0, 2.0, 3.0]])
    b, s, yh = estimate_offsets(y + 0.5, y, None)
    assert b[0] == pytest.approx(0.5) and s.size == 0
    np.testing.assert_allclose(yh, y + 0.5)


def _doublet_record(model, t, shift, bias, name="doublet"):
    from minirotor.flight.record import FlightRecord
    from minirotor.model.manoeuvres import doublet

    lon = doublet(t, amplitude=0.05, start=1.0, pulse_width=1.0)
    y = model.simulate(t, (lon + shift)[None, :]).outputs
    signals = {"lon": lon}
    for k, name_k in enumerate(model.outputs):
        signals[name_k] = y[k] + bias[k]
    return FlightRecord(t, signals, name=name)


def test_verify_recovers_shift_and_bias_of_a_linear_model():
    from ident_synthetic import longitudinal_structure

    from minirotor.ident.verify import verify
    from minirotor.model import LinearModel

    structure, truth = longitudinal_structure()
    model = LinearModel.from_parameters(structure, truth)  # unstable phugoid, +0.039 1/s: 10 s is fine
    t = np.arange(0.0, 10.0, 0.01)
    bias = np.array([0.3, 0.01, -0.02])  # u [m/s], q [rad/s], θ [rad]
    record = _doublet_record(model, t, shift=0.004, bias=bias)
    res = verify(model, record)
    np.testing.assert_allclose(res.bias, bias, atol=1e-9)
    assert res.shift[0] == pytest.approx(0.004, abs=1e-10)
    assert res.j_rms < 1e-6 and np.all(res.tic < 1e-6)
    assert res.units == ("m/s", "rad/s", "rad")
    # without the nuisance fit the offsets show: J_rms with unit weights in ft/s, deg/s, deg (§6)
    raw = verify(model, record, estimate_bias=False, estimate_shift=False)
    assert raw.j_rms == pytest.approx(rms_cost(raw.measured, raw.predicted, unit_weights(raw.units)), rel=1e-12)
    assert raw.j_rms > 1.0
    assert "J_rms" in res.summary() and res.to_dict()["shift"]["lon"] == pytest.approx(0.004, abs=1e-10)


def test_verify_of_a_wrong_model_reports_theil_inequality():
    from ident_synthetic import longitudinal_structure

    from minirotor.ident.verify import verify
    from minirotor.model import LinearModel

    structure, truth = longitudinal_structure()
    model = LinearModel.from_parameters(structure, truth)
    wrong = LinearModel.from_parameters(structure, truth.with_values(Mlon=20.0, Xlon=1.6))
    t = np.arange(0.0, 10.0, 0.01)
    record = _doublet_record(model, t, shift=0.0, bias=np.zeros(3))
    res = verify(wrong, record, outputs=["q"], estimate_shift=False, estimate_bias=False)
    q = record.signals["q"]
    q_hat = wrong.simulate(t, record.signals["lon"][None, :]).outputs[1]
    expected = np.sqrt(np.mean((q - q_hat) ** 2)) / (np.sqrt(np.mean(q**2)) + np.sqrt(np.mean(q_hat**2)))
    assert res.tic[0] == pytest.approx(expected, rel=1e-12)
    # B scaled by 0.8: q̂ = 0.8 q at every instant, so TIC = 0.2/1.8 exactly
    assert res.tic[0] == pytest.approx(0.2 / 1.8, rel=1e-9)


def test_verify_names_missing_inputs():
    from ident_synthetic import longitudinal_structure

    from minirotor.errors import RecordError
    from minirotor.flight.record import FlightRecord
    from minirotor.ident.verify import verify
    from minirotor.model import LinearModel

    structure, truth = longitudinal_structure()
    model = LinearModel.from_parameters(structure, truth)
    t = np.arange(0.0, 1.0, 0.01)
    with pytest.raises(RecordError, match="lon"):
        verify(model, FlightRecord(t, {"q": 0 * t}))


def test_unexcited_outputs_are_flagged_and_left_out_of_the_verdict():
    """A pedal doublet on the R-50 drives w, r, az; u, v, p, q, φ, θ, ax, ay move only by the pilot's
    corrections (≤ 5·10⁻⁵ of r in weight units) and score TIC 0.1-0.7 even against the true model."""
    from minirotor.flight.simulate import simulate_manoeuvre
    from minirotor.ident.verify import EXCITATION_MIN, excited_outputs, verify
    from minirotor.model import load_preset

    model = load_preset("r50-hover").model()
    res = verify(model, simulate_manoeuvre(model, "ped", "doublet", seed=0))
    excited = dict(zip(res.outputs, res.excited, strict=True))
    assert [o for o, e in excited.items() if e] == ["w", "r", "az"]
    assert max(t for t, e in zip(res.tic, res.excited, strict=True) if not e) > 0.3  # why they are flagged
    assert res.largest_excited_tic < 0.05 and res.is_acceptable  # the true model passes on what it drives
    assert "not excited: TIC not meaningful" in res.summary() and "deg/s" in res.summary()
    assert res.to_dict()["excited"]["p"] is False
    # the threshold itself: an output at exactly EXCITATION_MIN of the largest counts as excited
    y = np.vstack([np.sin(np.arange(100.0)), EXCITATION_MIN * np.sin(np.arange(100.0)),
                   0.5 * EXCITATION_MIN * np.sin(np.arange(100.0))])
    assert excited_outputs(y, np.ones(3)) == (True, True, False)


def test_verification_summary_prints_si_and_degrees():
    """Biases print in SI with angles in degrees (minirotor.units.display), no feet."""
    from minirotor.units import display

    assert display(np.pi, "rad")[1] == "deg" and float(display(np.pi, "rad")[0]) == pytest.approx(180.0)
    assert display(2.0, "m/s") == (pytest.approx(2.0), "m/s")


def test_verification_plot_has_an_input_trace():
    from minirotor.flight.simulate import simulate_manoeuvre
    from minirotor.ident.verify import verify
    from minirotor.model import load_preset

    model = load_preset("r50-hover").model()
    res = verify(model, simulate_manoeuvre(model, "lat", "doublet", seed=0), outputs=["p", "phi"])
    fig = res.plot()
    top, p_ax, phi_ax = fig.axes
    assert top.get_ylabel() == "input [fraction]" and p_ax.get_ylabel() == "p [deg/s]"
    assert phi_ax.get_ylabel() == "phi [deg]"
    lat = next(line for line in top.get_lines() if line.get_label() == "lat")
    assert np.max(np.abs(lat.get_ydata())) == pytest.approx(np.max(np.abs(res.input_signals[0])))
