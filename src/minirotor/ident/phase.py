"""One phase for every CSV, plot and report (issue 18 item 3): :func:`anchored_phase` and :func:`align_phase`.

Re-exported by :mod:`minirotor.ident.response` (``FrequencyResponse.phase`` uses it); the rule is in
:func:`anchored_phase` and docs/conventions.md ("Phase").
"""

from __future__ import annotations

import numpy as np

from .._typing import ComplexArray, FloatArray
from ..errors import EstimationError

__all__ = ["anchored_phase", "align_phase", "PHASE_COHERENCE", "PHASE_STEP_SMOOTH"]

PHASE_COHERENCE = 0.6
"""γ² at or above which a point belongs to a coherent run of :func:`anchored_phase` (docs/method.md §5.2)."""
PHASE_STEP_SMOOTH = np.radians(30.0)
"""Largest step [rad] between neighbouring points for which :func:`anchored_phase` follows the data's own
phase through a stretch of low coherence (30°: noise makes steps of up to 180°, a response sampled at
any usable density moves by far less between neighbours except at a lightly damped resonance)."""


def _smooth(steps: FloatArray, a: int, b: int) -> bool:
    """Whether every step from point ``a`` to point ``b`` (a ≤ b) is within :data:`PHASE_STEP_SMOOTH`."""
    return bool(np.all(np.abs(steps[a:b]) <= PHASE_STEP_SMOOTH))


def _turns_across(phase: FloatArray, inner: FloatArray, steps: FloatArray, i: int, k: int) -> float:
    """Turns (continuous) that put point ``k`` of a run (unwrapped ``inner``) on from placed point ``i``.

    Through the gap's own phase when it is continuous there (:func:`_smooth`), else by the smallest jump.
    """
    lo, hi = min(i, k), max(i, k)
    jump = inner[k] - inner[i] if _smooth(steps, lo, hi) else 0.0
    return float((phase[i] + jump - inner[k]) / (2 * np.pi))


def _row_phase(wrapped: FloatArray, g2: FloatArray, x: FloatArray, threshold: float) -> FloatArray:
    """:func:`anchored_phase` of one pair (n_ω,)."""
    n = wrapped.size
    steps = np.diff(wrapped)
    steps = steps - 2 * np.pi * np.round(steps / (2 * np.pi))
    inner = np.concatenate([[0.0], np.cumsum(steps)]) + wrapped[0]  # unwrapped along every point
    good = g2 >= threshold
    best = int(np.argmax(g2))  # the first of equals
    if not good.any():
        good = np.zeros(n, dtype=bool)
        good[best] = True  # nothing coherent: the best point alone is placed
    edges = np.flatnonzero(np.diff(good.astype(np.int8))) + 1
    bounds = np.concatenate([[0], edges, [n]]).astype(int)
    runs = [(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
    coherent = [r for r in runs if good[r[0]]]
    anchor = next(r for r in coherent if r[0] <= best < r[1])
    phase = np.full(n, np.nan)
    phase[anchor[0]:anchor[1]] = inner[anchor[0]:anchor[1]] + 2 * np.pi * np.round((wrapped[best] - inner[best])
                                                                                     / (2 * np.pi))
    placed = [anchor]
    for a, b in sorted((r for r in coherent if r != anchor), key=lambda r: (r[0] - r[1], r[0])):  # longest first
        left = max((r for r in placed if r[1] <= a), default=None)
        right = min((r for r in placed if r[0] >= b), default=None)
        targets = ([] if left is None else [_turns_across(phase, inner, steps, left[1] - 1, a)]) + (
            [] if right is None else [_turns_across(phase, inner, steps, right[0], b - 1)])
        phase[a:b] = inner[a:b] + 2 * np.pi * np.round(np.mean(targets))
        placed.append((a, b))
    # the points of low coherence: those joined to a placed neighbour by steps within 30° continue it; the
    # rest take the turn nearest the straight line (in ln ω) through the placed points (constant beyond)
    for a, b in (r for r in runs if not good[r[0]]):
        k = a
        if a > 0:
            while k < b and abs(steps[k - 1]) <= PHASE_STEP_SMOOTH:
                k += 1
            phase[a:k] = inner[a:k] + 2 * np.pi * np.round((phase[a - 1] - inner[a - 1]) / (2 * np.pi))
        m = b
        if b < n:
            while m > k and abs(steps[m - 1]) <= PHASE_STEP_SMOOTH:
                m -= 1
            phase[m:b] = inner[m:b] + 2 * np.pi * np.round((phase[b] - inner[b]) / (2 * np.pi))
    done = ~np.isnan(phase)
    ref = np.interp(x, x[done], phase[done])
    rest = ~done
    phase[rest] = wrapped[rest] + 2 * np.pi * np.round((ref[rest] - wrapped[rest]) / (2 * np.pi))
    return phase


def anchored_phase(H: ComplexArray, coherence: FloatArray, threshold: float = PHASE_COHERENCE, *,
                   omega: FloatArray | None = None) -> FloatArray:
    """Phase [rad] of responses (..., n_ω): continuous along each coherent run, runs joined, one anchor.

    The rule (docs/conventions.md, "Phase"):

    1. The points of a pair are split into runs of consecutive coherent points (γ² ≥ ``threshold``).
       Inside a run the phase is unwrapped (steps of less than π).
    2. The run holding the most coherent point (the first of equals) is placed so that this point
       takes its wrapped value in (−π, π]: the anchor.
    3. The other coherent runs are placed, longest first, by a whole number of turns: the one that
       continues the nearest placed run on each side across the gap, following the gap's own phase
       when it is continuous there (every step within :data:`PHASE_STEP_SMOOTH`, 30°, even at low
       coherence), else by the smallest jump.  Between two placed runs the mean of both decides.  A
       gap of noise therefore never shifts the next coherent run by 2π.
    4. Points of low coherence joined to a coherent run by steps within 30° continue it (from each
       side of a gap); any other point of low coherence takes the turn nearest the straight line (in
       ln ω) between the placed points around it, or the nearest placed value beyond the first or last
       of them: noise stays within π of the data around it instead of wandering by turns.
    5. With no coherent point at all, the most coherent point alone is placed (step 2), then step 4.

    ``omega`` [rad/s] gives the abscissa ln ω of step 4's line; without it the points are taken as
    log-spaced.  Loops over pairs and runs, vectorised over points.

    Examples
    --------
    >>> H = np.exp(1j * np.radians([-170.0, 170.0, 150.0, -100.0]))
    >>> np.round(np.degrees(anchored_phase(H, np.array([0.9, 0.95, 0.7, 0.1]))), 6).tolist()
    [190.0, 170.0, 150.0, 260.0]
    """
    H = np.asarray(H, dtype=complex)
    g2 = np.broadcast_to(np.asarray(coherence, dtype=float), H.shape)
    n = H.shape[-1]
    x = np.arange(n, dtype=float) if omega is None else np.log(np.asarray(omega, dtype=float))
    if x.shape != (n,):
        raise EstimationError(f"omega has shape {x.shape}; expected ({n},) to match the responses")
    wrapped = np.angle(H)
    wrapped = np.where(wrapped <= -np.pi, wrapped + 2 * np.pi, wrapped)  # (−π, π]
    rows_w, rows_g = wrapped.reshape(-1, n), g2.reshape(-1, n)
    out = np.empty(rows_w.shape)
    for r in range(rows_w.shape[0]):
        out[r] = _row_phase(rows_w[r], rows_g[r], x, threshold)
    return out.reshape(H.shape)


def align_phase(H: ComplexArray, omega: FloatArray, data_phase: FloatArray, data_omega: FloatArray,
                coherence: FloatArray) -> FloatArray:
    """Phase [rad] of a model response ``H`` on ``omega`` (n,), continuous, on the data's branch.

    The model phase is unwrapped along its own grid (a model has no noise), then shifted by the
    whole number of turns that puts it within π of the data's :func:`anchored_phase` ``data_phase``
    at the data's anchor, the most coherent point (the model interpolated there in ln ω).  So a model
    drawn beside data uses the same anchor as the data.
    """
    phase = np.unwrap(np.angle(np.asarray(H, dtype=complex)))
    k = int(np.argmax(np.asarray(coherence, dtype=float)))
    at = float(np.interp(np.log(data_omega[k]), np.log(np.asarray(omega, dtype=float)), phase))
    return phase + 2 * np.pi * np.round((float(data_phase[k]) - at) / (2 * np.pi))
