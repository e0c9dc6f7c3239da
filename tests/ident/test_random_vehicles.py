"""Three vehicles of the random test set (``validation/random_vehicles.py``, issue 13), identified by
the default pipeline (``pipeline.identify``: trusted band, selection, free delays, reduction) with
robust_fit as DERIVID, from the R-50 preset.

Tolerances, as the issue states them: the ten angular parameters the flight test excites (L_b, M_a,
τ_f, τ_s, A_c, B_d, A_lon, B_lat, C_lon, D_lat) within 10 % of the truth and within 3 calibrated
Cramér–Rao bounds (``Accuracy.calibrated_cramer_rao``), or else flagged by the fit's own guidelines
on J or on one of those ten parameters, or not trusted by the pipeline.  Measured: vehicle 0
(R-50-like) worst error +1.0 % (τ_f); vehicle 3 (X-Cell-like, A_lon 10× the R-50's), which the plain
fit misses (D_lat off by orders of magnitude, flagged), worst −4.6 % (D_lat); vehicle 9 (X-Cell-like),
whose C_lon the reduction removes: NOT TRUSTWORTHY (the removal moved A_lon by 3.2 of its new bounds),
flagged, not wrong.
"""

from __future__ import annotations

import pytest


@pytest.mark.slow
@pytest.mark.parametrize("index, expected", [(0, "ok"), (3, "ok"), (9, "flagged")])
def test_random_vehicle_is_recovered_or_flagged(index, expected, random_vehicles):
    rv = random_vehicles
    vehicle, result, _ = rv.run_vehicle(index)
    fit = result.fit
    assert vehicle.unstable  # the slow mode of the drawn vehicle is unstable, as in both presets
    a = rv.assess(fit, vehicle.truth, reasons=result.reasons)
    assert a.verdict == expected, (a.errors_percent, a.errors_cr, a.relevant_failures)
    if expected == "ok":
        assert max(abs(e) for e in a.errors_percent.values()) <= 10.0
        assert max(a.errors_cr.values()) <= 3.0
        # the four input delays are the transport delay, within 2 ms
        for d in rv.DELAYS:
            assert fit.parameters.value(d) == pytest.approx(vehicle.delay, abs=0.002)
    else:
        assert a.relevant_failures and fit.average_cost < 1.0  # the global minimum (J_ave 0.18), flagged by CR


@pytest.mark.slow
def test_a_model_the_data_cannot_separate_is_not_trusted_after_the_reduction(random_vehicles):
    # Vehicle 9 (X-Cell-like, flap and bar lags 0.096 s and 0.12 s): the full fit leaves τ_f, τ_s, A_lon,
    # B_lat at CR 57-69 % and within 4 % of the truth; the reduction fixes C_lon = 0 (J_ave 0.2312 ->
    # 0.2317, the data do not need it), which makes them precise (CR 3.5-8.6 %) and moves them 13-17 %
    # off the truth: A_lon by 3.2 of its new bounds (measured; pipeline.SHIFT_MAX_CR = 1).  No cost
    # guideline fails, so only this rule can say NOT TRUSTWORTHY, naming the parameters and the removal.
    vehicle, result, _ = random_vehicles.run_vehicle(9)
    assert "Clon" in [s.parameter for s in result.fit.reduction if s.accepted]
    assert not result.trustworthy
    reason = next(r for r in result.reasons if "not identifiable" in r)
    assert reason.startswith("removing Clon moved Alon") and "tau_f" in reason and "Blat" in reason
    assert result.headline().startswith("NOT TRUSTWORTHY")
    assert reason in result.summary() and reason in result.to_dict()["untrustworthy_because"]
    alon = result.fit.parameters.value("Alon") / vehicle.truth.value("Alon") - 1.0
    assert abs(alon) > 0.10  # why the rule exists: the reduced structure's A_lon is not the vehicle's
