"""Delay or servo lag (issue 19 item 2), and actuators through the fit and its Cramér–Rao bounds.

Mechanics on exact responses of the R-50 preset (coherence 1, no noise): the fit's Jacobian with
product entries against finite differences, a free first-order lag recovered exactly, the decision
adopting a lag that is there and refusing one that is not.  The acceptance numbers (independent flight
tests with and without servos) are ``validation/servo_study.py``'s, not these.
"""

import tomllib

import numpy as np
import pytest

from minirotor.ident.actuator import LAG_MIN, LAG_RULE, decide_lag, lag_start
from minirotor.ident.cost import cost_data
from minirotor.ident.fit import FitOptions, ModelResponse, fit_cost_data
from minirotor.ident.response import FrequencyResponse
from minirotor.model import LinearModel, Preset, load_preset
from minirotor.model.actuators import Actuator, actuator_parameters, add_actuator_parameters

OMEGA = np.geomspace(0.5, 40.0, 60)
PAIRS = (("p", "lat"), ("q", "lon"), ("ay", "lat"), ("ax", "lon"), ("r", "ped"), ("az", "col"), ("w", "col"))
DELAYS = {"tau_lat": 0.012, "tau_lon": 0.015, "tau_ped": 0.02, "tau_col": 0.015}


def _data(structure, parameters):
    model = LinearModel.from_parameters(structure, parameters)
    fr = FrequencyResponse.from_model(model, OMEGA, outputs=["p", "q", "ay", "ax", "r", "az", "w"],
                                      inputs=["lat", "lon", "ped", "col"])
    return cost_data([fr], pairs=PAIRS, n_points=30)


def _start(preset):
    free = [n for n in DELAYS]
    return preset.parameters.with_values(**DELAYS).bound("tau_lat", lower=0, upper=0.2).free(*free)


def test_jacobian_with_product_entries_is_exact():
    preset = load_preset("r50-hover")
    s = preset.structure.with_actuators({"lat": Actuator(omega="w_a", zeta="z_a"), "lon": Actuator(tau="t_a")})
    ps = add_actuator_parameters(_start(preset), actuator_parameters(s.actuators, omega=50.0, zeta=0.6, tau=0.03,
                                                                     free=True))
    ev = ModelResponse(s, ps, _data(s, ps))
    theta = ps.vector()
    r, jac = ev.jacobian(theta)
    for k, name in enumerate(ev.free):
        if name not in ("w_a", "z_a", "t_a", "Blat", "tau_lat"):
            continue
        h = 1e-6 * abs(theta[k])
        up, down = theta.copy(), theta.copy()
        up[k] += h
        down[k] -= h
        numeric = (ev.residuals(up) - ev.residuals(down)) / (2 * h)
        # central differences: relative error O(h²) ≈ 1e-12, round-off ≈ 1e-8 of the column
        np.testing.assert_allclose(jac[:, k], numeric, atol=1e-6 * np.abs(numeric).max(), err_msg=name)


def test_a_servo_lag_that_is_there_is_adopted_and_recovered():
    preset = load_preset("r50-hover")
    truth_s, truth_p = lag_start(preset.structure, preset.parameters.with_values(**DELAYS), preset.structure.inputs,
                                 tau=0.04)
    truth_p = truth_p.with_values(**DELAYS, tau_act_lat=0.04)
    data = _data(truth_s, truth_p)
    delay_fit = fit_cost_data(preset.structure, _start(preset), data, options=FitOptions(), warn=False)
    assert delay_fit.average_cost > 1.0  # the delays cannot stand for the lag (measured 4.8)
    decision = decide_lag(delay_fit, data, FitOptions())
    assert decision.adopted and decision.separable and decision.significant
    # exact data: the lag fit reaches the truth's neighbourhood (measured J_ave 0.0015, τ −0.2 %, where
    # least_squares' ftol stops on the flat valley of the lag against the delays): within 1 %
    assert decision.tau == pytest.approx(0.04, rel=0.01)
    assert decision.fit is not None and decision.fit.average_cost < 0.01
    # the delay-only fit put the lag into τ_f (measured 0.094 s against 0.046); the lag fit does not
    assert delay_fit.parameters.value("tau_f") > 1.5 * 0.046
    assert decision.fit.parameters.value("tau_f") == pytest.approx(0.046, rel=0.01)
    assert decision.evidence_pairs == ("r/ped", "az/col", "w/col")
    assert "servo lag kept" in decision.reason and decision.to_dict()["rule"] == LAG_RULE
    assert decision.fit.parameters["tau_act_lon"].tie == "tau_act_lat"  # one lag for every input
    # the written model carries its actuators (states, entries and the tied lag) and reads back the same
    written = decision.fit.to_preset(name="with-servos")
    again = Preset.from_dict(tomllib.loads(written.to_toml()))
    assert again.structure == written.structure and set(again.structure.actuators) == {"lat", "lon", "ped", "col"}
    assert again.parameters.value("tau_act_col") == pytest.approx(decision.tau, rel=1e-12)


def test_no_lag_where_there_is_none():
    preset = load_preset("r50-hover")
    truth = preset.parameters.with_values(**DELAYS)
    data = _data(preset.structure, truth)
    delay_fit = fit_cost_data(preset.structure, _start(preset), data, options=FitOptions(), warn=False)
    decision = decide_lag(delay_fit, data, FitOptions())
    assert not decision.adopted
    assert decision.tau == pytest.approx(LAG_MIN, abs=2e-4)  # the lag fit goes to its lower bound


def test_no_collective_or_pedal_pair_no_decision():
    preset = load_preset("r50-hover")
    truth = preset.parameters.with_values(**DELAYS)
    model = LinearModel.from_parameters(preset.structure, truth)
    fr = FrequencyResponse.from_model(model, OMEGA, outputs=["p", "q"], inputs=["lat", "lon"])
    data = cost_data([fr], pairs=(("p", "lat"), ("q", "lon")), n_points=30)
    start = preset.parameters.with_values(**DELAYS).free("tau_lat", "tau_lon")
    delay_fit = fit_cost_data(preset.structure, start, data, options=FitOptions(), warn=False)
    decision = decide_lag(delay_fit, data, FitOptions())
    assert not decision.adopted and decision.fit is None and "no collective or pedal pair" in decision.reason


def test_the_pipeline_reports_a_lag_it_cannot_separate_and_distrusts_the_fit():
    # exact responses with a 30 ms servo, five pairs: the lag is significant (F ≫ F_crit) but its CR is
    # 24 % of it (measured), above the 20 % guideline: not separable, so the delay-only model stays and the
    # verdict says NOT TRUSTWORTHY with the reason; --json carries the decision
    from minirotor.ident.pipeline import PipelineOptions, identify

    preset = load_preset("r50-hover")
    truth_s, truth_p = lag_start(preset.structure, preset.parameters.with_values(**DELAYS), preset.structure.inputs,
                                 tau=0.03)
    truth_p = truth_p.with_values(**DELAYS, tau_act_lat=0.03)
    model = LinearModel.from_parameters(truth_s, truth_p)
    fr = FrequencyResponse.from_model(model, OMEGA, outputs=["p", "q", "r", "az", "w"],
                                      inputs=["lat", "lon", "ped", "col"])
    pairs = (("p", "lat"), ("q", "lon"), ("r", "ped"), ("az", "col"), ("w", "col"))
    options = PipelineOptions(far_start=False, reduce=False, omega_min=0.5, pairs=pairs)
    result = identify([fr], preset.structure, preset.parameters.with_values(**DELAYS), options=options)
    lag = result.to_dict()["servo_lag"]
    assert lag["significant"] and not lag["separable"] and not lag["adopted"]
    assert lag["f_statistic"] > 100 * lag["f_critical"] and lag["dof"][0] == 1
    assert 100 * lag["tau_act_cramer_rao"] / lag["tau_act"] > 20.0
    assert not result.trustworthy and any("NOT separable" in r for r in result.reasons)
    assert not result.fit.structure.actuators  # the delay-only model is the one returned
    off = identify([fr], preset.structure, preset.parameters.with_values(**DELAYS),
                   options=PipelineOptions(far_start=False, reduce=False, omega_min=0.5, pairs=pairs, servo_lag=False))
    assert off.lag is None and off.to_dict()["servo_lag"] is None
