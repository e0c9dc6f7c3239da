"""minirotor.ident.pipeline.identify end to end on a simulated roll-axis flight test with a delay.

The truth is examples/r50_roll.toml (the R-50's roll axis) with an equivalent input delay of 30 ms
(tau_lat, 3 samples at 100 Hz) added after the actuator; two lateral sweeps (96 s, 106 s) flown by
the simulated pilot, 30 dB SNR (minirotor.flight.simulate).  The start is the example file itself,
tau_lat fixed at 0, as every preset has it.  Measured: J_ave 1.05 over v/lat, p/lat, ay/lat with the
delay freed, tau_lat = 29.6 ms ± 2.6 ms (CR); pinned at 0, J_ave 67.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from minirotor.cli import main
from minirotor.errors import ConvergenceWarning
from minirotor.flight.simulate import simulate_flight_test
from minirotor.ident.fit import FitOptions
from minirotor.ident.pipeline import DELAY_MAX, PipelineOptions, identify
from minirotor.model import LinearModel, Preset

ROLL = Path(__file__).resolve().parents[2] / "examples" / "r50_roll.toml"
TRUE_DELAY = 0.03
BAND = (0.5, 40.0)  # the estimate's grid: above 2 periods of the 40 s window (no WindowWarning)


@pytest.fixture(scope="module")
def roll():
    preset = Preset.from_file(ROLL)
    truth = preset.parameters.with_values(tau_lat=TRUE_DELAY)
    model = LinearModel.from_parameters(preset.structure, truth)
    records = simulate_flight_test(model, axes=("lat",), sweeps_per_axis=2, seed=3)
    free = identify(records, preset.structure, preset.parameters, options=PipelineOptions(band=BAND))
    return preset, truth, records, free


def test_delay_is_freed_and_recovered(roll):
    preset, truth, _, result = roll
    assert preset.parameters["tau_lat"].free is False and result.freed_delays == ("tau_lat",)
    assert result.trustworthy and result.converged and result.reasons == ()
    fit = result.fit
    acc = fit.accuracy
    i = acc.index("tau_lat")
    tau, cr = fit.parameters.value("tau_lat"), float(acc.cramer_rao[i])
    # within 3 CR bounds (measured 0.15) and 3 ms (a tenth of the delay) of the truth
    assert abs(tau - TRUE_DELAY) <= 3 * cr and abs(tau - TRUE_DELAY) < 0.003
    assert fit.parameters["tau_lat"].lower == 0.0 and fit.parameters["tau_lat"].upper == DELAY_MAX
    # the rotor parameters come out right too: within 3 CR bounds (measured at most 0.4)
    for name in ("Lb", "tau_f", "Blat", "tau_s"):
        k = acc.index(name)
        assert abs(fit.parameters.value(name) - truth.value(name)) <= 3 * acc.cramer_rao[k], name
    assert fit.average_cost < 2.0  # measured 1.05
    # the selection: phi left out (phi = p/s), v, p, ay fitted from 5 periods of the 40 s window
    assert set(result.selection.pairs) == {("v", "lat"), ("p", "lat"), ("ay", "lat")}
    assert "not independent" in result.selection.excluded[("phi", "lat")]
    assert result.omega_min == pytest.approx(0.778, rel=0.01)


def test_pinned_delay_stays_fixed_and_costs_the_fit(roll):
    preset, _, records, free = roll
    pinned = identify(records, preset.structure, preset.parameters,
                      options=PipelineOptions(band=BAND, pinned=("tau_lat",), reduce=False))
    assert pinned.freed_delays == () and pinned.fit.parameters.value("tau_lat") == 0.0
    # 30 ms unmodelled is 65° of phase at 38 rad/s: measured J_ave 67 against 1.05
    assert pinned.fit.average_cost > 20 * free.fit.average_cost


def test_out_of_evaluations_warns_is_untrustworthy_and_is_not_reduced(roll):
    preset, _, records, _ = roll
    options = PipelineOptions(band=BAND, fit=FitOptions(max_evaluations=2))
    # robust_fit: every least_squares call is limited to 2 evaluations; the message counts them all
    with pytest.warns(ConvergenceWarning, match=r"stopped after \d+ evaluations without meeting"):
        result = identify(records, preset.structure, preset.parameters, options=options)
    assert not result.converged and not result.trustworthy
    assert "did not converge" in result.reasons[0] and "--max-evaluations" in result.reasons[0]
    assert result.fit.reduction == () and "reduction skipped" in result.reduction_note
    assert result.summary().splitlines()[2].startswith("    NOT TRUSTWORTHY: did NOT converge")
    data = result.to_dict()
    assert data["trustworthy"] is False and data["converged"] is False
    assert [w["category"] for w in data["warnings"]] == ["ConvergenceWarning"]
    # asked for, the reduction runs anyway
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        anyway = identify(records, preset.structure, preset.parameters,
                          options=PipelineOptions(band=BAND, fit=FitOptions(max_evaluations=2), reduce_anyway=True))
    assert anyway.reduction_note == "" and anyway.fit.reduction


def test_cli_pairs_fix_and_max_evaluations(roll, tmp_path, capsys):
    preset, _, _, free = roll
    path = free.responses[0].to_csv(tmp_path / "roll.csv")
    base = ["identify", str(path), "--responses", "--start", str(ROLL), "--json"]
    assert main([*base, "--pairs", "p/lat", "--fix", "tau_lat=0", "--no-reduce"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert list(data["selection"]["fitted"]) == ["p/lat"] and data["freed_delays"] == []
    assert data["selection"]["excluded"]["ay/lat"] == "not among the pairs chosen by hand"
    assert data["fixed"]["tau_lat"] == 0.0
    # as a user runs it (a subprocess: pytest would capture the warning before the CLI prints it)
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2] / "src")}
    run = subprocess.run([sys.executable, "-c", "from minirotor.cli import entry_point; entry_point()", *base,
                          "--max-evaluations", "2"], capture_output=True, text=True, env=env, check=False)
    assert run.returncode == 0  # a failed fit is a result: exit 0
    data = json.loads(run.stdout)
    assert data["trustworthy"] is False and data["converged"] is False and data["reduction"] == []
    assert "minirotor identify: warning: ConvergenceWarning: least_squares stopped after " in run.stderr
    assert "NOT converged: J_ave" in run.stderr and "\nconverged" not in run.stderr


def test_cli_bad_pairs_and_evaluations_are_usage_errors(roll, tmp_path, capsys):
    _, _, _, free = roll
    path = free.responses[0].to_csv(tmp_path / "roll.csv")
    base = ["identify", str(path), "--responses", "--start", str(ROLL), "--no-reduce"]
    for extra, words in ((["--pairs", "plat"], ["'plat'", "OUT/IN"]),
                         (["--pairs", "zz/lat"], ["zz/lat", "not pairs of the responses"]),
                         (["--max-evaluations", "0"], ["--max-evaluations 0", "positive"])):
        assert main([*base, *extra]) == 2, extra
        err = capsys.readouterr().err.strip().splitlines()[-1]
        assert err.startswith("minirotor identify: error: ") and all(w in err for w in words), err


def test_parameter_held_by_its_bound_is_a_reason(roll):
    preset, _, records, _ = roll
    start = preset.parameters.with_values(tau_f=0.035).bound("tau_f", lower=0.0, upper=0.04)  # truth 0.046
    result = identify(records, preset.structure, start, options=PipelineOptions(band=BAND, reduce=False))
    assert result.fit.parameters.value("tau_f") == pytest.approx(0.04, rel=1e-9)
    assert not result.trustworthy and any(r.startswith("stopped at a bound: tau_f = 0.04") for r in result.reasons)


def test_an_input_that_does_not_move_is_left_out_of_the_conditioning_with_a_warning():
    # pipeline.INPUT_RMS_MIN: conditioning on an input recorded at 1e-5 of the cyclic's rms divides by
    # its near-zero auto-spectrum (a hostile-user audit: two sweeps fitted at J_ave 1.4e6); it is left
    # out, by name, when the user did not name the inputs, and kept when they did
    from minirotor.errors import PoorConditioningWarning
    from minirotor.flight.record import FlightRecord
    from minirotor.ident.pipeline import INPUT_RMS_MIN, _moving_inputs

    t = np.arange(0, 10, 0.01)
    rng = np.random.default_rng(0)
    rec = FlightRecord(t, {"lat": 0.05 * np.sin(t), "lon": 0.02 * rng.standard_normal(t.size),
                           "ped": 0.4 * INPUT_RMS_MIN * 0.05 * rng.standard_normal(t.size) + 3.0,
                           "col": 0.01 * np.cos(3 * t), "p": np.sin(t)})
    with pytest.warns(PoorConditioningWarning, match=r"left out of the conditioning: ped \(rms .*of lat's\)"):
        kept = _moving_inputs([rec], ("lat", "lon", "ped", "col"))
    assert kept == ("lat", "lon", "col")  # the constant offset of ped (3.0) does not count as motion
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _moving_inputs([rec], ("lat", "lon", "col")) == ("lat", "lon", "col")


def test_a_fit_still_falling_at_its_limit_is_told_to_raise_it(roll):
    # issue 18 item 7: the limit advice only while the cost still falls (measured from this start with
    # 20 evaluations of one plain fit: J_ave 4.94 -> 3.67 over the last 10, against 1.05 at the minimum);
    # the far-start case, where it had stopped, is the X-Cell start (test_r50_identification.py)
    preset, _, records, _ = roll
    start = preset.parameters.with_values(Lb=80.0, tau_f=0.1, Bd=0.3)
    options = PipelineOptions(band=BAND, far_start=False, fit=FitOptions(max_evaluations=20))
    with pytest.warns(ConvergenceWarning, match="the cost was still falling"):
        result = identify(records, preset.structure, start, options=options)
    assert not result.converged and result.fit.cost_trace.size == 20
    reason = result.reasons[0]
    assert "the cost was still falling (J_ave " in reason and reason.endswith("raise --max-evaluations "
                                                                              "(FitOptions.max_evaluations)")
    assert "scale" not in reason
