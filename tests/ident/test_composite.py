"""COMPOSITE (docs/method.md §4): the vectorised Gauss–Newton solution is the per-point minimum of J."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize

from minirotor.ident.composite import COHERENCE_WEIGHT, WEIGHT_POWER, composite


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
    np.testing.assert_allclose(out.weights, w)
    data = (gxx, gyy, gxy, g2, w)
    for i in range(0, 40, 7):  # reference: scipy's Nelder–Mead on J at a few points
        start = np.array([out.Gxx[i], out.Gyy[i], out.Gxy[i].real, out.Gxy[i].imag])
        best = scipy.optimize.minimize(_cost, start * 1.05, args=(i, data), method="Nelder-Mead",
                                       options={"xatol": 1e-12, "fatol": 1e-14, "maxiter": 20000})
        assert _cost(start, i, data) <= best.fun * (1 + 1e-9) + 1e-15
        np.testing.assert_allclose(start, best.x, rtol=1e-4, atol=1e-6)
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
