"""Convergence from a far start: staged, multi-start DERIVID fitting (issue 13).

(Measurements and the choice: see the bottom of this docstring once measured.)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..errors import IdentificationError, ModelError
from .cost import CostData
from .fit import FitOptions, fit_cost_data

__all__ = [
    "ON_AXIS_PAIRS",
    "ROTOR_PARAMETERS",
    "N_STAGE_STARTS",
    "STAGE_SPREAD",
    "N_FULL_FITS",
    "robust_fit",
]

ON_AXIS_PAIRS: tuple[tuple[str, str], ...] = (("p", "lat"), ("q", "lat"), ("p", "lon"), ("q", "lon"))
"""The pairs of the first stage: each input to its own rate (heave: acceleration)."""
ROTOR_PARAMETERS: tuple[str, ...] = (
    "Lb", "Ma", "tau_f", "tau_s", "Ab", "Ba", "Ac", "Bd", "Alat", "Alon", "Blat", "Blon", "Clon", "Dlat",
    "Lu", "Lv", "Mu", "Mv",
)
"""Parameters of the first stage (with the delays of the on-axis inputs): the seed's Table 1 angular
parameters (rotor, bar; Fig. 4) and the yaw-damper and heave terms that shape r/δped and a_z/δcol."""
N_STAGE_STARTS = 8
"""Starts of the first stage: the given one and this many minus one spread on a log scale."""
STAGE_SPREAD = 2.0
"""Log-scale spread of the first stage's starts: each parameter × e^U, U uniform in ±ln(STAGE_SPREAD)."""
STAGE_EVALUATIONS = 150
"""Evaluation limit of each first-stage fit."""
STAGE_OMEGA_MIN = 2.0
"""First-stage points below this frequency [rad/s] are left out (translational coupling)."""
STAGE_RANGE = 20.0
"""First-stage box: a parameter whose start is θ₀ ≠ 0 stays within θ₀/STAGE_RANGE … θ₀·STAGE_RANGE (and its
own bounds), so that the small first-stage problem cannot run off along a nearly flat valley."""
STAGE_CR_PERCENT = 20.0
"""A first-stage estimate with a larger Cramér–Rao bound [%] is not trusted as a start (see below)."""
RESET_LOOSE = 1
FULL_PROBE_EVALUATIONS = 60
"""Evaluation limit of the probing full fits; the best one then continues to convergence."""
N_FULL_FITS = 2
"""Full fits (every pair, every free parameter) run from the best first-stage solutions."""


@dataclass(frozen=True, slots=True)
class _Task:
    structure: Any
    start: Any
    data: CostData
    options: FitOptions


def _run(task: _Task) -> tuple[float, Any]:
    """One fit; (J, result) or (inf, None) when the start cannot be fitted."""
    try:
        fit = fit_cost_data(task.structure, task.start, task.data, options=task.options, warn=False)
    except (ModelError, IdentificationError):
        return math.inf, None
    j = fit.cost
    return (j if math.isfinite(j) else math.inf), fit


def _map(executor: Executor | None, tasks: Sequence[_Task]) -> list[tuple[float, Any]]:
    if executor is None:
        return [_run(t) for t in tasks]
    futures = [executor.submit(_run, t) for t in tasks]
    return [f.result() for f in futures]


def _best(results: Sequence[tuple[float, Any]], n: int, distinct: float = 0.0) -> list[int]:
    """Indices of the n lowest finite costs, ties broken by index (independent of completion order).

    With ``distinct`` > 0, a cost within that relative distance of an already chosen one (the same
    minimum reached from another start) is skipped."""
    order = sorted((j, k) for k, (j, _) in enumerate(results) if math.isfinite(j))
    out: list[int] = []
    for j, k in order:
        if len(out) == n:
            break
        if all(abs(j - results[m][0]) > distinct * max(j, 1e-300) for m in out):
            out.append(k)
    return out


def _above(pair: Any, omega_min: float) -> Any:
    from .cost import FitPair

    keep = pair.omega >= omega_min
    if keep.sum() < 2:
        return None
    if keep.all():
        return pair
    return FitPair(pair.output, pair.input, pair.omega[keep], pair.magnitude_db[keep], pair.phase_deg[keep],
                   pair.coherence[keep], pair.band)


def _boxed(start: Any, names: Sequence[str], factor: float) -> Any:
    out = start
    for n in names:
        p = start[n]
        v = p.value
        if v == 0 or not math.isfinite(factor):
            continue
        a, b = sorted((v / factor, v * factor))
        out = out.bound(n, lower=max(a, p.lower), upper=min(b, p.upper))
    return out


def _spread(start: Any, names: Sequence[str], rng: np.random.Generator, factor: float) -> Any:
    lo, hi = start.bounds()
    free = list(start.free_names)
    values = {}
    log = math.log(factor)
    for n in names:
        k = free.index(n)
        v = start.value(n) * math.exp(rng.uniform(-log, log))
        values[n] = float(np.clip(v, lo[k], hi[k]))
    return start.with_values(**values)


def robust_fit(
    structure: Any,
    data: CostData,
    start: Any,
    *,
    options: FitOptions | None = None,
    executor: Executor | None = None,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> Any:
    """Fit ``structure`` to ``data`` from a far ``start``, by stages and multiple starts (module docstring)."""
    options = options or FitOptions()
    say = progress or (lambda _msg: None)
    single = replace(options, n_starts=1)
    free = list(start.free_names)
    fitted = {(p.output, p.input) for p in data.pairs}
    stage_pairs = tuple(_above(p, STAGE_OMEGA_MIN) for p in data.pairs if (p.output, p.input) in set(ON_AXIS_PAIRS))
    stage_pairs = tuple(p for p in stage_pairs if p is not None)
    delays = dict(structure.delays)
    stage_inputs = {p.input for p in stage_pairs}
    stage_names = [n for n in free if n in ROTOR_PARAMETERS or n in {delays.get(u) for u in stage_inputs}]
    rng = np.random.default_rng(seed)
    candidates = [start]
    if stage_pairs and stage_names:
        stage_data = CostData(stage_pairs)
        fixed = [n for n in free if n not in stage_names]
        stage_start = _boxed(start.fix(*fixed), stage_names, STAGE_RANGE)
        starts = [stage_start] + [_spread(stage_start, stage_names, rng, STAGE_SPREAD)
                                  for _ in range(N_STAGE_STARTS - 1)]
        stage_options = replace(single, max_evaluations=STAGE_EVALUATIONS)
        results = _map(executor, [_Task(structure, s, stage_data, stage_options) for s in starts])
        best = _best(results, N_FULL_FITS, distinct=1e-3)
        say(f"stage 1: {len(stage_pairs)} on-axis pairs, {len(stage_names)} parameters, {len(starts)} starts; "
            f"best J_ave {results[best[0]][0] / len(stage_pairs):.4g}" if best else "stage 1: no start fitted")
        for k in best:
            stage_fit = results[k][1]
            acc = stage_fit.accuracy
            values = {n: stage_fit.parameters.value(n) for n in stage_names}
            candidates.append(start.with_values(**values))
            # the same with the parameters the first stage could not pin down back at their start values
            loose = [n for n in stage_names if not acc.cramer_rao_percent[acc.index(n)] <= STAGE_CR_PERCENT]
            if loose and RESET_LOOSE:
                candidates.append(start.with_values(**{n: x for n, x in values.items() if n not in loose}))
    del fitted
    probe = replace(single, max_evaluations=FULL_PROBE_EVALUATIONS)
    full = _map(executor, [_Task(structure, c, data, probe) for c in candidates])
    best = _best(full, 1)
    if not best:
        raise IdentificationError("robust_fit: no candidate start could be fitted (s M − F singular)")
    say("probes: " + ", ".join(f"{j / data.n_pairs:.4g}" for j, _ in full))
    fit = full[best[0]][1]
    if fit.message.startswith("The maximum number"):
        fit = _run(_Task(structure, start.with_vector(fit.parameters.vector()), data, single))[1]
    say(f"full fit: J_ave {fit.average_cost:.4g} (best of {len(candidates)})")
    return fit
