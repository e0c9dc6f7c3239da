"""Stability margins of a loop broken at one point: gain, phase, disk, delay, sensitivity peak.

Conventions (docs/control.md §5), the same as python-control's ``stability_margins`` and
``disk_margins``: negative feedback around ``L``; at each gain crossing (``|L| = 1``) the phase margin is
``(∠L mod 2π) − π``; at each phase crossing (``L`` real and negative) the gain margin is ``1/|L|``.  The
reported phase margin is the one of smallest magnitude over all crossings, the gain margin the one of
smallest ``|log GM|`` (a margin below 1 means a *decrease* of gain by that much destabilises, as on a
conditionally stable loop).  The delay margin is ``min (PM_i mod 2π)/ω_i`` over the crossings (a delay
turns each crossing clockwise until one reaches −1); the symmetric disk margin is ``α = 1/max_ω |S − ½|`` with ``S = 1/(1 + L)`` (skew 0), and
``±20 log10((1 + α/2)/(1 − α/2))`` dB, ``±2 atan(α/2)`` of phase at once.  Crossings are found on the
frequency grid and refined on the loop function itself (Brent's method to 1e-12 relative), so the
margins do not depend on the grid once it brackets every crossing.

Margins alone do not prove stability (an unstable open loop needs encirclements): every design and
check here also takes the closed-loop eigenvalues (:mod:`.loops`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from .._typing import ComplexArray, FloatArray
from ..errors import ArgumentError

__all__ = ["LoopMargins", "loop_margins", "screening_margins", "disk_gain_db", "disk_phase", "interpolated_loop"]

LoopFunction = Callable[[FloatArray], ComplexArray]


def disk_gain_db(alpha: float) -> float:
    """The gain variation (±, dB) a symmetric disk margin ``α`` tolerates: ``20 log10((1 + α/2)/(1 − α/2))``."""
    if alpha >= 2.0:
        return math.inf
    return 20.0 * math.log10((1.0 + alpha / 2.0) / (1.0 - alpha / 2.0))


def disk_phase(alpha: float) -> float:
    """The phase variation (±, rad) a symmetric disk margin ``α`` tolerates: ``2 atan(α/2)``."""
    return 2.0 * math.atan(alpha / 2.0)


@dataclass(frozen=True)
class LoopMargins:
    """Margins of one broken loop; frequencies in rad/s, phases in rad, gains as ratios.

    ``gain_margin`` is ``inf`` when the phase never crosses −180°, ``phase_margin`` ``inf`` when the
    gain never crosses 1 (then ``crossover`` is ``nan``).
    """

    gain_margin: float
    gain_margin_frequency: float
    phase_margin: float
    crossover: float
    delay_margin: float
    delay_margin_frequency: float
    disk_margin: float
    disk_margin_frequency: float
    sensitivity_peak: float
    sensitivity_peak_frequency: float
    crossovers: tuple[float, ...]
    phase_crossings: tuple[float, ...]
    omega_max: float

    @property
    def gain_margin_db(self) -> float:
        """``20 log10 GM`` (negative for a lower gain margin)."""
        return 20.0 * math.log10(self.gain_margin) if self.gain_margin > 0 else -math.inf

    @property
    def sensitivity_peak_db(self) -> float:
        return 20.0 * math.log10(self.sensitivity_peak)

    def to_dict(self) -> dict[str, object]:
        """JSON form, margins in dB and degrees as the specification states them (frequencies rad/s)."""
        return {
            "gain_margin_db": self.gain_margin_db, "gain_margin_frequency_rad_s": self.gain_margin_frequency,
            "phase_margin_deg": math.degrees(self.phase_margin), "crossover_rad_s": self.crossover,
            "delay_margin_s": self.delay_margin, "delay_margin_frequency_rad_s": self.delay_margin_frequency,
            "disk_margin": self.disk_margin, "disk_margin_frequency_rad_s": self.disk_margin_frequency,
            "disk_gain_db": disk_gain_db(self.disk_margin), "disk_phase_deg": math.degrees(disk_phase(self.disk_margin)),
            "sensitivity_peak_db": self.sensitivity_peak_db,
            "sensitivity_peak_frequency_rad_s": self.sensitivity_peak_frequency,
            "crossovers_rad_s": list(self.crossovers), "phase_crossings_rad_s": list(self.phase_crossings),
            "omega_max_rad_s": self.omega_max,
        }


def _grid_interpolant(omega: FloatArray, L: ComplexArray) -> LoopFunction:
    """Real and imaginary parts linear in log ω between the grid points (screening only)."""
    logw = np.log(omega)

    def f(w: FloatArray) -> ComplexArray:
        lw = np.log(np.asarray(w, dtype=float))
        return np.interp(lw, logw, L.real) + 1j * np.interp(lw, logw, L.imag)

    return f


def _grid_roots(omega: FloatArray, values: FloatArray) -> list[float]:
    """Sign changes of ``values``, interpolated linearly in log ω (screening)."""
    i = np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)
    a, b = values[i], values[i + 1]
    lw = np.log(omega)
    return list(np.exp(lw[i] + a / (a - b) * (lw[i + 1] - lw[i])))


def _refine_roots(f: Callable[[float], float], omega: FloatArray, values: FloatArray,
                  refine: bool = True) -> list[float]:
    if not refine:
        return _grid_roots(omega, values)
    roots = []
    for i in np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) <= 0):
        a, b = float(omega[i]), float(omega[i + 1])
        fa, fb = f(a), f(b)
        if fa == 0.0:
            roots.append(a)
        elif fa * fb < 0:
            roots.append(scipy.optimize.brentq(f, a, b, xtol=1e-14, rtol=1e-13))
    return sorted(set(roots))


def _peak(g: Callable[[float], float], omega: FloatArray, values: FloatArray,
          refine_peaks: bool = True) -> tuple[float, float]:
    """Largest value of ``g`` over the grid, refined between the neighbours of the grid maximum."""
    i = int(np.argmax(values))
    lo, hi = float(omega[max(i - 1, 0)]), float(omega[min(i + 1, omega.size - 1)])
    best_w, best = float(omega[i]), float(values[i])
    if hi > lo and refine_peaks:
        res = scipy.optimize.minimize_scalar(lambda w: -g(w), bounds=(lo, hi), method="bounded",
                                             options={"xatol": 1e-10 * hi})
        if -res.fun > best:
            best_w, best = float(res.x), float(-res.fun)
    return best_w, best


def loop_margins(loop: LoopFunction, omega: FloatArray, *, refine: bool = True,
                 values: ComplexArray | None = None) -> LoopMargins:
    """Margins of the loop ``L(ω)`` (a vectorised function of frequency [rad/s]) over the grid ``omega``.

    The grid must be increasing and bracket every crossing (for a discrete loop, stop below π/T).
    ``refine=False`` interpolates the crossings linearly in log ω between grid points and takes the
    peaks at grid points (a screening mode for the design search, no further evaluation of ``loop``);
    ``values`` are ``loop(omega)`` when already known.
    """
    omega = np.asarray(omega, dtype=float)
    if omega.ndim != 1 or omega.size < 3 or not np.all(np.diff(omega) > 0) or omega[0] <= 0:
        raise ArgumentError("omega must be an increasing grid of at least 3 positive frequencies [rad/s]")
    L = np.asarray(loop(omega) if values is None else values, dtype=complex)
    if L.shape != omega.shape or not np.all(np.isfinite(L)):
        raise ArgumentError("the loop function must return finite complex values, one per frequency")

    if not refine:
        return screening_margins(omega, L)

    def one(w: float) -> complex:
        return complex(np.asarray(loop(np.array([w])))[0])

    # gain crossings and phase margins
    wc = _refine_roots(lambda w: math.log(abs(one(w))), omega, np.log(np.abs(L)), refine)
    pms = [float(np.remainder(np.angle(one(w)), 2 * math.pi)) - math.pi for w in wc]
    if pms:
        k = int(np.argmin(np.abs(pms)))
        pm, crossover = pms[k], wc[k]
        # a delay turns L(jω_i) clockwise by ω_i τ: it reaches −1 after (PM_i mod 2π) at crossing i
        dms = [float(np.remainder(p, 2 * math.pi)) / w for p, w in zip(pms, wc, strict=True)]
        j = int(np.argmin(dms))
        dm, dm_w = dms[j], wc[j]
    else:
        pm, crossover, dm, dm_w = math.inf, math.nan, math.inf, math.nan
    # phase crossings: Im L = 0 with Re L < 0
    w180 = [w for w in _refine_roots(lambda w: one(w).imag, omega, L.imag, refine) if one(w).real < 0]
    if w180:
        gms = [1.0 / abs(one(w)) if abs(one(w)) > 0 else math.inf for w in w180]
        k = int(np.argmin(np.abs(np.log(gms))))
        gm, gm_w = gms[k], w180[k]
    else:
        gm, gm_w = math.inf, math.nan
    # sensitivity peak and symmetric disk margin
    S = 1.0 / (1.0 + L)
    s_w, s_peak = _peak(lambda w: abs(1.0 / (1.0 + one(w))), omega, np.abs(S), refine)
    d_w, d_peak = _peak(lambda w: abs(1.0 / (1.0 + one(w)) - 0.5), omega, np.abs(S - 0.5), refine)
    return LoopMargins(float(gm), float(gm_w), float(pm), float(crossover), float(dm), float(dm_w),
                       float(1.0 / d_peak), float(d_w), float(s_peak), float(s_w), tuple(wc), tuple(w180),
                       float(omega[-1]))


def screening_margins(omega: FloatArray, L: ComplexArray) -> LoopMargins:
    """:func:`loop_margins` with ``refine=False``, every crossing at once: the same values as evaluating the
    grid interpolant crossing by crossing (``np.interp`` point by point), without a Python loop."""
    f = _grid_interpolant(omega, L)
    wc = np.array(_grid_roots(omega, np.log(np.abs(L))), dtype=float)
    if wc.size:
        pms = np.remainder(np.angle(f(wc)), 2 * math.pi) - math.pi
        k = int(np.argmin(np.abs(pms)))
        pm, crossover = float(pms[k]), float(wc[k])
        dms = np.remainder(pms, 2 * math.pi) / wc
        j = int(np.argmin(dms))
        dm, dm_w = float(dms[j]), float(wc[j])
    else:
        pm, crossover, dm, dm_w = math.inf, math.nan, math.inf, math.nan
    roots = np.array(_grid_roots(omega, L.imag), dtype=float)
    at = f(roots) if roots.size else np.zeros(0, dtype=complex)
    w180, L180 = roots[at.real < 0], at[at.real < 0]
    if w180.size:
        mag = np.abs(L180)
        gms = np.where(mag > 0, 1.0 / np.where(mag > 0, mag, 1.0), math.inf)
        k = int(np.argmin(np.abs(np.log(gms))))
        gm, gm_w = float(gms[k]), float(w180[k])
    else:
        gm, gm_w = math.inf, math.nan
    S = 1.0 / (1.0 + L)
    s_k = int(np.argmax(np.abs(S)))
    d = np.abs(S - 0.5)
    d_k = int(np.argmax(d))
    return LoopMargins(gm, gm_w, pm, crossover, dm, dm_w, float(1.0 / d[d_k]), float(omega[d_k]),
                       float(np.abs(S[s_k])), float(omega[s_k]), tuple(float(w) for w in wc),
                       tuple(float(w) for w in w180), float(omega[-1]))


def interpolated_loop(omega: FloatArray, L: ComplexArray) -> LoopFunction:
    """A loop function from samples (a measured response): log-magnitude and continuous phase linear in
    log ω between the samples; outside the samples it raises (no extrapolation)."""
    omega = np.asarray(omega, dtype=float)
    L = np.asarray(L, dtype=complex)
    logw = np.log(omega)
    logm = np.log(np.abs(L))
    ph = np.unwrap(np.angle(L))

    def f(w: FloatArray) -> ComplexArray:
        w = np.asarray(w, dtype=float)
        if np.any(w < omega[0] * (1 - 1e-12)) or np.any(w > omega[-1] * (1 + 1e-12)):
            raise ArgumentError(f"frequency outside the measured band {omega[0]:.4g}-{omega[-1]:.4g} rad/s")
        lw = np.log(w)
        return np.exp(np.interp(lw, logw, logm) + 1j * np.interp(lw, logw, ph))

    return f
