"""Three vehicles of the random test set (``validation/random_vehicles.py``, issue 13), identified by
the default pipeline (``pipeline.identify``: trusted band, selection, free delays, reduction) with
robust_fit as DERIVID, from the R-50 preset.

Tolerances, as the issue states them: the ten angular parameters the flight test excites (L_b, M_a,
τ_f, τ_s, A_c, B_d, A_lon, B_lat, C_lon, D_lat) within 10 % of the truth and within 3 calibrated
Cramér–Rao bounds (``Accuracy.calibrated_cramer_rao``), or else flagged by the fit's own guidelines
on J or on one of those ten parameters.  Measured: vehicle 0 (R-50-like) worst error +1.4 % (τ_f);
vehicle 3 (X-Cell-like, A_lon 10× the R-50's), which the plain fit misses (D_lat off by orders of
magnitude, flagged), worst −6.9 % (D_lat); vehicle 9 (X-Cell-like), whose C_lon the reduction removes
and whose D_lat has a CR bound of 58 %: flagged, not wrong.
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
    a = rv.assess(fit, vehicle.truth)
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
def test_estimates_made_precise_only_by_a_removal_carry_a_caution(random_vehicles):
    # Vehicle 9 (X-Cell-like): the reduction fixes C_lon = 0 (F = 0.64, the data do not need it), which
    # takes A_lon's Cramér–Rao bound from 372 % to 3.6 % and leaves A_lon 16 % off the truth (measured).
    # No cost guideline fails, so the verdict cannot say NOT TRUSTWORTHY; it must say that A_lon, B_lat
    # are determined only with C_lon fixed.
    vehicle, result, _ = random_vehicles.run_vehicle(9)
    assert "Clon" in [s.parameter for s in result.fit.reduction if s.accepted]
    assert len(result.cautions) == 1
    caution = result.cautions[0]
    assert "Alon" in caution and "Blat" in caution and "determined only with Clon" in caution
    assert caution in result.summary() and result.to_dict()["cautions"] == [caution]
    alon = result.fit.parameters.value("Alon") / vehicle.truth.value("Alon") - 1.0
    assert abs(alon) > 0.10  # why the caution exists: the reduced structure's A_lon is not the vehicle's
