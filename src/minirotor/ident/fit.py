"""DERIVID: fit the parameters of a model structure to frequency responses (sysid-method §5).

The model is M ẋ = F x + G u(t − τ), y = H₀ x + H₁ ẋ, whose transfer matrix is

    T(s) = (H₀ + s H₁) (s M − F)⁻¹ G · diag(e^(−s τ_j))                            (§5.1)

Every entry of M, F, G, H₀, H₁ is linear in one parameter, so M(θ) = M₀ + Σ_p θ_p ∂M/∂θ_p with
constant sensitivities, and the derivative of T is exact and cheap.  For one pair (output i, input j)
at one frequency, with x = (sM − F)⁻¹ g_j and yᵀ = c_i(s)ᵀ (sM − F)⁻¹, c_i(s) = H₀[i] + s H₁[i]:

    ∂T/∂θ_p = [ (∂H₀_p[i] + s ∂H₁_p[i]) x − yᵀ (s ∂M_p − ∂F_p) x + yᵀ ∂G_p[:, j] ] e^(−sτ_j) − s T ∂τ_j/∂θ_p

Both solves are batched over every fitted point with ``numpy.linalg.solve``; there is no loop over
frequency.  The cost is CIFER's (:mod:`minirotor.ident.cost`), minimised by
``scipy.optimize.least_squares`` with this exact Jacobian.  Following §5.3 there is no stability
constraint and no regularisation; bounds come from the parameter set, ties make several structure
parameters follow one free parameter.
"""

from __future__ import annotations

import time as _time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.optimize

from .._typing import ComplexArray, FloatArray
from ..errors import ConvergenceWarning, IdentificationError, ModelError
from .accuracy import HessianConvention, parameter_accuracy
from .cost import COHERENCE_MIN, N_POINTS, CostData, cost_data, pair_costs, residual_jacobian, residuals

__all__ = ["FitOptions", "ModelResponse", "fit_parameters", "fit_cost_data"]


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
        Pairs to fit (default: every pair of the responses that the structure has and whose data are
        coherent).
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
            raise ValueError(f"n_starts={self.n_starts} must be at least 1")
        if not 0.0 <= self.start_spread < 1.0:
            raise ValueError(f"start_spread={self.start_spread} must lie in [0, 1)")


class ModelResponse:
    """Frequency response of a structure at the fitted points, and its exact parameter derivatives.

    An internal evaluator of :func:`fit_parameters`, public for tests and benchmarks.  It stacks
    every fitted point of every pair and evaluates them with two batched solves.

    Parameters
    ----------
    structure : ModelStructure
    parameters : ParameterSet
        Values of the fixed parameters, the free set and the ties.
    data : CostData
        The pairs and their points.
    """

    def __init__(self, structure: Any, parameters: Any, data: CostData) -> None:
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
        zeros = {n: 0.0 for n in names}
        base = structure.matrices(zeros)
        self._base = {m: np.asarray(getattr(base, m), dtype=float) for m in ("M", "F", "G", "H0", "H1")}
        # the parameters that enter the matrices, and their constant sensitivities
        delay_of = {inp: structure.delays[inp] for inp in getattr(structure, "delays", {}) or {}}
        delay_names = set(delay_of.values())
        matrix_names = [n for n in structure.parameter_names if n not in delay_names]
        self._matrix_names = matrix_names
        sens = [structure.sensitivity(n) for n in matrix_names]
        self._dM = np.array([s.M for s in sens], dtype=float).reshape(len(sens), n_x, n_x)
        self._dF = np.array([s.F for s in sens], dtype=float).reshape(len(sens), n_x, n_x)
        self._dG = np.array([s.G for s in sens], dtype=float).reshape(len(sens), n_x, len(inputs))
        self._dH0 = np.array([s.H0 for s in sens], dtype=float).reshape(len(sens), len(outputs), n_x)
        self._dH1 = np.array([s.H1 for s in sens], dtype=float).reshape(len(sens), len(outputs), n_x)
        # stacked points
        self._s = 1j * np.concatenate([p.omega for p in data.pairs])
        self._out = np.concatenate([[outputs.index(p.output)] * p.n_points for p in data.pairs])
        self._inp = np.concatenate([[inputs.index(p.input)] * p.n_points for p in data.pairs])
        self._splits = np.cumsum([p.n_points for p in data.pairs])[:-1]
        self._delay_name = [delay_of.get(inputs[j]) for j in range(len(inputs))]
        # d(structure parameter)/d(free parameter): ties make one free parameter drive several
        self._map = np.zeros((len(names), len(self.free)))
        for a, n in enumerate(names):
            root = self._root(n)
            if root in self.free:
                self._map[a, self.free.index(root)] = 1.0
        self._matrix_rows = [names.index(n) for n in matrix_names]
        resolved = parameters.values()
        self._fixed = np.array([0.0 if self._map[a].any() else float(resolved[n]) for a, n in enumerate(names)])

    def _root(self, name: str) -> str:
        seen = set()
        while True:
            tie = self.parameters[name].tie
            if not tie:
                return name
            if name in seen:
                raise IdentificationError(f"parameter ties form a loop through {name!r}")
            seen.add(name)
            name = tie

    def full_vector(self, theta: FloatArray) -> FloatArray:
        """Values of every parameter (order :attr:`names`, ties resolved) for the free vector ``theta``."""
        return self._fixed + self._map @ np.asarray(theta, dtype=float)

    def values(self, theta: FloatArray) -> dict[str, float]:
        """All parameter values (ties resolved) for the free vector ``theta``."""
        return dict(zip(self.names, self.full_vector(theta).tolist(), strict=True))

    def evaluate(self, theta: FloatArray, *, derivatives: bool = True) -> tuple[ComplexArray, ComplexArray | None]:
        """T at every stacked point, and ∂T/∂θ_free of shape (n_free, n_points) when asked."""
        full = self.full_vector(theta)
        v = full[self._matrix_rows]
        m = self._base["M"] + np.tensordot(v, self._dM, axes=1)
        f = self._base["F"] + np.tensordot(v, self._dF, axes=1)
        g = self._base["G"] + np.tensordot(v, self._dG, axes=1)
        h0 = self._base["H0"] + np.tensordot(v, self._dH0, axes=1)
        h1 = self._base["H1"] + np.tensordot(v, self._dH1, axes=1)
        s = self._s
        a = s[:, None, None] * m - f  # (N, n_x, n_x)
        c = h0[self._out] + s[:, None] * h1[self._out]  # (N, n_x): output rows c_i(s)
        gj = g[:, self._inp].T  # (N, n_x): input columns g_j
        try:
            x = np.linalg.solve(a, gj[..., None])[..., 0]
            y = np.linalg.solve(np.swapaxes(a, 1, 2), c[..., None])[..., 0] if derivatives else None
        except np.linalg.LinAlgError:
            raise ModelError(
                "s M − F is singular at a fitted frequency (M singular, or a pole on the jω axis)"
            ) from None
        tau = np.array([full[self.names.index(d)] if d else 0.0 for d in self._delay_name])[self._inp]
        delay = np.exp(-s * tau)
        t = np.einsum("kn,kn->k", c, x) * delay
        if not derivatives:
            return t, None
        n_pts = s.size
        z = (y[:, :, None] * x[:, None, :]).reshape(n_pts, -1)  # y ⊗ x, (N, n_x²)
        n_p = len(self._matrix_names)
        d_m = self._dM.reshape(n_p, -1).T
        d_f = self._dF.reshape(n_p, -1).T
        dt = -(s[:, None] * (z @ d_m)) + z @ d_f  # −yᵀ(s dM − dF)x, (N, n_p)
        dt += np.einsum("kn,pnk->kp", y, self._dG[:, :, self._inp])
        dt += np.einsum("pkn,kn->kp", self._dH0[:, self._out, :], x)
        dt += s[:, None] * np.einsum("pkn,kn->kp", self._dH1[:, self._out, :], x)
        dt *= delay[:, None]
        d_full = np.zeros((n_pts, len(self.names)), dtype=complex)
        d_full[:, self._matrix_rows] = dt
        for j, d in enumerate(self._delay_name):
            if d:
                col = self.names.index(d)
                sel = self._inp == j
                d_full[sel, col] += -s[sel] * t[sel]
        return t, (d_full @ self._map).T

    def split(self, stacked: ComplexArray) -> list[ComplexArray]:
        """Split a stacked array (last axis over points) into one array per pair."""
        return np.split(stacked, self._splits, axis=-1)

    def residuals(self, theta: FloatArray) -> FloatArray:
        """The cost's residual vector r(θ) (Σ r² = J)."""
        t, _ = self.evaluate(theta, derivatives=False)
        return residuals(self.data, self.split(t))

    def jacobian(self, theta: FloatArray) -> tuple[FloatArray, FloatArray]:
        """r(θ) and the exact ∂r/∂θ, shape (n_residuals, n_free)."""
        t, dt = self.evaluate(theta)
        parts = self.split(t)
        return residuals(self.data, parts), residual_jacobian(self.data, parts, self.split(dt))


def _check_paths(evaluator: ModelResponse, theta: FloatArray) -> None:
    m = evaluator.structure.matrices(evaluator.values(theta)).M
    if np.linalg.cond(m) > 1e12:
        zero = [n for n, v in evaluator.values(theta).items() if v == 0 and evaluator.structure.sensitivity(n).M.any()]
        raise ModelError(f"M is singular at the start values (zero M parameters: {zero}); A = M⁻¹F does not exist")
    t, _ = evaluator.evaluate(theta, derivatives=False)
    for p, part in zip(evaluator.data.pairs, evaluator.split(t), strict=True):
        if np.any(np.abs(part) == 0) or not np.all(np.isfinite(part)):
            raise IdentificationError(
                f"the start model has no response from {p.input} to {p.output} (|T| = 0 or not finite); "
                "the structure has no path for this pair or the start values cut it: leave the pair out"
            )


def _solve(evaluator: ModelResponse, theta0: FloatArray, lower: FloatArray, upper: FloatArray,
           options: FitOptions) -> scipy.optimize.OptimizeResult:
    cache: dict[bytes, tuple[FloatArray, FloatArray]] = {}

    def both(theta: FloatArray) -> tuple[FloatArray, FloatArray]:
        key = theta.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = evaluator.jacobian(theta)
        return cache[key]

    return scipy.optimize.least_squares(
        lambda th: both(th)[0],
        theta0,
        jac=lambda th: both(th)[1],
        bounds=(lower, upper),
        method="trf",
        x_scale=np.where(np.abs(theta0) > 0, np.abs(theta0), 1.0),  # relative steps: θ spans 1e-3..1e2
        ftol=options.tolerance,
        xtol=options.tolerance,
        gtol=options.tolerance,
        max_nfev=options.max_evaluations,
    )


def fit_cost_data(
    structure: Any,
    start: Any,
    data: CostData,
    *,
    options: FitOptions | None = None,
    responses: Sequence[Any] = (),
    warn: bool = True,
) -> Any:
    """Fit ``structure`` from ``start`` to prepared cost data; see :func:`fit_parameters`."""
    from .results import FitResult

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
    best = None
    start_costs = []
    n_eval = 0
    for th in starts:
        try:
            sol = _solve(evaluator, th, lower, upper, options)
        except ModelError:
            start_costs.append(np.inf)
            continue
        n_eval += sol.nfev
        j_ave = 2.0 * sol.cost / data.n_pairs  # least_squares' cost is ½ Σ r²
        start_costs.append(j_ave)
        if best is None or sol.cost < best.cost:
            best = sol
    if best is None:
        raise IdentificationError("every start failed: s M − F was singular at a fitted frequency")
    if warn and best.status == 0:
        warnings.warn(
            f"least_squares stopped after {best.nfev} evaluations without meeting its tolerance; "
            "raise FitOptions.max_evaluations",
            ConvergenceWarning,
            stacklevel=3,
        )
    theta = best.x
    r, jac = evaluator.jacobian(theta)
    parts = evaluator.split(evaluator.evaluate(theta, derivatives=False)[0])
    identified = start.with_vector(theta)
    accuracy = parameter_accuracy(
        jac, theta, evaluator.free, cost=float(r @ r), convention=options.convention
    )
    result = FitResult(
        structure=structure,
        parameters=identified,
        start=start,
        data=data,
        model_responses=tuple(parts),
        pair_costs=pair_costs(data, parts),
        accuracy=accuracy,
        responses=tuple(responses),
        n_evaluations=int(n_eval),
        message=str(best.message),
        elapsed=_time.perf_counter() - t_start,
        start_costs=np.array(start_costs),
        options=options,
    )
    if warn:
        result.warn_guidelines(stacklevel=3)
    return result


def fit_parameters(
    structure: Any,
    responses: Any,
    start: Any,
    *,
    options: FitOptions | None = None,
    warn: bool = True,
) -> Any:
    """Identify the free parameters of ``structure`` from frequency responses (sysid-method §5).

    Parameters
    ----------
    structure : ModelStructure
        The model structure (entries of M, F, G, H₀, H₁ and per-input delays).
    responses : FrequencyResponse or sequence of them
        Estimated responses; each pair the structure has (output among its outputs, input among its
        inputs) is fitted over its coherent band unless ``options.pairs`` says otherwise.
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
    data = cost_data(
        responses,
        outputs=structure.outputs,
        inputs=structure.inputs,
        pairs=options.pairs,
        n_points=options.n_points,
        coherence_min=options.coherence_min,
        bands=options.bands,
    )
    return fit_cost_data(structure, start, data, options=options, responses=responses, warn=warn)
