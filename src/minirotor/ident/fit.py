"""DERIVID: fit the parameters of a model structure to frequency responses (docs/method.md §5).

The model is M ẋ = F x + G u(t − τ), y = H₀ x + H₁ ẋ, whose transfer matrix is

    T(s) = (H₀ + s H₁) (s M − F)⁻¹ G · diag(e^(−s τ_j))                            (§5.1)

Every entry of M, F, G, H₀, H₁ is linear in one parameter, so M(θ) = M₀ + Σ_p θ_p ∂M/∂θ_p with
constant sensitivities, and the derivative of T is exact and cheap.  For one pair (output i, input j)
at one frequency, with x = (sM − F)⁻¹ g_j and yᵀ = c_i(s)ᵀ (sM − F)⁻¹, c_i(s) = H₀[i] + s H₁[i]:

    ∂T/∂θ_p = [ (∂H₀_p[i] + s ∂H₁_p[i]) x − yᵀ (s ∂M_p − ∂F_p) x + yᵀ ∂G_p[:, j] ] e^(−sτ_j) − s T ∂τ_j/∂θ_p

Both solves are batched over every fitted point with ``numpy.linalg.solve``; there is no loop over
frequency.  The cost is CIFER's, minimised by ``scipy.optimize.least_squares`` with this exact
Jacobian; this module only evaluates T and ∂T/∂θ, while the residuals, their Jacobian and the cost
per pair are :class:`~minirotor.ident.cost.CostData`'s.  Following §5.3 there is no stability
constraint and no regularisation; bounds come from the parameter set, ties make several structure
parameters follow one free parameter.
"""

from __future__ import annotations

import time as _time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import scipy  # scipy.optimize (0.4 s to import) is loaded by the first fit, not by `frequency`

from .._threads import one_blas_thread, single_threaded
from .._typing import ComplexArray, FloatArray
from ..errors import ArgumentError, ConvergenceWarning, IdentificationError, ModelError
from ..model.structure import SystemMatrices
from .accuracy import HessianConvention, parameter_accuracy
from .cost import COHERENCE_MIN, N_POINTS, CostData, cost_data
from .results import FitResult
from .selection import select_pairs, trusted_omega_min
from .verdict import convergence_advice

if TYPE_CHECKING:
    from ..model import ModelStructure, ParameterSet
    from .response import FrequencyResponse

__all__ = ["FitOptions", "ModelResponse", "fit_parameters", "fit_cost_data"]

_MATRICES = ("M", "F", "G", "H0", "H1")


@dataclass(frozen=True, slots=True)
class FitOptions:
    """Options of :func:`fit_parameters`.

    Parameters
    ----------
    n_points : int
        Log-spaced points per pair (default 20, §5.2).
    coherence_min : float
        Coherence threshold γ² of the fitted band (default 0.6, §5.2).
    bands : mapping (output, input) -> (ω_min, ω_max) [rad/s]
        Per-pair bands overriding the coherent band.
    pairs : tuple of (output, input), optional
        Pairs to fit (default: :func:`minirotor.ident.selection.select_pairs`: independent outputs,
        the widest trusted coherent run of at least an octave of each pair).
    n_starts : int
        Number of starts (default 1).  Starts after the first perturb every free parameter by a
        uniform relative factor in ±``start_spread`` (then clip to its bounds); the lowest J wins.
    start_spread : float
        Relative perturbation of the extra starts (default 0.3).
    seed : int
        Seed of the extra starts' generator.
    convention : {"gauss-newton", "full", "residual-variance"}
        Hessian convention of the accuracy analysis (:mod:`minirotor.ident.accuracy`).
    max_evaluations : int
        Limit on cost evaluations per start.
    tolerance : float
        ``ftol`` = ``xtol`` of ``least_squares``.
    """

    n_points: int = N_POINTS
    coherence_min: float = COHERENCE_MIN
    bands: Mapping[tuple[str, str], tuple[float, float]] = field(default_factory=dict)
    pairs: tuple[tuple[str, str], ...] | None = None
    n_starts: int = 1
    start_spread: float = 0.3
    seed: int = 0
    convention: HessianConvention = "gauss-newton"
    max_evaluations: int = 500
    tolerance: float = 1e-10

    def __post_init__(self) -> None:
        if self.n_starts < 1:
            raise ArgumentError(f"n_starts={self.n_starts} must be at least 1")
        if not 0.0 <= self.start_spread < 1.0:
            raise ArgumentError(f"start_spread={self.start_spread} must lie in [0, 1)")


_SPARSE_CACHE: dict[tuple[int, tuple[str, ...]], tuple[ModelStructure, dict[str, tuple[np.ndarray, ...]]]] = {}
"""Nonzero sensitivity entries per (structure, parameters): fits, starts and reduction steps reuse them."""


def _sparse_sensitivities(structure: ModelStructure, names: tuple[str, ...]) -> dict[str, tuple[np.ndarray, ...]]:
    """Per matrix: rows, columns, coefficients and parameter index (into ``names``) of every nonzero
    entry of the constant sensitivities ∂M/∂θ, ..., ∂H1/∂θ."""
    key = (id(structure), names)
    hit = _SPARSE_CACHE.get(key)
    if hit is not None and hit[0] is structure:
        return hit[1]
    linear = structure.linear_part()  # the products of two parameters are ModelResponse._products
    none = SystemMatrices(*(np.zeros((0, 0)),) * len(_MATRICES))  # a parameter only in products
    sens = [linear.sensitivity(n) if n in linear.parameter_names else none for n in names]
    out: dict[str, tuple[np.ndarray, ...]] = {}
    for m in _MATRICES:
        parts = [np.nonzero(np.asarray(getattr(sm, m))) for sm in sens]
        rows = np.concatenate([r for r, _ in parts]) if parts else np.zeros(0, dtype=int)
        cols = np.concatenate([c for _, c in parts]) if parts else np.zeros(0, dtype=int)
        coef = (np.concatenate([np.asarray(getattr(sm, m))[r, c] for sm, (r, c) in zip(sens, parts, strict=True)])
                if parts else np.zeros(0))
        owner = (np.concatenate([np.full(r.size, k, dtype=int) for k, (r, _) in enumerate(parts)])
                 if parts else np.zeros(0, dtype=int))
        out[m] = (rows.astype(int), cols.astype(int), coef.astype(float), owner)
    if len(_SPARSE_CACHE) > 32:
        _SPARSE_CACHE.clear()
    _SPARSE_CACHE[key] = (structure, out)  # the structure is kept: its id cannot be reused meanwhile
    return out


class ModelResponse:
    """Frequency response of a structure at the fitted points, and its exact parameter derivatives.

    An internal evaluator of :func:`fit_parameters`, public for tests and benchmarks.  It stacks
    every fitted point of every pair and evaluates them with two batched solves.  The parameter
    derivatives use the nonzero entries of the constant sensitivity matrices: an entry ∂F/∂θ_p at
    (r, c) contributes y_r x_c to ∂T/∂θ_p, one at ∂M contributes −s y_r x_c, one at ∂G[r, j]
    contributes y_r, one at ∂H₀[i, c] contributes x_c and one at ∂H₁[i, c] contributes s x_c.

    Parameters
    ----------
    structure : ModelStructure
    parameters : ParameterSet
        Values of the fixed parameters, the free set and the ties.
    data : CostData
        The pairs and their points.
    """

    def __init__(self, structure: ModelStructure, parameters: ParameterSet, data: CostData) -> None:
        self.structure = structure
        self.parameters = parameters
        self.data = data
        states = list(structure.states)
        outputs = list(structure.outputs)
        inputs = list(structure.inputs)
        unknown = [p.label for p in data.pairs if p.output not in outputs or p.input not in inputs]
        if unknown:
            raise IdentificationError(
                f"pairs {unknown} are not pairs of the structure (outputs {outputs}, inputs {inputs})"
            )
        names = list(parameters.names)
        missing = [n for n in structure.parameter_names if n not in names]
        if missing:
            raise IdentificationError(f"the parameter set lacks the structure parameters {missing}")
        self.names = names
        self.free = list(parameters.free_names)
        if not self.free:
            raise IdentificationError("no free parameter to fit")
        n_x = len(states)
        base = structure.matrices({n: 0.0 for n in names})
        self._base = {m: np.asarray(getattr(base, m), dtype=float) for m in _MATRICES}
        delay_of = dict(structure.delays)
        delay_names = set(delay_of.values())
        matrix_names = [n for n in structure.parameter_names if n not in delay_names]
        # d(structure parameter)/d(free parameter): ties make one free parameter drive several
        self._map = np.zeros((len(names), len(self.free)))
        for a, n in enumerate(names):
            root = self._root(n)
            if root in self.free:
                self._map[a, self.free.index(root)] = 1.0
        resolved = parameters.values()
        self._fixed = np.array([0.0 if self._map[a].any() else float(resolved[n]) for a, n in enumerate(names)])
        # nonzero sensitivity entries: per matrix (rows, cols, coefficients, parameter index in names)
        self._entries: dict[str, tuple[np.ndarray, ...]] = {}
        sparse = _sparse_sensitivities(structure, tuple(matrix_names))
        position = np.array([names.index(n) for n in matrix_names], dtype=int)
        for m in _MATRICES:
            r, c, coef, k = sparse[m]
            self._entries[m] = (r, c, coef, position[k] if k.size else k)
        self._products = structure.product_entries(names)
        # stacked points
        self._s = 1j * np.concatenate([p.omega for p in data.pairs])
        self._out = np.concatenate([[outputs.index(p.output)] * p.n_points for p in data.pairs])
        self._inp = np.concatenate([[inputs.index(p.input)] * p.n_points for p in data.pairs])
        self._delay_index = np.array([names.index(delay_of[u]) if u in delay_of else -1 for u in inputs])
        self._point_delay = self._delay_index[self._inp]
        # one-hot masks of the stacked points for G (input) and H (output) entries
        r, c, _, _ = self._entries["G"]
        self._g_mask = self._inp[:, None] == c[None, :]
        self._h_mask = {m: self._out[:, None] == self._entries[m][0][None, :] for m in ("H0", "H1")}
        # every entry's contribution, then entries -> structure parameters -> free parameters
        owner = np.concatenate([self._entries[m][3] for m in _MATRICES])
        to_names = np.zeros((owner.size, len(names)))
        to_names[np.arange(owner.size), owner] = 1.0
        self._to_free = to_names @ self._map  # (n_entries, n_free)
        delay_cols = np.zeros((len(inputs), len(self.free)))
        for j, k in enumerate(self._delay_index):
            if k >= 0:
                delay_cols[j] = self._map[k]
        self._delay_to_free = delay_cols[self._inp]  # (N, n_free)
        self._n_x = n_x
        # pairs share frequencies: solve once per distinct frequency for every input and used output
        omega_all = np.concatenate([p.omega for p in data.pairs])
        uniq, self._w_index = np.unique(omega_all, return_inverse=True)
        self._s_unique = 1j * uniq
        self._outs_used, self._out_pos = np.unique(self._out, return_inverse=True)

    def _root(self, name: str) -> str:
        tie = self.parameters[name].tie
        return tie if tie else name

    def full_vector(self, theta: FloatArray) -> FloatArray:
        """Values of every parameter (order :attr:`names`, ties resolved) for the free vector ``theta``."""
        return self._fixed + self._map @ np.asarray(theta, dtype=float)

    def values(self, theta: FloatArray) -> dict[str, float]:
        """All parameter values (ties resolved) for the free vector ``theta``."""
        return dict(zip(self.names, self.full_vector(theta).tolist(), strict=True))

    def matrices(self, theta: FloatArray) -> dict[str, FloatArray]:
        """M, F, G, H0, H1 for the free vector ``theta``."""
        return self._matrices(self.full_vector(theta))

    def _matrices(self, full: FloatArray) -> dict[str, FloatArray]:
        out = {}
        for m in _MATRICES:
            r, c, coef, owner = self._entries[m]
            mat = self._base[m].copy()
            np.add.at(mat, (r, c), coef * full[owner])
            r, c, coef, p, q = self._products[m]
            np.add.at(mat, (r, c), coef * full[p] * full[q])
            out[m] = mat
        return out

    def evaluate(self, theta: FloatArray, *, derivatives: bool = True) -> tuple[ComplexArray, ComplexArray | None]:
        """T at every stacked point, and ∂T/∂θ_free of shape (n_points, n_free) when asked."""
        full = self.full_vector(theta)
        mats = self._matrices(full)
        s = self._s
        su = self._s_unique
        a = su[:, None, None] * mats["M"] - mats["F"]  # (U, n_x, n_x) at the distinct frequencies
        cu = mats["H0"][self._outs_used] + su[:, None, None] * mats["H1"][self._outs_used]  # (U, n_o, n_x)
        w, o = self._w_index, self._out_pos
        try:
            xu = np.linalg.solve(a, np.broadcast_to(mats["G"], (su.size, *mats["G"].shape)))  # A⁻¹ G
            x = xu[w, :, self._inp]  # (N, n_x): A⁻¹ g_j at each point
            if derivatives:
                yu = np.linalg.solve(np.swapaxes(a, 1, 2), np.swapaxes(cu, 1, 2))  # A⁻ᵀ c_iᵀ
                y = yu[w, :, o]
        except np.linalg.LinAlgError:
            raise ModelError(
                "s M − F is singular at a fitted frequency (M singular, or a pole on the jω axis)"
            ) from None
        c = cu[w, o, :]  # output rows c_i(s), (N, n_x)
        tau = np.where(self._point_delay >= 0, full[self._point_delay], 0.0)
        delay = np.exp(-s * tau)
        t = np.einsum("kn,kn->k", c, x) * delay
        if not derivatives:
            return t, None
        parts = []
        for m in _MATRICES:
            r, cc, coef, _ = self._entries[m]
            if m == "M":
                parts.append(-s[:, None] * coef * y[:, r] * x[:, cc])
            elif m == "F":
                parts.append(coef * y[:, r] * x[:, cc])
            elif m == "G":
                parts.append(self._g_mask * (coef * y[:, r]))
            elif m == "H0":
                parts.append(self._h_mask[m] * (coef * x[:, cc]))
            else:
                parts.append(self._h_mask[m] * (s[:, None] * coef * x[:, cc]))
        contrib = np.concatenate(parts, axis=1)  # (N, n_entries)
        dt = (contrib @ self._to_free) * delay[:, None] - (s * t)[:, None] * self._delay_to_free
        if any(self._products[m][0].size for m in _MATRICES):
            dt = dt + self._product_derivatives(full, x, y) * delay[:, None]
        return t, dt

    def _product_derivatives(self, full: FloatArray, x: np.ndarray, y: np.ndarray) -> ComplexArray:
        """The part of ∂T/∂θ_free (before the delay) of the entries c·θ_p·θ_q: ∂T/∂(entry) times
        c (θ_q ∂θ_p/∂θ + θ_p ∂θ_q/∂θ) (the second-order actuators of :mod:`minirotor.model.actuators`)."""
        s, out = self._s, 0.0
        for m in (m for m in _MATRICES if self._products[m][0].size):
            r, cc, coef, p, q = self._products[m]
            if m in ("M", "F"):
                d = y[:, r] * x[:, cc] * (-s[:, None] if m == "M" else 1.0)
            elif m == "G":
                d = (self._inp[:, None] == cc[None, :]) * y[:, r]
            else:
                d = (self._out[:, None] == r[None, :]) * (x[:, cc] * (s[:, None] if m == "H1" else 1.0))
            chain = coef[:, None] * (full[q][:, None] * self._map[p] + full[p][:, None] * self._map[q])
            out = out + d @ chain
        return np.asarray(out)

    def residuals(self, theta: FloatArray) -> FloatArray:
        """The cost's residual vector r(θ) (Σ r² = J), in the stacked layout of the cost module."""
        t, _ = self.evaluate(theta, derivatives=False)
        return self.data.residuals(t)

    def jacobian(self, theta: FloatArray) -> tuple[FloatArray, FloatArray]:
        """r(θ) and the exact ∂r/∂θ, shape (n_residuals, n_free)."""
        t, dt = self.evaluate(theta)
        assert dt is not None  # asked for
        return self.data.residuals(t), self.data.jacobian(t, dt)


def _check_paths(evaluator: ModelResponse, theta: FloatArray) -> None:
    m = evaluator.matrices(theta)["M"]
    cond = np.linalg.cond(m)
    if cond > 1e12:
        vals = evaluator.values(theta)
        in_m = {n: v for n, v in vals.items() if evaluator.structure.sensitivity(n, vals).M.any()}
        zero = [n for n, v in in_m.items() if v == 0]
        smallest = sorted(in_m, key=lambda n: abs(in_m[n]))[:3]
        raise ModelError(f"M is singular at the start values (condition number {cond:.3g}; zero M parameters: "
                         f"{zero}; smallest: {', '.join(f'{n} = {in_m[n]:.3g}' for n in smallest)}); "
                         "A = M⁻¹F does not exist")
    t, _ = evaluator.evaluate(theta, derivatives=False)
    for p, part in zip(evaluator.data.pairs, evaluator.data.split(t), strict=True):
        if np.any(np.abs(part) == 0) or not np.all(np.isfinite(part)):
            raise IdentificationError(
                f"the start model has no response from {p.input} to {p.output} (|T| = 0 or not finite); "
                "the structure has no path for this pair or the start values cut it: leave the pair out"
            )


PROGRESS_INTERVAL = 2.0
"""Seconds of a fit between two progress lines (a long fit is never silent for longer)."""


def _solve(evaluator: ModelResponse, theta0: FloatArray, lower: FloatArray, upper: FloatArray,
           options: FitOptions, progress: Callable[[str], None] | None = None,
           trace: list[float] | None = None) -> scipy.optimize.OptimizeResult:
    import scipy.optimize

    calls = [0, _time.perf_counter()]  # evaluations, time of the last line

    def fun(theta: FloatArray) -> FloatArray:
        r = evaluator.residuals(theta)
        calls[0] += 1
        if trace is not None:  # J of every evaluation, for the verdict's advice (is the cost still falling?)
            trace.append(float(r @ r))
        if progress is not None and _time.perf_counter() - calls[1] >= PROGRESS_INTERVAL:
            calls[1] = _time.perf_counter()
            progress(f"  fitting: {calls[0]} evaluations, J_ave {float(r @ r) / evaluator.data.n_pairs:.4g}")
        return r

    def jac(theta: FloatArray) -> FloatArray:
        return evaluator.jacobian(theta)[1]

    # the kernels solve thousands of n_x × n_x systems (n_x ≈ 13): a multi-threaded BLAS only adds
    # synchronisation.  Measured on the shared 2-core machine, the demo's 33-parameter fit: 0.08–0.17 s
    # with one OpenBLAS thread, 0.27–1.97 s with the default two (the four-axis flight test:
    # 3 s against 24 s), so the fit runs with one BLAS thread (nested in its caller's, minirotor._threads)
    with one_blas_thread():
        return scipy.optimize.least_squares(
            fun,
            theta0,
            jac=jac,
            bounds=(lower, upper),
            method="trf",
            x_scale=np.where(np.abs(theta0) > 0, np.abs(theta0), 1.0),  # relative steps: θ spans 1e-3..1e2
            ftol=options.tolerance,
            xtol=options.tolerance,
            gtol=options.tolerance,
            max_nfev=options.max_evaluations,
        )


@single_threaded
def fit_cost_data(
    structure: ModelStructure,
    start: ParameterSet,
    data: CostData,
    *,
    options: FitOptions | None = None,
    responses: Sequence[FrequencyResponse] = (),
    warn: bool = True,
    progress: Callable[[str], None] | None = None,
) -> FitResult:
    """Fit ``structure`` from ``start`` to prepared cost data; see :func:`fit_parameters`.

    ``progress`` gets a line every :data:`PROGRESS_INTERVAL` seconds of a long fit.
    """

    options = options or FitOptions()
    t_start = _time.perf_counter()
    evaluator = ModelResponse(structure, start, data)
    theta0 = np.asarray(start.vector(), dtype=float)
    lower, upper = (np.asarray(b, dtype=float) for b in start.bounds())
    if np.any(theta0 < lower) or np.any(theta0 > upper):
        bad = [n for n, x, lo, hi in zip(evaluator.free, theta0, lower, upper, strict=True) if not lo <= x <= hi]
        raise IdentificationError(f"start values of {bad} lie outside their bounds")
    _check_paths(evaluator, theta0)
    rng = np.random.default_rng(options.seed)
    starts = [theta0]
    for _ in range(options.n_starts - 1):
        trial = theta0 * (1.0 + rng.uniform(-options.start_spread, options.start_spread, theta0.size))
        starts.append(np.clip(trial, lower, upper))
    best, best_trace, start_costs, n_eval = None, [], [], 0
    for th in starts:
        trace: list[float] = []
        try:
            sol = _solve(evaluator, th, lower, upper, options, progress, trace)
        except ModelError:
            start_costs.append(np.inf)
            continue
        n_eval += sol.nfev
        j_ave = 2.0 * sol.cost / data.n_pairs  # least_squares' cost is ½ Σ r²
        start_costs.append(j_ave)
        if best is None or sol.cost < best.cost:
            best, best_trace = sol, trace
    if best is None:
        raise IdentificationError("every start failed: s M − F was singular at a fitted frequency")
    converged = bool(best.status > 0)  # 0: max_nfev reached; -1: failed (least_squares' status)
    theta = best.x
    t, dt = evaluator.evaluate(theta)
    assert dt is not None  # asked for
    r, jac = data.residuals(t), data.jacobian(t, dt)
    parts = data.split(t)
    identified = start.with_vector(theta, source="identified (minirotor DERIVID)")
    accuracy = parameter_accuracy(
        jac, theta, evaluator.free, cost=float(r @ r), convention=options.convention,
        residuals=r, pair_points=[p.n_points for p in data.pairs],
    )
    result = FitResult(
        structure=structure,
        parameters=identified,
        start=start,
        data=data,
        model_responses=tuple(parts),
        pair_costs=data.pair_costs(r),
        accuracy=accuracy,
        responses=tuple(responses),
        n_evaluations=int(n_eval),
        message=str(best.message),
        elapsed=_time.perf_counter() - t_start,
        start_costs=np.array(start_costs),
        options=options,
        converged=converged,
        cost_trace=np.array(best_trace) / data.n_pairs,
    )
    if warn and not converged:  # the advice reads the cost trace: more evaluations only while J still falls
        warnings.warn(f"least_squares stopped after {best.nfev} evaluations without meeting its tolerance "
                      f"({best.message}); {convergence_advice(result)}", ConvergenceWarning, stacklevel=3)
    if warn:
        result.warn_guidelines(stacklevel=3)
    return result


@single_threaded
def fit_parameters(
    structure: ModelStructure,
    responses: FrequencyResponse | Sequence[FrequencyResponse],
    start: ParameterSet,
    *,
    options: FitOptions | None = None,
    warn: bool = True,
) -> FitResult:
    """Identify the free parameters of ``structure`` from frequency responses (docs/method.md §5).

    Parameters
    ----------
    structure : ModelStructure
        The model structure (entries of M, F, G, H₀, H₁ and per-input delays).
    responses : FrequencyResponse or sequence of them
        Estimated responses; without ``options.pairs`` the pairs and their bands are chosen by
        :func:`~minirotor.ident.selection.select_pairs` (independent outputs, a contiguous trusted
        coherent band of at least an octave above :func:`~minirotor.ident.selection.trusted_omega_min`).
    start : ParameterSet
        Starting values; free, fixed, bounded and tied parameters as in the set.
    options : FitOptions, optional
    warn : bool
        Warn with :class:`~minirotor.errors.AccuracyWarning` when a guideline fails
        (CR ≤ 20 %, I ≤ 10 %, J_ave ≤ 100, J_l ≤ 200) and with
        :class:`~minirotor.errors.ConvergenceWarning` when the optimiser runs out of evaluations.

    Returns
    -------
    FitResult

    Raises
    ------
    IdentificationError
        If there is nothing to fit, a pair has no path through the structure, or a start value lies
        outside its bounds.
    """

    options = options or FitOptions()
    if not isinstance(responses, Sequence):
        responses = [responses]
    pairs, excluded = options.pairs, {}
    if pairs is None:  # the library's selection (minirotor.ident.selection); a band given by hand adds its pair
        selection = select_pairs(responses, outputs=structure.outputs, inputs=structure.inputs,
                                 coherence_min=options.coherence_min,
                                 omega_min=max(trusted_omega_min(fr)[0] for fr in responses))
        bands = {**selection.bands, **options.bands}
        pairs = tuple(bands)
        excluded = {k: why for k, why in selection.excluded.items() if k not in bands}
    else:
        bands = dict(options.bands)
    data = cost_data(
        responses,
        pairs=pairs,
        n_points=options.n_points,
        coherence_min=options.coherence_min,
        bands=bands,
    )
    if excluded:
        data = CostData(data.pairs, tuple((o, i, why) for (o, i), why in excluded.items()))
    return fit_cost_data(structure, start, data, options=options, responses=responses, warn=warn)
