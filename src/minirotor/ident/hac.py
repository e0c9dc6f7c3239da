"""Cramér–Rao bounds that see the correlation of the residuals along frequency (issue 19).

The Gauss–Newton bound CR = sqrt((SᵀS)⁻¹)_ii assumes independent residuals of unit variance; scaled by the
residual standard deviation s it assumes independent residuals of variance s².  Neither holds for a
frequency-response fit: neighbouring points of one pair share spectral windows (Hann windows with 80 %
overlap, a composite of several window lengths), so their errors are correlated, and a model error shows
as a smooth run of residuals of one sign.  The sandwich (heteroskedasticity-and-autocorrelation-consistent)
covariance of least squares takes both from the fit's own residuals:

    C = H⁻¹ Ω H⁻¹,   H = SᵀS,   Ω = Σ_pairs [ Σ_k g_k g_kᵀ + Σ_{l=1..L} w_l Σ_k (g_{k+l} g_kᵀ + g_k g_{k+l}ᵀ) ]

with g_k = Σ_(residuals of point k) S_rk r_r the score of frequency point k (its magnitude and phase
residuals together), points numbered along frequency within each pair, and the Bartlett weights
w_l = 1 − l/(L + 1) of Newey & West (1987, Econometrica 55: 703–708), which keep Ω positive semi-definite.
Pairs are independent of each other (different outputs or inputs; their cross terms are left out).
L = :data:`HAC_BANDWIDTH` points: the correlation length of neighbouring estimates (docs/conventions.md,
"Bounds per parameter").  With L = 0 it is White's heteroskedasticity-robust covariance; with independent
residuals of equal variance s² it tends to s²·H⁻¹, the residual-variance bound.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .._typing import FloatArray
from ..errors import IdentificationError

__all__ = ["HAC_BANDWIDTH", "point_scores", "newey_west_covariance"]

HAC_BANDWIDTH = 2
"""L, the Newey–West bandwidth in frequency points.  With 40 log-spaced points per pair (12 % apart over
two decades) the main lobe of the shortest window (±ω/10 at its top frequency, 20 cycles long) reaches the
neighbouring point: estimates one point apart share data, two apart a little, three and more hardly.
Fixed on that ground before the calibration; measured afterwards (``validation/bound_coverage.py``, the
check set): L = 0, 1, 2, 4, 8, each with its own c_i, all keep every case's coverage interval within
90–98 %, with 1, 1, 1, 2 and 4 trustworthy estimates of 1260 beyond 3 bounds."""


def point_scores(jacobian: FloatArray, residuals: FloatArray, n_points: int) -> FloatArray:
    """g_k = Σ S_rk r_r over the residuals of each point, shape (n_points, n), for the layout of
    :meth:`minirotor.ident.cost.CostData.residuals` (the magnitude residuals of every point, then their
    phase residuals)."""
    s, r = np.asarray(jacobian, dtype=float), np.asarray(residuals, dtype=float)
    if s.ndim != 2 or r.shape != (s.shape[0],) or s.shape[0] != 2 * n_points:
        raise IdentificationError(f"jacobian shape {s.shape} and residuals shape {r.shape} do not hold 2 × "
                                  f"{n_points} residuals (magnitude and phase of every point)")
    return s[:n_points] * r[:n_points, None] + s[n_points:] * r[n_points:, None]


def newey_west_covariance(scores: FloatArray, pair_points: Sequence[int],
                          bandwidth: int = HAC_BANDWIDTH) -> FloatArray:
    """Ω (n × n) from the per-point scores (:func:`point_scores`) of consecutive pairs of ``pair_points``
    points each (module docstring)."""
    g = np.asarray(scores, dtype=float)
    counts = [int(k) for k in pair_points]
    if g.ndim != 2 or sum(counts) != g.shape[0] or any(k < 1 for k in counts):
        raise IdentificationError(f"scores of shape {g.shape} do not split into pairs of {counts} points")
    if bandwidth < 0:
        raise IdentificationError(f"{bandwidth=} must be 0 or more (points)")
    omega = g.T @ g
    start = 0
    for k in counts:
        gp = g[start:start + k]
        start += k
        for lag in range(1, min(bandwidth, k - 1) + 1):
            c = gp[lag:].T @ gp[:-lag]
            omega += (1.0 - lag / (bandwidth + 1.0)) * (c + c.T)
    return omega
