"""Spectral windows: the Hann taper, segmentation, overlap statistics and window-length choice.

Implements docs/method.md §2 (FRESPID): Hann taper ``w[n] = 0.5 (1 - cos 2πn/(N-1))``, step
``D = round((1 - r) N)`` with overlap ``r = 0.8`` (the CIFER default), ``n_r = ⌊(N_rec - N)/D⌋ + 1``
segments, and the window-length guidelines (shortest window ≈ 20 cycles of the highest frequency,
longest ≤ half the shortest record and ≤ a fifth of the total, five windows spread evenly between).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import numpy as np
import scipy.signal

from .._typing import FloatArray
from ..errors import EstimationError, WindowWarning

__all__ = [
    "OVERLAP",
    "N_WINDOWS",
    "MIN_CYCLES",
    "SHORTEST_WINDOW_CYCLES",
    "MIN_INDEPENDENT_WINDOWS",
    "hann",
    "window_power",
    "segment_step",
    "segment_starts",
    "overlap_error_factor",
    "choose_windows",
    "lowest_frequency",
    "check_windows",
]

OVERLAP = 0.8
"""Fraction of each segment shared with the next (CIFER default, docs/method.md §2 step 1)."""
N_WINDOWS = 5
"""Standard number of window lengths (Tischler & Remple §13.5, docs/method.md §0)."""
MIN_CYCLES = 2.0
"""Lowest usable frequency of a window: this many periods fit in it (czt_FRF.m rule, §2)."""
SHORTEST_WINDOW_CYCLES = 20.0
"""Shortest window holds this many periods of the highest frequency of interest (§2 guidelines)."""
MIN_INDEPENDENT_WINDOWS = 5.0
"""Warn when the total record holds fewer than this many (non-overlapped) windows (§2 guidelines)."""


def hann(n_window: int) -> FloatArray:
    """Symmetric Hann taper ``w[n] = 0.5 (1 - cos(2πn/(N-1)))``, n = 0..N-1 (docs/method.md §2 step 2)."""
    if n_window < 2:
        raise EstimationError(f"a spectral window needs at least 2 samples, got {n_window=}")
    return scipy.signal.windows.hann(n_window, sym=True)


def window_power(taper: FloatArray) -> float:
    """Mean-square power factor ``U = (1/N) Σ w[n]²`` [-].

    For the symmetric Hann taper ``U = 3(N-1)/(8N)``, which tends to 3/8 = 0.375 (docs/method.md §2
    step 2).  The exact finite-N value is used, so that the densities equal ``scipy.signal.csd``'s to
    rounding error; it differs from 0.375 by a factor (N-1)/N (< 0.1 % for N ≥ 1000).
    """
    return float(np.mean(np.square(taper)))


def segment_step(n_window: int, overlap: float = OVERLAP) -> int:
    """Segment step ``D = round((1 - r) N)`` [samples] (docs/method.md §2 step 1)."""
    if not 0.0 <= overlap < 1.0:
        raise EstimationError(f"{overlap=} must lie in [0, 1)")
    return max(1, round((1.0 - overlap) * n_window))


def segment_starts(n_samples: int, n_window: int, overlap: float = OVERLAP) -> np.ndarray:
    """First sample of each of the ``n_r = ⌊(N_rec - N)/D⌋ + 1`` segments.

    Raises
    ------
    EstimationError
        If the window is longer than the record (no segment would fit; nothing is zero-padded).
    """
    if n_window > n_samples:
        raise EstimationError(
            f"window of {n_window} samples is longer than the record of {n_samples} samples; "
            "choose a shorter window (no zero-padding is done)"
        )
    step = segment_step(n_window, overlap)
    return np.arange((n_samples - n_window) // step + 1) * step


def overlap_error_factor(n_window: int, overlap: float = OVERLAP) -> float:
    """Overlap constant C_ε of the random error for the Hann taper (Welch 1967).

    With ``n_d = T_rec/T_win`` independent windows, averaging K ≫ 1 overlapped segments reduces the
    variance of a spectral estimate by ``(D/N)(1 + 2 Σ_j ρ_j²)/n_d``, where ρ_j is the correlation of
    the taper with itself shifted by j·D samples.  C_ε is the square root of that factor, so that
    ε_r = C_ε √(1-γ²)/(|γ| √(2 n_d)) (docs/method.md §2 step 7, where C_ε is marked [U]).

    Returns 0.694 for Hann with 80 % overlap and 0.726 with 50 % (the §2 table computes 0.694 and
    0.727).
    """
    taper = hann(n_window)
    step = segment_step(n_window, overlap)
    power = float(np.sum(taper**2))
    rho = [float(np.sum(taper[: n_window - j * step] * taper[j * step:])) / power
           for j in range(1, (n_window - 1) // step + 1)]
    return math.sqrt(step / n_window * (1.0 + 2.0 * float(np.sum(np.square(rho)))))


def lowest_frequency(window: float, cycles: float = MIN_CYCLES) -> float:
    """Lowest usable frequency of a window of ``window`` [s]: ``2π·cycles/T_win`` [rad/s]."""
    return 2.0 * math.pi * cycles / window


def choose_windows(
    record_durations: Sequence[float],
    omega_max: float,
    *,
    n_windows: int = N_WINDOWS,
) -> tuple[float, ...]:
    """Window lengths [s] from the records and the band, by the guidelines of docs/method.md §2.

    ``T_min = 20·2π/ω_max`` (20 cycles of the highest frequency);
    ``T_max = min(T_shortest/2, T_total/5)``; the ``n_windows`` lengths are spread evenly between
    them (pyAircraftIden ``np.linspace(win_min, win_max, 5)``).

    Parameters
    ----------
    record_durations : Sequence[float]
        Duration of each record [s].
    omega_max : float
        Highest frequency of interest [rad/s].
    n_windows : int
        Number of window lengths (5 is the CIFER standard).

    Raises
    ------
    EstimationError
        If the records are too short for even the shortest window (``T_min > T_max``).
    """
    durations = np.asarray(record_durations, dtype=float)
    if durations.size == 0:
        raise EstimationError("choose_windows needs at least one record duration")
    if omega_max <= 0:
        raise EstimationError(f"{omega_max=} rad/s must be positive")
    t_min = SHORTEST_WINDOW_CYCLES * 2.0 * math.pi / omega_max
    t_max = min(float(durations.min()) / 2.0, float(durations.sum()) / MIN_INDEPENDENT_WINDOWS)
    if t_min > t_max:
        raise EstimationError(
            f"records too short: the shortest window (20 cycles of omega_max={omega_max:g} rad/s) is "
            f"{t_min:.3g} s but the longest allowed (half the shortest record {durations.min():.3g} s, a "
            f"fifth of the total {durations.sum():.3g} s) is {t_max:.3g} s"
        )
    if n_windows == 1:
        return (t_max,)
    return tuple(float(t) for t in np.linspace(t_min, t_max, n_windows))


MAX_WINDOWS = 20
"""Most window lengths of one estimate (CIFER's composite uses up to 5): each costs a spectral matrix over
every frequency, so 2,000 windows took 2.2 GB (docs/bad-inputs.md row 84)."""

MIN_WINDOW_SAMPLES = 8
"""Fewest samples of a window: a shorter one resolves no frequency below the Nyquist frequency."""


def check_windows(windows: Sequence[float], record_durations: Sequence[float], *, dt: float | None = None) -> None:
    """Raise if there are more than :data:`MAX_WINDOWS` windows, one is given twice, is shorter than
    :data:`MIN_WINDOW_SAMPLES` samples of ``dt`` or longer than a record; warn if fewer than 5
    independent windows fit."""
    shortest = min(record_durations)
    total = float(sum(record_durations))
    if len(windows) > MAX_WINDOWS:
        raise EstimationError(f"{len(windows)} window lengths; expected at most {MAX_WINDOWS} (CIFER's composite "
                              "uses 5): each window costs a spectral matrix over every frequency")
    repeated = sorted({w for w in windows if list(windows).count(w) > 1})
    if repeated:
        raise EstimationError(f"window length {repeated[0]:g} s is given twice; expected distinct windows")
    for w in windows:
        if not w > 0 or w == np.inf:
            raise EstimationError(f"window length {w!r} s must be positive and finite")
        if dt is not None and w < MIN_WINDOW_SAMPLES * dt:
            raise EstimationError(f"window length {w:g} s is shorter than {MIN_WINDOW_SAMPLES} samples "
                                  f"({MIN_WINDOW_SAMPLES * dt:g} s at dt = {dt:g} s); expected a window of "
                                  "seconds, e.g. 5-40 s for a sweep")
        if w > shortest:
            raise EstimationError(
                f"window {w:.6g} s is longer than the shortest record ({shortest:.6g} s); "
                f"use windows of at most {shortest:.6g} s"
            )
        n_d = total / w
        if n_d < MIN_INDEPENDENT_WINDOWS:
            warnings.warn(
                f"window {w:.6g} s fits only {n_d:.3g} times in the {total:.6g} s of data "
                f"(guideline ≥ {MIN_INDEPENDENT_WINDOWS:g}); its random error will be large",
                WindowWarning,
                stacklevel=3,
            )
