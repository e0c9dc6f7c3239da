"""Model-structure reduction: remove unidentifiable parameters one at a time (docs/method.md §5.5).

Starting from a converged fit of a fully populated structure, each step

1. runs the accuracy analysis (:mod:`minirotor.ident.accuracy`);
2. picks the single most **insensitive** free parameter (largest I %, when above the I guideline),
   else the most **correlated** one (largest CR %, when above the CR guideline and its largest
   correlation with another parameter is |ρ| ≥ :data:`~minirotor.ident.accuracy.HIGH_CORRELATION` = 0.9,
   docs/method.md §5.5: a bound that is wide without a strong partner is not a correlation to remove);
3. removes it by fixing it at 0 (which deletes its term from M, F, G, H₀, H₁ or its delay) and
   reconverges.  When a zero would break the model (a singular M, or a fitted pair losing its only
   path) the parameter is kept, and the log says why: fixing it at its estimate instead would remove
   nothing from the structure and only make the other bounds conditional on a value the data did not
   determine;
4. a removal is undone, logged as rejected, and the parameter kept for good when either

   * J_ave rises by more than the allowance (:data:`J_AVE_RISE_MAX`), or
   * the rise is **significant**: the partial F-statistic F = ΔJ / s², with s² = J/(m − n) the
     residual variance of the larger model (m residuals, n free parameters), exceeds
     :data:`F_REMOVE_MAX` (the F-to-remove test of stepwise regression, Klein & Morelli, *Aircraft
     System Identification*, 2006, ch. 5).  Under the Gauss–Newton convention F ≈ (θ_i/CR_i)²/s²,
     i.e. the square of the parameter's distance from zero in *statistical* standard deviations.

   F is never negative: a refit whose J is lower than the fit's (the optimiser's tolerance, or a fit
   that had stopped short of its minimum) has F = 0, and the log says when J fell beyond the tolerance.

   The guideline bounds CR % ≤ 20 and I % ≤ 10 are stated for the cost of CIFER's scale, where
   J_ave of a good fit is 10–100; on clean data (J_ave ≈ 1) the same bounds flag parameters that the
   data determine to a few per cent, and the absolute allowance alone then removes real derivatives
   (the simulated R-50: Nv, Mu, Nr, Za, Zb); the F test keeps them;
5. stops when every remaining candidate meets I % ≤ 10 % and, unless no parameter is correlated with it
   by |ρ| ≥ 0.9, CR % ≤ 20 % (or has been kept).

Every fit has its own statistics: the result's ``n_evaluations`` and ``elapsed`` are those of the refit
that produced it (``refit_of``), and :attr:`FitResult.fits` lists the full fit and every refit.

Every step is logged in :attr:`FitResult.reduction` (parameter, reason, I %, CR %, J_ave before
and after).  The book's "no significant rise in J_ave" criterion is not public (§5.5, [U]); the
allowance defaults to one unit of J_ave per removed parameter, :data:`J_AVE_RISE_MAX`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, TypedDict

import numpy as np

from ..errors import IdentificationError, ModelError
from .accuracy import CR_PERCENT_MAX, HIGH_CORRELATION, INSENSITIVITY_PERCENT_MAX, meaningless_bounds
from .fit import fit_cost_data
from .results import FitResult, ReductionStep

if TYPE_CHECKING:
    from ..model import ParameterSet

__all__ = ["J_AVE_RISE_MAX", "F_REMOVE_MAX", "ReductionSettings", "reduce_structure"]

J_AVE_RISE_MAX = 1.0
"""Largest accepted rise of J_ave per removed parameter (docs/method.md §5.5 says 'a few units' [U]).

With the Gauss–Newton convention of §5.4, fixing θ_i at 0 raises J (the sum over pairs) by about
(θ_i/CR_i)² = (100/CR_i%)², so J_ave by that over n_TF.  One unit of J_ave per removal accepts the
removal of a parameter lying within about sqrt(n_TF) Cramér–Rao bounds of zero (3.5 for 12 pairs);
'a few units' (3) removed real speed derivatives of the simulated R-50 and biased the angular ones."""


F_REMOVE_MAX = 4.0
"""Largest partial F-statistic ΔJ/s² of an accepted removal (F-to-remove of stepwise regression,
Klein & Morelli 2006, ch. 5: 4 is about the 95 % point of F(1, ν) for large ν).  A parameter that
only carries noise raises J by about s²·χ²₁ (F ≈ 1); one the data need raises it by far more."""


class ReductionSettings(TypedDict, total=False):
    """Keyword arguments of :func:`reduce_structure` other than the fit and progress (any subset)."""

    cr_max: float
    insensitivity_max: float
    correlation_min: float
    j_ave_rise_max: float
    f_remove_max: float | None
    max_steps: int


def _candidate(
    fit: FitResult, cr_max: float, insensitivity_max: float, kept: set[str], correlation_min: float = HIGH_CORRELATION
) -> tuple[str, str] | None:
    """The next parameter to remove and why: the most insensitive (I % > ``insensitivity_max``), else the
    most correlated (CR % > ``cr_max`` with a partner at |ρ| ≥ ``correlation_min``), else None."""
    acc = fit.accuracy
    allowed = np.array([n not in kept for n in acc.names])
    big = np.finfo(float).max
    ins = np.where(allowed, np.nan_to_num(np.asarray(acc.insensitivity_percent), posinf=big), -1.0)
    if np.any(ins > insensitivity_max):
        return acc.names[int(np.argmax(ins))], "insensitive"
    partnered = np.array([abs(acc.max_correlation(n)[1]) >= correlation_min for n in acc.names])
    cr = np.where(allowed & partnered, np.nan_to_num(np.asarray(acc.cramer_rao_percent), posinf=big), -1.0)
    if np.any(cr > cr_max):
        return acc.names[int(np.argmax(cr))], "correlated"
    return None


def _predicted_start(fit: FitResult, name: str, value: float) -> ParameterSet:
    """Parameters with ``name`` fixed at ``value`` and the others moved to the quadratic-model optimum.

    With ΔJ ≈ Δθᵀ H Δθ and Δθ_p = δ held, the others minimise at Δθ_o = −H_oo⁺ H_op δ: a removed
    parameter's correlated partners take over its effect before reconvergence starts (without this
    a partner may have to cross zero, where |T| = 0 is a barrier of the dB cost).
    """
    acc = fit.accuracy
    i = acc.index(name)
    others = [k for k in range(len(acc.names)) if k != i]
    delta = value - float(acc.values[i])
    h = np.asarray(acc.hessian)
    step = -np.linalg.pinv(h[np.ix_(others, others)], rcond=1e-12) @ h[others, i] * delta
    lower, upper = fit.parameters.bounds()
    free = list(fit.parameters.free_names)
    moved = {}
    for k, d in zip(others, step, strict=True):
        n = acc.names[k]
        j = free.index(n)
        moved[n] = float(np.clip(acc.values[k] + d, lower[j], upper[j]))
    return fit.parameters.with_values(source=None, **moved, **{name: value}).fix(name)


def reduce_structure(
    fit: FitResult,
    *,
    cr_max: float = CR_PERCENT_MAX,
    insensitivity_max: float = INSENSITIVITY_PERCENT_MAX,
    correlation_min: float = HIGH_CORRELATION,
    j_ave_rise_max: float = J_AVE_RISE_MAX,
    f_remove_max: float | None = F_REMOVE_MAX,
    max_steps: int = 50,
    progress: Callable[[str], None] | None = None,
    warn: bool = True,
) -> FitResult:
    """Remove insensitive and correlated parameters until the guidelines hold (docs/method.md §5.5).

    Parameters
    ----------
    fit : FitResult
        A converged fit of the full structure.
    cr_max, insensitivity_max : float
        Guidelines [%] (default 20 and 10).
    correlation_min : float
        Smallest |ρ| with another parameter for a removal as correlated (default 0.9, §5.5).
    j_ave_rise_max : float
        Largest accepted rise of J_ave for one removal (default :data:`J_AVE_RISE_MAX`).
    f_remove_max : float or None
        Largest accepted partial F-statistic of one removal (default :data:`F_REMOVE_MAX`);
        ``None`` switches the significance test off (the allowance alone decides).
    max_steps : int
        Upper limit on removals.
    progress : callable(str), optional
        Called with one line per step (the CLI prints it on stderr).
    warn : bool
        Warn with :class:`~minirotor.errors.AccuracyWarning` if the final fit still fails a guideline.

    Returns
    -------
    FitResult
        The reduced fit, with the log of every step in ``reduction`` (earlier steps of ``fit``
        included).
    """
    if math.isnan(j_ave_rise_max):  # every comparison with NaN is False: every removal would be accepted
        raise IdentificationError(f"j_ave_rise_max={j_ave_rise_max!r}; expected a rise of J_ave (negative rejects all)")
    if f_remove_max is not None and math.isnan(f_remove_max):
        raise IdentificationError(f"f_remove_max={f_remove_max!r}; expected a number (or None for no F-test)")
    log = list(fit.reduction)
    fits = list(fit.fits) or [fit.statistics("full fit")]
    current = fit
    options = replace(fit.options, n_starts=1)
    kept: set[str] = set()  # parameters whose removal was rejected: they stay in the model
    for _ in range(max_steps):
        pick = _candidate(current, cr_max, insensitivity_max, kept, correlation_min)
        if pick is None or len(current.accuracy.names) <= 1:
            break
        name, reason = pick
        acc = current.accuracy
        i = acc.index(name)
        partner, rho = acc.max_correlation(name)
        detail = ""
        if name in meaningless_bounds(acc, current.parameters):  # its I % and CR % would be numbers of nothing
            why = current.not_determined().get(name, "")
            detail = why.split(":")[0] + ", not determined"
        trial = None
        failure = ""
        bounds = current.parameters[name]
        if not bounds.lower <= 0.0 <= bounds.upper:  # e.g. a time constant bounded below by 1 ms
            starts: tuple[ParameterSet, ...] = ()
            failure = f"0 lies outside its bounds [{bounds.lower:g}, {bounds.upper:g}]"
        else:
            starts = (_predicted_start(current, name, 0.0),
                      current.parameters.with_values(source=None, **{name: 0.0}).fix(name))
        # zero from the quadratic-model start, else zero from the current values.  Never fixed at the
        # estimate: that removes nothing from the structure and only makes the others' bounds conditional
        # on a value the data did not determine (measured: a random X-Cell-like vehicle's A_lon CR went
        # from 16.6 % to 4.4 % with τ_f "removed" at its estimate, the structure unchanged)
        for start in starts:
            try:
                trial = fit_cost_data(
                    current.structure, start, current.data, options=options, responses=current.responses, warn=False
                )
                break
            except (ModelError, IdentificationError) as exc:
                trial, failure = None, str(exc)
        if trial is None:
            # e.g. a time constant in M: fixed at 0 it makes M singular. Keep it, log why, go on.
            step = ReductionStep(
                parameter=name, reason=reason, insensitivity_percent=float(acc.insensitivity_percent[i]),
                cramer_rao_percent=float(acc.cramer_rao_percent[i]),
                correlated_with=partner if reason == "correlated" else "",
                correlation=rho if reason == "correlated" else float("nan"), value=0.0,
                j_ave_before=current.average_cost, j_ave_after=float("nan"), accepted=False,
                rejected_because=f"unfittable: {failure}", detail=detail,
            )
            log.append(step)
            if progress is not None:
                progress(f"reduction step {len(log)}: {step.describe()}")
            kept.add(name)
            continue
        value = trial.parameters.value(name)
        rise = trial.average_cost - current.average_cost
        dof = current.data.n_residuals - len(acc.names)
        s2 = current.cost / dof if dof > 0 and current.cost > 0 else float("nan")
        # never negative: a lower J after the removal is the tolerance, or a minimum the fit had not reached
        f_stat = max(trial.cost - current.cost, 0.0) / s2 if s2 == s2 else float("nan")
        if rise > j_ave_rise_max:
            because = "rise"
        elif f_remove_max is not None and f_stat == f_stat and f_stat > f_remove_max:
            because = "significant"
        else:
            because = ""
        step = ReductionStep(
            parameter=name,
            reason=reason,
            insensitivity_percent=float(acc.insensitivity_percent[i]),
            cramer_rao_percent=float(acc.cramer_rao_percent[i]),
            correlated_with=partner if reason == "correlated" else "",
            correlation=rho if reason == "correlated" else float("nan"),
            value=value,
            j_ave_before=current.average_cost,
            j_ave_after=trial.average_cost,
            accepted=not because,
            f_statistic=f_stat,
            rejected_because=because,
            detail=detail,
        )
        log.append(step)
        outcome = "accepted" if step.accepted else {"rise": "rejected: J_ave rose too much",
                                                   "significant": "rejected: significant (F)"}[because]
        fits.append(trial.statistics(f"refit {len(log)}: fix {name} = 0", outcome))
        if progress is not None:
            progress(f"reduction step {len(log)}: {step.describe()}")
        if not step.accepted:
            kept.add(name)
            continue
        current = replace(trial, refit_of=len(log))
    result = replace(current, start=fit.start, reduction=tuple(log), fits=tuple(fits))
    if warn:
        result.warn_guidelines(stacklevel=2)
    return result
