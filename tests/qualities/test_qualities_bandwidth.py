"""ADS-33 bandwidth and phase delay (docs/method.md §7 golden case), phase bandwidth, rate sensitivity."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from minirotor.qualities.bandwidth import (
    bandwidth,
    crossing,
    gain_at,
    phase_bandwidth,
    unwrapped_phase,
)

TAU, T1 = 0.05, 0.1  # golden case: theta/delta = exp(-0.05 s) / (s (0.1 s + 1))


def golden(omega):
    s = 1j * omega
    return np.exp(-TAU * s) / (s * (T1 * s + 1.0))


def golden_phase(w):  # exact attitude phase [rad]
    return -math.pi / 2 - math.atan(T1 * w) - TAU * w


def test_golden_case_to_three_figures():
    # docs/method.md §7: omega_180 = 13.065, omega_BW,phase = 5.560, omega_BW,gain = 8.293,
    # omega_BW = 5.560 (phase-limited), delta_phi = 53.92 deg, tau_p = 0.0360 s.  Three figures is the
    # acceptance precision (docs/method.md §8 test 9); a 400-point log grid interpolates well inside it.
    w = np.geomspace(0.1, 100.0, 400)
    bw = bandwidth(w, golden(w), response="attitude")
    assert f"{bw.omega_180:.2f}" == "13.07"
    assert f"{bw.omega_bw:.2f}" == "5.56" and bw.limited_by == "phase"
    assert f"{bw.omega_bw_gain:.2f}" == "8.29"
    assert f"{bw.phase_delay:.3f}" == "0.036"
    assert math.degrees(bw.delta_phase_2w180) == pytest.approx(53.92, abs=0.01)
    assert bw.notes == ()


def test_golden_case_matches_exact_roots_on_a_fine_grid():
    w = np.geomspace(0.1, 100.0, 4000)
    bw = bandwidth(w, golden(w), response="attitude")
    w180 = brentq(lambda x: golden_phase(x) + math.pi, 1.0, 50.0)
    w135 = brentq(lambda x: golden_phase(x) + 0.75 * math.pi, 1.0, 50.0)
    gain = lambda x: -20 * math.log10(x * math.hypot(1.0, T1 * x))  # noqa: E731
    wgain = brentq(lambda x: gain(x) - gain(w180) - 6.0, 1.0, w180)
    tau_p = -(golden_phase(2 * w180) + math.pi) / (2 * w180)
    # linear interpolation in log omega on a 4000-point grid: relative error < 1e-5
    assert bw.omega_180 == pytest.approx(w180, rel=1e-5)
    assert bw.omega_bw_phase == pytest.approx(w135, rel=1e-5)
    assert bw.omega_bw_gain == pytest.approx(wgain, rel=1e-5)
    assert bw.phase_delay == pytest.approx(tau_p, rel=1e-4)


def test_rate_input_is_integrated_to_attitude():
    w = np.geomspace(0.1, 100.0, 400)
    from_rate = bandwidth(w, golden(w) * 1j * w, response="rate")
    from_attitude = bandwidth(w, golden(w), response="attitude")
    assert from_rate.omega_bw == pytest.approx(from_attitude.omega_bw, rel=1e-12)
    assert from_rate.phase_delay == pytest.approx(from_attitude.phase_delay, rel=1e-12)


def test_first_crossing_is_found_when_measured_phase_is_not_monotone():
    # An attitude phase that dips below -135 deg at 5 rad/s, recovers to -120 deg, then falls on:
    # the bandwidth is the first crossing (5 rad/s), not a monotone-table lookup.
    w = np.array([1.0, 4.0, 5.0, 6.0, 7.0, 10.0, 20.0, 40.0])
    phase_deg = np.array([-95.0, -130.0, -135.0, -140.0, -120.0, -170.0, -190.0, -230.0])
    H = np.exp(1j * np.radians(phase_deg)) / w
    bw = bandwidth(w, H, response="attitude")
    assert bw.omega_bw_phase == pytest.approx(5.0, rel=1e-12)
    # omega_180 between 10 (-170) and 20 (-190): halfway in log omega
    assert bw.omega_180 == pytest.approx(math.sqrt(10.0 * 20.0), rel=1e-12)
    # 2 omega_180 = 28.3 rad/s: phase interpolated in log omega between 20 and 40 rad/s
    expected = -190.0 + (-40.0) * math.log(2 * bw.omega_180 / 20.0) / math.log(2.0)
    assert math.degrees(bw.delta_phase_2w180) == pytest.approx(-(expected + 180.0), rel=1e-12)


def test_noisy_wrapped_phase_is_unwrapped_and_still_crosses_near_truth(rng):
    w = np.geomspace(0.5, 60.0, 300)
    noise = np.radians(rng.normal(0.0, 2.0, w.size))  # 2 deg rms phase noise
    H = golden(w) * np.exp(1j * noise) * (1.0 + rng.normal(0.0, 0.02, w.size))
    bw = bandwidth(w, H, response="attitude")
    # a 2 deg error at the -135 deg crossing, slope ~ 9 deg per rad/s, moves it by < 0.3 rad/s
    assert bw.omega_bw_phase == pytest.approx(5.56, abs=0.3)
    assert bw.omega_180 == pytest.approx(13.07, abs=0.6)


def test_gain_limited_and_acah_selection():
    # A rate response with a big resonance near omega_180: the gain bandwidth comes first.
    w = np.geomspace(0.1, 200.0, 3000)
    s = 1j * w
    wn, zeta = 12.0, 0.08
    rate = wn**2 / (s**2 + 2 * zeta * wn * s + wn**2) * np.exp(-0.01 * s)
    bw = bandwidth(w, rate, response="rate")
    assert bw.limited_by == "gain" and bw.omega_bw == bw.omega_bw_gain < bw.omega_bw_phase
    acah = bandwidth(w, rate, response="rate", response_type="acah")
    assert acah.omega_bw == acah.omega_bw_phase and acah.limited_by == "phase"
    assert any("ACAH" in n for n in acah.notes)


def test_missing_omega_180_and_short_range_are_reported_not_guessed():
    w = np.geomspace(0.1, 10.0, 200)  # phase reaches -180 deg only at 13.07 rad/s
    bw = bandwidth(w, golden(w), response="attitude")
    assert math.isnan(bw.omega_180) and math.isnan(bw.phase_delay) and bw.limited_by == "phase"
    assert "-180" in bw.notes[0]
    w = np.geomspace(0.1, 20.0, 200)  # omega_180 reached, 2 omega_180 = 26 rad/s is not
    bw = bandwidth(w, golden(w), response="attitude")
    assert bw.omega_180 == pytest.approx(13.065, rel=1e-3) and math.isnan(bw.phase_delay)
    assert "beyond the data" in bw.notes[0]
    with pytest.raises(ValueError, match="-135"):
        bandwidth(np.geomspace(0.1, 2.0, 50), golden(np.geomspace(0.1, 2.0, 50)), response="attitude")


def test_phase_bandwidth_of_a_first_order_rate_response_with_delay():
    # Eq. 12 with a delay: p/dlat = K e^(-tau s)/(s + a); phase = -atan(w/a) - w tau (Figs. 5-6 marks)
    K, a, tau = 27.53, 47.7, 0.06
    w = np.geomspace(0.1, 200.0, 3000)
    H = K * np.exp(-tau * 1j * w) / (1j * w + a)
    exact = brentq(lambda x: -math.atan(x / a) - x * tau + 0.75 * math.pi, 1.0, 200.0)
    assert phase_bandwidth(w, H) == pytest.approx(exact, rel=1e-5)


def test_rate_sensitivity_is_exact_for_power_laws_and_first_order():
    w = np.array([0.5, 2.0])
    assert gain_at(w, 3.0 / (1j * w) ** 2) == pytest.approx(3.0, rel=1e-12)  # log-log exact
    K, a = 27.53, 47.7  # R-50 quasi-steady roll (Table 7): steady-state 0.577 rad/s
    w = np.geomspace(0.1, 10.0, 100)
    assert gain_at(w, K / (1j * w + a)) == pytest.approx(K / math.hypot(1.0, a), rel=1e-4)
    with pytest.raises(ValueError, match="outside"):
        gain_at(np.geomspace(2.0, 10.0, 10), np.ones(10))


def test_crossing_and_unwrap_helpers():
    assert math.isnan(crossing(np.array([1.0, 2.0]), np.array([0.0, 1.0]), 0.5))
    assert crossing(np.array([1.0, 2.0]), np.array([0.0, 1.0]), 0.5, direction="up") == pytest.approx(
        math.sqrt(2.0))
    phase = unwrapped_phase(np.exp(1j * np.linspace(-1.0, -10.0, 50)) * 1j ** 0, branch_start=-math.pi / 2)
    assert phase[0] == pytest.approx(-1.0) and phase[-1] == pytest.approx(-10.0)


@pytest.mark.parametrize(
    ("omega", "H", "message"),
    [
        (np.array([1.0]), np.array([1.0 + 0j]), "at least 2"),
        (np.array([1.0, 2.0]), np.ones(3, complex), "shape"),
        (np.array([0.0, 2.0]), np.ones(2, complex), "positive"),
        (np.array([2.0, 1.0]), np.ones(2, complex), "increase"),
        (np.array([1.0, 2.0]), np.array([1.0, np.nan]), "finite"),
    ],
)
def test_bad_arrays_are_rejected(omega, H, message):
    with pytest.raises(ValueError, match=message):
        bandwidth(omega, H)


def test_negative_sense_response_is_rejected_with_a_hint():
    # A rate that opposes the stick has its rate phase near +-180 deg at low frequency: the -135 deg
    # crossing would be meaningless, so it is an error that says to negate H (the negated one works).
    w = np.geomspace(0.1, 100.0, 400)
    reversed_sense = -golden(w)
    with pytest.raises(ValueError, match="negative sense"):
        bandwidth(w, reversed_sense, response="attitude")
    assert bandwidth(w, -reversed_sense, response="attitude").omega_180 == pytest.approx(13.065, rel=1e-3)


def test_resonance_above_the_gain_level_is_noted():
    # Attitude response with a lightly damped mode that lifts the gain back above the 6 dB level before
    # omega_180: the first crossing is kept (conservative), and the note gives the last one.
    w = np.geomspace(0.1, 100.0, 4000)
    s = 1j * w
    wn, zeta = 10.0, 0.03
    H = np.exp(-0.02 * s) / s * wn**2 / (s**2 + 2 * zeta * wn * s + wn**2) * (s / 2.0 + 1.0)
    bw = bandwidth(w, H, response="attitude")
    assert any("resonance" in n for n in bw.notes)
    first = bw.omega_bw_gain
    level = 20 * np.log10(abs(np.interp(bw.omega_180, w, np.abs(H)))) + 6.0
    gain = 20 * np.log10(np.abs(H))
    between = (w > first * 1.05) & (w < bw.omega_180)
    assert np.any(gain[between] > level)  # the gain does return above the level


def test_frequency_metrics_from_arrays_warn_where_coherence_is_low():
    from minirotor.errors import LowCoherenceWarning
    from minirotor.qualities import frequency_metrics

    w = np.geomspace(0.1, 100.0, 800)
    rate = golden(w) * 1j * w
    coherence = np.where((w > 4.0) & (w < 7.0), 0.4, 0.95)  # poor around omega_BW = 5.56 rad/s only
    with pytest.warns(LowCoherenceWarning, match="omega_BW") as record:
        m = frequency_metrics((w, rate, coherence), "theta_dot", "lon")
    assert len(record) == 1 and len(m.notes) == 1 and "0.40" in m.notes[0]
    clean = frequency_metrics((w, rate), "q", "lon")
    assert clean.notes == () and clean.ads33 == m.ads33
    assert clean.gain_at_1rad_s == pytest.approx(1 / math.hypot(1, T1), rel=1e-4)  # |1/(0.1j+1)|


def test_frequency_metrics_note_missing_1_rad_s_instead_of_failing():
    from minirotor.qualities import frequency_metrics

    w = np.geomspace(2.0, 100.0, 400)  # measured data often start above 1 rad/s
    m = frequency_metrics((w, golden(w) * 1j * w), "q", "lon")
    assert math.isnan(m.gain_at_1rad_s) and "1 rad/s lies outside" in m.notes[0]
    assert m.ads33.omega_180 == pytest.approx(13.065, rel=1e-3)
    with pytest.raises(TypeError, match="LinearModel"):
        frequency_metrics([w, w], "q", "lon")
