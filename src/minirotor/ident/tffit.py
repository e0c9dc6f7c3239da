"""Transfer-function fits of one measured response (CIFER's NAVFIT, MATLAB's ``tfest``).

``fit_transfer_function(response, "K*exp(-tau*s)*(s+z)/((s+p)*(s^2+2*zeta*w*s+w^2))", pair="p/lat")``
fits the named parameters of an expression (:mod:`minirotor.ident.tfexpr`: a small safe parser, no
``eval``), or ``order=(N, M)`` NAVFIT's polynomial form with a free delay, to one pair of a
:class:`~minirotor.ident.response.FrequencyResponse` with the CIFER cost the grey-box fit uses
(:mod:`minirotor.ident.cost`: 40 log-spaced points over the band ``identify`` selects, W_g = 1, W_p = 0.01745,
W_γ, phase error wrapped), then gives Cramér–Rao bounds and insensitivities
(:func:`~minirotor.ident.accuracy.parameter_accuracy`, the calibrated bound too) and the verdict by the
pipeline's rules: converged, J ≤ 100 (one pair: J = J_ave ≤ J_AVE_MAX and ≤ J_PAIR_MAX), every free
parameter with a finite bound and off its bounds; the CR ≤ 20 % / I ≤ 10 % guidelines are listed apart.

Starts (several, seeded, the same result on every machine; :data:`N_STARTS`):

* each parameter's dimension is inferred from the expression (``Expression.dimensions``): a
  frequency (1/s) starts log-uniformly over [ω_lo/2, 2 ω_hi] of the fitted band, a time at the
  inverse, a dimensionless one over [0.1, 1.5] (a damping ratio), a delay (inside ``exp``) over
  [0, 0.1] s, in a seeded Latin hypercube of :data:`N_STARTS` points;
* a gain (a parameter the response is proportional to) is then set in closed form to the
  coherence-weighted mean of the magnitude error, with the sign of the smaller cost;
* the order form adds, for each start delay of :data:`DELAY_GRID`, the Sanathanan–Koerner linear fit
  (five reweighted iterations) of the polynomials to the delay-compensated data;
* the user's ``start`` values, when given, are one more start (missing ones from the hypercube).

Every start is first run for :data:`EXPLORE_EVALUATIONS` evaluations; the :data:`REFINE` lowest are
run to convergence and the lowest J is kept.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .._threads import single_threaded
from .._typing import FloatArray
from ..errors import ArgumentError, IdentificationError
from .accuracy import parameter_accuracy
from .cost import COHERENCE_MIN, DB_PER_NEPER, N_POINTS, CostData, FitPair, coherence_weight, select_points
from .pipeline import DELAY_MAX
from .response import FrequencyResponse
from .selection import coherent_band, trusted_omega_min
from .tfexpr import Expression, order_expression
from .tfresult import TransferFunctionFit

__all__ = ["fit_transfer_function", "N_STARTS", "DELAY_GRID", "EXPLORE_EVALUATIONS", "REFINE"]

N_STARTS = 24
"""Latin-hypercube starts of an expression fit (module docstring)."""
DELAY_GRID = (0.0, 0.02, 0.05, 0.1)
"""Start delays [s] of the Sanathanan–Koerner starts of an order form."""
EXPLORE_EVALUATIONS = 60
"""Evaluations of every start before the best are refined."""
REFINE = 3
"""Starts run to convergence (the lowest J after exploring)."""
MAX_EVALUATIONS = 3000
"""Evaluation limit of a refined fit (a ``ConvergenceWarning``-free fit takes tens to hundreds)."""
TOLERANCE = 1e-10
"""ftol, xtol and gtol of ``least_squares`` (as ``FitOptions.tolerance``)."""


def _pair_of(response: FrequencyResponse, pair: str | tuple[str, str] | None) -> tuple[str, str]:
    if pair is None:
        if len(response.outputs) * len(response.inputs) != 1:
            raise ArgumentError(f"the response holds {len(response.outputs)} outputs × {len(response.inputs)} "
                                "inputs; name the pair to fit, e.g. pair='p/lat'")
        return response.outputs[0], response.inputs[0]
    if isinstance(pair, str):
        if pair.count("/") != 1:
            raise ArgumentError(f"pair {pair!r}: expected 'output/input', e.g. 'p/lat'")
        o, i = pair.split("/")
        return o, i
    o, i = pair
    return str(o), str(i)


def _gains(expr: Expression, s: Any, values: Mapping[str, float], free: list[str]) -> list[str]:
    """Free parameters the response is proportional to (θ ∂T/∂θ = T at every point)."""
    probe = {n: (v if v != 0 else 1.0) for n, v in values.items()}
    t, d = expr.evaluate(s, probe, free)
    out = []
    for k, n in enumerate(free):
        if np.allclose(probe[n] * d[:, k], t, rtol=1e-9, atol=1e-300):
            out.append(n)
    return out


def _sk_start(data: FitPair, n_num: int, n_den: int, delay: float) -> dict[str, float]:
    """Sanathanan–Koerner fit of N/D (D monic) to the data with ``delay`` removed (five iterations)."""
    w = data.omega
    s = 1j * w
    h = 10 ** (data.magnitude_db / 20) * np.exp(1j * np.radians(data.phase_deg)) * np.exp(s * delay)
    weight = np.sqrt(coherence_weight(data.coherence))
    den_prev = np.ones_like(s)
    coef = np.zeros(n_num + 1 + n_den)
    for _ in range(5):
        # unknowns b_m..b_0, a_{n-1}..a_0: N(s) - h (s^n + Σ a_k s^k) = 0
        cols = [s**k for k in range(n_num, -1, -1)] + [-h * s**k for k in range(n_den - 1, -1, -1)]
        A = np.stack(cols, axis=1) * (weight / np.abs(den_prev))[:, None]
        rhs = h * s**n_den * weight / np.abs(den_prev)
        scale = np.linalg.norm(np.vstack([A.real, A.imag]), axis=0)
        scale[scale == 0] = 1.0
        sol, *_ = np.linalg.lstsq(np.vstack([A.real, A.imag]) / scale, np.concatenate([rhs.real, rhs.imag]), rcond=None)
        coef = sol / scale
        den_prev = s**n_den + sum(coef[n_num + 1 + j] * s ** (n_den - 1 - j) for j in range(n_den))
    start = {f"b{n_num - k}": float(coef[k]) for k in range(n_num + 1)}
    start.update({f"a{n_den - 1 - j}": float(coef[n_num + 1 + j]) for j in range(n_den)})
    return start


@single_threaded
def fit_transfer_function(
    response: FrequencyResponse,
    form: str | None = None,
    *,
    pair: str | tuple[str, str] | None = None,
    order: tuple[int, int] | None = None,
    delay: bool = True,
    band: tuple[float, float] | None = None,
    start: Mapping[str, float] | None = None,
    fix: Mapping[str, float] | None = None,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    n_points: int = N_POINTS,
    coherence_min: float = COHERENCE_MIN,
    n_starts: int = N_STARTS,
    seed: int = 0,
) -> TransferFunctionFit:
    """Fit a transfer function to one measured pair with the CIFER cost (module docstring).

    Parameters
    ----------
    response : FrequencyResponse
        Estimated responses (e.g. ``FrequencyResponse.from_csv`` of ``minirotor frequency``).
    form : str, optional
        The expression in s and named parameters, e.g. ``"K*exp(-tau*s)/(s^2+2*zeta*w*s+w^2)"``.
    pair : "output/input" or (output, input), optional
        The pair (default: the only one).
    order : (N, M), optional
        Instead of ``form``: NAVFIT's polynomial form of numerator order N and denominator order M
        (:func:`~minirotor.ident.tfexpr.order_expression`), with a free delay ``tau`` unless
        ``delay=False``.
    band : (lo, hi), optional
        Fitted band [rad/s].  Default: the band ``identify`` selects for the pair
        (:func:`~minirotor.ident.selection.coherent_band`: the widest run of γ² ≥ ``coherence_min``
        not flagged as biased, above 5 periods of the longest window, at least an octave).
    start, fix, bounds : mappings by parameter name, optional
        Start values; parameters held at a value; (lower, upper) bounds.  A delay is bounded to
        [0, 0.2 s] (the pipeline's ``DELAY_MAX``) unless ``bounds`` says otherwise.
    n_points, coherence_min
        As the grey-box fit (:func:`~minirotor.ident.cost.select_points`).
    n_starts, seed
        Latin-hypercube starts and their seed.

    Returns
    -------
    TransferFunctionFit
        ``.to_control()``, ``.delay``, ``.frequency_response(omega)``, ``.summary()``, ``.plot()``.
    """
    if (form is None) == (order is None):
        raise ArgumentError("give either form= (an expression) or order=(N, M), not both and not neither")
    text = order_expression(*order, delay=delay) if order is not None else str(form)
    expr = Expression(text)
    if not isinstance(n_starts, int) or not 1 <= n_starts <= 1000:
        raise ArgumentError(f"n_starts={n_starts!r}: expected a whole number in 1..1000")
    output, input = _pair_of(response, pair)
    h, g2 = response.pair(output, input)
    if band is None:  # the band identify's selection gives the pair (ident.selection)
        omega_min, _ = trusted_omega_min(response)
        band, why = coherent_band(response, output, input, coherence_min=coherence_min, omega_min=omega_min)
        if band is None:
            raise IdentificationError(f"pair {output}/{input}: {why}; give band=(lo, hi) to fit anyway")
    data = select_points(response.omega, h, g2, output=output, input=input, n_points=n_points,
                         coherence_min=coherence_min, band=band)
    cost = CostData((data,))
    fix = dict(fix or {})
    start = dict(start or {})
    bounds = dict(bounds or {})
    for label, given in (("start", start), ("fix", fix), ("bounds", bounds)):
        unknown = sorted(set(given) - set(expr.parameters))
        if unknown:
            raise ArgumentError(f"{label} names {unknown}, which the transfer function {text!r} does not have; "
                                f"its parameters are {list(expr.parameters)}")
    free = [n for n in expr.parameters if n not in fix]
    if not free:
        raise ArgumentError(f"every parameter of {text!r} is fixed; nothing to fit")
    lower = np.array([bounds.get(n, (0.0, DELAY_MAX) if n in expr.delays else (-np.inf, np.inf))[0] for n in free],
                     dtype=float)
    upper = np.array([bounds.get(n, (0.0, DELAY_MAX) if n in expr.delays else (-np.inf, np.inf))[1] for n in free],
                     dtype=float)
    if np.any(~(lower < upper)):
        k = int(np.flatnonzero(~(lower < upper))[0])
        raise ArgumentError(f"bounds of {free[k]}: ({lower[k]:g}, {upper[k]:g}); expected lower < upper")
    s = 1j * data.omega

    def full(theta: FloatArray) -> dict[str, float]:
        return {**fix, **dict(zip(free, (float(v) for v in theta), strict=True))}

    def residuals(theta: FloatArray) -> FloatArray:
        t, _ = expr.evaluate(s, full(theta))
        return cost.residuals(t)

    def jacobian(theta: FloatArray) -> FloatArray:
        t, d = expr.evaluate(s, full(theta), free)
        return cost.jacobian(t, d)

    starts = _starts(expr, data, free, fix, start, lower, upper, order, n_starts, seed)

    import scipy.optimize  # 0.4 s of CPU to import: only when a fit runs (tests/test_imports.py)

    def run(theta0: FloatArray, evaluations: int) -> Any:
        theta0 = np.clip(theta0, lower, upper)
        with np.errstate(all="ignore"):
            return scipy.optimize.least_squares(
                residuals, theta0, jac=jacobian, bounds=(lower, upper), method="trf",
                x_scale=np.where(np.abs(theta0) > 0, np.abs(theta0), 1.0),
                ftol=TOLERANCE, xtol=TOLERANCE, gtol=TOLERANCE, max_nfev=evaluations)

    explored = []
    evaluations = 0
    for theta0 in starts:
        try:
            sol = run(theta0, EXPLORE_EVALUATIONS)
        except ValueError:  # a start where the response is not finite
            continue
        evaluations += int(sol.nfev)
        if np.isfinite(sol.cost):
            explored.append((float(sol.cost), sol.x))
    if not explored:
        raise IdentificationError(f"no start of {text!r} gives a finite cost on {output}/{input}")
    explored.sort(key=lambda c: c[0])
    best = None
    for _, theta in explored[:REFINE]:
        sol = run(theta, MAX_EVALUATIONS)
        evaluations += int(sol.nfev)
        if best is None or sol.cost < best.cost:
            best = sol
    assert best is not None
    values = full(best.x)
    t, d = expr.evaluate(s, values, free)
    jac, r = cost.jacobian(t, d), cost.residuals(t)
    j = float(cost.pair_costs(r)[0])
    acc = parameter_accuracy(jac, best.x, free, cost=j, residuals=r, pair_points=[p.n_points for p in cost.pairs])
    # at a bound: within 1e-6 of the bound's own scale (a delay bounded to [0, 0.2] s: 0.2 µs)
    scale = np.maximum.reduce([np.abs(best.x), np.where(np.isfinite(lower), np.abs(lower), 0.0),
                               np.where(np.isfinite(upper), np.abs(upper), 0.0), np.full(len(free), 1e-12)])
    at_bound = tuple(n for n, v, lo, hi, sc in zip(free, best.x, lower, upper, scale, strict=True)
                     if (np.isfinite(lo) and v - lo <= 1e-6 * sc) or (np.isfinite(hi) and hi - v <= 1e-6 * sc))
    return TransferFunctionFit(
        expression=expr, values=values, free=tuple(free), accuracy=acc, data=data, cost=j,
        converged=bool(best.status > 0), message=str(best.message), n_evaluations=evaluations,
        n_starts=len(starts), at_bounds=at_bound,
        bounds={n: (float(lo), float(hi)) for n, lo, hi in zip(free, lower, upper, strict=True)},
        response=response.select([output], [input]))


def _starts(expr: Expression, data: FitPair, free: list[str], fix: Mapping[str, float], start: Mapping[str, float],
            lower: FloatArray, upper: FloatArray, order: tuple[int, int] | None, n_starts: int,
            seed: int) -> list[FloatArray]:
    """The start vectors over ``free`` (module docstring)."""
    lo, hi = data.band
    dims = expr.dimensions()
    rng = np.random.default_rng(seed)
    n = len(free)
    # a Latin hypercube in [0, 1)^n: each column a permutation of the strata
    u = (np.argsort(rng.random((n_starts, n)), axis=0) + rng.random((n_starts, n))) / n_starts
    cands = np.empty((n_starts, n))
    for k, name in enumerate(free):
        d = dims.get(name)
        if name in expr.delays:
            cands[:, k] = 0.1 * u[:, k]
        elif d is None or d == 0:
            cands[:, k] = 0.1 * 15.0 ** u[:, k]  # dimensionless (or a gain, set below): 0.1-1.5
        else:
            omega = (lo / 2) * ((4 * hi / lo) ** u[:, k])
            cands[:, k] = omega**d
    rows = [c for c in cands]
    if start:
        user = cands[0].copy()
        for k, name in enumerate(free):
            if name in start:
                user[k] = float(start[name])
        rows.insert(0, user)
    if order is not None:
        for tau in DELAY_GRID:
            sk = _sk_start(data, order[0], order[1], tau)
            sk["tau"] = tau
            rows.append(np.array([sk.get(name, 0.0) for name in free]))
    s = 1j * data.omega
    cost = CostData((data,))
    out = []
    for theta in rows:
        theta = np.clip(theta, lower, upper)
        values = {**fix, **dict(zip(free, theta.tolist(), strict=True))}
        try:
            gains = _gains(expr, s, values, free)
        except (ZeroDivisionError, FloatingPointError):
            gains = []
        for g in gains:
            if g in start:
                continue
            k = free.index(g)
            with np.errstate(all="ignore"):
                t, _ = expr.evaluate(s, values)
            mag = DB_PER_NEPER * np.log(np.abs(t))
            if not np.all(np.isfinite(mag)):
                continue
            wgt = coherence_weight(data.coherence)
            factor = 10 ** (np.sum(wgt * (data.magnitude_db - mag)) / np.sum(wgt) / 20)
            best = None
            for sign in (1.0, -1.0):
                trial = theta[k] * factor * sign if theta[k] != 0 else factor * sign
                tv = dict(values, **{g: float(trial)})
                r = cost.residuals(expr.evaluate(s, tv)[0])
                if best is None or float(r @ r) < best[0]:
                    best = (float(r @ r), trial)
            assert best is not None
            theta[k] = best[1]
            values[g] = float(best[1])
        out.append(np.clip(theta, lower, upper))
    return out
