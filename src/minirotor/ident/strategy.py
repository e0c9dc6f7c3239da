"""Convergence from a far start: a staged, multi-start DERIVID fit (issue 13; docs/conventions.md).

A user starts from the nearest preset.  A plain fit (:func:`~minirotor.ident.fit.fit_cost_data`) from
there stops in a local minimum when the vehicle's gains are far from the preset's (the X-Cell's
A_lon, B_lat are 11 and 6 times the R-50's, seed Table 1).  :func:`robust_fit` does, in order:

1. **First stage: the angular block.**  Only the pairs p, q / δlat, δlon (:data:`ANGULAR_PAIRS`), above
   :data:`STAGE_OMEGA_MIN` = 2 rad/s, and only the parameters that shape them (:data:`STAGE_PARAMETERS`:
   the 14 rotor/bar parameters of Table 1, the speed derivatives L_u, L_v, M_u, M_v, and the lat/lon
   input delays) are fitted; everything else stays at the start.  This problem is small (4 pairs,
   ≤ 20 parameters, 50 ms a fit), so it is solved from :data:`N_STAGE_STARTS` = 8 starts: the given
   one and 7 spread on a log scale (each parameter × e^U, U uniform in ±ln 2, :data:`STAGE_SPREAD`),
   each kept within ×/÷ 20 of the start (:data:`STAGE_RANGE`) and limited to 150 evaluations.
2. **Candidates.**  The start itself, and for each of the best 2 distinct first-stage minima the start
   with that minimum's values, plus the same with the first-stage estimates whose Cramér–Rao bound
   exceeds 20 % (typically the bar gains C_lon, D_lat) put back at their start values: those loose
   estimates otherwise lead the full fit down the A_c·C_lon valley (A_c → 0, C_lon → ∞).
3. **Probes.**  A full fit (every pair, every free parameter) from each candidate, limited to
   :data:`PROBE_EVALUATIONS` = 60 evaluations; the lowest cost wins and, if it ran out of
   evaluations, continues to convergence.

Stages 1 and 3 go through ``executor``; the starts are drawn before anything runs and the winner is
the lowest (cost, index), so the result is bit-identical for a seed whatever the executor.

Measured (``validation/random_vehicles.py``: 20 vehicles, every Table 1 angular parameter of one of the
two presets × ½–2 log-uniform, 10–40 ms transport delay, pilot, 30 dB noise, slow mode unstable in
all; identified from ``r50-hover`` with the four input delays free).  First with the pairs of
:func:`~minirotor.ident.selection.select_pairs` above a fixed 0.6 rad/s; "reached" means the J_ave of
the fit started at the truth (±1 %):

=====================================================  ========  ==================================
strategy                                               reached   CPU per vehicle (BLAS 1 thread)
=====================================================  ========  ==================================
plain fit from the preset                              14 / 20   1.6 s mean, 10 s max (J_ave 55–162
                                                                 when missed, 500 evaluations)
stage 1 on p/δlat, q/δlon, r/δped, a_z/δcol only,      8 / 20    5.5 s mean
rotor parameters free, then full fits
stage 1 on the angular block (no L_u … M_v), all        9 / 20    5.3 s
points
stage 1 on the angular block with L_u, L_v, M_u, M_v,  19 / 20   0.8 s mean, 5.4 s max
above 2 rad/s, 2 probes from its minima + the start
the same with the loose estimates reset (this module)  20 / 20   0.57 s mean, 0.96 s max
  the same, seed 1                                     20 / 20   0.61 s mean, 1.04 s max
  four further vehicles (20–23)                        4 / 4
=====================================================  ========  ==================================

Then through the default pipeline (:func:`minirotor.ident.pipeline.identify`: trusted-frequency rule,
bias flags, selection, reduction), whose cleaner bands bring J_ave at the minimum to 0.12–0.45: the
plain fit reaches robust_fit's minimum on 18 of 20 (vehicle 3 stops at J_ave 0.36 with D_lat off by
orders of magnitude after 500 evaluations, vehicle 11 at J_ave 99), robust_fit on all 20.  All ten
excited angular parameters within 10 % and 3 calibrated CR: 18 of 20 with robust_fit, 16 with the
plain fit; the two others (vehicles 9 and 13, X-Cell-like) have D_lat bounds of 41–58 % at their
minimum and are flagged; none is wrong and unflagged.  ``identify`` end to end on the 12 sweeps
(estimation, selection, robust_fit, reduction) took 2.7–3.5 s of CPU (one BLAS thread); a
``ThreadPoolExecutor`` of 2 gains little (the fits are bound by Python-level work under the GIL).

Reaching the global minimum is what the strategy can do; whether that minimum is within 10 % of the
truth is a property of the flight test: the bar gains C_lon and D_lat of X-Cell-like vehicles are
barely separable from A_lon, B_lat, and the CR guideline says so.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from .._threads import single_threaded
from ..errors import IdentificationError, ModelError
from .cost import CostData, FitPair
from .fit import FitOptions, fit_cost_data

if TYPE_CHECKING:
    from ..model import ModelStructure, ParameterSet
    from .results import FitResult

__all__ = [
    "ANGULAR_PAIRS",
    "STAGE_PARAMETERS",
    "STAGE_OMEGA_MIN",
    "N_STAGE_STARTS",
    "STAGE_SPREAD",
    "STAGE_RANGE",
    "STAGE_EVALUATIONS",
    "STAGE_CR_PERCENT",
    "N_STAGE_CANDIDATES",
    "PROBE_EVALUATIONS",
    "robust_fit",
]

ANGULAR_PAIRS: tuple[tuple[str, str], ...] = (("p", "lat"), ("q", "lat"), ("p", "lon"), ("q", "lon"))
"""The pairs of the first stage: roll and pitch rate to both cyclic inputs."""
STAGE_PARAMETERS: tuple[str, ...] = (
    "Lb", "Ma", "tau_f", "tau_s", "Ab", "Ba", "Ac", "Bd", "Alat", "Alon", "Blat", "Blon", "Clon", "Dlat",
    "Lu", "Lv", "Mu", "Mv",
)
"""Free in the first stage (with the delays of its inputs): the seed's Table 1 angular parameters
(Fig. 4) and the speed derivatives of roll and pitch, which shape p/δlon and q/δlat even above 2 rad/s
(with the R-50's L_u on an X-Cell-like vehicle the stage ends at J_ave ≈ 40 from the truth itself)."""
STAGE_OMEGA_MIN = 2.0
"""First-stage points below this frequency [rad/s] are left out: there the translational modes, fixed
in the first stage, shape p and q."""
N_STAGE_STARTS = 8
"""Starts of the first stage: the given one and this many minus one spread on a log scale."""
STAGE_SPREAD = 2.0
"""Log-scale spread of the first stage's extra starts: each parameter × e^U, U uniform in ±ln(2)."""
STAGE_RANGE = 20.0
"""First-stage box: a parameter whose start is θ₀ ≠ 0 stays within θ₀/20 … 20·θ₀ (and its own bounds),
so that the small problem cannot run off along a nearly flat valley; the probes are not boxed."""
STAGE_EVALUATIONS = 150
"""Evaluation limit of each first-stage fit."""
STAGE_CR_PERCENT = 20.0
"""A first-stage estimate with a larger Cramér–Rao bound [%] is also tried at its start value (step 2)."""
N_STAGE_CANDIDATES = 2
"""Distinct first-stage minima (costs more than :data:`DISTINCT` apart) that seed a probe."""
DISTINCT = 1e-3
"""Relative cost difference below which two fits count as the same minimum."""
PROBE_EVALUATIONS = 60
"""Evaluation limit of the probes (full fits); the best one then continues to convergence."""


@dataclass(frozen=True, slots=True)
class _Task:
    structure: ModelStructure
    start: ParameterSet
    data: CostData
    options: FitOptions


def _run(task: _Task) -> tuple[float, FitResult | None]:
    """One fit; (J, result), or (inf, None) when s M − F turns singular on the way."""
    try:
        fit = fit_cost_data(task.structure, task.start, task.data, options=task.options, warn=False)
    except ModelError:
        return math.inf, None
    j = fit.cost
    return (j if math.isfinite(j) else math.inf), fit


def _map(executor: Executor | None, tasks: Sequence[_Task], say: Callable[[str], None],
         what: str) -> list[tuple[float, FitResult | None]]:
    """Run the fits (in order, or through ``executor``), a progress line as each one ends."""
    out = []
    futures = [] if executor is None else [executor.submit(_run, t) for t in tasks]
    for k, t in enumerate(tasks):
        out.append(_run(t) if executor is None else futures[k].result())
        j = out[-1][0] / t.data.n_pairs
        say(f"  {what} {k + 1}/{len(tasks)}: J_ave {j:.4g}")
    return out


def _best(results: Sequence[tuple[float, FitResult | None]], n: int, distinct: float = 0.0) -> list[int]:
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


def _fitted(results: Sequence[tuple[float, FitResult | None]], k: int) -> FitResult:
    """The fit of result ``k``, one that :func:`_best` chose: its cost is finite, so it is not a failed start."""
    fit = results[k][1]
    assert fit is not None, f"result {k} has cost {results[k][0]} but no fit"
    return fit


def _above(pair: FitPair, omega_min: float) -> FitPair | None:
    """The pair's points at or above ``omega_min`` (None when fewer than two remain)."""
    keep = pair.omega >= omega_min
    if keep.sum() < 2:
        return None
    if keep.all():
        return pair
    return FitPair(pair.output, pair.input, pair.omega[keep], pair.magnitude_db[keep], pair.phase_deg[keep],
                   pair.coherence[keep], pair.band)


def _boxed(start: ParameterSet, names: Sequence[str], factor: float) -> ParameterSet:
    """``start`` with each nonzero parameter of ``names`` bounded to ×/÷ ``factor`` of its value."""
    out = start
    for n in names:
        p = start[n]
        v = p.value
        if v == 0 or not math.isfinite(factor):
            continue
        a, b = sorted((v / factor, v * factor))
        out = out.bound(n, lower=max(a, p.lower), upper=min(b, p.upper))
    return out


def _spread(start: ParameterSet, names: Sequence[str], rng: np.random.Generator, factor: float) -> ParameterSet:
    """``start`` with each parameter of ``names`` × e^U, U uniform in ±ln ``factor``, clipped to its bounds."""
    lo, hi = start.bounds()
    free = list(start.free_names)
    values = {}
    log = math.log(factor)
    for n in names:
        k = free.index(n)
        v = start.value(n) * math.exp(rng.uniform(-log, log))
        values[n] = float(np.clip(v, lo[k], hi[k]))
    return start.with_values(source=None, **values)


@single_threaded
def robust_fit(
    structure: ModelStructure,
    data: CostData,
    start: ParameterSet,
    *,
    options: FitOptions | None = None,
    executor: Executor | None = None,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> FitResult:
    """Fit ``structure`` to ``data`` from a far ``start``: first stage, probes, continuation.

    Parameters
    ----------
    structure : ModelStructure
    data : CostData
        The selected pairs and points (:func:`minirotor.ident.cost.cost_data`).
    start : ParameterSet
        Start values, e.g. the nearest preset with the input delays freed.  Its free, fixed, tied and
        bounded parameters are respected by every fit.
    options : FitOptions, optional
        Options of the fits (``n_points``, ``convention``, ``tolerance``, ``max_evaluations`` of the
        final fit).  ``n_starts``, ``start_spread`` and ``seed`` are replaced by this function's own
        starts and ``seed``.
    executor : concurrent.futures.Executor, optional
        Runs the first-stage starts and the probes (``submit``/``result``; e.g. a
        ``ThreadPoolExecutor``).  ``None`` runs them one after the other.  The result does not
        depend on it: every start is drawn before anything is submitted, and the winner is chosen
        by (cost, position in the list), never by completion order.  A process pool or a Dask
        cluster would need the tasks to pickle: ``ModelStructure`` and ``ParameterSet`` do not yet
        (they hold ``mappingproxy`` objects), so use threads until the model layer allows it.
    seed : int
        Seed of the first stage's log-spread starts; the same seed gives the same result, bit for bit.
    progress : callable, optional
        Receives one line per stage.

    Returns
    -------
    FitResult
        The winning fit, with ``start`` the given start, ``n_evaluations`` and ``elapsed`` over every
        fit run, ``start_costs`` the J_ave each probe reached and ``message`` the final optimiser's.

    Raises
    ------
    IdentificationError
        As :func:`~minirotor.ident.fit.fit_cost_data` (a start outside its bounds, a pair without a path
        through the structure), or when no candidate could be fitted at all.
    """
    t0 = time.perf_counter()
    options = options or FitOptions()
    say = progress or (lambda _msg: None)
    single = replace(options, n_starts=1)
    free = list(start.free_names)
    stage_pairs = tuple(q for q in (_above(p, STAGE_OMEGA_MIN) for p in data.pairs
                                    if (p.output, p.input) in set(ANGULAR_PAIRS)) if q is not None)
    delays = dict(structure.delays)
    stage_delays = {delays.get(p.input) for p in stage_pairs}
    stage_names = [n for n in free if n in STAGE_PARAMETERS or n in stage_delays]
    rng = np.random.default_rng(seed)
    candidates = [start]
    n_eval = 0
    if stage_pairs and stage_names:
        stage_data = CostData(stage_pairs)
        others = [n for n in free if n not in stage_names]
        stage_start = _boxed(start.fix(*others), stage_names, STAGE_RANGE)
        starts = [stage_start] + [_spread(stage_start, stage_names, rng, STAGE_SPREAD)
                                  for _ in range(N_STAGE_STARTS - 1)]
        stage_options = replace(single, max_evaluations=STAGE_EVALUATIONS)
        results = _map(executor, [_Task(structure, s, stage_data, stage_options) for s in starts], say, "start")
        n_eval += sum(f.n_evaluations for _, f in results if f is not None)
        best = _best(results, N_STAGE_CANDIDATES, distinct=DISTINCT)
        say(f"stage 1: {len(stage_pairs)} angular pairs, {len(stage_names)} parameters, {len(starts)} starts, "
            + (f"{len(best)} distinct minima, best J_ave {results[best[0]][0] / len(stage_pairs):.4g}"
               if best else "none fitted"))
        for k in best:
            stage_fit = _fitted(results, k)
            acc = stage_fit.accuracy
            values = {n: stage_fit.parameters.value(n) for n in stage_names}
            candidates.append(start.with_values(source=None, **values))
            loose = [n for n in stage_names if not acc.cramer_rao_percent[acc.index(n)] <= STAGE_CR_PERCENT]
            if loose:  # the same with what the first stage could not pin down back at the start values
                candidates.append(start.with_values(source=None, **{n: x for n, x in values.items() if n not in loose}))
    probe = replace(single, max_evaluations=min(PROBE_EVALUATIONS, options.max_evaluations))
    full = _map(executor, [_Task(structure, c, data, probe) for c in candidates], say, "probe")
    n_eval += sum(f.n_evaluations for _, f in full if f is not None)
    best = _best(full, 1)
    if not best:
        raise IdentificationError("robust_fit: no candidate start could be fitted (s M − F singular at a fitted "
                                  "frequency from every start)")
    probe_j = np.array([j / data.n_pairs for j, _ in full])
    say(f"probes ({probe.max_evaluations} evaluations each): J_ave " + ", ".join(f"{j:.4g}" for j in probe_j))
    fit = _fitted(full, best[0])
    if not fit.converged and options.max_evaluations > fit.n_evaluations:
        rest = replace(single, max_evaluations=options.max_evaluations - fit.n_evaluations)
        try:
            fit = fit_cost_data(structure, start.with_vector(fit.parameters.vector()), data, options=rest, warn=False,
                                progress=progress)
        except (ModelError, IdentificationError) as exc:
            # the probe ended where the model breaks down (e.g. a time constant at its bound 0 makes M
            # singular): it cannot be continued, so it is returned as it is, not converged, and the
            # caller says so (measured on a gusty flight test of an independent simulator)
            say(f"the best probe cannot be continued ({exc}); it is returned unconverged")
        else:
            n_eval += fit.n_evaluations
            say(f"continued the best probe: J_ave {fit.average_cost:.4g}")
    return dataclasses.replace(fit, start=start, n_evaluations=n_eval, elapsed=time.perf_counter() - t0,
                               start_costs=probe_j, options=options)
