"""A fit-tf result as the design's plant (issue 20 item 9): ``minirotor fit-tf ... -o tf.json`` then
``minirotor design tf.json``.

The simulated R-50 roll sweeps (13 states, 30 dB, seed 1; the recipe of tests/ident/test_tffit.py) give
p/δlat; the 1/3 form with a free delay is fitted over the coherent band and designed on.  Against the
true 13-state model (seed Table 1 R-50 in hover, every axis flown):

* the crossover target (from the bare-airframe −135° frequency) agrees within 3 % (measured 1 %): the fit
  matches the truth within 0.4 dB and 3° over 11–14 rad/s (asserted below), so the −135° point moves
  little;
* the gains designed on the fit, closed on the true model with the other axes at their defaults (as the
  true design has them), meet every hard constraint of the specification and the closed loop is stable:
  the fit's design is a design for the vehicle;
* the margins the fit predicts for its gains match those the truth has for the same gains: crossover
  within 3 % (measured 0.1 %), phase margin within 5° (measured 3.7°: the fit's ≤ 3° phase error about
  the crossover plus the pitch and yaw loops the single pair does not see), disk margin within 0.05
  (measured 0.004); the fit's gain margin lies at 61 rad/s, beyond the fitted band (the design's notes
  say it is extrapolated), the truth's phase crossing there within 15 % (measured 67 rad/s), while the
  truth's smallest |gain margin| is a lower one at 0.27 rad/s, below the band, from the hover's slow
  modes that no fit over the band can see.

Designing on the truth gives other gains (the search trades P against D and ANG_P at the same crossover:
the design is not unique), so the margins are compared for the same gains, not between two designs.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from minirotor.cli import main
from minirotor.control import design_controller
from minirotor.control.coupled import coupled_check
from minirotor.control.design import constraint_values, violations
from minirotor.control.evaluate import design_grid
from minirotor.control.tfplant import read_tf_plant, transfer_function_model
from minirotor.errors import ArgumentError, DesignError
from minirotor.ident.tfexpr import Expression

FORM = "K*exp(-tau*s)*(s+z)/((s+p)*(s^2+2*zeta*w*s+w^2))"
MIXER = 5.0  # the R-50's inputs per unit of normalised output (tests/control_design/test_design.py)


def test_the_state_space_is_the_transfer_function():
    values = {"K": 284.5, "tau": 0.0125, "z": 5.9, "p": 23.1, "zeta": 0.18, "w": 11.7}
    num, den, tau = Expression(FORM).rational(values)
    model = transfer_function_model(num, den, tau, "p", "lat")
    w = np.geomspace(0.1, 200.0, 50)
    H = model.frequency_response(w)[0, 0]  # LinearModel's response includes its input delay
    ref = Expression(FORM).evaluate(1j * w, values)[0]
    assert np.max(np.abs(H / ref - 1.0)) < 1e-12  # the same rational function; the delay exact
    assert model.delays == (0.0125,) and model.inputs == ("lat",) and model.outputs == ("p",)


def test_bad_fits_are_refused_by_name(tmp_path):
    with pytest.raises(ArgumentError, match="strictly proper"):
        transfer_function_model([1.0, 2.0], [1.0, 3.0], 0.0, "p", "lat")
    base = {"pair": "p/lat", "numerator": [100.0], "denominator": [1.0, 4.0, 100.0], "delay_s": 0.01,
            "trustworthy": True, "band_rad_s": [0.5, 30.0]}
    for change, error, text in (({"pair": "phi/lat"}, ArgumentError, "rate per actuator"),
                                ({"trustworthy": False, "untrustworthy_because": ["J = 250 > 100"]}, DesignError,
                                 "J = 250"),
                                ({"numerator": "x"}, ArgumentError, "not a fit-tf result")):
        path = tmp_path / "tf.json"
        path.write_text(json.dumps({**base, **change}))
        with pytest.raises(error, match=text):
            read_tf_plant(str(path))
    path.write_text(json.dumps(base))
    assert main(["design", str(path), "--target", "px4", "--mixer-gain", "1", "--covariance", "c.json",
                 "-o", str(tmp_path / "o")]) == 2  # a covariance needs a model of the vehicle


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    from minirotor.flight.simulate import simulate_flight_test
    from minirotor.ident.frespid import estimate_frequency_responses
    from minirotor.model import load_preset

    model = load_preset("r50-hover").model()
    folder = tmp_path_factory.mktemp("tfplant")
    fr = estimate_frequency_responses(simulate_flight_test(model, seed=1, axes=("lat",)), ["lat"], ["p"],
                                      band=(0.3, 40.0))
    csv = fr.to_csv(folder / "fr.csv", units={"p": "rad/s", "lat": "1"})
    assert main(["fit-tf", str(csv), "--pair", "p/lat", "--form", FORM, "-o", str(folder / "tf.json"),
                 "--quiet"]) == 0
    assert main(["design", str(folder / "tf.json"), "--target", "ardupilot-heli", "--mixer-gain", str(MIXER),
                 "-o", str(folder / "out"), "--quiet"]) == 0
    result = json.loads((folder / "out" / "design.json").read_text())
    return model, read_tf_plant(str(folder / "tf.json")), result, folder


def test_design_on_the_fit_is_a_design_for_the_vehicle(flown):
    model, tfp, result, folder = flown
    assert result["feasible"] and list(result["axes"]) == ["roll"]
    assert (folder / "out" / "design.param").exists()
    assert any("outside the fitted band" in n and "gain margin" in n for n in result["notes"])
    fit_design = design_controller(tfp.model, target="ardupilot-heli", mixer_gain=MIXER, axes=["roll"])
    assert fit_design.controller.gains["roll"].to_dict() == pytest.approx(result["controller"]["gains"]["roll"],
                                                                         rel=1e-12)
    true_design = design_controller(model, target="ardupilot-heli", mixer_gain=MIXER, axes=["roll"])
    assert fit_design.axes["roll"].crossover_target == pytest.approx(true_design.axes["roll"].crossover_target,
                                                                      rel=0.03)
    # the fit's gains on the true 13-state model, every axis flown (pitch and yaw at their defaults)
    controller = true_design.controller.with_gains("roll", fit_design.controller.gains["roll"])
    truth = coupled_check(true_design.plant, controller, design_grid(true_design.plant.dt, 600))
    assert truth.stable
    assert not violations(constraint_values(truth.evaluation, "roll", fit_design.spec, true_design.plant.dt))
    predicted, actual = fit_design.coupled.evaluation.axes["roll"].coupled, truth.evaluation.axes["roll"].coupled
    assert predicted.crossover == pytest.approx(actual.crossover, rel=0.03)
    assert math.degrees(predicted.phase_margin) == pytest.approx(math.degrees(actual.phase_margin), abs=5.0)
    assert predicted.disk_margin == pytest.approx(actual.disk_margin, abs=0.05)
    # gain margins: the fit's is above the crossover, beyond its band (extrapolated, so noted); the truth's
    # smallest is a *lower* margin below the fitted band, from the hover's slow modes the band excludes
    band = tfp.fit["band_rad_s"]
    assert predicted.gain_margin_frequency > band[1] and predicted.gain_margin_db > 6.0
    assert actual.gain_margin_frequency < band[0] and actual.gain_margin_db < -6.0
    upper = min(actual.phase_crossings, key=lambda w: abs(math.log(w / predicted.gain_margin_frequency)))
    assert upper == pytest.approx(predicted.gain_margin_frequency, rel=0.15)
    # the fit's error where it matters: within 0.4 dB and 3 deg of the truth about the crossover
    w = np.array([0.9, 1.0, 1.1]) * actual.crossover
    ratio = tfp.model.frequency_response(w)[0, 0] / \
        model.frequency_response(w, outputs=["p"], inputs=["lat"])[0, 0]
    assert np.max(np.abs(20 * np.log10(np.abs(ratio)))) < 0.4
    assert np.max(np.abs(np.degrees(np.angle(ratio)))) < 3.0
