"""What the verdict says beyond the cost: unstable modes the data do not support, and advice that helps.

Two questions of :class:`~minirotor.ident.pipeline.IdentificationResult` that need more than the fit's
cost and bounds (docs/conventions.md "Unstable modes in the verdict", "Advice on a fit that did not
converge"):

* :func:`unstable_modes`: every right-half-plane mode of the identified A = M⁻¹F that lies outside what
  the data support: below the lowest fitted frequency, or with a real part whose ±2 calibrated bound
  includes zero.  The bound is the first-order propagation of the calibrated Cramér–Rao covariance,
  σ²(Re λ) = gᵀ C g with g_i = Re ∂λ/∂θ_i = Re (wᴴ ∂A/∂θ_i v)/(wᴴ v) (v, w the right and left
  eigenvectors, ∂A/∂θ_i = M⁻¹(∂F/∂θ_i − ∂M/∂θ_i A)).  Such a mode is a caution, never by itself a reason
  not to trust the fit: hover models are unstable (the seed's R-50 has its slow translational mode at
  0.31 ± 0.09j 1/s, below every band its flight test can fit), and the fit has no stability
  constraint (docs/method.md §5.3).
* :func:`convergence_advice`: for a fit that ran out of evaluations, whether raising the limit can
  help (the cost was still falling at the end) or a nearer start is needed (it had stopped falling far
  from an acceptable fit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg

from .results import J_AVE_MAX

if TYPE_CHECKING:
    from .results import FitResult

__all__ = ["BOUND_MULTIPLE", "FALLING_MIN", "TAIL_FRACTION", "UnstableMode", "unstable_modes", "convergence_advice"]

BOUND_MULTIPLE = 2.0
"""A mode's real part is told from zero when it lies beyond ±2 calibrated bounds: the coverage the
calibration of the bounds was set for (90–98 % at ±2, docs/conventions.md)."""

SHARE_MIN = 0.3
"""A parameter is named as setting a mode when its contribution θ_i ∂Re λ/∂θ_i is at least this share of
the largest one."""


@dataclass(frozen=True, slots=True)
class UnstableMode:
    """A right-half-plane mode of an identified model that the data do not support.

    Attributes
    ----------
    eigenvalue : complex
        λ [1/s] (for a pair, the member with positive imaginary part).
    real_bound : float
        The calibrated 1σ bound on Re λ [1/s]; ``inf`` when it depends on a parameter without a finite bound.
    band : (float, float)
        The lowest and highest fitted frequency [rad/s] over every fitted pair.
    below_band : bool
        |λ| is below the lowest fitted frequency.
    parameters : tuple of str
        The free parameters that set Re λ (largest θ_i ∂Re λ/∂θ_i first).
    states : tuple of str
        The states that dominate its eigenvector.
    """

    eigenvalue: complex
    real_bound: float
    band: tuple[float, float]
    below_band: bool
    parameters: tuple[str, ...]
    states: tuple[str, ...]

    @property
    def bound_excludes_zero(self) -> bool:
        """Re λ lies beyond :data:`BOUND_MULTIPLE` calibrated bounds from zero."""
        return self.eigenvalue.real > BOUND_MULTIPLE * self.real_bound

    @property
    def doubling_time(self) -> float:
        """ln 2 / Re λ [s]."""
        return math.log(2.0) / self.eigenvalue.real

    @property
    def value_text(self) -> str:
        """λ as printed: ``+0.308 ± 0.0938j`` or ``+1.74``."""
        lam = self.eigenvalue
        return f"{lam.real:+.3g} ± {abs(lam.imag):.3g}j" if lam.imag else f"{lam.real:+.3g}"

    def describe(self, not_determined: tuple[str, ...] = ()) -> str:
        """One line for the verdict's cautions."""
        lam = self.eigenvalue
        value = self.value_text
        who = ", ".join(f"{n} (NOT DETERMINED)" if n in not_determined else n for n in self.parameters)
        where = []
        if self.below_band:
            where.append(f"|λ| = {abs(lam):.3g} rad/s lies below the fitted band "
                         f"({self.band[0]:.3g}-{self.band[1]:.3g} rad/s), so the data do not reach it and its "
                         "growth is the structure's extrapolation")
        if not self.bound_excludes_zero:
            where.append(f"its ±{BOUND_MULTIPLE:g} calibrated bounds include zero, so the data cannot tell "
                         "whether it is unstable")
        bound = ("Re λ has no finite bound" if not math.isfinite(self.real_bound)
                 else f"Re λ = {lam.real:+.3g} ± {self.real_bound:.2g} 1/s (calibrated bound)")
        return (f"unstable mode λ = {value} 1/s (time to double {self.doubling_time:.2g} s; states "
                f"{', '.join(self.states)}; set by {who or 'no single parameter'}): {'; and '.join(where)}; "
                f"{bound}. Check it against other evidence before relying on it: a simulation longer "
                "than a few doubling times diverges on it")

    def to_dict(self) -> dict[str, Any]:
        return {"eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag], "frequency": abs(self.eigenvalue),
                "real_part_bound_calibrated": self.real_bound if math.isfinite(self.real_bound) else None,
                "doubling_time_s": self.doubling_time, "fitted_band": list(self.band), "below_band": self.below_band,
                "bound_excludes_zero": self.bound_excludes_zero, "parameters": list(self.parameters),
                "states": list(self.states)}


def _sensitivities(fit: FitResult) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """A = M⁻¹F, M⁻¹ and ∂A/∂θ_i for every free parameter (a tie's followers included)."""
    structure, params = fit.structure, fit.parameters
    mats = structure.matrices(params.values())
    m_inv = np.linalg.inv(np.asarray(mats.M))
    a = m_inv @ np.asarray(mats.F)
    used = set(structure.parameter_names)
    d_a = []
    for name in fit.accuracy.names:
        drivers = [name, *(k for k in params.names if params[k].tie == name)]
        d = np.zeros_like(a)
        for k in drivers:
            if k in used:
                sens = structure.sensitivity(k)
                d += m_inv @ (np.asarray(sens.F) - np.asarray(sens.M) @ a)
        d_a.append(d)
    return a, m_inv, d_a


def unstable_modes(fit: FitResult) -> tuple[UnstableMode, ...]:
    """The right-half-plane modes of ``fit``'s model outside what the data support (module docstring)."""
    try:
        a, _, d_a = _sensitivities(fit)
    except np.linalg.LinAlgError:
        return ()  # M singular: the model's own reading fails first, and says so
    lam, left, right = scipy.linalg.eig(a, left=True, right=True)
    scale = max(1.0, float(np.abs(lam).max(initial=0.0)))
    omegas = np.concatenate([np.asarray(p.omega) for p in fit.data.pairs])
    band = (float(omegas.min()), float(omegas.max()))
    acc = fit.accuracy
    cr = np.asarray(acc.cramer_rao, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(np.isfinite(cr) & (cr > 0), np.asarray(acc.calibrated_cramer_rao) / cr, np.nan)
    cov = np.asarray(acc.covariance, dtype=float)
    values = np.asarray(acc.values, dtype=float)
    out = []
    for k in np.argsort(np.abs(lam)):
        value = complex(lam[k])
        if value.real <= 1e-9 * scale or value.imag < -1e-12 * scale:
            continue  # stable, an integrator, or the lower member of a pair
        v, w = right[:, k], left[:, k]
        denom = np.vdot(w, v)
        if abs(denom) < 1e-12 * np.linalg.norm(w) * np.linalg.norm(v):
            g = np.full(len(d_a), np.inf)  # a defective eigenvalue: no first-order sensitivity
        else:
            g = np.array([(np.vdot(w, d @ v) / denom).real for d in d_a])
        moves = g != 0.0
        if np.any(moves & ~np.isfinite(ratio)) or not np.all(np.isfinite(g)):
            sigma = math.inf
        else:
            gs = np.where(moves, g * np.nan_to_num(ratio), 0.0)
            c = np.where(np.outer(moves, moves), cov, 0.0)
            sigma = float(math.sqrt(max(float(gs @ c @ gs), 0.0)))
        below = abs(value) < band[0]
        mode = UnstableMode(value if abs(value.imag) > 1e-12 * scale else complex(value.real, 0.0), sigma, band,
                            below, _setters(acc.names, values, g), _states(fit, v))
        if below or not mode.bound_excludes_zero:
            out.append(mode)
    return tuple(out)


def _setters(names: tuple[str, ...], values: np.ndarray, g: np.ndarray) -> tuple[str, ...]:
    share = np.abs(np.nan_to_num(g * values, nan=0.0, posinf=0.0, neginf=0.0))
    if not share.size or share.max() == 0.0:
        return ()
    order = [i for i in np.argsort(-share) if share[i] >= SHARE_MIN * share.max()]
    return tuple(names[i] for i in order[:3])


def _states(fit: FitResult, v: np.ndarray) -> tuple[str, ...]:
    mag = np.abs(v) / max(float(np.abs(v).max()), 1e-300)
    return tuple(fit.structure.states[j] for j in np.argsort(-mag) if mag[j] >= 0.3)


FALLING_MIN = 0.01
"""The cost counts as still falling when its best value fell by more than 1 % over the last
:data:`TAIL_FRACTION` of the evaluations: at that rate as many evaluations again would lower J by some
5 %, worth a higher limit; less, and they would not change the verdict (the X-Cell start of the R-50
flight test: ten times the evaluations, 76 s, moved J_ave from 1583 to 1582)."""
TAIL_FRACTION = 0.2
"""The end of a run over which :data:`FALLING_MIN` is judged (at least 10 evaluations)."""

START_ADVICE = ("start nearer: from the preset of the most similar vehicle, or from one scaled to this rotor, "
                "`minirotor scale PRESET --factor N --law mach -o start.toml` (N = the preset's rotor radius over "
                "this rotor's), then `--start start.toml`")


def convergence_advice(fit: FitResult) -> str:
    """What to do about a fit that ran out of evaluations (docs/conventions.md): raise the limit only
    when the cost was still falling at the end; a nearer start when it had stopped far from an acceptable
    fit (J_ave > 100); otherwise say that more evaluations would not change it."""
    trace = np.minimum.accumulate(np.asarray(fit.cost_trace, dtype=float)) if fit.cost_trace.size else np.zeros(0)
    if trace.size < 10 or not np.all(np.isfinite(trace[-1:])):
        return "raise --max-evaluations (FitOptions.max_evaluations)"
    k = max(10, int(round(TAIL_FRACTION * trace.size)))
    k = min(k, trace.size - 1)
    fall = (trace[-k - 1] - trace[-1]) / max(trace[-1], 1e-300)
    seen = f"J_ave {trace[-k - 1]:.4g} -> {trace[-1]:.4g} over the last {k} evaluations"
    if fall > FALLING_MIN:
        return f"the cost was still falling ({seen}): raise --max-evaluations (FitOptions.max_evaluations)"
    if fit.average_cost > J_AVE_MAX:
        return (f"the cost had stopped falling ({seen}) far from an acceptable fit (J_ave > {J_AVE_MAX:g}): more "
                f"evaluations will not help; {START_ADVICE}")
    return (f"the cost had stopped falling ({seen}): more evaluations would hardly change the fit; the optimiser "
            "crawls along directions the data barely determine (see what is not determined)")
