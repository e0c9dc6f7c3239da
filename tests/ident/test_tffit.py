"""Transfer-function fits (issue 20 item 9; ``ident.tffit``, ``ident.tfexpr``; docs/method.md §5.1–5.4).

Acceptance: (1) a known transfer function flown in the time domain (a log sweep, output noise, the
responses estimated by FRESPID as for flight data): parameters recovered and their calibrated bounds
cover the truth; (2) the coverage of those bounds over 8 seeds; (3) the 13-state
R-50 p/δlat of a simulated flight test: the fitted complex pole pair is the model's own mode; (4) the
real TradHeli chirp: the same function as the grey-box roll model gives the grey-box's numbers.
"""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.errors import ArgumentError, IdentificationError
from minirotor.flight.record import FlightRecord
from minirotor.ident.frespid import estimate_frequency_responses
from minirotor.ident.response import FrequencyResponse
from minirotor.ident.tfexpr import Expression
from minirotor.ident.tffit import fit_transfer_function

FORM = "K*exp(-tau*s)*(s+z)/((s+p)*(s^2+2*zeta*w*s+w^2))"
TRUTH = {"K": 300.0, "tau": 0.03, "z": 2.0, "p": 0.8, "zeta": 0.35, "w": 12.0}
ZOH_DELAY = 0.005
"""Half a sample at 100 Hz: LinearModel.simulate holds each input sample (zero-order hold), whose
response is e^(−sT/2) sinc(ωT/2), an equivalent delay of T/2 on top of the flown 30 ms."""


def _flown(seed: int, snr_db: float = 30.0) -> FrequencyResponse:
    """The known function as a LinearModel (from a python-control TransferFunction), flown with a
    0.3-40 rad/s log sweep plus 5 % white input dither for 120 s at 100 Hz, output noise at ``snr_db``,
    the delay applied exactly by shifting the input; responses by FRESPID."""
    import control

    num, den, tau = Expression(FORM).rational(TRUTH)
    from minirotor.model import LinearModel

    model = LinearModel.from_control(control.tf(num, den, inputs=["lat"], outputs=["p"]))
    rng = np.random.default_rng(seed)
    fs, duration = 100.0, 120.0
    t = np.arange(0.0, duration, 1 / fs)
    w0, w1 = 0.3, 40.0
    phase = w0 * duration / np.log(w1 / w0) * (np.exp(t / duration * np.log(w1 / w0)) - 1)
    u = 0.05 * np.sin(phase) + 0.0025 * rng.standard_normal(t.size)
    delayed = np.interp(t - tau, t, u, left=0.0)
    y = model.simulate(t, delayed[None]).outputs[0]
    y = y + np.std(y) * 10 ** (-snr_db / 20) * rng.standard_normal(t.size)
    rec = FlightRecord(t, {"lat": u, "p": y}, {"lat": "1", "p": "rad/s"}, name=f"known-tf-{seed}")
    return estimate_frequency_responses([rec], ["lat"], ["p"], band=(0.6, 40.0))  # 2 cycles of T/5


def test_known_function_flown_with_noise_is_recovered_within_its_bounds():
    """Every parameter within 3 calibrated Cramér–Rao bounds of the truth and within 15 % (measured:
    errors 0.1-5 %), the verdict trustworthy, J small (measured 1.3)."""
    fit = fit_transfer_function(_flown(1), FORM)
    assert fit.trustworthy and fit.cost < 10.0, fit.summary()
    acc = fit.accuracy
    for name, true in {**TRUTH, "tau": TRUTH["tau"] + ZOH_DELAY}.items():
        k = acc.index(name)
        err = fit.values[name] - true
        assert abs(err) <= 3 * acc.calibrated_cramer_rao[k], (name, fit.values[name], acc.calibrated_cramer_rao[k])
        assert abs(err) <= 0.15 * abs(true), name
    assert fit.delay == fit.values["tau"]


@pytest.mark.slow
def test_bounds_cover_the_truth_over_seeds_of_flown_data():
    """Coverage by Monte Carlo on the flown known function (8 seeds of input dither and output noise,
    responses by FRESPID, so neighbouring points are correlated as in flight data): per parameter at
    least 7 of 8 errors within 2 calibrated Cramér–Rao bounds (measured 8 of 8; largest 1.49 bounds,
    τ), and the bounds are not vacuous: the largest error over all parameters is at least half a bound.
    (On independent frequency-domain noise the calibrated bound, whose c = 2.9 accounts for correlated
    points, is conservative: 20 of 20 within one bound, the largest 0.73.)"""
    truth = {**TRUTH, "tau": TRUTH["tau"] + ZOH_DELAY}
    errors = {n: [] for n in truth}
    for seed in range(10, 18):
        fit = fit_transfer_function(_flown(seed), FORM)
        for n, true in truth.items():
            errors[n].append(abs(fit.values[n] - true) / fit.accuracy.calibrated_cramer_rao[fit.accuracy.index(n)])
    assert all(sum(e <= 2.0 for e in v) >= 7 for v in errors.values()), errors
    assert max(max(v) for v in errors.values()) >= 0.5, errors


def test_order_form_matches_the_expression_and_exports_to_python_control():
    """NAVFIT's 1/3 polynomial form with a free delay fits the same function: the same J, the same
    N, D and delay; ``to_control`` gives N/D (delay apart) and a Padé product; ``frequency_response``
    includes the delay exactly."""
    import control

    fr = _flown(2)
    fit = fit_transfer_function(fr, FORM)
    poly = fit_transfer_function(fr, order=(1, 3))
    assert poly.cost == pytest.approx(fit.cost, rel=1e-4)
    np.testing.assert_allclose(poly.denominator, fit.denominator, rtol=1e-3)
    np.testing.assert_allclose(poly.numerator, fit.numerator, rtol=1e-3)
    assert poly.delay == pytest.approx(fit.delay, rel=1e-3)
    tf = poly.to_control()
    assert isinstance(tf, control.TransferFunction) and tf.input_labels == ["lat"] and tf.output_labels == ["p"]
    w = np.array([1.0, 5.0, 20.0])
    rational = np.array([complex(tf(1j * x)) for x in w])
    np.testing.assert_allclose(poly.frequency_response(w), rational * np.exp(-1j * w * poly.delay), rtol=1e-12)
    pade = poly.to_control(pade_order=4)  # 4th-order Padé of a 30 ms delay: exact to 1e-6 below 20 rad/s
    np.testing.assert_allclose([complex(pade(1j * x)) for x in w], poly.frequency_response(w), rtol=1e-6)
    model = poly.to_model()  # a LinearModel with the exact delay on its input
    assert model.inputs == ("lat",) and model.outputs == ("p",) and model.delays == (poly.delay,)
    np.testing.assert_allclose(model.frequency_response(w)[0, 0], poly.frequency_response(w), rtol=1e-9)
    d = poly.to_dict()
    assert d["delay_s"] == pytest.approx(poly.delay) and d["trustworthy"] == poly.trustworthy


def test_a_parameter_the_data_do_not_determine_is_named_not_printed():
    """Two gains that only appear as their product (A·K): the Hessian is singular along A/K, so neither
    has a finite bound; the fit is NOT TRUSTWORTHY naming them, and prints 'not determined'."""
    fit = fit_transfer_function(_flown(3), f"A*{FORM}", n_starts=6)
    assert not fit.trustworthy
    assert any("no finite Cramér–Rao bound for A, K" in r for r in fit.reasons), fit.reasons
    assert fit.summary().count("not determined") >= 2
    assert fit.to_dict()["parameters"]["A"]["cramer_rao"] is None


def test_r50_13_state_roll_response_gives_the_models_own_mode():
    """p/δlat of the simulated R-50 flight test (13 states, pilot in the loop, 30 dB): a 1/3 form
    with a complex pair recovers the model's −2.67 ± 11.56j mode as ω_n within 3 % and ζ within 0.06
    (measured ω_n 11.66 against 11.86, ζ 0.183 against 0.225: the other twelve modes shift an
    equivalent system's pair a little), J ≤ 10 (measured 7.6), the truth's zero delay within 2 bounds."""
    from minirotor.flight.simulate import simulate_flight_test
    from minirotor.model import load_preset

    model = load_preset("r50-hover").model()
    fr = estimate_frequency_responses(simulate_flight_test(model, seed=1, axes=("lat",)), ["lat"], ["p"],
                                      band=(0.3, 40.0))
    fit = fit_transfer_function(fr, FORM)
    lam = min((m.eigenvalue for m in model.modes() if m.eigenvalue.imag > 0), key=lambda e: abs(abs(e) - 11.8))
    assert lam.real == pytest.approx(-2.667, abs=0.01)
    assert fit.values["w"] == pytest.approx(abs(lam), rel=0.03)
    assert fit.values["zeta"] == pytest.approx(-lam.real / abs(lam), abs=0.06)
    assert fit.cost <= 10.0 and fit.trustworthy
    k = fit.accuracy.index("tau")
    assert fit.values["tau"] <= 2 * fit.accuracy.calibrated_cramer_rao[k]


@pytest.mark.realdata
def test_real_tradheli_chirp_reproduces_the_grey_box_roll_model(real_data):
    """The TradHeli roll chirp over the example's 3-50 rad/s: the examples/tradheli_x8_roll.toml
    structure is p/lat = Lb·Blat·e^(−τs)/((s − Lp)(τ_f s + 1)); fitted as that transfer function it
    gives identify's numbers (tests/cli/test_identify_cli.py: J_ave 45.22, τ_f 0.0389 s, Lp +1.74 1/s)
    within 1 %, and the delay, which identify's reduction removes, at its bound 0: named."""
    from minirotor.flight.io import Column, ColumnMapping, read_csv

    path = real_data / "tradheli_x8_roll_mixer_chirp.csv"
    if not path.exists():
        pytest.skip(f"{path} not found")
    mapping = ColumnMapping({"time": Column(0, "s"), "lat": Column(1, "1"), "p": Column(2, "deg/s")},
                            header=False, resample="linear")
    fr = estimate_frequency_responses(read_csv(path, mapping=mapping), ["lat"], ["p"], band=(1.0, 60.0))
    fit = fit_transfer_function(fr, "K*exp(-tau*s)/((s-Lp)*(tau_f*s+1))", band=(3.0, 50.0))
    assert fit.cost == pytest.approx(45.22, rel=0.01)
    assert fit.values["tau_f"] == pytest.approx(0.0389, rel=0.01)
    assert fit.values["Lp"] == pytest.approx(1.74, rel=0.01)
    assert fit.at_bounds == ("tau",) and not fit.trustworthy and "tau stopped at a bound" in fit.reasons[0]
    fixed = fit_transfer_function(fr, "K*exp(-tau*s)/((s-Lp)*(tau_f*s+1))", band=(3.0, 50.0), fix={"tau": 0.0})
    assert fixed.trustworthy and fixed.values["tau_f"] == pytest.approx(0.0389, rel=0.01)


def test_bad_requests_are_named():
    fr = _flown(4)
    with pytest.raises(ArgumentError, match="either form= .* or order="):
        fit_transfer_function(fr)
    with pytest.raises(ArgumentError, match=r"start names \['q'\]"):
        fit_transfer_function(fr, FORM, start={"q": 1.0})
    with pytest.raises(ArgumentError, match="every parameter .* is fixed"):
        fit_transfer_function(fr, "K/(s+p)", fix={"K": 1.0, "p": 2.0})
    with pytest.raises(ArgumentError, match="expected 'output/input'"):
        fit_transfer_function(fr, FORM, pair="p")
    with pytest.raises(ArgumentError, match="numerator order exceeds"):
        fit_transfer_function(fr, order=(3, 2))
    with pytest.raises(ArgumentError, match=r"band \(0.01, 0.1\) rad/s must be .* within the data"):
        fit_transfer_function(fr, FORM, band=(0.01, 0.1))
    flat = FrequencyResponse(fr.omega, fr.H, np.full(fr.H.shape, 0.3), fr.random_error, fr.outputs, fr.inputs)
    with pytest.raises(IdentificationError, match="fewer than two trusted points"):
        fit_transfer_function(flat, FORM)
