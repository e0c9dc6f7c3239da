"""Accuracy of identified parameters: Cramér–Rao bounds, insensitivities, correlations.

Convention (docs/method.md §5.4).  With the residual vector r of :mod:`minirotor.ident.cost`
(Σ r² = J, the CIFER cost including its 20/n_ω and W_g, W_p, W_γ weights) and its Jacobian
S = ∂r/∂θ, the default Hessian is the Gauss–Newton form

    H = Sᵀ S = (20/n_ω) Σ_l Σ_k W_γ (∂ε/∂θ)ᵀ W (∂ε/∂θ)   (= ½ ∂²J/∂θ² at a zero-residual minimum)

so that ΔJ ≈ Δθᵀ H Δθ and the ΔJ = 1 ellipsoid is Δθᵀ H Δθ = 1.  Then

    CR_i = sqrt((H⁻¹)_ii),   I_i = 1/sqrt(H_ii),   ρ_ij = C_ij / sqrt(C_ii C_jj) with C = H⁻¹,

and CR_i ≥ I_i always.  Whether CIFER's own H carries the factor 2 or a residual-variance scale is not
known (§5.4 "convention risk"), so the convention is a switch:

* ``"gauss-newton"`` (default): H = SᵀS, as above;
* ``"full"``: H = 2 SᵀS = ∂²J/∂θ² (bounds smaller by √2);
* ``"residual-variance"``: H = SᵀS / s² with s² = J/(m − n), the statistical covariance of
  weighted least squares (as lmfit and ``scipy.optimize.curve_fit`` report).

The guidelines (docs/method.md §5.4, [OH58D]) are CR ≤ 20 % and I ≤ 10 %; they are judged on the plain
Gauss–Newton CR.  ``Accuracy.calibrated_cramer_rao`` = max(c_i·CR^HAC, f·CR) scales it with the fit's
residuals and their correlation along frequency (CR^HAC, :mod:`minirotor.ident.hac`), c_i and f measured
on independent flight tests (docs/conventions.md "Bounds per parameter"); max(c·s, f)·CR when only J is
known.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

from .._typing import FloatArray, readonly
from ..errors import IdentificationError
from .hac import newey_west_covariance, point_scores

if TYPE_CHECKING:
    from ..model import ParameterSet

__all__ = [
    "HessianConvention",
    "CR_PERCENT_MAX",
    "INSENSITIVITY_PERCENT_MAX",
    "HIGH_CORRELATION",
    "SINGULAR_RCOND",
    "CRAMER_RAO_CORRELATION_FACTOR",
    "CRAMER_RAO_FLOOR",
    "DELAY_CR_MAX",
    "PERCENT_PRINT_MAX",
    "CRAMER_RAO_FACTORS",
    "CRAMER_RAO_HAC_FACTOR",
    "calibration_multiples",
    "hac_factors",
    "Accuracy",
    "gauss_newton_hessian",
    "parameter_accuracy",
    "at_bound",
    "meaningless_bounds",
    "not_determined",
    "format_percent",
    "percent_text",
]

HessianConvention = Literal["gauss-newton", "full", "residual-variance"]

CR_PERCENT_MAX = 20.0
"""Guideline for the Cramér–Rao bound [%] (docs/method.md §5.4, [OH58D])."""
INSENSITIVITY_PERCENT_MAX = 10.0
"""Guideline for the insensitivity [%] (docs/method.md §5.4, [OH58D])."""
HIGH_CORRELATION = 0.9
"""|ρ| above which a pair of parameters is reported as strongly correlated."""
SINGULAR_RCOND = 1e-12
"""Eigenvalues of the scaled Hessian below this fraction of the largest count as zero (unidentifiable)."""

CRAMER_RAO_CORRELATION_FACTOR = 2.9
"""c in max(c·s, f)·CR, s = sqrt(J/(m − n)) the residual standard deviation: the residual-variance bound
times c for the correlation of neighbouring frequency points (issue 13; measured on minirotor's simulator,
c = 2.21–3.07 for 95 % from 10 to 30 dB, and on 11 independent flight tests, docs/conventions.md
"Calibrated Cramér–Rao bounds").  Since issue 19 the calibrated bound uses the sandwich bound of the fit's
own residuals (:data:`CRAMER_RAO_FACTORS`); max(c·s, f) remains the bound when only J is known, and c
the residual correlation of the servo-lag F-test (:mod:`minirotor.ident.actuator`)."""
CRAMER_RAO_FLOOR = 0.12
"""f, the smallest calibrated bound in Gauss–Newton bounds: with 40 dB noise (24 realisations,
s 0.025–0.052) the errors still scatter by 0.13 CR whatever s, an error floor of the estimator that the
residual level does not see; ±2 max(c·s, f)·CR holds 94.6 % there, and 97.7 %, 97.8 %, 93.8 %, 96.2 %
of the 30 dB, 20 dB, 10 dB and gust sets.  The floor is not 1 (never tighter than the plain bound):
that holds 100 % of the simulator's errors with bounds 5–8× wider than they are, and for J_ave ≳ 10
c·s > 1 anyway, so it would only widen bounds the data justify tighter."""


CRAMER_RAO_FACTORS: dict[str, float] = {
    "Lb": 2.65, "Ma": 1.9, "tau_f": 1.55, "tau_s": 1.55, "Ac": 1.9, "Bd": 2.5, "Alon": 1.3, "Blat": 1.4,
    "Clon": 1.4, "Dlat": 1.5,
}
"""c_i of the ten angular parameters of the seed's Table 1 that the flight tests excite: the calibrated bound
is max(c_i·CR_i^HAC, f·CR_i), CR^HAC the Newey–West sandwich bound of :mod:`minirotor.ident.hac` (the fit's
own residuals and their correlation along frequency), f = :data:`CRAMER_RAO_FLOOR`.  Measured (issue 19)
on a calibration set of flight tests that minirotor's simulator did not make
(``validation/servo_study.py --seeds 101:115 --n-random 2``: ``validation/independent_sim.py``'s R-50 and
two random vehicles per seed, 42 flight tests each of 2 % noise, the faster rotor and 5 % noise, identified
by the default pipeline from ``r50-hover``): 2·c_i is the 96 % quantile of |θ̂ − θ|/CR^HAC over the 126
fits, rounded to 0.05, and checked on a separate set (seeds 201–214, other vehicles and noise;
``validation/bound_coverage.py``, docs/conventions.md "Bounds per parameter")."""
CRAMER_RAO_HAC_FACTOR = 2.0
"""c of the parameters not in :data:`CRAMER_RAO_FACTORS`: the 96 % quantile of |θ̂ − θ|/CR^HAC over the ten
angular parameters of the calibration set together, halved (their truth is the only one measured)."""


def calibration_multiples(names: Sequence[str], residual_std: float) -> FloatArray:
    """max(c·s, f) per parameter, the bound over the Gauss–Newton one when the fit's residuals are not
    known (only its cost): c = :data:`CRAMER_RAO_CORRELATION_FACTOR`, f = :data:`CRAMER_RAO_FLOOR`
    (``nan`` for an unknown s).  With the residuals, :attr:`Accuracy.calibrated_cramer_rao` uses the
    sandwich bound instead."""
    c = np.full(len(names), CRAMER_RAO_CORRELATION_FACTOR)
    return np.maximum(c * residual_std, CRAMER_RAO_FLOOR)


def hac_factors(names: Sequence[str]) -> FloatArray:
    """c_i of :data:`CRAMER_RAO_FACTORS`, else :data:`CRAMER_RAO_HAC_FACTOR`."""
    return np.array([CRAMER_RAO_FACTORS.get(n, CRAMER_RAO_HAC_FACTOR) for n in names], dtype=float)


DELAY_CR_MAX = 0.005
"""The guideline of a free equivalent delay [s]: determined when its calibrated Cramér–Rao bound is at most
5 ms (docs/conventions.md "What the data do not determine").  A relative guideline means nothing for a
quantity whose natural value is near zero (a 3 ms delay known to ±1.2 ms is 40 %, yet well determined):
5 ms is half a sample of the 100 Hz logs minirotor reads, 20 % of a typical 25 ms servo-and-sensor delay,
and 3° of phase at 10 rad/s.  I ≤ CR always, so a delay within it is also insensitive to less than 5 ms."""

PERCENT_PRINT_MAX = 1e6
"""A bound of more than 10⁶ % (10⁴ times the value) is printed as "—": such a number only says that the
estimate is indistinguishable from zero (a delay at 0 gave "I = 6.49e+41 %"), which the parameter's
"not determined" already says."""


def format_percent(value: float) -> str:
    """A percentage for a report cell: 3 significant figures, or "—" when it is not finite or above
    :data:`PERCENT_PRINT_MAX` (a bound so much larger than the value carries no number worth printing)."""
    v = float(value)
    return f"{v:.3g}" if math.isfinite(v) and abs(v) <= PERCENT_PRINT_MAX else "—"


def percent_text(value: float) -> str:
    """A percentage for a sentence: "12.3 %", "no finite bound" or "above 1e+06 % (indistinguishable from
    zero)" (:data:`PERCENT_PRINT_MAX`)."""
    v = float(value)
    if not math.isfinite(v):
        return "not finite (no bound)"
    text = format_percent(v)
    return f"{text} %" if text != "—" else f"above {PERCENT_PRINT_MAX:.0e} % (indistinguishable from zero)"


def at_bound(parameters: ParameterSet, name: str) -> float | None:
    """The bound a free parameter stopped at (within 10⁻⁹ relative), or None."""
    p, v = parameters[name], parameters.value(name)
    for bound in (p.lower, p.upper):
        if math.isfinite(bound) and abs(v - bound) <= 1e-9 * max(1.0, abs(bound)):
            return float(bound)
    return None


def meaningless_bounds(accuracy: Accuracy, parameters: ParameterSet) -> frozenset[str]:
    """Free parameters whose Cramér–Rao numbers mean nothing: at one of their bounds (the curvature there
    describes a censored estimate), or without a finite bound.  Reports print "not determined" for them
    and ``--json`` gives ``null``."""
    return frozenset(n for i, n in enumerate(accuracy.names) if at_bound(parameters, n) is not None
                     or not (math.isfinite(float(accuracy.cramer_rao[i])) and float(accuracy.cramer_rao[i]) > 0))


def not_determined(accuracy: Accuracy, parameters: ParameterSet, delays: Collection[str] = ()) -> dict[str, str]:
    """The free parameters the data do not determine, each with the reason (docs/conventions.md).

    In order: a parameter at one of its bounds (the minimum lies at or beyond it, so the estimate is
    the bound, not a measurement); one without a finite Cramér–Rao bound; a delay (``delays``) whose
    calibrated bound exceeds :data:`DELAY_CR_MAX`; any other whose calibrated bound
    (:attr:`Accuracy.calibrated_cramer_rao`) exceeds the :data:`CR_PERCENT_MAX` guideline, or whose
    insensitivity, calibrated by the same factor, exceeds :data:`INSENSITIVITY_PERCENT_MAX`.  The
    guidelines are stated for CIFER's cost scale; the calibration brings every fit to it (on clean data
    the plain bounds flag parameters known to a few per cent, on noisy data they pass loose ones).
    """
    out: dict[str, str] = {}
    cal = np.asarray(accuracy.calibrated_cramer_rao)
    for i, name in enumerate(accuracy.names):
        bound = at_bound(parameters, name)
        cr, ins, value = float(accuracy.cramer_rao[i]), float(accuracy.insensitivity[i]), float(accuracy.values[i])
        if bound is not None:
            out[name] = (f"at its bound {bound:g}" + (": the data show no delay (fix it at 0)"
                                                      if name in delays and bound == 0.0 else
                                                      ": the minimum lies at or beyond it"))
            continue
        if not (math.isfinite(cr) and cr > 0):
            out[name] = "no finite Cramér–Rao bound: the fitted pairs do not determine it"
            continue
        ratio = float(cal[i]) / cr  # the calibration factor, however the calibration is defined
        if not math.isfinite(ratio):
            out[name] = "no calibrated bound (the fit's cost is unknown)"
        elif name in delays:
            if cal[i] > DELAY_CR_MAX:
                out[name] = f"calibrated CR {1e3 * cal[i]:.3g} ms > {1e3 * DELAY_CR_MAX:g} ms"
        elif value == 0.0:
            out[name] = "its estimate is 0: no relative bound"
        else:
            cr_pct, ins_pct = 100.0 * cal[i] / abs(value), 100.0 * ratio * ins / abs(value)
            why = [f"calibrated {what} {percent_text(pct)} > {limit:g} %" for what, pct, limit in
                   (("CR", cr_pct, CR_PERCENT_MAX), ("I", ins_pct, INSENSITIVITY_PERCENT_MAX)) if pct > limit]
            if why:
                out[name] = ", ".join(why)
    return out


def gauss_newton_hessian(jacobian: FloatArray) -> FloatArray:
    """H = Sᵀ S from the residual Jacobian S = ∂r/∂θ, shape (m, n) (docs/method.md §5.4)."""
    s = np.asarray(jacobian, dtype=float)
    if s.ndim != 2:
        raise IdentificationError(f"jacobian must be two-dimensional (residuals × parameters), got shape {s.shape}")
    return s.T @ s


@dataclass(frozen=True, slots=True)
class Accuracy:
    """Cramér–Rao bounds, insensitivities and correlations of a set of estimates (§5.4).

    Parameters
    ----------
    names : tuple[str, ...]
        Parameter names, in the order of every array.
    values : FloatArray
        Estimates θ̂ [their units].
    hessian : FloatArray
        H under ``convention`` [1/(unit_i unit_j)].
    covariance : FloatArray
        C = H⁻¹; rows/columns of unidentifiable parameters are ``inf`` on the diagonal.
    cramer_rao : FloatArray
        CR_i = sqrt(C_ii) [unit of θ_i]; ``inf`` when H is singular along θ_i.
    insensitivity : FloatArray
        I_i = 1/sqrt(H_ii) [unit of θ_i]; ``inf`` when J does not depend on θ_i.
    correlation : FloatArray
        ρ_ij; ``nan`` for a parameter J does not depend on at all.  For parameters along an
        unidentifiable direction it comes from a ridge-regularised inverse and tends to ±1.
    convention : HessianConvention
    cost : float
        J = Σ r² at the optimum (``nan`` when not given to :func:`parameter_accuracy`).
    n_residuals : int
        m, the number of residuals (rows of the Jacobian: 2 per fitted frequency point).
    robust_cramer_rao : FloatArray, optional
        CR_i^HAC, the Newey–West sandwich bound (:mod:`minirotor.ident.hac`) [unit of θ_i], when the
        residuals were given to :func:`parameter_accuracy`; ``None`` otherwise.
    """

    names: tuple[str, ...]
    values: FloatArray
    hessian: FloatArray
    covariance: FloatArray
    cramer_rao: FloatArray
    insensitivity: FloatArray
    correlation: FloatArray
    convention: HessianConvention
    cost: float = float("nan")
    n_residuals: int = 0
    robust_cramer_rao: FloatArray | None = None

    def __post_init__(self) -> None:
        for name in ("values", "hessian", "covariance", "cramer_rao", "insensitivity", "correlation"):
            object.__setattr__(self, name, readonly(np.asarray(getattr(self, name), dtype=float)))
        if self.robust_cramer_rao is not None:
            robust = np.asarray(self.robust_cramer_rao, dtype=float)
            if robust.shape != (len(self.names),):
                raise IdentificationError(f"robust_cramer_rao has shape {robust.shape}, expected ({len(self.names)},)")
            object.__setattr__(self, "robust_cramer_rao", readonly(robust))

    @property
    def cramer_rao_percent(self) -> FloatArray:
        """CR_i% = 100 CR_i / |θ_i| (``inf`` for a zero estimate)."""
        return _percent(self.cramer_rao, self.values)

    @property
    def residual_std(self) -> float:
        """s = sqrt(J / (m − n)), the standard deviation of the weighted residuals at the optimum
        (``nan`` when J is unknown or m ≤ n)."""
        dof = self.n_residuals - len(self.names)
        if not np.isfinite(self.cost) or dof <= 0:
            return float("nan")
        return float(np.sqrt(self.cost / dof))

    @property
    def calibration_multiple(self) -> float:
        """max(c·s, f) with c = :data:`CRAMER_RAO_CORRELATION_FACTOR`, f = :data:`CRAMER_RAO_FLOOR`: the
        residual-level multiple of the Gauss–Newton bound (``nan`` when J is unknown).  The calibrated bound
        itself is per parameter (:attr:`calibration_multiples`)."""
        return float(np.maximum(CRAMER_RAO_CORRELATION_FACTOR * self.residual_std, CRAMER_RAO_FLOOR))

    @property
    def calibration_multiples(self) -> FloatArray:
        """The calibrated bound over the Gauss–Newton one, per parameter: max(c_i·CR_i^HAC/CR_i, f) with the
        residuals (:attr:`calibrated_cramer_rao`), else max(c·s, f) (:func:`calibration_multiples`)."""
        if self.robust_cramer_rao is None:
            return calibration_multiples(self.names, self.residual_std)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = hac_factors(self.names) * np.asarray(self.robust_cramer_rao) / self._gauss_newton_cramer_rao
        return np.where(np.isfinite(ratio), np.maximum(ratio, CRAMER_RAO_FLOOR), np.nan)

    @property
    def _gauss_newton_cramer_rao(self) -> FloatArray:
        """CR brought back to the Gauss–Newton convention, whatever ``convention``."""
        s = self.residual_std
        with np.errstate(divide="ignore", invalid="ignore"):
            to_gauss_newton = {"gauss-newton": 1.0, "full": np.sqrt(2.0),
                               "residual-variance": np.float64(1.0) / s}[self.convention]
        return np.asarray(self.cramer_rao * to_gauss_newton)

    @property
    def calibrated_cramer_rao(self) -> FloatArray:
        """The calibrated bound [unit of θ_i]: max(c_i·CR_i^HAC, f·CR_i), CR_i the Gauss–Newton bound whatever
        ``convention``, CR^HAC the sandwich bound from the fit's residuals (:mod:`minirotor.ident.hac`), c_i
        :func:`hac_factors`, f = :data:`CRAMER_RAO_FLOOR` (never tighter than what the data support at low
        J); without the residuals max(c·s, f)·CR_i.  ``inf`` for a parameter without a finite bound;
        ``nan`` when neither the residuals nor J are known: nothing to scale by, so no number is guessed."""
        gn = self._gauss_newton_cramer_rao
        if self.robust_cramer_rao is None:
            return gn * self.calibration_multiples
        robust = hac_factors(self.names) * np.asarray(self.robust_cramer_rao)
        return np.where(np.isfinite(gn), np.maximum(robust, CRAMER_RAO_FLOOR * gn), np.inf)

    @property
    def calibrated_cramer_rao_percent(self) -> FloatArray:
        """The calibrated bound in % of |θ_i| (``inf`` for a zero estimate)."""
        return _percent(self.calibrated_cramer_rao, self.values)

    @property
    def insensitivity_percent(self) -> FloatArray:
        """I_i% = 100 I_i / |θ_i| (``inf`` for a zero estimate)."""
        return _percent(self.insensitivity, self.values)

    def index(self, name: str) -> int:
        """Position of parameter ``name``."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"parameter {name!r} is not among the estimated {list(self.names)}") from None

    def max_correlation(self, name: str) -> tuple[str, float]:
        """The parameter most correlated with ``name`` and ρ (``("", nan)`` when alone)."""
        i = self.index(name)
        row = np.abs(np.where(np.isfinite(self.correlation[i]), self.correlation[i], 0.0))
        row[i] = -1.0
        if len(self.names) < 2:
            return "", float("nan")
        j = int(np.argmax(row))
        return self.names[j], float(self.correlation[i, j])

    def strong_correlations(self, threshold: float = HIGH_CORRELATION) -> list[tuple[str, str, float]]:
        """Pairs with |ρ| ≥ ``threshold``, strongest first."""
        out = []
        n = len(self.names)
        for i in range(n):
            for j in range(i + 1, n):
                rho = self.correlation[i, j]
                if np.isfinite(rho) and abs(rho) >= threshold:
                    out.append((self.names[i], self.names[j], float(rho)))
        return sorted(out, key=lambda t: -abs(t[2]))

    def failures(
        self, cr_max: float = CR_PERCENT_MAX, insensitivity_max: float = INSENSITIVITY_PERCENT_MAX
    ) -> list[str]:
        """Human-readable list of the guideline failures (empty when every parameter passes)."""
        out = []
        for n, cr, ins in zip(self.names, self.cramer_rao_percent, self.insensitivity_percent, strict=True):
            for what, pct, limit in (("I", ins, insensitivity_max), ("CR", cr, cr_max)):
                if pct > limit:
                    out.append(f"{n}: {what} = {format_percent(pct)} % > {limit:g} %" if format_percent(pct) != "—"
                               else f"{n}: {what} {percent_text(pct)}")
        return out


def _percent(bound: FloatArray, values: FloatArray) -> FloatArray:
    with np.errstate(divide="ignore", invalid="ignore"):
        pct = 100.0 * bound / np.abs(values)
    return np.where(np.abs(values) > 0, pct, np.inf)


def parameter_accuracy(
    jacobian: FloatArray,
    values: FloatArray | Sequence[float],
    names: Sequence[str],
    *,
    cost: float | None = None,
    convention: HessianConvention = "gauss-newton",
    residuals: FloatArray | None = None,
    pair_points: Sequence[int] | None = None,
) -> Accuracy:
    """Cramér–Rao bounds, insensitivities and correlations from the residual Jacobian (§5.4).

    Parameters
    ----------
    jacobian : FloatArray
        S = ∂r/∂θ at the optimum, shape (m residuals, n parameters), of the residuals of
        :mod:`minirotor.ident.cost` (Σ r² = J).
    values : FloatArray
        The estimates θ̂.
    names : sequence of str
        Their names.
    cost : float, optional
        J at the optimum; needed for ``convention="residual-variance"``.
    convention : {"gauss-newton", "full", "residual-variance"}
        Hessian convention (module docstring).  Default ``"gauss-newton"``: H = SᵀS = ½ ∂²J/∂θ².
    residuals : FloatArray, optional
        r at the optimum in the layout of :meth:`minirotor.ident.cost.CostData.residuals`, with
        ``pair_points`` (the number of points of each pair, in order): gives the sandwich bound
        :attr:`Accuracy.robust_cramer_rao` that the calibrated bound uses.

    Returns
    -------
    Accuracy

    Notes
    -----
    The inverse is taken on the scaled Hessian D⁻¹HD⁻¹ (D = sqrt(diag H)) by eigen-decomposition.
    Directions with eigenvalue below :data:`SINGULAR_RCOND` times the largest are unidentifiable: each
    parameter with a component along them gets CR = ``inf`` rather than a meaningless finite number.
    """
    s = np.asarray(jacobian, dtype=float)
    theta = np.asarray(values, dtype=float)
    names = tuple(names)
    m, n = s.shape if s.ndim == 2 else (0, -1)
    if s.ndim != 2 or theta.shape != (n,) or len(names) != n:
        raise IdentificationError(
            f"jacobian shape {s.shape}, values shape {theta.shape} and {len(names)} names do not agree"
        )
    if n == 0:
        raise IdentificationError("no free parameter: nothing to assess")
    hessian = gauss_newton_hessian(s)
    if convention == "full":
        hessian = 2.0 * hessian
    elif convention == "residual-variance":
        if cost is None:
            raise IdentificationError("convention='residual-variance' needs the cost J at the optimum")
        if m <= n:
            raise IdentificationError(f"residual variance needs more residuals ({m}) than parameters ({n})")
        hessian = hessian / (cost / (m - n))
    elif convention != "gauss-newton":
        raise IdentificationError(f"{convention=} is not one of 'gauss-newton', 'full', 'residual-variance'")

    diag = np.diag(hessian).copy()
    with np.errstate(divide="ignore"):
        insensitivity = np.where(diag > 0, 1.0 / np.sqrt(np.where(diag > 0, diag, 1.0)), np.inf)
    d = np.sqrt(np.where(diag > 0, diag, 1.0))
    scaled = hessian / np.outer(d, d)
    lam, vec = np.linalg.eigh(scaled)
    good = lam > SINGULAR_RCOND * max(lam.max(), 0.0)
    inv_scaled = (vec[:, good] / lam[good]) @ vec[:, good].T
    covariance = inv_scaled / np.outer(d, d)
    unidentified = (np.abs(vec[:, ~good]) > 1e-6).any(axis=1) | (diag <= 0)
    var = np.diag(covariance).copy()
    var[unidentified] = np.inf
    cramer_rao = np.sqrt(var)
    # correlations from a ridge-regularised inverse: finite along unidentifiable directions, where they
    # tend to ±1 between the parameters that share the direction (equal to the plain inverse elsewhere)
    if np.any(~good):
        ridge = (vec / (np.maximum(lam, 0.0) + SINGULAR_RCOND * max(lam.max(), 1e-300))) @ vec.T
    else:
        ridge = inv_scaled
    with np.errstate(divide="ignore", invalid="ignore"):
        sd = np.sqrt(np.diag(ridge))
        correlation = ridge / np.outer(sd, sd)
    correlation[diag <= 0, :] = np.nan
    correlation[:, diag <= 0] = np.nan
    np.fill_diagonal(correlation, 1.0)
    cov_out = covariance.copy()
    cov_out[np.diag_indices(n)] = var
    robust = None
    if residuals is not None or pair_points is not None:
        if residuals is None or pair_points is None:
            raise IdentificationError("the sandwich bound needs both the residuals and the points of each pair")
        gn_cov = inv_scaled / np.outer(d, d) * {"gauss-newton": 1.0, "full": 2.0,
                                                 "residual-variance": (m - n) / cost if cost else np.nan}[convention]
        omega = newey_west_covariance(point_scores(s, np.asarray(residuals, dtype=float), m // 2), pair_points)
        robust = np.sqrt(np.maximum(np.diag(gn_cov @ omega @ gn_cov), 0.0))
        robust[unidentified] = np.inf
    return Accuracy(
        names=names,
        values=theta,
        hessian=hessian,
        covariance=cov_out,
        cramer_rao=cramer_rao,
        insensitivity=insensitivity,
        correlation=correlation,
        convention=convention,
        cost=float("nan") if cost is None else float(cost),
        n_residuals=int(m),
        robust_cramer_rao=robust,
    )
