"""Crossings of a frequency response: the first frequency at which a phase or gain crosses a level
(interpolated against log ω), the phase unwrapped on the branch of its lowest frequency, and the
checks of the arrays every bandwidth metric reads (:mod:`.bandwidth`, ``docs/method.md`` §7).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from .._typing import ComplexArray, FloatArray
from ..errors import QualitiesError

__all__ = ["crossing", "unwrapped_phase"]


def _check(omega: FloatArray, H: ComplexArray) -> tuple[FloatArray, ComplexArray]:
    omega = np.asarray(omega, dtype=float)
    H = np.asarray(H, dtype=complex)
    if omega.ndim != 1 or omega.size < 2:
        raise QualitiesError(f"omega must be a 1-D array of at least 2 frequencies, got shape {omega.shape}")
    if H.shape != omega.shape:
        raise QualitiesError(f"H has shape {H.shape}; expected {omega.shape}, one value per frequency in omega")
    if not np.all(np.isfinite(omega)) or omega[0] <= 0.0:
        raise QualitiesError(f"omega must be positive and finite [rad/s]; got minimum {omega.min()!r}")
    if np.any(np.diff(omega) <= 0.0):
        i = int(np.argmax(np.diff(omega) <= 0.0))
        raise QualitiesError(f"omega must increase strictly; omega[{i + 1}]={omega[i + 1]!r} <= {omega[i]!r}")
    if not np.all(np.isfinite(H)) or np.any(H == 0.0):
        i = int(np.argmax(~np.isfinite(H) | (H == 0.0)))
        raise QualitiesError(f"H must be finite and non-zero; H[{i}]={H[i]!r} at omega={omega[i]!r} rad/s")
    return omega, H


def unwrapped_phase(H: ComplexArray, *, branch_start: float = -math.pi) -> FloatArray:
    """Phase of ``H`` unwrapped along frequency [rad], the first value in (start − π, start + π].

    Parameters
    ----------
    H : complex array (n_omega,)
        Frequency response in increasing frequency order.
    branch_start : float
        Centre of the branch for the lowest frequency [rad] (−π/2 for an attitude response).
    """
    phase = np.unwrap(np.angle(np.asarray(H, dtype=complex)))
    turns = np.ceil((phase[0] - branch_start - math.pi) / (2.0 * math.pi))
    return phase - 2.0 * math.pi * turns


def crossing(omega: FloatArray, values: FloatArray, level: float, *,
             direction: Literal["down", "up"] = "down") -> float:
    """First frequency at which ``values`` crosses ``level``, interpolated against log ω [rad/s].

    Parameters
    ----------
    omega : array (n,)
        Increasing frequencies [rad/s].
    values : array (n,)
        Phase [rad] or gain [dB] at ``omega``.
    level : float
        Level to cross (same unit as ``values``).
    direction : {"down", "up"}
        ``"down"``: values go from ≥ level to < level (phase and gain falling with frequency).

    Returns
    -------
    float
        The crossing frequency, or NaN when ``values`` never crosses ``level`` in that direction.

    Examples
    --------
    >>> crossing(np.array([1.0, 10.0]), np.array([0.0, -2.0]), -1.0)  # halfway in log ω
    3.1622776601683795
    """
    omega = np.asarray(omega, dtype=float)
    v = np.asarray(values, dtype=float) - level
    if direction == "up":
        v = -v
    elif direction != "down":
        raise QualitiesError(f"direction {direction!r} is not 'down' or 'up'")
    hits = np.flatnonzero((v[:-1] >= 0.0) & (v[1:] < 0.0))
    if hits.size == 0:
        return math.nan
    i = int(hits[0])
    lw = np.log(omega[i : i + 2])
    fraction = v[i] / (v[i] - v[i + 1])  # v[i] >= 0 > v[i+1], so 0 <= fraction < 1
    return float(np.exp(lw[0] + fraction * (lw[1] - lw[0])))


def _at(omega: FloatArray, values: FloatArray, target: float) -> float:
    """``values`` interpolated linearly against log ω at ``target``; NaN outside the data."""
    if not omega[0] <= target <= omega[-1]:
        return math.nan
    return float(np.interp(math.log(target), np.log(omega), values))
