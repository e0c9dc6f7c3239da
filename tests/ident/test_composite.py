"""COMPOSITE (docs/method.md §4): the vectorised Gauss–Newton solution is the per-point minimum of J,
and the composite coherence is never below that of a window the composite is consistent with.

J is evaluated on each window's spectra normalised by its own input auto-spectrum (1, G_yy/G_xx, H),
so that a window's pull is set by its weight alone (issue 14; composite.py docstring).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize

from minirotor.ident.composite import (
    BIAS_TOLERANCE,
    COHERENCE_WEIGHT,
    OUTLIER_SIGMAS,
    REFERENCE_ERROR_RATIO,
    WEIGHT_POWER,
    composite,
)


def _windows(rng, n_win=5, n_pts=40):
    """Per-window spectra scattered around a true response, with window-dependent coherence."""
    gxx = rng.uniform(0.5, 2.0, (n_win, n_pts))
    h = (1 + 0.1 * rng.standard_normal((n_win, n_pts))) * np.exp(1j * rng.uniform(-3, 3, n_pts))
    g2 = rng.uniform(0.5, 0.99, (n_win, n_pts))
    gxy = h * gxx
    gyy = np.abs(gxy) ** 2 / (gxx * g2)
    err = 0.7 * np.sqrt(1 - g2) / np.sqrt(g2 * 2 * np.array([40, 20, 10, 6, 4])[:, None])
    return gxx, gyy, gxy, g2, err


def _cost(theta, i, data):
    gxx, gyy, gxy, g2, w = (x[:, i] for x in data)
    gxx, gyy, gxy = np.ones_like(gxx), gyy / gxx, gxy / gxx  # each window normalised by its G_xx
    w2 = w**2
    ref = [np.sum(w2 * v) / np.sum(w2) for v in (gxx, gyy, gxy)]
    ref_g2 = abs(ref[2]) ** 2 / (ref[0] * ref[1])
    a, b, c, d = theta
    g2c = (c * c + d * d) / (a * b)
    return np.sum(w * (((a - gxx) / ref[0]) ** 2 + ((b - gyy) / ref[1]) ** 2 + ((c - gxy.real) / abs(ref[2])) ** 2
                       + ((d - gxy.imag) / abs(ref[2])) ** 2 + COHERENCE_WEIGHT * ((g2c - g2) / ref_g2) ** 2))


def test_vectorised_composite_equals_a_per_point_optimiser(rng):
    gxx, gyy, gxy, g2, err = _windows(rng)
    usable = np.ones(gxx.shape, dtype=bool)
    out = composite(gxx, gyy, gxy, g2, err, usable, c_epsilon=np.full(5, 0.7), n_dof=np.array([40, 20, 10, 6, 4.0]))
    w = (err / err.min(axis=0)) ** -WEIGHT_POWER
    # windows inconsistent with the most coherent one of comparable random error (within
    # REFERENCE_ERROR_RATIO of the smallest; 3 combined random errors) are faded out
    h = gxy / gxx
    eligible = err <= REFERENCE_ERROR_RATIO * err.min(axis=0)
    assert np.any(~eligible & (g2 > np.max(np.where(eligible, g2, 0), axis=0)))  # the rule matters here
    best = np.argmax(np.where(eligible, g2, -1), axis=0)
    dev = np.abs(np.log(h / h[best, np.arange(h.shape[1])]))
    x = np.clip(dev / np.maximum(BIAS_TOLERANCE, OUTLIER_SIGMAS * np.hypot(err, err[best, np.arange(h.shape[1])]))
                - 1, 0, 1)  # faded out from the limit (x = 0) to twice it (x = 1)
    assert 0 < np.sum(x > 0) < x.size and np.any(x == 1)  # the scatter of the test data exercises the rule
    fade = 1 - x * x * (3 - 2 * x)
    w = w * fade
    np.testing.assert_allclose(out.weights, w)
    data = (gxx, gyy, gxy, g2, w)
    for i in range(0, 40, 7):  # reference: scipy's Nelder–Mead on J at a few points
        start = out.normalised[:, i]
        best = scipy.optimize.minimize(_cost, start * 1.05, args=(i, data), method="Nelder-Mead",
                                       options={"xatol": 1e-12, "fatol": 1e-14, "maxiter": 20000})
        assert _cost(start, i, data) <= best.fun * (1 + 1e-9) + 1e-15
        np.testing.assert_allclose(start, best.x, rtol=1e-4, atol=1e-6)
        a, b, c, d = best.x
        np.testing.assert_allclose(out.H[i], (c + 1j * d) / a, rtol=1e-4)
        # the reported coherence: the fitted one lifted to the most coherent consistent window, in
        # proportion to how consistent it is (composite.py "Coherence")
        fitted = (c * c + d * d) / (a * b)
        lifted = fitted + np.max(np.where(w[:, i] > 0, fade[:, i], 0.0) * np.maximum(g2[:, i] - fitted, 0.0))
        np.testing.assert_allclose(out.coherence[i], lifted, rtol=1e-4)
        assert out.coherence[i] >= np.max(np.where(fade[:, i] == 1, g2[:, i], 0.0)) - 1e-6
    np.testing.assert_allclose(out.H, out.Gxy / out.Gxx)
    np.testing.assert_allclose(out.coherence, np.abs(out.Gxy) ** 2 / (out.Gxx * out.Gyy), rtol=1e-10)


def test_identical_windows_give_that_window_and_unusable_windows_are_ignored(rng):
    gxx, gyy, gxy, g2, err = _windows(rng, n_pts=10)
    same = [np.broadcast_to(x[:1], x.shape) for x in (gxx, gyy, gxy, g2, err)]
    out = composite(*same, np.ones(gxx.shape, bool), c_epsilon=np.full(5, 0.7), n_dof=np.full(5, 10.0))
    np.testing.assert_allclose(out.H, gxy[0] / gxx[0], rtol=1e-10)
    np.testing.assert_allclose(out.coherence, g2[0], rtol=1e-10)
    only_last = np.zeros(gxx.shape, bool)
    only_last[-1] = True
    out = composite(gxx, gyy, gxy, g2, err, only_last, c_epsilon=np.full(5, 0.7), n_dof=np.full(5, 10.0))
    np.testing.assert_allclose(out.H, gxy[-1] / gxx[-1], rtol=1e-10)
    assert np.all(out.weights[:-1] == 0)
    with pytest.raises(ValueError, match="no usable window"):
        composite(gxx, gyy, gxy, g2, err, np.zeros(gxx.shape, bool), c_epsilon=np.full(5, 0.7),
                  n_dof=np.full(5, 10.0))


def test_admission_ramps_the_log_weight_so_a_joining_window_takes_over_smoothly(rng):
    """A window 10× more accurate than the others joins at ω = 1: the composite moves from the others'
    H (1.0) to its H (1.1) without any step larger than a tenth of the difference (the smoothstep's
    slope over 16 points: 0.09), where a plain on/off admission jumps by the whole difference at once."""
    from minirotor.ident.composite import admission, composite_admitted

    omega = np.geomspace(0.5, 3.0, 80)
    a = admission(omega, np.array([0.1, 1.0]))
    assert np.all(a[0] == 1.0) and np.all(a[1][omega <= 1.0] == 0) and np.all(a[1][omega >= 1.5] == 1.0)
    assert np.all(np.diff(a[1]) >= 0)
    h = np.array([1.0, 1.1])[:, None] * np.ones((2, omega.size))
    g2 = np.full((2, omega.size), 0.95)
    err = np.array([0.1, 0.01])[:, None] * np.ones((2, omega.size))
    gxx = np.ones((2, omega.size))
    gyy = np.abs(h) ** 2 / g2
    out = composite_admitted(gxx, gyy, h * gxx, g2, err, a, c_epsilon=np.full(2, 0.7), n_dof=np.full(2, 10.0))
    assert out.H[0].real == pytest.approx(1.0, abs=1e-6) and out.H[-1].real == pytest.approx(1.1, abs=1e-3)
    assert np.max(np.abs(np.diff(out.H.real))) < 0.01
    hard = composite(gxx, gyy, h * gxx, g2, err, a > 0, c_epsilon=np.full(2, 0.7), n_dof=np.full(2, 10.0))
    assert np.max(np.abs(np.diff(hard.H.real))) > 0.09


def test_bias_flags_mark_uncovered_points_disagreeing_windows_and_unconverged_corrections():
    """Four points, each flagged by one rule (composite.bias_flags) or none."""
    from minirotor.ident.composite import BIAS_TOLERANCE, bias_flags

    n = 4
    h = np.ones((2, n), dtype=complex)
    h[1, 1] = np.exp(0.2)  # point 1: two comparable windows 0.2 apart in log magnitude (1.7 dB)
    g2 = np.full((2, n), 0.99)
    err = np.full((2, n), 0.01)  # 3 σ of the difference: 0.042 < 0.2
    gxx = np.ones((2, n))
    out = composite(gxx, np.abs(h) ** 2 / g2, h, g2, err, np.ones((2, n)), c_epsilon=np.full(2, 0.7),
                    n_dof=np.full(2, 10.0))
    correction = np.full((2, n), 0.01)
    correction[:, 2] = 2 * BIAS_TOLERANCE  # point 2: the last leakage term is 1 dB
    uncovered = np.array([False, False, False, True])  # point 3: below every window's 2 cycles
    flags = bias_flags(h, err, out, correction, uncovered)
    assert flags.tolist() == [False, True, True, True]
    # the same disagreement within the random errors is not a bias
    assert not bias_flags(h, np.full((2, n), 0.1), out, correction, np.zeros(n, bool))[1]
    # windows without a leakage correction (NaN) do not enter rule (c)
    assert not bias_flags(h, err, out, np.full((2, n), np.nan), np.zeros(n, bool))[2]


def test_a_short_window_that_smears_a_peak_is_left_out_even_with_the_smallest_random_error():
    """Issue 14 fault 1: at a lightly damped peak a 3 s window read −1.3 dB with γ² 0.93 over many
    segments (ε 0.011), the long windows were right with γ² 0.99 over few (ε 0.022).  Weighted by ε
    alone the short window would win (weight 16× the long ones'); it differs from the most coherent
    window by 0.15 in ln|H|, 6 combined random errors, so it is left out and the composite is the long
    windows' response (to 1e-4: the coherence term of J pulls H by 3e-6)."""
    n = 3
    h = np.array([10 ** (-1.3 / 20), 1.0, 1.0])[:, None] * np.ones((3, n)) * np.exp(1j * 0.5)
    g2 = np.array([0.93, 0.99, 0.985])[:, None] * np.ones((3, n))
    err = np.array([0.011, 0.022, 0.024])[:, None] * np.ones((3, n))
    gxx = np.array([50.0, 1.0, 1.0])[:, None] * np.ones((3, n))  # the short window's input spectrum is larger
    out = composite(gxx, np.abs(h) ** 2 * gxx / g2, h * gxx, g2, err, np.ones((3, n)), c_epsilon=np.full(3, 0.7),
                    n_dof=np.array([100.0, 5.0, 5.0]))
    np.testing.assert_allclose(out.H, h[1], rtol=1e-4)
    assert np.all(out.weights[0] == 0) and np.all(out.candidates[0] > out.candidates[1])
