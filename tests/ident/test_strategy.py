"""robust_fit (ident/strategy.py): reaches from the R-50 preset the minimum a plain fit misses, and gives
the same result, bit for bit, for a seed whatever the executor.

The vehicle is number 11 of ``validation/random_vehicles.py``: the X-Cell preset with every Table 1
angular parameter scaled (A_lon is 19× the R-50's, B_lat 6×), 40 ms transport delay, pilot, 30 dB
noise.  Measured: the plain fit from ``r50-hover`` ends at J_ave 162 (500 evaluations); the fit started
at the truth ends at J_ave 1.76; robust_fit reaches 1.76 as well.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from minirotor.ident.fit import fit_cost_data
from minirotor.ident.strategy import ANGULAR_PAIRS, robust_fit


@pytest.fixture(scope="module")
def vehicle11(random_vehicles):
    rv = random_vehicles
    vehicle = rv.draw_vehicle(11)
    fr = rv.fly(vehicle, seed=12)
    structure, start = rv.identification_start()
    options, data = rv.fit_data(structure, fr)
    at_truth = fit_cost_data(structure, start.with_values(**{n: vehicle.truth.value(n) for n in start.free_names}),
                             data, options=options, warn=False)
    return rv, vehicle, structure, start, options, data, at_truth


@pytest.mark.slow
def test_reaches_the_minimum_that_the_plain_fit_misses(vehicle11):
    rv, vehicle, structure, start, options, data, at_truth = vehicle11
    plain = fit_cost_data(structure, start, data, options=options, warn=False)
    assert plain.average_cost > 20 * at_truth.average_cost  # measured 162 against 1.76
    lines = []
    fit = robust_fit(structure, data, start, options=options, progress=lines.append)
    # the same minimum: J_ave within 0.1 % and every free parameter within 1 % (or 1e-4 absolute)
    assert fit.average_cost == pytest.approx(at_truth.average_cost, rel=1e-3)
    a, b = fit.parameters.vector(), at_truth.parameters.vector()
    off = np.abs(a - b) > 0.01 * np.abs(b) + 1e-4
    assert not off.any(), np.array(start.free_names)[off]
    # the identified delays are the transport delay (40 ms), each within 2 ms
    for d in rv.DELAYS:
        assert fit.parameters.value(d) == pytest.approx(vehicle.delay, abs=0.002)
    # bookkeeping: the given start, every evaluation counted, one J_ave per probe, one line per stage
    # (q/lat is not coherent over an octave above 0.6 rad/s for this vehicle: 3 angular pairs)
    assert fit.start is start
    assert fit.n_evaluations > 8 * 10 and fit.start_costs.size >= 2
    assert fit.average_cost <= np.min(fit.start_costs) * (1 + 1e-12)  # the continuation only goes down
    n_angular = sum((p.output, p.input) in ANGULAR_PAIRS and np.sum(p.omega >= 2.0) >= 2 for p in data.pairs)
    stage = [s for s in lines if s.startswith("stage 1")]
    assert stage and stage[0].startswith(f"stage 1: {n_angular} angular pairs, 20 parameters, 8 starts")
    assert any(s.startswith("probes") for s in lines)
    # a line as each start and each probe ends, so that the first stage is never silent for long
    assert sum(s.startswith("  start ") for s in lines) == 8
    assert sum(s.startswith("  probe ") for s in lines) == fit.start_costs.size


@pytest.mark.slow
def test_same_seed_same_result_whatever_the_executor(vehicle11):
    _, _, structure, start, options, data, _ = vehicle11
    serial = robust_fit(structure, data, start, options=options, seed=3)
    with ThreadPoolExecutor(2) as pool:
        threaded = robust_fit(structure, data, start, options=options, seed=3, executor=pool)
    assert np.array_equal(serial.parameters.vector(), threaded.parameters.vector())
    assert np.array_equal(serial.pair_costs, threaded.pair_costs)
    assert np.array_equal(serial.start_costs, threaded.start_costs)
    assert serial.n_evaluations == threaded.n_evaluations


@pytest.mark.slow
def test_without_an_angular_pair_it_is_the_plain_fit(vehicle11):
    # only yaw and heave pairs: no first stage, one probe from the start, continued to convergence
    _, _, structure, start, options, data, _ = vehicle11
    from minirotor.ident.cost import CostData

    sub = CostData(tuple(p for p in data.pairs if (p.output, p.input) in (("r", "ped"), ("az", "col"))))
    assert sub.n_pairs == 2 and not {(p.output, p.input) for p in sub.pairs} & set(ANGULAR_PAIRS)
    lines = []
    fit = robust_fit(structure, sub, start, options=options, progress=lines.append)
    plain = fit_cost_data(structure, start, sub, options=options, warn=False)
    assert fit.start_costs.size == 1 and not any(s.startswith("stage 1") for s in lines)
    assert fit.average_cost == pytest.approx(plain.average_cost, rel=1e-3)
