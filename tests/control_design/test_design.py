"""The per-axis design on the seed's unstable hover models, checked coupled (issue 20 items 3-5).

R-50 and X-Cell (seed Table 1; open-loop unstable in hover) with ArduPilot's heli controller and PX4's:
every hard constraint of DesignSpec met on the loop broken at each actuator with every loop of every axis
closed on the 13-state model, the closed loop's eigenvalues inside the unit circle, gains inside the
firmware's ranges.  The mixer gains are stated (the presets' inputs are fractions of full deflection, not
the firmware's normalised output): 5 for the R-50 (its rate sensitivity with the bar, 0.52 rad/s per
unit at 1 rad/s, needs FF = 1.9 per unit of output otherwise, outside FF's range 0.05-0.5), 2 for the
X-Cell.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import minirotor as mr
from minirotor.control import DesignSpec, ParameterCovariance, design_controller, robust_margins
from minirotor.control.design import constraint_values
from minirotor.errors import ArgumentError, DesignError

CASES = {("r50-hover", "ardupilot-heli"): 5.0, ("xcell-hover", "ardupilot-heli"): 2.0,
         ("r50-hover", "px4"): 5.0}


@pytest.fixture(scope="module")
def designs():
    return {key: design_controller(mr.load_preset(key[0]).model(), target=key[1], mixer_gain=k)
            for key, k in CASES.items()}


@pytest.mark.parametrize("key", list(CASES))
def test_unstable_presets_get_designs_meeting_every_constraint(designs, key):
    d = designs[key]
    assert max(m.eigenvalue.real for m in mr.load_preset(key[0]).model().modes()) > 0  # open loop unstable
    assert d.feasible, d.nominal_violations
    assert d.coupled.stable
    assert d.coupled.evaluation.spectral_radius < 1.0
    spec = DesignSpec()
    for axis, ev in d.coupled.evaluation.axes.items():
        m = ev.coupled
        assert abs(m.gain_margin_db) >= spec.gain_margin_db
        assert math.degrees(m.phase_margin) >= spec.phase_margin_deg
        assert m.disk_margin >= spec.disk_margin
        assert m.delay_margin >= 2 * d.plant.dt
        assert m.sensitivity_peak_db <= spec.sensitivity_peak_db
        g = d.controller.gains[axis].to_dict()
        for name, (lo, hi) in d.controller.ranges.items():
            if name in g and name in ("P", "I", "D", "ANG_P", "ATT_P"):
                assert lo - 1e-12 <= g[name] <= hi + 1e-12, (axis, name, g[name])
    # loop-at-a-time margins bound the simultaneous disk margin from above (the simultaneous bound is taken
    # on the 600-point grid, the loop-at-a-time margin at its refined peak: 0.1 % covers the grid spacing)
    loop_at_a_time = min(e.coupled.disk_margin for e in d.coupled.evaluation.axes.values())
    assert 0.5 <= d.coupled.simultaneous_disk_margin <= loop_at_a_time * 1.001


def test_feed_forward_is_the_inverse_quasi_steady_rate_gain(designs):
    d = designs[("r50-hover", "ardupilot-heli")]
    roll = d.axes["roll"]
    assert d.controller.gains["roll"].FF == pytest.approx(1.0 / roll.quasi_steady_gain, rel=1e-12)
    # |G_qs| per unit output = mixer gain x the residualised model's plateau (>= its 1 rad/s value 0.519)
    assert roll.quasi_steady_gain / 5.0 >= 0.519 * 0.99


def test_impossible_spec_names_what_binds_and_refuses(designs):
    model = mr.load_preset("xcell-hover").model()
    d = design_controller(model, target="ardupilot-heli", mixer_gain=2.0, axes=("roll",),
                          spec=DesignSpec(phase_margin_deg=89.0, gain_margin_db=30.0))
    assert not d.feasible
    bad = d.nominal_violations
    assert any("phase margin" in k or "gain margin" in k for k in bad)
    assert all(v > 0 for v in bad.values())
    with pytest.raises(DesignError, match="short by"):
        d.require()


def test_constraint_values_are_margin_minus_bound(designs):
    d = designs[("xcell-hover", "ardupilot-heli")]
    ev = d.coupled.evaluation
    cons = constraint_values(ev, "roll", DesignSpec(), d.plant.dt)
    m = ev.axes["roll"].coupled
    assert cons["phase margin [deg]"] == pytest.approx(math.degrees(m.phase_margin) - 45.0)
    assert cons["disk margin"] == pytest.approx(m.disk_margin - 0.5)


def test_mixer_gain_is_required_and_checked():
    model = mr.load_preset("r50-hover").model()
    with pytest.raises(ArgumentError, match="mixer gain"):
        design_controller(model, target="ardupilot-heli", mixer_gain=0.0)
    with pytest.raises(ArgumentError, match="mixer gain missing"):
        design_controller(model, target="ardupilot-heli", mixer_gain={"lat": 1.0})


def _covariance(preset, percent: float) -> ParameterCovariance:
    names = ("Lb", "Ma", "tau_f", "tau_s", "Ab", "Ba", "Blat", "Alon", "Clon", "Dlat")
    vals = np.array([preset.parameters.value(n) for n in names])
    return ParameterCovariance(names, vals, np.diag((percent / 100 * vals) ** 2))


def test_robust_draws_are_bit_identical_with_an_executor(designs):
    from concurrent.futures import ThreadPoolExecutor

    preset = mr.load_preset("r50-hover")
    d = designs[("r50-hover", "ardupilot-heli")]
    spec = DesignSpec(draws=24, seed=7)
    args = (preset.structure, preset.parameters, _covariance(preset, 5.0), d.controller)
    a = robust_margins(*args, mixer_gain=5.0, spec=spec)
    with ThreadPoolExecutor(max_workers=2) as ex:
        b = robust_margins(*args, mixer_gain=5.0, spec=spec, executor=ex)
    for axis in a.values:
        for k, v in a.values[axis].items():
            assert np.array_equal(v, b.values[axis][k])
    assert a.worst == b.worst and a.percentile5 == b.percentile5
    c = robust_margins(*args, mixer_gain=5.0, spec=DesignSpec(draws=24, seed=8))
    assert not np.array_equal(a.values["roll"]["phase_margin_deg"], c.values["roll"]["phase_margin_deg"])
    # the worst case is no better than the 5th percentile, which is no better than the nominal
    nominal = math.degrees(d.coupled.evaluation.axes["roll"].coupled.phase_margin)
    assert a.worst["roll"]["phase_margin_deg"] <= a.percentile5["roll"]["phase_margin_deg"] <= nominal + 1.0


def test_robust_worst_case_over_256_draws_keeps_40_deg_and_5_db(designs):
    preset = mr.load_preset("r50-hover")
    d = designs[("r50-hover", "ardupilot-heli")]
    r = robust_margins(preset.structure, preset.parameters, _covariance(preset, 5.0), d.controller, mixer_gain=5.0,
                       spec=DesignSpec())
    assert r.draws == 256 and r.failed == 0 and r.unstable == 0
    for axis, w in r.worst.items():
        assert w["phase_margin_deg"] >= 40.0, axis
        assert w["gain_margin_db"] >= 5.0, axis


@pytest.mark.slow
def test_robust_shortfall_re_designs_then_refuses():
    """30 % uncertainty on the rotor parameters: the first robust check misses 40 deg / 5 dB, the design is
    re-run with the nominal bounds raised by the shortfall (docs/control.md §9), and when the worst case
    still misses (some draws are unstable) the design is refused, naming the shortfalls."""
    preset = mr.load_preset("r50-hover")
    names = ("Lb", "Ma", "tau_f", "Blat", "Alon")
    vals = np.array([preset.parameters.value(n) for n in names])
    cov = ParameterCovariance(names, vals, np.diag((0.3 * vals) ** 2))
    d = design_controller(preset.model(), target="ardupilot-heli", mixer_gain=5.0,
                          uncertainty=(preset.structure, preset.parameters, cov))
    assert any(n.startswith("robust worst case short") and "re-designed" in n for n in d.notes)
    assert not d.feasible
    assert d.robust is not None and d.robust_violations
    assert all(v > 0 for v in d.robust_violations.values())
    with pytest.raises(DesignError, match="robust"):
        d.require()
