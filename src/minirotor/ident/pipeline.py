"""The identification pipeline: one call from flight records to a model and a verdict (docs/method.md).

:func:`identify` runs the CIFER chain of docs/method.md in order and returns one
:class:`IdentificationResult`; the ``identify`` and ``demo`` verbs of the command line are thin
wrappers of it, and a Python user gets exactly what they print::

    FRESPID → MISOSA → COMPOSITE   estimate_frequency_responses (per group of records)
    pair/band selection            select_pairs (or the pairs named in PipelineOptions.pairs)
    DERIVID                        _fit_step (robust_fit: staged multi-start from a far start, ident/strategy.py;
                                   equivalent input delays free)
    structure reduction            reduce_structure (only on a fit that met the cost guidelines)
    VERIFY                         verify (optional records of other manoeuvres)

Decisions, each measured (docs/method.md):

* **Lowest trusted frequency.**  :data:`~minirotor.ident.selection.TRUSTED_CYCLES` periods of the
  longest spectral window, measured against exact responses (its docstring), and the points that
  ``FrequencyResponse.biased`` flags.
* **Equivalent delays free by default**, as in every CIFER derivative model (docs/method.md): fixed at 0
  the rotor parameters absorb the actuator and sensor lags.  Each fitted input's delay is freed in
  [0, :data:`DELAY_MAX`] from :data:`DELAY_START`; ``pinned`` names (``--fix tau_lat=0``) stay fixed.
* **Honesty.**  ``converged`` only when ``least_squares`` met a tolerance; running out of evaluations
  is a :class:`~minirotor.errors.ConvergenceWarning`.  A fit that misses the cost guidelines
  (J_ave ≤ 100, J_l ≤ 200) or did not converge is not reduced (unless ``reduce_anyway``): removing
  parameters of a wrong model is meaningless.  :attr:`IdentificationResult.trustworthy` is False with
  its reasons (failed convergence, failed cost guideline with the pairs that dominate J, parameters
  without a finite Cramér–Rao bound, a free parameter held by a bound other than a delay at 0); the
  CR ≤ 20 % / I ≤ 10 % notes of the accuracy analysis are reported as guideline notes, not as
  distrust (on clean data they flag parameters known to a few per cent, see
  :mod:`minirotor.ident.reduction`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from .._threads import single_threaded
from ..errors import ConvergenceWarning, IdentificationError, PoorConditioningWarning, WindowWarning
from ..flight.readers import group_records
from .accuracy import CR_PERCENT_MAX, at_bound, percent_text
from .actuator import LagDecision, decide_lag
from .cost import COHERENCE_MIN, CostData, cost_data
from .fit import FitOptions, fit_cost_data
from .frespid import estimate_frequency_responses
from .reduction import ReductionSettings, reduce_structure
from .response import FrequencyResponse
from .results import J_AVE_MAX, J_PAIR_MAX, FitResult, Report, Section
from .selection import (
    MIN_OCTAVES,
    TRUSTED_CYCLES,
    PairSelection,
    coherent_band,
    excited_outputs,
    select_pairs,
    trusted_omega_min,
)
from .strategy import robust_fit
from .verdict import UnstableMode, convergence_advice, unstable_modes
from .verify import verify

if TYPE_CHECKING:
    from ..flight.record import FlightRecord
    from ..model import ModelStructure, ParameterSet
    from .verify import VerificationResult

__all__ = ["DELAY_MAX", "DELAY_START", "TRUSTED_CYCLES", "PipelineOptions", "IdentificationResult", "identify",
           "trusted_omega_min", "free_delays", "excited_outputs"]

DELAY_MAX = 0.2
"""Upper bound [s] of a freed equivalent input delay (CIFER models: 10–150 ms; 0.2 s leaves room)."""
DELAY_START = 0.01
"""Start value [s] of a freed delay whose start is 0 (one sample at 100 Hz; a start on the bound
gives ``least_squares`` no scale for the step)."""
Progress = Callable[[str], None]


@dataclass(frozen=True, slots=True)
class PipelineOptions:
    """Settings of :func:`identify`; every field has the default the command line uses.

    Parameters
    ----------
    band : (float, float)
        Band [rad/s] of the frequency-response estimate (default 0.3–40).
    windows : tuple of float, optional
        Window lengths [s] (default chosen from the records, docs/method.md).
    outputs, inputs : tuple of str, optional
        Signals to use (default every output and input of the structure).
    pairs : tuple of (output, input), optional
        Fit these pairs (by hand) instead of the selection; each over its selected band when it has
        one, else over the band its coherent points span.
    bands : mapping (output, input) -> (lo, hi)
        Per-pair bands [rad/s] overriding the selection's.
    coherence_min, min_octaves : float
        Selection thresholds (γ² ≥ 0.6, at least one octave).
    omega_min : float, optional
        Lowest trusted frequency [rad/s]; default from the windows (:func:`trusted_omega_min`).
    free_delays : bool
        Free the equivalent delay of every fitted input (default True).
    pinned : tuple of str
        Parameters the user fixed: they stay fixed whatever ``free_delays`` says.
    fit : FitOptions
        DERIVID options (points per pair, starts, Hessian convention, evaluation limit).
    far_start : bool
        Fit with :func:`~minirotor.ident.strategy.robust_fit` (default: staged angular fit from
        log-spread starts, then full fits from the best minima; 20 of 20 random vehicles reach the
        truth's minimum from the R-50 preset against 19 of 20 for one plain fit, docs/conventions.md);
        ``False`` runs one plain ``least_squares`` from the start.
    reduce, reduce_anyway : bool
        Run the structure reduction (default), also on a fit that failed the cost guidelines.
    reduction : mapping
        Keyword arguments of :func:`~minirotor.ident.reduction.reduce_structure`
        (``j_ave_rise_max``, ``f_remove_max``).
    """

    band: tuple[float, float] = (0.3, 40.0)
    windows: tuple[float, ...] | None = None
    outputs: tuple[str, ...] | None = None
    inputs: tuple[str, ...] | None = None
    pairs: tuple[tuple[str, str], ...] | None = None
    bands: Mapping[tuple[str, str], tuple[float, float]] = field(default_factory=dict)
    coherence_min: float = COHERENCE_MIN
    min_octaves: float = MIN_OCTAVES
    omega_min: float | None = None
    free_delays: bool = True
    pinned: tuple[str, ...] = ()
    fit: FitOptions = field(default_factory=FitOptions)
    far_start: bool = True
    reduce: bool = True
    reduce_anyway: bool = False
    reduction: ReductionSettings = field(default_factory=ReductionSettings)
    servo_lag: bool = True
    """Decide between delay and a shared first-order servo lag when the start has no actuators
    (:func:`~minirotor.ident.actuator.decide_lag`)."""

    def __post_init__(self) -> None:
        if self.omega_min is not None and not (math.isfinite(self.omega_min) and self.omega_min >= 0):
            raise IdentificationError(f"omega_min={self.omega_min!r} rad/s; expected a finite frequency ≥ 0")
        if not 0.0 <= self.coherence_min < 1.0:
            raise IdentificationError(f"coherence_min={self.coherence_min!r}; expected γ² in [0, 1)")
        if not (math.isfinite(self.min_octaves) and self.min_octaves >= 0):
            raise IdentificationError(f"min_octaves={self.min_octaves!r}; expected a band width ≥ 0 octaves")


def free_delays(structure: ModelStructure, start: ParameterSet, inputs: Sequence[str],
                pinned: Sequence[str] = ()) -> tuple[ParameterSet, tuple[str, ...]]:
    """Free the equivalent delay of each of ``inputs`` that ``start`` fixes and the user did not pin.

    Returns the new set and the names freed.  Bounds [0, :data:`DELAY_MAX`]; start
    :data:`DELAY_START` where the value is 0.  A delay tied to another parameter is left alone.
    """
    freed = []
    delays = dict(structure.delays)
    for u in inputs:
        name = delays.get(u)
        if name is None or name in pinned or name in freed or name not in start.names:
            continue
        p = start[name]
        if p.is_free or p.tie:
            continue
        value = min(max(p.value, 0.0), DELAY_MAX) or DELAY_START
        start = start.with_values(source=None, **{name: value}).bound(name, lower=0.0, upper=DELAY_MAX).free(name)
        freed.append(name)
    return start, tuple(freed)


def _fit_step(structure: ModelStructure, data: CostData, start: ParameterSet, options: FitOptions, *,
              far_start: bool = True, executor: Executor | None = None, seed: int = 0,
              progress: Progress | None = None) -> FitResult:
    """DERIVID, in one place: :func:`~minirotor.ident.strategy.robust_fit`, or one plain fit."""
    if not far_start:
        return fit_cost_data(structure, start, data, options=options, warn=False, progress=progress)
    return robust_fit(structure, data, start, options=options, executor=executor, seed=seed, progress=progress)


def _cost_failures(fit: FitResult) -> list[str]:
    """Why a fit cannot be trusted on its cost and convergence (the reduction's precondition)."""
    out = []
    if not fit.converged:
        out.append(f"the optimiser did not converge ({fit.message}; {fit.n_evaluations} evaluations in all, "
                   f"limit {fit.options.max_evaluations} per fit): {convergence_advice(fit)}")
    costs = dict(zip(fit.pair_labels, fit.pair_costs.tolist(), strict=True))
    top = sorted(costs, key=lambda k: costs[k], reverse=True)
    share = ", ".join(f"{k} {costs[k]:.4g} ({100 * costs[k] / max(fit.cost, 1e-300):.0f} % of J)" for k in top[:3])
    if fit.average_cost > J_AVE_MAX:
        out.append(f"J_ave = {fit.average_cost:.4g} > {J_AVE_MAX:g}; the pairs that dominate J: {share}")
    high = [k for k in top if costs[k] > J_PAIR_MAX]
    if high:
        out.append(f"J_l > {J_PAIR_MAX:g} for {', '.join(f'{k} ({costs[k]:.4g})' for k in high)}")
    return out


SHIFT_MAX_CR = 1.0
"""Largest move of a kept parameter, in its own Cramér–Rao bounds after the reduction, that the
reduction may cause.  A removal the data do not need (J barely rises) that moves another estimate by
more than its new bound shows that the data fit as well at both values: the new, tighter bound is
conditional on the zero the reduction assumed, not a property of the data, and the result is not
trusted.  A removal of a parameter that is zero in truth moves the others by noise, about its own
calibrated bound (≈ 0.12–0.17 CR) times their correlation.  Measured on a random X-Cell-like vehicle whose
flap and bar lags nearly coincide (τ_f 0.096 s, τ_s 0.12 s): fixing C_lon = 0 (J_ave 0.2312 -> 0.2317)
moved A_lon from +3.6 % to +16.4 % of the truth (3.2 of its new 3.5 % bounds), τ_f from +4.1 % to
+17.1 % (1.8 bounds); on the other 19 vehicles of ``validation/random_vehicles.py`` (up to four
removals each) no move exceeds 0.09 bounds."""


CAUTION_CR_RATIO = 0.5
"""A removal that takes an estimate's CR across the guideline earns a caution only when it at least
halves it: the demo's removal of four zero delays takes N_rfb from 20.8 % to 17.8 %, which is noise
across a line, not precision the removal created (X-Cell-like vehicles: C_lon 46.9 % -> 19.9 %)."""


HEADLINE_NAMES = 6
"""The headline names at most this many not-determined parameters (the verdict lists every one)."""


def _removed(before: FitResult, after: FitResult) -> list[str]:
    """The parameters the reduction removed between ``before`` and ``after``."""
    return [st.parameter for st in after.reduction[len(before.reduction):] if st.accepted]


def _made_precise(before: FitResult, after: FitResult) -> list[str]:
    """Free parameters of ``after`` whose CR was above the guideline in ``before`` and is within it, and at
    most :data:`CAUTION_CR_RATIO` of it, in ``after``, while the reduction removed something in between."""
    if not _removed(before, after):
        return []
    b, a = before.accuracy, after.accuracy
    out = []
    for n in a.names:
        if n not in b.names:
            continue
        old, new = b.cramer_rao_percent[b.index(n)], a.cramer_rao_percent[a.index(n)]
        if old > CR_PERCENT_MAX and new <= CR_PERCENT_MAX and new <= CAUTION_CR_RATIO * old:
            out.append(n)
    return out


def _precise_note(before: FitResult, after: FitResult, names: list[str]) -> str:
    removed = _removed(before, after)
    b, a = before.accuracy, after.accuracy
    detail = ", ".join(f"{n} (CR {percent_text(b.cramer_rao_percent[b.index(n)])} -> "
                       f"{percent_text(a.cramer_rao_percent[a.index(n)])})"
                       for n in names)
    return (f"{detail}: determined only with {', '.join(removed)} fixed by the reduction; the full fit did "
            "not separate them, so read them as parameters of the reduced structure, not of the vehicle")


def _distrust(fit: FitResult) -> list[str]:
    out = _cost_failures(fit)
    acc = fit.accuracy
    bad = [n for n, c in zip(acc.names, np.asarray(acc.cramer_rao), strict=True) if not np.isfinite(c)]
    if bad:
        out.append(f"no finite Cramér–Rao bound for {', '.join(bad)}: these pairs do not determine them "
                   "(fix them, or fit more outputs)")
    delays = set(dict(fit.structure.delays).values())
    stuck = []
    for name in acc.names:  # a free parameter held by its bound is not an estimate (a delay at 0 is: no delay)
        bound = at_bound(fit.parameters, name)
        if bound is not None and not (name in delays and bound == 0.0):
            stuck.append(f"{name} = {fit.parameters.value(name):.4g} (bound {bound:g})")
    if stuck:
        out.append(f"stopped at a bound: {', '.join(stuck)}; the minimum lies beyond it (widen the bound, or "
                   "start nearer)")
    return out


@dataclass(frozen=True, slots=True)
class IdentificationResult:
    """Everything :func:`identify` found: the fit, how the data were chosen, and whether to trust it.

    Parameters
    ----------
    fit : FitResult
        The final fit (reduced when the reduction ran).
    unreduced : FitResult
        The fit before the reduction.
    selection : PairSelection
        The fitted pairs with their bands and every excluded pair with its reason.
    responses : tuple of FrequencyResponse
        The estimated (or given) frequency responses.
    omega_min : float
        The lowest trusted frequency [rad/s]; ``omega_min_rule`` says where it came from.
    freed_delays : tuple of str
        Delays the pipeline freed.
    reduction_note : str
        Why the reduction did not run ('' when it ran or was not asked for).
    verifications : tuple of VerificationResult
    warnings : tuple of (str, str)
        ``(class name, message)`` of every warning raised on the way.
    reasons : tuple of str
        Why the result is not to be trusted (empty when it is).
    """

    fit: FitResult
    unreduced: FitResult
    selection: PairSelection
    responses: tuple[FrequencyResponse, ...]
    omega_min: float
    omega_min_rule: str
    freed_delays: tuple[str, ...] = ()
    reduction_note: str = ""
    verifications: tuple[VerificationResult, ...] = ()
    warnings: tuple[tuple[str, str], ...] = ()
    reasons: tuple[str, ...] = ()
    lag: LagDecision | None = None
    """The delay-or-lag decision (None when not made: the start has actuators, or ``servo_lag`` off)."""

    @property
    def trustworthy(self) -> bool:
        """True when the fit converged, met the cost guidelines and bounds every parameter."""
        return not self.reasons

    @property
    def converged(self) -> bool:
        """True when the optimiser met its tolerance (for the final fit)."""
        return self.fit.converged

    @property
    def not_determined(self) -> tuple[str, ...]:
        """The free parameters of the final fit that the data do not determine (a stable attribute).

        A parameter at one of its bounds or without a finite Cramér–Rao bound; a delay whose calibrated
        bound exceeds :data:`~minirotor.ident.accuracy.DELAY_CR_MAX` (5 ms); any other whose calibrated
        bound exceeds the 20 % guideline or whose calibrated insensitivity exceeds 10 %
        (:func:`~minirotor.ident.accuracy.not_determined`, docs/conventions.md).  They do not count as
        identified: a trustworthy verdict holds for the other free parameters.  The reasons are
        :attr:`not_determined_reasons`."""
        return tuple(self.fit.not_determined())

    @property
    def not_determined_reasons(self) -> Mapping[str, str]:
        """Name -> why the data do not determine it, for each of :attr:`not_determined`."""
        return self.fit.not_determined()

    @property
    def unstable_modes(self) -> tuple[UnstableMode, ...]:
        """Right-half-plane modes of the final model outside what the data support (below the fitted band,
        or with a real part within ±2 calibrated bounds of zero; :func:`~minirotor.ident.verdict.unstable_modes`).
        Each is a caution (docs/conventions.md "Unstable modes in the verdict")."""
        return unstable_modes(self.fit)

    @property
    def cautions(self) -> tuple[str, ...]:
        """What the verdict does not vouch for although it does not distrust the fit:

        * estimates the reduction made precise: CR above the guideline in the full fit, within it and at
          most half of it (:data:`CAUTION_CR_RATIO`) only with the removed parameters fixed.  Their values
          hold for the reduced structure, not necessarily the vehicle.  (When the removal also moved them
          beyond their new bounds, that is a reason not to trust the result: :data:`SHIFT_MAX_CR`.)
        * each of :attr:`unstable_modes`, with its eigenvalue, its bound and the fitted band."""
        names = _made_precise(self.unreduced, self.fit)
        precise = (_precise_note(self.unreduced, self.fit, names),) if names else ()
        loose = self.not_determined
        return precise + tuple(m.describe(loose) for m in self.unstable_modes)

    def headline(self) -> str:
        """One line: the verdict, J_ave, the pairs, and how many free parameters are not determined."""
        n = len(self.fit.accuracy.names)
        core = f"J_ave = {self.fit.average_cost:.4g} over {self.fit.data.n_pairs} pairs, {n} free parameters"
        loose = self.not_determined
        if loose:
            names = ", ".join(loose[:HEADLINE_NAMES]) + (", ..." if len(loose) > HEADLINE_NAMES else "")
            core += f", {len(loose)} NOT DETERMINED ({names})"
        modes = self.unstable_modes
        if modes:  # named here too: the one line a script prints (the caution says why)
            core += "; unstable outside the data: " + ", ".join(f"λ = {m.value_text} 1/s" for m in modes)
        if self.trustworthy:
            return f"trustworthy: converged, {core}" + (f"; the verdict holds for the other {n - len(loose)}"
                                                         if loose else "")
        if not self.converged:
            return f"NOT TRUSTWORTHY: did NOT converge, {core}"
        return f"NOT TRUSTWORTHY: {core} (the reasons follow)"

    def verdict_lines(self) -> tuple[str, ...]:
        """The verdict as printed: the headline, each reason, what is not determined and why, each caution."""
        return (self.headline(), *(f"reason: {r}" for r in self.reasons),
                *(f"not determined: {n}: {why}" for n, why in self.not_determined_reasons.items()),
                *(f"caution: {c}" for c in self.cautions),
                *((f"servo lag: {self.lag.reason}",) if self.lag else ()))

    def notes(self) -> str:
        """The written model's notes: the verdict (:meth:`verdict_lines`), then the fit's own notes."""
        own = self.fit.to_preset().notes
        return " ".join(f"{line}." if not line.endswith(".") else line for line in self.verdict_lines()) + " " + own

    def summary(self, format: str = "text") -> str:
        """:meth:`report` as ``"text"`` (default), ``"markdown"`` or ``"html"``, like every ``summary()``."""
        return self.report().render(format)

    def report(self) -> Report:
        """The report, verdict first: trust, pairs and bands, the fit's report, verification."""
        trust = Section("Verdict", lines=(*self.verdict_lines(),
                                          *((self.reduction_note,) if self.reduction_note else ())))
        fitted = tuple((f"{o}/{i}", f"{lo:.3g}", f"{hi:.3g}") for (o, i), (lo, hi) in self.selection.bands.items())
        sel = Section(
            "Pair selection",
            lines=(f"lowest trusted frequency: {self.omega_min_rule}",
                   *(f"freed delay {n} (bounds 0-{DELAY_MAX:g} s)" for n in self.freed_delays),
                   *(f"excluded {o}/{i}: {why}" for (o, i), why in self.selection.excluded.items())),
            header=("pair", "from [rad/s]", "to [rad/s]"), rows=fitted,
        )
        fit_sections = [replace(x, lines=()) if x.title == "Costs per pair" else x  # excluded: listed above
                        for x in self.fit.report().sections]
        sections = [trust, sel, *fit_sections]
        if self.verifications:
            sections.append(Section(
                "Verification (VERIFY)", header=("manoeuvre", "J_rms", "TIC per output"),
                rows=tuple((v.name, f"{v.j_rms:.3g}", ", ".join(f"{o} {t:.2f}" for o, t in
                                                                   zip(v.outputs, v.tic, strict=True)))
                           for v in self.verifications)))
        if self.warnings:
            sections.append(Section("Warnings", lines=tuple(f"{c}: {m}" for c, m in self.warnings)))
        return Report("Identification (minirotor)", tuple(sections))

    def report_html(self) -> str:
        """The verdict and the selection as an HTML fragment (the top of the HTML report)."""
        sections = self.report().sections[:2]
        return Report("Verdict", sections).as_html()

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form: the verdict first, then the selection and the fit."""
        return {
            "trustworthy": self.trustworthy,
            "headline": self.headline(),
            "untrustworthy_because": list(self.reasons),
            "not_determined": dict(self.not_determined_reasons),
            "cautions": list(self.cautions),
            "unstable_modes": [m.to_dict() for m in self.unstable_modes],
            "converged": self.converged,
            "warnings": [{"category": c, "message": m} for c, m in self.warnings],
            "selection": self.selection.to_dict(),
            "omega_min": self.omega_min,
            "omega_min_rule": self.omega_min_rule,
            "freed_delays": list(self.freed_delays),
            "servo_lag": self.lag.to_dict() if self.lag else None,
            "reduction_note": self.reduction_note,
            **self.fit.to_dict(),
            "verification": [v.to_dict() for v in self.verifications],
        }


def _responses(data: Sequence[FlightRecord] | Sequence[FrequencyResponse], structure: ModelStructure,
               options: PipelineOptions, progress: Progress | None) -> list[FrequencyResponse]:
    outputs = options.outputs or tuple(structure.outputs)
    inputs = options.inputs or tuple(structure.inputs)
    items = list(data)
    if not items:
        raise IdentificationError("no flight record or frequency response to identify from")
    if all(isinstance(d, FrequencyResponse) for d in items):
        given: list[FrequencyResponse] = items  # type: ignore[assignment]
    else:
        if options.inputs is None:
            inputs = _moving_inputs(items, inputs)  # type: ignore[arg-type]
        given = []
        for ins, outs, group in group_records(items, inputs, outputs):  # type: ignore[arg-type]
            if progress is not None:
                progress(f"estimating frequency responses of {list(outs)} to {list(ins)} from {len(group)} records")
            given.append(estimate_frequency_responses(group, ins, outs, band=options.band, windows=options.windows,
                                                      progress=progress))
    out = []
    for fr in given:
        ys = [y for y in fr.outputs if y in outputs]
        us = [u for u in fr.inputs if u in inputs]
        if ys and us:
            out.append(fr.select(ys, us))
    if not out:
        raise IdentificationError(f"no response holds one of the inputs {list(inputs)} with one of the outputs "
                                  f"{list(outputs)}")
    return out


INPUT_RMS_MIN = 1e-3
"""An input whose rms (over the records that hold it, each less its mean) is below this fraction of
the most-moved input's is left out of the conditioning when the user did not name the inputs, with a
:class:`~minirotor.errors.PoorConditioningWarning`.  Conditioning on an input that does not move
divides by its near-zero auto-spectrum: two sweeps (lateral, longitudinal) with the pedal and
collective recorded at rms 1e-5 of the cyclic's excluded p/δlat and q/δlon and ended at J_ave 1.4e6;
without the two still inputs the same records fit at J_ave 3.4."""


def _moving_inputs(records: Sequence[FlightRecord], inputs: tuple[str, ...]) -> tuple[str, ...]:
    rms = {}
    for name in inputs:
        parts = [np.asarray(r.signals[name], dtype=float) for r in records if name in r.signals]
        if parts:
            rms[name] = float(np.sqrt(np.mean(np.concatenate([p - np.mean(p) for p in parts]) ** 2)))
    if not rms:
        return inputs
    top = max(rms.values())
    still = [n for n, v in rms.items() if v < INPUT_RMS_MIN * top]
    if not still or top == 0.0:
        return inputs
    loudest = max(rms, key=lambda n: rms[n])
    warnings.warn(
        "inputs that barely move are left out of the conditioning: " + ", ".join(
            f"{n} (rms {rms[n]:.3g}, {rms[n] / top:.1e} of {loudest}'s)" for n in still)
        + f"; below {INPUT_RMS_MIN:g} of the most-moved input they only make the conditioning singular "
        "(name the inputs with --inputs to keep them)", PoorConditioningWarning, stacklevel=4)
    return tuple(n for n in inputs if n not in still)


def _select(responses: list[FrequencyResponse], structure: ModelStructure,
            options: PipelineOptions) -> tuple[PairSelection, float, str]:
    rules = [trusted_omega_min(fr) for fr in responses]
    if options.omega_min is not None:
        omega_min, rule = options.omega_min, f"{options.omega_min:.3g} rad/s (given)"
    else:
        omega_min, rule = max(rules, key=lambda r: r[0])
    sel = select_pairs(responses, outputs=structure.outputs, inputs=structure.inputs,
                       coherence_min=options.coherence_min, omega_min=omega_min, min_octaves=options.min_octaves)
    available = {(o, i) for fr in responses for o in fr.outputs for i in fr.inputs}
    for (o, i), (lo, _) in options.bands.items():
        if (o, i) not in available:
            raise IdentificationError(f"a band is given for pair {o}/{i}, which no response holds")
        if lo < omega_min:  # the user's choice, kept, but never without a word
            warnings.warn(f"the band of {o}/{i} starts at {lo:.3g} rad/s, below the lowest trusted frequency, "
                          f"{rule}: its points below carry the longest window's "
                          "low-frequency bias", WindowWarning, stacklevel=2)
    if options.pairs is None:  # a band given by hand also fits its pair
        bands = {k: options.bands.get(k, b) for k, b in sel.bands.items()}
        bands.update({k: b for k, b in options.bands.items() if k not in bands})
        excluded = {k: why for k, why in sel.excluded.items() if k not in bands}
        return PairSelection(bands, excluded), omega_min, rule
    missing = [f"{o}/{i}" for o, i in options.pairs if (o, i) not in available]
    if missing:
        raise IdentificationError(f"--pairs {missing}: not pairs of the responses; available "
                                  f"{sorted(f'{o}/{i}' for o, i in available)}")
    bands = {}
    for key in options.pairs:
        band = options.bands.get(key) or sel.bands.get(key)
        if band is None:  # chosen by hand although the rules exclude it: its coherent span above the floor
            fr = next(f for f in responses if key[0] in f.outputs and key[1] in f.inputs)
            band, why = coherent_band(fr, *key, coherence_min=options.coherence_min, omega_min=omega_min,
                                      min_octaves=0.0)
            if band is None:
                raise IdentificationError(f"--pairs {key[0]}/{key[1]}: {why} (the lowest trusted frequency, "
                                          f"{rule}); give --band {key[0]}/{key[1]}=LO:HI or a lower --omega-min")
        bands[key] = band
    excluded = {k: why for k, why in sel.excluded.items() if k not in bands}
    excluded.update({k: "not among the pairs chosen by hand" for k in sel.bands if k not in bands})
    return PairSelection(bands, excluded), omega_min, rule


@single_threaded
def identify(
    data: Sequence[FlightRecord] | Sequence[FrequencyResponse],
    structure: ModelStructure,
    start: ParameterSet,
    *,
    options: PipelineOptions | None = None,
    verification: Sequence[FlightRecord] = (),
    executor: Executor | None = None,
    progress: Progress | None = None,
) -> IdentificationResult:
    """Identify ``structure`` from flight records (or frequency responses), starting at ``start``.

    Parameters
    ----------
    data : sequence of FlightRecord, or of FrequencyResponse
        Sweeps (grouped by the inputs and outputs they hold), or estimated responses.
    structure : ModelStructure
    start : ParameterSet
        Start values, free/fixed/bounds/ties as the user wants them (delays are freed by default,
        see :class:`PipelineOptions`).
    options : PipelineOptions, optional
    verification : sequence of FlightRecord
        Other manoeuvres (doublets, 3-2-1-1s) for VERIFY; each on the outputs its axis excites when
        the record names its ``axis`` in its metadata, else on every model output it holds.
    executor : concurrent.futures.Executor-like, optional
        Passed to the fit step (multi-start strategies).
    progress : callable(str), optional
        One line per step.

    Returns
    -------
    IdentificationResult
        Never raises on a bad fit: an unusable one is returned with ``trustworthy`` False and its
        reasons (and a :class:`~minirotor.errors.ConvergenceWarning` when the optimiser ran out of
        evaluations).
    """
    options = options or PipelineOptions()
    say = progress or (lambda _msg: None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        responses = _responses(data, structure, options, progress)
        selection, omega_min, rule = _select(responses, structure, options)
        if not selection.bands:
            raise IdentificationError(
                "no pair to fit: " + "; ".join(f"{o}/{i}: {why}" for (o, i), why in selection.excluded.items()))
        say(f"selected {len(selection.bands)} pairs ({len(selection.excluded)} excluded), lowest trusted "
            f"frequency {omega_min:.3g} rad/s")
        fitted_inputs = tuple(dict.fromkeys(i for _, i in selection.bands))
        if options.free_delays:
            start, freed = free_delays(structure, start, fitted_inputs, options.pinned)
        else:
            freed = ()
        cdata = cost_data(responses, pairs=selection.pairs, n_points=options.fit.n_points,
                          coherence_min=options.coherence_min, bands=selection.bands)
        cdata = CostData(cdata.pairs, tuple((o, i, why) for (o, i), why in selection.excluded.items()))
        say(f"fitting {len(start.free_names)} free parameters"
            + (f" (freed delays {', '.join(freed)})" if freed else ""))
        fit = _fit_step(structure, cdata, start, options.fit, far_start=options.far_start, executor=executor,
                        seed=options.fit.seed, progress=progress)
        lag = None
        if options.servo_lag and not structure.actuators and fit.converged:
            fit, lag = _servo_lag(fit, cdata, options, say)
        fit = replace(fit, responses=tuple(responses))
        if not fit.converged:
            warnings.warn(f"least_squares stopped after {fit.n_evaluations} evaluations without meeting its "
                          f"tolerance ({fit.message}); {convergence_advice(fit)}", ConvergenceWarning, stacklevel=2)
        failures = _cost_failures(fit)
        if not fit.converged:
            say(f"NOT converged: J_ave = {fit.average_cost:.4g} ({fit.n_evaluations} evaluations, {fit.elapsed:.2f} s)")
        else:
            say(f"fit: J_ave = {fit.average_cost:.4g} ({fit.n_evaluations} evaluations, {fit.elapsed:.2f} s)"
                + ("; it FAILS the guidelines (see the verdict)" if failures else ""))
        unreduced, note = fit, ""
        if options.reduce:
            if failures and not options.reduce_anyway:
                note = ("structure reduction skipped: the fit failed its guidelines (" + "; ".join(failures)
                        + "); --reduce-anyway runs it")
                say(note)
            else:
                fit = reduce_structure(fit, progress=progress, warn=False, **options.reduction)
                say(f"reduced: J_ave = {fit.average_cost:.4g}, {len(fit.accuracy.names)} free parameters")
        checks = _verify(fit, responses, verification, omega_min, options)
    return IdentificationResult(
        fit=fit, unreduced=unreduced, selection=selection, responses=tuple(responses), omega_min=omega_min,
        omega_min_rule=rule, freed_delays=freed, reduction_note=note, verifications=checks,
        warnings=_rewarn(caught), reasons=tuple(_distrust(fit) + _moved(unreduced, fit) + _lag_distrust(lag)),
        lag=lag,
    )


def _servo_lag(fit: FitResult, cdata: CostData, options: PipelineOptions,
               say: Progress) -> tuple[FitResult, LagDecision]:
    """The delay-or-lag decision (ident/actuator.py): the fit it keeps, and the decision."""
    say("deciding between delays and a shared servo lag")
    lag = decide_lag(fit, cdata, options.fit)
    say(f"servo lag: {lag.reason}")
    return (lag.fit if lag.adopted and lag.fit is not None else fit), replace(lag, fit=None)


def _lag_distrust(lag: LagDecision | None) -> list[str]:
    """A lag the data show but the fit cannot separate from the delays: the rotor parameters may hold it."""
    if lag is None or lag.adopted or not lag.significant:
        return []
    return [lag.reason]


def _moved(unreduced: FitResult, fit: FitResult) -> list[str]:
    """Why the reduction's bounds cannot be trusted: kept parameters it moved by more than
    :data:`SHIFT_MAX_CR` of their new Cramér–Rao bounds (empty when it removed nothing)."""
    removed = _removed(unreduced, fit)
    if not removed:
        return []
    before, acc = unreduced.parameters, fit.accuracy
    moves = []
    for n, bound in zip(acc.names, np.asarray(acc.cramer_rao), strict=True):
        new, old = fit.parameters.value(n), before.value(n)
        if np.isfinite(bound) and bound > 0 and abs(new - old) > SHIFT_MAX_CR * bound:
            moves.append((abs(new - old) / bound, f"{n} {old:.4g} -> {new:.4g} ({abs(new - old) / bound:.2g} CR)"))
    if not moves:
        return []
    moves.sort(reverse=True)
    j0, j1 = unreduced.average_cost, fit.average_cost
    if j1 < j0:  # the reduced fit found a lower minimum: the full fit had stopped short of its own
        change = (f"while J_ave fell {j0:.4g} -> {j1:.4g} (the full fit had not reached its minimum, so its "
                  "values are not a reference either)")
    else:
        change = f"while J_ave rose only {j0:.4g} -> {j1:.4g}: the data fit as well at both values"
    return [f"removing {', '.join(removed)} moved {', '.join(m for _, m in moves)} {change}; the reduced "
            "model's bounds hold only if the removed parameters are zero, and the full model is not "
            "identifiable from these data (excite what separates them, or fix what is known, docs/guide.md)"]


def _verify(fit: FitResult, responses: list[FrequencyResponse], records: Sequence[FlightRecord], omega_min: float,
            options: PipelineOptions) -> tuple[VerificationResult, ...]:

    if not records:
        return ()
    model = fit.model
    out = []
    for r in records:
        axis = (r.metadata or {}).get("axis")
        outs = None
        if axis is not None:
            outs = [o for o in excited_outputs(responses, axis, omega_min=omega_min,
                                               coherence_min=options.coherence_min,
                                               min_octaves=options.min_octaves) if o in r.signals] or None
        out.append(verify(model, r, outputs=outs))
    return tuple(out)


def _rewarn(caught: list[warnings.WarningMessage]) -> tuple[tuple[str, str], ...]:
    """Record the caught warnings and raise them again for the caller's filters (the CLI prints them)."""
    seen = []
    for w in caught:
        item = (w.category.__name__, str(w.message))
        if item not in seen:
            seen.append(item)
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return tuple(seen)
