"""What each step of an identification did: the structure-reduction log and each optimiser run's statistics.

:class:`ReductionStep` is one step of :func:`~minirotor.ident.reduction.reduce_structure` (docs/method.md
§5.5); :class:`FitStatistics` the evaluations, time and J_ave of one run (the full fit, or one refit of
the reduction), so that a report describes each fit by its own numbers (issue 18).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .accuracy import format_percent

__all__ = ["FELL_RTOL", "ReductionStep", "FitStatistics"]


@dataclass(frozen=True, slots=True)
class ReductionStep:
    """One step of the structure-reduction loop (docs/method.md §5.5).

    Parameters
    ----------
    parameter : str
        The parameter removed (fixed at ``value``).
    reason : str
        ``"insensitive"`` or ``"correlated"``.
    insensitivity_percent, cramer_rao_percent : float
        Its I % and CR % before removal.
    correlated_with : str
        The parameter it was most correlated with ('' if not applicable), and ``correlation`` ρ.
    value : float
        The value it was fixed at (0 removes the term).
    j_ave_before, j_ave_after : float
        J_ave before removal and after reconvergence.
    accepted : bool
        False when the removal was undone (see ``rejected_because``).
    f_statistic : float
        Partial F-statistic of the removal, ΔJ / s² with s² = J / (m − n) of the larger model
        (:func:`minirotor.ident.reduction.reduce_structure`); NaN when not computed.
    rejected_because : str
        Why a rejected step was undone: ``"rise"`` (J_ave rose by more than the allowance),
        ``"significant"`` (the F-statistic exceeded its limit: the data need the parameter) or
        ``"unfittable: <reason>"`` (no model could be fitted without it, e.g. M singular).
    detail : str
        Why its I % and CR % mean nothing, when they do not (e.g. ``"at its bound 0"``): printed
        instead of them.
    """

    parameter: str
    reason: str
    insensitivity_percent: float
    cramer_rao_percent: float
    correlated_with: str
    correlation: float
    value: float
    j_ave_before: float
    j_ave_after: float
    accepted: bool
    f_statistic: float = float("nan")
    rejected_because: str = ""
    detail: str = ""

    def describe(self) -> str:
        """One line: what was removed, why, and the J_ave change."""
        if self.detail:
            why = f"{self.reason}: {self.detail}"
        elif self.reason == "insensitive":
            why = f"insensitive, I = {format_percent(self.insensitivity_percent)} %"
        else:
            why = (f"correlated, CR = {format_percent(self.cramer_rao_percent)} %, rho({self.correlated_with}) = "
                   f"{self.correlation:+.3f}")
        if self.accepted:
            verdict = ""
        elif self.rejected_because == "significant":
            verdict = "  REJECTED (significant rise: the data need it; step undone)"
        elif self.rejected_because.startswith("unfittable"):
            return (f"fix {self.parameter} = 0 ({why}): REJECTED, the reduced model cannot be fitted "
                    f"({self.rejected_because.removeprefix('unfittable: ')}); parameter kept")
        else:
            verdict = "  REJECTED (J_ave rose too much; step undone)"
        f_text = "" if self.f_statistic != self.f_statistic else f", F = {self.f_statistic:.3g}"
        if self.f_statistic == 0.0 and self.j_ave_after < self.j_ave_before * (1.0 - FELL_RTOL):
            f_text += " (J fell: the fit before had not reached its minimum)"
        return (
            f"fix {self.parameter} = {self.value:.4g} ({why}): J_ave {self.j_ave_before:.4g} -> "
            f"{self.j_ave_after:.4g}{f_text}{verdict}"
        )


FELL_RTOL = 1e-6
"""A refit whose J is below the previous fit's by more than this fraction found a lower minimum (the
previous fit had stopped short of its own); a smaller fall is the optimiser's tolerance.  Either way the
F-statistic of the removal is 0 (:func:`~minirotor.ident.reduction.reduce_structure`), never negative."""


@dataclass(frozen=True, slots=True)
class FitStatistics:
    """What one optimiser run cost and reached: the full fit, or one refit of the structure reduction.

    Parameters
    ----------
    label : str
        Which fit (``"full fit"``, ``"refit 3: fix tau_lon = 0"``, ...).
    n_free : int
        Free parameters of that fit.
    n_evaluations : int
        Its cost evaluations (over all its starts).
    elapsed : float
        Its wall time [s].
    j_ave : float
        The J_ave it reached.
    converged : bool
        Whether it met its tolerance.
    outcome : str
        For a refit: ``"accepted"``, or why it was rejected; '' for the full fit.
    """

    label: str
    n_free: int
    n_evaluations: int
    elapsed: float
    j_ave: float
    converged: bool
    outcome: str = ""

    def row(self) -> tuple[str, ...]:
        """The cells of the report's "Fits" table."""
        return (self.label, str(self.n_free), str(self.n_evaluations), f"{self.elapsed:.3g}", f"{self.j_ave:.4g}",
                "converged" if self.converged else "NOT converged", self.outcome)

    def to_dict(self) -> dict[str, Any]:
        return {"fit": self.label, "free_parameters": self.n_free, "evaluations": self.n_evaluations,
                "elapsed_s": self.elapsed, "j_ave": self.j_ave, "converged": self.converged, "outcome": self.outcome}
