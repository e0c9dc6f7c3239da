"""Delay or servo lag: the default pipeline's decision between them, from the data (issue 19).

A CIFER derivative model carries a free equivalent delay on each input.  A first-order servo lag
1/(τs + 1) is not a delay: below 1/τ its phase is nearly the delay ωτ's, but it also drops the
magnitude (−3 dB at 1/τ) and its phase saturates at 90°.  Fitted with delays only, an unmodelled servo
of 20 ms goes mostly into the flap time constant τ_f (+22…+33 % on an independent simulator, issue 19);
the cyclic channels cannot tell the two apart, because τ_f is a lag on the same path.  The collective
and pedal channels can: their outputs (a_z, w over δ_col; r over δ_ped) have no rotor state between
the command and the response, so a lag there is visible only as what it is.

:func:`decide_lag` fits, next to the delay-only fit, the same model with one shared first-order
actuator on every fitted input (``tau_act_<input>`` tied across the inputs, bounded
[:data:`LAG_MIN`, :data:`LAG_MAX`]; the delays stay free), started from the delay-only optimum, and
keeps it when the data support the added parameter by an F-test on the CIFER cost's residuals
(:data:`LAG_RULE`), the evidence being the J reduction of the collective and pedal pairs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model.actuators import Actuator, actuator_parameters, add_actuator_parameters
from .accuracy import CR_PERCENT_MAX, CRAMER_RAO_CORRELATION_FACTOR
from .fit import FitOptions, fit_cost_data

if TYPE_CHECKING:
    from ..model import ModelStructure, ParameterSet
    from .cost import CostData
    from .results import FitResult

__all__ = ["LAG_START", "LAG_MIN", "LAG_MAX", "LAG_ALPHA", "EVIDENCE_PAIRS", "LAG_RULE", "LagDecision",
           "lag_start", "decide_lag"]

LAG_START = 0.02
"""Start value [s] of the shared servo lag (a typical hobby servo: 15–40 ms)."""
LAG_MIN = 0.001
"""Lower bound [s] of the lag (τ = 0 makes M singular; 1 ms is no lag at the fitted frequencies)."""
LAG_MAX = 0.1
"""Upper bound [s] of the lag: a 100 ms servo has its corner at 10 rad/s, inside every fitted band."""
LAG_ALPHA = 0.01
"""Significance level of the F-test: the probability of adopting a lag that is not there."""
EVIDENCE_PAIRS = (("az", "col"), ("w", "col"), ("r", "ped"))
"""The pairs whose outputs have no rotor state between command and response (module docstring)."""
LAG_RULE = (
    "F-test on the CIFER cost's residuals: F = ΔJ_e / (c² s²), ΔJ_e the J reduction of the collective and "
    "pedal pairs (a_z, w / δ_col; r / δ_ped) when the shared lag is added, s² = J/(m − n) of the lag fit, "
    "c the residual-correlation factor of the calibrated bounds (m/c² independent residuals); the lag is "
    f"kept when F exceeds the {100 * (1 - LAG_ALPHA):g} % point of F(1, (m − n)/c²)"
)
"""The stated rule (printed with the decision)."""


@dataclass(frozen=True, slots=True)
class LagDecision:
    """Delay or lag, and why (:func:`decide_lag`).

    ``adopted``: the lag model is kept.  ``significant``: the F-test favours the lag (the fit converged
    inside the lag's bounds).  ``separable``: the lag's Cramér–Rao bound meets the 20 %
    guideline, so lag and delays are told apart.  ``f_statistic``, ``f_critical``, ``dof`` (1, ν): the
    test.  ``delta_j_evidence``, ``delta_j``: the J reductions of the evidence pairs and of all pairs.
    """

    adopted: bool
    separable: bool
    significant: bool
    tau: float
    tau_cramer_rao: float
    f_statistic: float
    f_critical: float
    dof: tuple[int, float]
    delta_j_evidence: float
    delta_j: float
    evidence_pairs: tuple[str, ...]
    reason: str
    fit: FitResult | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (no fit)."""
        return {"adopted": self.adopted, "separable": self.separable, "significant": self.significant,
                "tau_act": self.tau,
                "tau_act_cramer_rao": self.tau_cramer_rao, "f_statistic": self.f_statistic,
                "f_critical": self.f_critical, "dof": list(self.dof), "delta_j_evidence": self.delta_j_evidence,
                "delta_j": self.delta_j, "evidence_pairs": list(self.evidence_pairs), "rule": LAG_RULE,
                "reason": self.reason}


def lag_start(structure: ModelStructure, start: ParameterSet, inputs: tuple[str, ...],
              tau: float = LAG_START) -> tuple[ModelStructure, ParameterSet]:
    """``structure`` with a first-order actuator on each of ``inputs``, ``tau_act_<input>`` tied across
    them (free, bounded [:data:`LAG_MIN`, :data:`LAG_MAX`]), and ``start`` with its parameters.  Each
    free delay starts ``tau``/2 shorter (not below 1 ms): the lag takes over part of the delay it absorbed."""
    acts = {u: Actuator(tau=f"tau_act_{u}") for u in inputs}
    s = structure.with_actuators(acts)
    params = add_actuator_parameters(start, actuator_parameters(s.actuators, tau=tau, free=True, lower=LAG_MIN,
                                                                upper=LAG_MAX, source="identified servo lag"))
    moved = {}
    for u in inputs:
        d = structure.delays.get(u)
        if d is not None and params[d].is_free:
            moved[d] = min(max(params.value(d) - tau / 2, 0.001, params[d].lower), params[d].upper)
    return s, params.with_values(source=None, **moved)


def _evidence(fit: FitResult) -> tuple[list[int], tuple[str, ...]]:
    labels = fit.pair_labels
    idx = [k for k, p in enumerate(fit.data.pairs) if (p.output, p.input) in EVIDENCE_PAIRS]
    return idx, tuple(labels[k] for k in idx)


def decide_lag(delay_fit: FitResult, data: CostData, options: FitOptions) -> LagDecision:
    """Fit the shared first-order lag next to the delays of ``delay_fit`` and decide by :data:`LAG_RULE`.

    The lag model is fitted by one ``least_squares`` from the delay-only optimum (it is a small step
    from there).  Without collective or pedal pairs there is no evidence and the delay-only model stays.
    """
    fitted = {p.input for p in data.pairs}
    inputs = tuple(u for u in delay_fit.structure.inputs if u in fitted)
    idx, labels = _evidence(delay_fit)
    if not idx:
        return LagDecision(False, False, False, math.nan, math.nan, math.nan, math.nan, (1, math.nan), math.nan, math.nan,
                           (), "no collective or pedal pair to tell a servo lag from a delay: the delay-only "
                           "model is kept")
    structure, start = lag_start(delay_fit.structure, delay_fit.parameters, inputs)
    lag = fit_cost_data(structure, start, data, options=replace(options, n_starts=1), warn=False)
    acc = lag.accuracy
    name = f"tau_act_{inputs[0]}"
    tau = lag.parameters.value(name)
    cr = float(acc.cramer_rao[acc.index(name)])
    j0_e = float(np.sum(np.asarray(delay_fit.pair_costs)[idx]))
    j1_e = float(np.sum(np.asarray(lag.pair_costs)[idx]))
    m, n = acc.n_residuals, len(acc.names)
    c2 = CRAMER_RAO_CORRELATION_FACTOR ** 2
    s2 = lag.cost / max(m - n, 1)
    nu = max(m - n, 1) / c2
    f = max(j0_e - j1_e, 0.0) / (c2 * s2) if s2 > 0 else math.inf  # never negative (issue 18; method.md §5.5)
    import scipy.stats  # with scipy.signal and .optimize 1 s to import: not for `frequency`

    f_crit = float(scipy.stats.f.ppf(1.0 - LAG_ALPHA, 1, nu))
    separable = bool(np.isfinite(cr) and tau > 0 and 100 * cr / tau <= CR_PERCENT_MAX)
    at_bound = tau <= LAG_MIN * (1 + 1e-6) or tau >= LAG_MAX * (1 - 1e-6)
    significant = f > f_crit and lag.converged and not at_bound
    test = (f"F = {f:.3g} against {f_crit:.3g} (F(1, {nu:.0f}) at {100 * (1 - LAG_ALPHA):g} %; ΔJ of "
            f"{', '.join(labels)} {j0_e - j1_e:.4g}, all pairs {delay_fit.cost - lag.cost:.4g}"
            + ("; F = 0: the lag fit's J is higher, it lowers nothing" if j1_e > j0_e else "") + ")")
    if significant and separable:
        reason = (f"servo lag kept: τ_act = {1000 * tau:.3g} ± {1000 * cr:.2g} ms (CR) on every input; {test}")
    elif significant:
        reason = (f"servo lag and delays NOT separable (τ_act = {1000 * tau:.3g} ms, CR {100 * cr / tau:.3g} % > "
                  f"{CR_PERCENT_MAX:g} %) although the data favour a lag ({test}): the delay-only model is kept, "
                  "and its rotor time constants may hold part of a servo lag (measure the servos)")
    elif at_bound:
        reason = f"no servo lag: the fitted lag stopped at its bound ({1000 * tau:.3g} ms); {test}"
    else:
        reason = f"no servo lag supported by the data: {test}; the delays stand for it"
    return LagDecision(bool(significant and separable), separable, bool(significant), float(tau), cr, float(f), f_crit,
                       (1, float(nu)), j0_e - j1_e, delay_fit.cost - lag.cost, labels, reason, lag)
