"""Identification results: FitResult (its reduction log and per-fit statistics are :mod:`.history`'s, its
fixed-format Report :mod:`.layout`'s).

``FitResult.summary()`` (text; ``report()`` is the structured report) reads like lmfit's ``fit_report``:
fit statistics, the cost per pair, each estimate ± its Cramér–Rao bound with CR % and I %, the strong
correlations and the structure-reduction log, with the guideline flags of docs/method.md §5.2 and §5.4.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._typing import ComplexArray, FloatArray, readonly
from ..errors import AccuracyWarning
from ..model import LinearModel, ParameterSet, Preset
from .accuracy import (
    CR_PERCENT_MAX,
    HIGH_CORRELATION,
    INSENSITIVITY_PERCENT_MAX,
    Accuracy,
    at_bound,
    format_percent,
    meaningless_bounds,
    not_determined,
)
from .cost import CostData
from .history import FitStatistics, ReductionStep
from .layout import Report, Section

if TYPE_CHECKING:
    from collections.abc import Mapping

    from ..model import ModelStructure
    from ..model.presets import PhysicalQuantity
    from .fit import FitOptions
    from .response import FrequencyResponse

__all__ = [
    "J_AVE_MAX",
    "J_AVE_EXCELLENT",
    "J_PAIR_MAX",
    "Section",
    "Report",
    "ReductionStep",
    "FitStatistics",
    "FitResult",
]

J_AVE_MAX = 100.0
"""Guideline J_ave ≤ 100: acceptable for flight-dynamics modelling (docs/method.md §5.2)."""
J_AVE_EXCELLENT = 50.0
"""J_ave ≤ 50: nearly indistinguishable from the data (docs/method.md §5.2)."""
J_PAIR_MAX = 200.0
"""An individual J_l ≤ 150–200 is tolerable when J_ave ≤ 100; the upper end (docs/method.md §5.2)."""

_CONVENTION_TEXT = {
    "gauss-newton": "gauss-newton, H = S'S = 1/2 d2J/dtheta2",
    "full": "full, H = 2 S'S = d2J/dtheta2",
    "residual-variance": "residual-variance, H = S'S / (J/(m-n))",
}


_PLAIN_NOTE = ("(these guidelines are judged on the plain Gauss–Newton bounds, CIFER's; what the data do not "
               "determine is judged on the calibrated ones: Not determined, docs/conventions.md)")


@dataclass(frozen=True, slots=True)
class FitResult:
    """The outcome of a frequency-domain parameter fit (docs/method.md §5).

    Parameters
    ----------
    structure : ModelStructure
    parameters : ParameterSet
        Identified set (free parameters at their estimates; fixed and tied as given).
    start : ParameterSet
        The starting set.
    data : CostData
        The fitted pairs and points.
    model_responses : tuple of ComplexArray
        The identified model's response at each pair's points.
    pair_costs : FloatArray
        J_l per pair.
    accuracy : Accuracy
        CR bounds, insensitivities and correlations of the free parameters.
    responses : tuple of FrequencyResponse
        The data responses (for plots), possibly empty.
    n_evaluations : int
        Cost evaluations over all starts.
    message : str
        The optimiser's final message.
    elapsed : float
        Wall time [s].
    start_costs : FloatArray
        Final J_ave of each start.
    options : FitOptions
    reduction : tuple of ReductionStep
        The reduction log (empty when no reduction was run).
    converged : bool
        True only when ``least_squares`` met a tolerance (status > 0) for the best start; False when
        it ran out of evaluations (status 0) or failed.
    cost_trace : FloatArray
        J_ave after each cost evaluation of the run that produced these values (the best start's;
        trial steps the optimiser rejected included), for the verdict's advice on a fit that did not
        converge: was the cost still falling at the end?  Empty when not recorded.
    fits : tuple of FitStatistics
        Every optimiser run behind this result, in order: the full fit, then each refit of the
        structure reduction, accepted or not.  Empty for a single fit (its own ``n_evaluations`` and
        ``elapsed`` are its statistics).
    refit_of : int
        The reduction step whose refit produced these values (1-based), 0 for the full fit.
        ``n_evaluations`` and ``elapsed`` are always those of that one run, never a sum.
    """

    structure: ModelStructure
    parameters: ParameterSet
    start: ParameterSet
    data: CostData
    model_responses: tuple[ComplexArray, ...]
    pair_costs: FloatArray
    accuracy: Accuracy
    responses: tuple[FrequencyResponse, ...]
    n_evaluations: int
    message: str
    elapsed: float
    start_costs: FloatArray
    options: FitOptions
    reduction: tuple[ReductionStep, ...] = field(default=())
    converged: bool = True
    cost_trace: FloatArray = field(default_factory=lambda: np.zeros(0))
    fits: tuple[FitStatistics, ...] = field(default=())
    refit_of: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "pair_costs", readonly(np.asarray(self.pair_costs, dtype=float)))
        object.__setattr__(self, "cost_trace", readonly(np.asarray(self.cost_trace, dtype=float)))
        object.__setattr__(self, "start_costs", readonly(np.asarray(self.start_costs, dtype=float)))
        object.__setattr__(self, "model_responses", tuple(readonly(np.asarray(t)) for t in self.model_responses))

    # ---- costs -------------------------------------------------------------------------------
    @property
    def cost(self) -> float:
        """J = Σ_l J_l."""
        return float(np.sum(self.pair_costs))

    @property
    def average_cost(self) -> float:
        """J_ave = J / n_TF (docs/method.md §5.2)."""
        return float(np.mean(self.pair_costs))

    @property
    def pair_labels(self) -> tuple[str, ...]:
        """``"output/input"`` of each fitted pair."""
        return tuple(p.label for p in self.data.pairs)

    def statistics(self, label: str = "full fit", outcome: str = "") -> FitStatistics:
        """This run's own :class:`FitStatistics`."""
        return FitStatistics(label, len(self.accuracy.names), self.n_evaluations, self.elapsed, self.average_cost,
                             self.converged, outcome)

    @property
    def total_evaluations(self) -> int:
        """Cost evaluations of every run behind this result (:attr:`fits`), or of this one."""
        return sum(f.n_evaluations for f in self.fits) if self.fits else self.n_evaluations

    def not_determined(self) -> dict[str, str]:
        """Free parameters the data do not determine, name -> reason
        (:func:`~minirotor.ident.accuracy.not_determined`: at a bound, no finite bound, calibrated CR or I
        beyond the guidelines; a delay's guideline is absolute, docs/conventions.md)."""
        return not_determined(self.accuracy, self.parameters, set(dict(self.structure.delays).values()))

    # ---- models and exports -----------------------------------------------------------------
    @property
    def model(self) -> LinearModel:
        """The identified LinearModel."""

        return LinearModel.from_parameters(self.structure, self.parameters)

    def to_control(self) -> Any:
        """The identified model as a python-control ``StateSpace`` (delays as in ``LinearModel``)."""
        return self.model.to_control()

    def to_preset(self, *, name: str = "identified", title: str = "",
                  physical: Mapping[str, PhysicalQuantity] | None = None) -> Preset:
        """The identified model as a :class:`~minirotor.model.Preset`, provenance in each parameter.

        ``physical`` (a mapping name -> :class:`~minirotor.model.presets.PhysicalQuantity`, e.g. the
        start preset's ``physical``) is carried over, so that flying qualities of the identified model
        can use the thrust, inertias and hub height (k_β/(T h), seed Table 3).
        """

        params = []
        acc = self.accuracy
        loose = self.not_determined()
        empty = meaningless_bounds(acc, self.parameters)
        for _, p in self.parameters.items():
            if p.name in acc.names:
                i = acc.index(p.name)
                note = (f"NOT DETERMINED ({loose[p.name]})" if p.name in empty else
                        f"CR {format_percent(acc.cramer_rao_percent[i])} %, "
                        f"I {format_percent(acc.insensitivity_percent[i])} %"
                        + (f"; NOT DETERMINED ({loose[p.name]})" if p.name in loose else ""))
                params.append(replace(p, source="identified (minirotor DERIVID)", note=note))
            else:
                params.append(p)
        notes = (
            f"identified by minirotor: J_ave = {self.average_cost:.4g} over {self.data.n_pairs} pairs "
            f"({', '.join(self.pair_labels)})"
            + (f"; NOT DETERMINED by the data: {', '.join(loose)}" if loose else "")
        )
        return Preset(
            name=name,
            title=title or f"identified model ({name})",
            structure=self.structure,
            parameters=ParameterSet(params),
            physical=dict(physical or {}),
            notes=notes,
        )

    def to_toml(self, path: str | Path, *, name: str = "identified", title: str = "",
                physical: Mapping[str, PhysicalQuantity] | None = None) -> Path:
        """Write the identified model in the preset TOML format; returns the path."""
        path = Path(path)
        return self.to_preset(name=name, title=title, physical=physical).write(path)

    # ---- guidelines --------------------------------------------------------------------------
    def guideline_failures(self) -> list[str]:
        """Every failed guideline: CR ≤ 20 %, I ≤ 10 % (§5.4), J_ave ≤ 100, J_l ≤ 200 (§5.2)."""
        out = self.accuracy.failures()
        if self.average_cost > J_AVE_MAX:
            out.append(f"J_ave = {self.average_cost:.4g} > {J_AVE_MAX:g}")
        for label, j in zip(self.pair_labels, self.pair_costs, strict=True):
            if j > J_PAIR_MAX:
                out.append(f"J({label}) = {j:.4g} > {J_PAIR_MAX:g}")
        return out

    @property
    def meets_guidelines(self) -> bool:
        """True when no guideline fails."""
        return not self.guideline_failures()

    def warn_guidelines(self, stacklevel: int = 2) -> None:
        """Warn with :class:`AccuracyWarning` listing the failed guidelines (if any)."""
        fails = self.guideline_failures()
        if fails:
            warnings.warn(
                "identification guidelines not met: " + "; ".join(fails), AccuracyWarning, stacklevel=stacklevel + 1
            )

    # ---- report ------------------------------------------------------------------------------
    def summary(self, format: str = "text") -> str:
        """:meth:`report` as ``"text"`` (default), ``"markdown"`` or ``"html"``, like every ``summary()``."""
        return self.report().render(format)

    def report(self) -> Report:
        """The fit report: statistics, costs per pair, estimates, correlations, reduction log."""
        acc = self.accuracy
        start_values = self.start.values()
        j_flag = "ok" if self.average_cost <= J_AVE_EXCELLENT else (
            "acceptable" if self.average_cost <= J_AVE_MAX else "FAILS")
        stats = Section(
            "Fit Statistics",
            lines=(
                f"# pairs (n_TF)      = {self.data.n_pairs}",
                f"# frequency points  = {self.data.n_residuals // 2}",
                f"# free parameters   = {len(acc.names)}",
                "fit                 = " + (f"the refit of reduction step {self.refit_of} (each fit under Fits)"
                                             if self.refit_of else "the full fit"
                                             + (" (each refit of the reduction under Fits)" if self.fits else "")),
                f"# evaluations       = {self.n_evaluations}"
                + (f" over {self.start_costs.size} starts" if self.start_costs.size > 1 else ""),
                f"J_ave               = {self.average_cost:.4g}  "
                f"({j_flag}: <= {J_AVE_EXCELLENT:g} excellent, <= {J_AVE_MAX:g} acceptable)",
                f"J (sum)             = {self.cost:.4g}",
                f"Hessian convention  = {_CONVENTION_TEXT[acc.convention]}",
                f"optimiser           = {'converged' if self.converged else 'NOT converged'}: {self.message}",
                f"time                = {self.elapsed:.3g} s",
            ),
        )
        cost_rows = tuple(
            (
                p.label,
                f"{j:.4g}",
                str(p.n_points),
                f"{p.band[0]:.3g}-{p.band[1]:.3g}",
                "" if j <= J_PAIR_MAX else f"> {J_PAIR_MAX:g}",
            )
            for p, j in zip(self.data.pairs, self.pair_costs, strict=True)
        )
        costs = Section(
            "Costs per pair",
            header=("pair", "J", "n_w", "band [rad/s]", "flag"),
            rows=cost_rows,
            lines=tuple(f"excluded {o}/{i}: {why}" for o, i, why in self.data.excluded),
        )
        rows = []
        loose = self.not_determined()
        empty = meaningless_bounds(acc, self.parameters)
        for _, p in self.parameters.items():
            if p.name in acc.names:
                i = acc.index(p.name)
                cr, ins = acc.cramer_rao_percent[i], acc.insensitivity_percent[i]
                flag = " ".join(
                    f for f, bad in (("CR", cr > CR_PERCENT_MAX), ("I", ins > INSENSITIVITY_PERCENT_MAX),
                                     ("NOT DETERMINED", p.name in loose)) if bad
                )
                if p.name in empty:
                    cells = ("not determined", "—", "—", "—")
                else:
                    cells = (f"+/- {acc.cramer_rao[i]:.3g}", format_percent(cr),
                             format_percent(acc.calibrated_cramer_rao_percent[i]), format_percent(ins))
                bound = at_bound(self.parameters, p.name)  # 3.06e-47 for a delay at 0 is the bound, printed 0
                value = f"{p.value if bound is None else bound:.5g}"
                rows.append((p.name, value, *cells, f"{start_values[p.name]:.4g}", p.unit, flag))
            else:
                status = f"tied to {p.tie}" if p.tie else "fixed"
                rows.append((p.name, f"{self.parameters.value(p.name):.5g}", f"({status})", "", "", "", "", p.unit,
                             ""))
        params = Section(
            "Parameters",
            header=("name", "value", "CR bound", "CR %", "CR cal %", "I %", "start", "unit", "flag"),
            rows=tuple(rows),
        )
        strong = acc.strong_correlations(HIGH_CORRELATION)
        corr = Section(
            f"Correlations (unreported |rho| < {HIGH_CORRELATION:g})",
            lines=tuple(f"C({a}, {b}) = {rho:+.4f}" for a, b, rho in strong) or ("none",),
        )
        sections = [stats, costs, params, corr]
        if self.fits:
            sections.append(Section(
                "Fits", header=("fit", "free", "evaluations", "time [s]", "J_ave", "optimiser", "outcome"),
                rows=tuple(f.row() for f in self.fits)))
        if loose:
            sections.append(Section("Not determined", lines=tuple(f"{n}: {why}" for n, why in loose.items())))
        if self.reduction:
            sections.append(
                Section("Structure reduction", lines=tuple(f"{k + 1}. {s.describe()}" for k, s in
                                                           enumerate(self.reduction)))
            )
        fails = self.guideline_failures()
        sections.append(Section("Guidelines", lines=tuple(fails) or ("all met (CR <= 20 %, I <= 10 %, "
                                                                   "J_ave <= 100, J <= 200 per pair)",)))
        if fails and any(f.startswith(f"{n}: ") for f in fails for n in acc.names):
            sections[-1] = replace(sections[-1], lines=(*sections[-1].lines, _PLAIN_NOTE))
        return Report("Frequency-domain fit (DERIVID)", tuple(sections))

    def to_dict(self) -> dict[str, Any]:
        """Plain values for JSON output."""
        acc = self.accuracy
        loose = self.not_determined()
        empty = meaningless_bounds(acc, self.parameters)

        def number(x: float, name: str) -> float | None:
            return None if name in empty or not np.isfinite(x) else float(x)

        return {
            "j_ave": self.average_cost,
            "j": self.cost,
            "pairs": {lab: float(j) for lab, j in zip(self.pair_labels, self.pair_costs, strict=True)},
            "parameters": {
                n: {
                    "value": float(v),
                    "cramer_rao": number(acc.cramer_rao[i], n),
                    "cramer_rao_percent": number(acc.cramer_rao_percent[i], n),
                    "cramer_rao_calibrated": number(acc.calibrated_cramer_rao[i], n),
                    "cramer_rao_calibrated_percent": number(acc.calibrated_cramer_rao_percent[i], n),
                    "insensitivity_percent": number(acc.insensitivity_percent[i], n),
                    "determined": n not in loose,
                    "not_determined_because": loose.get(n),
                }
                for i, (n, v) in enumerate(zip(acc.names, acc.values, strict=True))
            },
            "fixed": {n: self.parameters.value(n) for n in self.parameters.names if n not in acc.names},
            "hessian_convention": acc.convention,
            "reduction": [s.describe() for s in self.reduction],
            "guideline_failures": self.guideline_failures(),
            "evaluations": self.n_evaluations,
            "converged": self.converged,
            "optimiser_message": self.message,
            "elapsed_s": self.elapsed,
            "refit_of_reduction_step": self.refit_of,
            "fits": [f.to_dict() for f in self.fits] or [self.statistics().to_dict()],
        }

    def plot(self, output: str | None = None, input: str | None = None, ax: Any = None) -> Any:
        """Bode overlay of data and model for one pair (default the first); see plotting.fit."""
        from ..plotting.fit import fit_bode_plot

        return fit_bode_plot(self, output=output, input=input, ax=ax)


