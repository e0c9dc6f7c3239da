"""CIFER's frequency-domain cost: J per response pair, J_ave, and its residual-vector form.

For each frequency-response pair l (one output over one input) the cost is (docs/method.md §5.2)

    J_l = (20/n_ω) Σ_k W_γ(ω_k) [ W_g (|T̂|_dB − |T|_dB)² + W_p (∠T̂ − ∠T)²_deg ]

with W_g = 1, W_p = 0.01745 (1 dB costs as much as 7.57°) and W_γ = [1.58 (1 − e^(−γ²))]².
The n_ω points (:data:`N_POINTS`, 40 by default) are log-spaced over the band where the data are coherent
(γ² ≥ 0.6); points whose coherence falls below the threshold inside that band are dropped, so n_ω may
be smaller.
The data are sampled by interpolating the magnitude in dB and the *unwrapped* phase against log ω
(never the complex value), and the phase error is wrapped into (−180°, 180°].

J = Σ_l J_l and J_ave = J / n_TF.  The residual vector r with Σ r² = J (:meth:`CostData.residuals`) is

    r = sqrt((20/n_ω) W_γ) · [ sqrt(W_g) ΔdB , sqrt(W_p) Δdeg ]

stacked pair by pair, magnitude block then phase block (§5.3); the fit minimises ‖r‖² with
``scipy.optimize.least_squares``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .._typing import ComplexArray, FloatArray, readonly
from ..errors import ArgumentError, IdentificationError

if TYPE_CHECKING:
    from .response import FrequencyResponse

__all__ = [
    "MAGNITUDE_WEIGHT",
    "PHASE_WEIGHT",
    "COHERENCE_WEIGHT_GAIN",
    "COST_SCALE",
    "N_POINTS",
    "COHERENCE_MIN",
    "DB_PER_NEPER",
    "coherence_weight",
    "wrap_phase_deg",
    "FitPair",
    "CostData",
    "select_points",
    "cost_data",
]

MAGNITUDE_WEIGHT = 1.0
"""W_g, weight of the magnitude error [1/dB²] (docs/method.md §5.2)."""
PHASE_WEIGHT = 0.01745
"""W_p, weight of the phase error [1/deg²] (docs/method.md §5.2; ≈ π/180, so 1 dB ≙ 7.57°)."""
COHERENCE_WEIGHT_GAIN = 1.58
"""The 1.58 in W_γ = [1.58 (1 − e^(−γ²))]², which normalises W_γ(γ² = 1) to 0.998 (§5.2)."""
COST_SCALE = 20.0
"""The 20 in J_l = (20/n_ω) Σ ... (CIFER's normalisation to 20 frequency points, §5.2)."""
N_POINTS = 40
"""Default number of log-spaced frequency points per pair (§5.2; CIFER's convention is 20, a deviation,
docs/conventions.md).  J_l is a mean over the points (the 20/n_ω factor), so J and its guidelines do
not depend on n_ω; the estimate does: on the 20 random vehicles of ``validation/random_vehicles.py``,
20 points spread over bands of up to six octaves (3–4 per octave) leave most of a window's resolved
frequencies unused, and D_lat of an X-Cell-like vehicle came out 13 % off where 40 points give
under 3 % (19 of 20 vehicles within 10 %, against 18 of 20 with 20 points)."""
COHERENCE_MIN = 0.6
"""Default coherence threshold γ² of the fitted band (§5.2, 'Tischler Eq. 7.54')."""
DB_PER_NEPER = 20.0 / math.log(10.0)
"""d(20 log10 |T|)/d(ln |T|) [dB]."""


def coherence_weight(coherence: FloatArray | float) -> FloatArray:
    """CIFER's coherence weighting W_γ = [1.58 (1 − e^(−γ²))]² (docs/method.md §5.2).

    Parameters
    ----------
    coherence : array_like
        Coherence γ² (not γ) in [0, 1].

    Returns
    -------
    FloatArray
        W_γ, e.g. 0.508 at γ² = 0.6 and 0.998 at γ² = 1.

    Raises
    ------
    ValueError
        If a coherence lies outside [0, 1] or is not finite.

    Examples
    --------
    >>> round(float(coherence_weight(0.6)), 3)  # docs/method.md §5.2 table
    0.508
    """
    g2 = np.asarray(coherence, dtype=float)
    if not np.all(np.isfinite(g2)) or np.any(g2 < 0.0) or np.any(g2 > 1.0):
        bad = g2[~(np.isfinite(g2) & (g2 >= 0.0) & (g2 <= 1.0))].ravel()[0]
        raise ArgumentError(f"coherence must be γ² in [0, 1], got {bad!r}")
    return (COHERENCE_WEIGHT_GAIN * (1.0 - np.exp(-g2))) ** 2


def wrap_phase_deg(error: FloatArray | float) -> FloatArray:
    """Wrap a phase difference into (−180°, 180°] [deg].

    Examples
    --------
    >>> float(wrap_phase_deg(350.0)), float(wrap_phase_deg(-180.0))
    (-10.0, 180.0)
    """
    e = np.asarray(error, dtype=float)
    return e - 360.0 * np.ceil((e - 180.0) / 360.0)


@dataclass(frozen=True, slots=True)
class FitPair:
    """The sampled data of one frequency-response pair, as the cost sees it.

    Parameters
    ----------
    output, input : str
        Signal names of the pair (output over input).
    omega : FloatArray
        The n_ω fitted frequencies [rad/s], increasing.
    magnitude_db : FloatArray
        Data magnitude 20 log10 |T̂| at ``omega`` [dB].
    phase_deg : FloatArray
        Data phase, unwrapped, at ``omega`` [deg].
    coherence : FloatArray
        Data coherence γ² at ``omega``.
    band : tuple[float, float]
        The band [rad/s] the points were spread over.
    """

    output: str
    input: str
    omega: FloatArray
    magnitude_db: FloatArray
    phase_deg: FloatArray
    coherence: FloatArray
    band: tuple[float, float]
    weight: FloatArray = field(init=False)

    def __post_init__(self) -> None:
        n = len(self.omega)
        for name in ("omega", "magnitude_db", "phase_deg", "coherence"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != (n,):
                raise ArgumentError(f"{name} of pair {self.label} has shape {arr.shape}, expected ({n},)")
            object.__setattr__(self, name, readonly(arr))
        if n == 0:
            raise IdentificationError(f"pair {self.label} has no frequency point")
        # (20/n_ω) W_γ: the weight of each point's squared, W_g/W_p-weighted error (§5.2)
        object.__setattr__(self, "weight", readonly(COST_SCALE / n * coherence_weight(self.coherence)))

    @property
    def label(self) -> str:
        """``"output/input"``."""
        return f"{self.output}/{self.input}"

    @property
    def n_points(self) -> int:
        """n_ω, the number of fitted points."""
        return len(self.omega)

    def cost(self, response: ComplexArray) -> float:
        """J_l of a model response ``response`` evaluated at :attr:`omega` (§5.2)."""
        data = CostData((self,))
        return float(data.pair_costs(data.residuals(np.asarray(response)))[0])


@dataclass(frozen=True, slots=True)
class CostData:
    """The cost as one object: every fitted pair's data, the stacked residuals r(T), their exact
    Jacobian from ∂T/∂θ, and the cost per pair; plus the pairs that were left out and why.

    The fit (:mod:`minirotor.ident.fit`) only evaluates the model response T and ∂T/∂θ at the
    stacked points (:attr:`n_points`, pair by pair); everything the cost does with them is here.

    Parameters
    ----------
    pairs : tuple[FitPair, ...]
        The fitted pairs, in order.
    excluded : tuple[tuple[str, str, str], ...]
        ``(output, input, reason)`` of pairs that were available but not fitted.
    """

    pairs: tuple[FitPair, ...]
    excluded: tuple[tuple[str, str, str], ...] = ()
    magnitude_db: FloatArray = field(init=False, repr=False)
    phase_deg: FloatArray = field(init=False, repr=False)
    magnitude_scale: FloatArray = field(init=False, repr=False)
    phase_scale: FloatArray = field(init=False, repr=False)
    _starts: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not self.pairs:
            raise IdentificationError(
                "no frequency-response pair to fit (every pair was excluded or none given)"
            )
        labels = [p.label for p in self.pairs]
        dup = {x for x in labels if labels.count(x) > 1}
        if dup:
            raise IdentificationError(f"pairs given twice: {sorted(dup)}")
        # every point of every pair, stacked (the fit's fast path): data and sqrt((20/n_ω) W_γ W_g|p)
        root_w = np.sqrt(np.concatenate([p.weight for p in self.pairs]))
        object.__setattr__(self, "magnitude_db", readonly(np.concatenate([p.magnitude_db for p in self.pairs])))
        object.__setattr__(self, "phase_deg", readonly(np.concatenate([p.phase_deg for p in self.pairs])))
        object.__setattr__(self, "magnitude_scale", readonly(root_w * math.sqrt(MAGNITUDE_WEIGHT)))
        object.__setattr__(self, "phase_scale", readonly(root_w * math.sqrt(PHASE_WEIGHT)))
        object.__setattr__(self, "_starts", np.cumsum([0] + [p.n_points for p in self.pairs[:-1]]))

    @property
    def n_pairs(self) -> int:
        """n_TF, the number of fitted pairs."""
        return len(self.pairs)

    @property
    def n_residuals(self) -> int:
        """Length of the residual vector (2 per frequency point)."""
        return 2 * sum(p.n_points for p in self.pairs)

    @property
    def n_points(self) -> int:
        """Fitted points over every pair (the residual vector has twice as many entries)."""
        return int(self.magnitude_db.size)

    def residuals(self, response: ComplexArray) -> FloatArray:
        """r (Σ r² = J) for the model response at every point of every pair, stacked in pair order (§5.3).

        Layout: the magnitude residuals of all points, then their phase residuals.
        """
        t = np.asarray(response)
        if t.shape != (self.n_points,):
            raise ValueError(f"model response has shape {t.shape}, expected ({self.n_points},): one value per point")
        # a trial step of the fit may put a zero of the model's response exactly on a point (a gain stepped
        # through 0): its residual is then infinite, which least_squares rejects by shrinking its step
        with np.errstate(divide="ignore"):
            d_db = self.magnitude_db - DB_PER_NEPER * np.log(np.abs(t))
        d_deg = wrap_phase_deg(self.phase_deg - np.degrees(np.angle(t)))
        return np.concatenate([self.magnitude_scale * d_db, self.phase_scale * d_deg])

    def jacobian(self, response: ComplexArray, derivatives: ComplexArray) -> FloatArray:
        """Exact ∂r/∂θ in the layout of :meth:`residuals`; ``derivatives`` ∂T/∂θ has shape (n_points, n_θ).

        With ln T = ln|T| + j∠T, ∂|T|_dB/∂θ = (20/ln 10) Re(T'/T) and ∂∠T_deg/∂θ = (180/π) Im(T'/T); the
        residuals carry the opposite sign (data minus model).
        """
        ratio = np.asarray(derivatives) / np.asarray(response)[:, None]
        return np.concatenate([
            -(self.magnitude_scale * DB_PER_NEPER)[:, None] * ratio.real,
            -np.degrees(self.phase_scale)[:, None] * ratio.imag,
        ])

    def pair_costs(self, residuals: FloatArray) -> FloatArray:
        """J_l of each pair from a residual vector of :meth:`residuals` (their mean is J_ave, §5.2)."""
        r = np.asarray(residuals)
        n = self.n_points
        return np.add.reduceat(r[:n] ** 2 + r[n:] ** 2, self._starts)

    def split(self, stacked: ComplexArray) -> list[ComplexArray]:
        """Split an array stacked over the points (last axis) into one array per pair."""
        return np.split(np.asarray(stacked), self._starts[1:], axis=-1)

    def pair(self, output: str, input: str) -> FitPair:
        """The pair ``output/input``."""
        for p in self.pairs:
            if p.output == output and p.input == input:
                return p
        fitted = [p.label for p in self.pairs]
        raise KeyError(f"pair {output}/{input} is not in the cost; fitted pairs: {fitted}")


def select_points(
    omega: FloatArray,
    response: ComplexArray,
    coherence: FloatArray,
    *,
    output: str,
    input: str,
    n_points: int = N_POINTS,
    coherence_min: float = COHERENCE_MIN,
    band: tuple[float, float] | None = None,
) -> FitPair:
    """Sample one pair at n_ω log-spaced points over its coherent band (docs/method.md §5.2).

    Parameters
    ----------
    omega : FloatArray
        Frequencies of the estimate [rad/s], increasing, positive.
    response : ComplexArray
        The estimated frequency response T̂(jω).
    coherence : FloatArray
        Its coherence γ².
    output, input : str
        Names of the pair.
    n_points : int
        Number of log-spaced points before low-coherence points are dropped (default 20).
    coherence_min : float
        Coherence threshold γ² (default 0.6).
    band : tuple[float, float], optional
        Band [rad/s] to fit instead of the coherent band; it must lie within ``omega``.  Points
        with γ² < ``coherence_min`` are still dropped.

    Returns
    -------
    FitPair

    Raises
    ------
    IdentificationError
        If no point of the band reaches ``coherence_min``.
    ValueError
        On mismatched shapes, a non-increasing ``omega`` or a band outside the data.
    """
    w = np.asarray(omega, dtype=float)
    h = np.asarray(response, dtype=complex)
    g2 = np.asarray(coherence, dtype=float)
    if w.ndim != 1 or h.shape != w.shape or g2.shape != w.shape:
        raise ArgumentError(
            f"pair {output}/{input}: omega, response and coherence must have one shape, got "
            f"{w.shape}, {h.shape}, {g2.shape}"
        )
    if w.size < 2 or np.any(np.diff(w) <= 0) or w[0] <= 0:
        raise ArgumentError(f"pair {output}/{input}: omega must be positive and strictly increasing")
    if n_points < 2:
        raise ArgumentError(f"{n_points=} must be at least 2")
    if not 0.0 <= coherence_min < 1.0:
        raise ArgumentError(f"{coherence_min=} must lie in [0, 1)")
    bad = (h == 0) | ~np.isfinite(h)
    if bad.any():
        k = np.flatnonzero(bad)
        raise ArgumentError(f"pair {output}/{input}: response is {h[k[0]]} at omega = {w[k[0]]:.6g} rad/s (point "
                            f"{int(k[0])} of {w.size}; {k.size} such points); expected finite, non-zero values")
    if band is None:
        good = np.flatnonzero(g2 >= coherence_min)
        if good.size == 0:
            raise IdentificationError(
                f"pair {output}/{input}: coherence never reaches γ² = {coherence_min:g} "
                f"(maximum {g2.max():.3g}); leave the pair out or lower coherence_min"
            )
        lo, hi = float(w[good[0]]), float(w[good[-1]])
    else:
        lo, hi = map(float, band)
        if not (lo < hi and lo >= w[0] * (1 - 1e-12) and hi <= w[-1] * (1 + 1e-12)):
            raise ArgumentError(
                f"pair {output}/{input}: band ({lo:g}, {hi:g}) rad/s must be increasing and within the "
                f"data ({w[0]:g}, {w[-1]:g}) rad/s"
            )
        lo, hi = max(lo, float(w[0])), min(hi, float(w[-1]))
    if lo == hi:
        raise IdentificationError(
            f"pair {output}/{input}: the coherent band is the single frequency {lo:g} rad/s"
        )
    log_w = np.log(w)
    points = np.geomspace(lo, hi, n_points)
    log_p = np.log(points)
    g2_p = np.clip(np.interp(log_p, log_w, g2), 0.0, 1.0)
    keep = g2_p >= coherence_min
    if not np.any(keep):
        raise IdentificationError(
            f"pair {output}/{input}: no point of the band ({lo:g}, {hi:g}) rad/s reaches "
            f"γ² = {coherence_min:g}"
        )
    mag_db = DB_PER_NEPER * np.log(np.abs(h))
    phase_deg = np.degrees(np.unwrap(np.angle(h)))
    return FitPair(
        output=output,
        input=input,
        omega=points[keep],
        magnitude_db=np.interp(log_p, log_w, mag_db)[keep],
        phase_deg=np.interp(log_p, log_w, phase_deg)[keep],
        coherence=g2_p[keep],
        band=(lo, hi),
    )


def cost_data(
    responses: FrequencyResponse | Sequence[FrequencyResponse],
    *,
    outputs: Sequence[str] | None = None,
    inputs: Sequence[str] | None = None,
    pairs: Sequence[tuple[str, str]] | None = None,
    n_points: int = N_POINTS,
    coherence_min: float = COHERENCE_MIN,
    bands: Mapping[tuple[str, str], tuple[float, float]] | None = None,
) -> CostData:
    """Collect the fitted pairs from one or more frequency responses (docs/method.md §5.2).

    Parameters
    ----------
    responses : sequence of FrequencyResponse
        Estimated responses (``omega``, ``H``, ``coherence``, ``outputs``, ``inputs``).  A pair may
        appear in only one of them.
    outputs, inputs : sequence of str, optional
        Restrict the automatic choice of pairs to these signals (e.g. the model's outputs).
    pairs : sequence of (output, input), optional
        The pairs to fit.  Each must exist and have coherent data, else an error is raised.  Without
        it every available pair is used, and pairs that never reach ``coherence_min`` are listed in
        :attr:`CostData.excluded`.
    n_points, coherence_min
        See :func:`select_points`.
    bands : mapping (output, input) -> (ω_min, ω_max), optional
        Per-pair frequency band [rad/s] overriding the coherent band.

    Returns
    -------
    CostData
    """
    if isinstance(responses, (str, bytes)) or not isinstance(responses, Sequence):
        responses = [responses]
    available: dict[tuple[str, str], FrequencyResponse] = {}
    for fr in responses:
        for o in fr.outputs:
            for i in fr.inputs:
                if (o, i) in available:
                    raise IdentificationError(f"pair {o}/{i} appears in more than one frequency response")
                available[(o, i)] = fr
    bands = dict(bands or {})
    for key in bands:
        if key not in available:
            raise IdentificationError(f"a band is given for pair {key[0]}/{key[1]}, which no response holds")
    explicit = pairs is not None
    if pairs is not None:
        wanted = [tuple(p) for p in pairs]
        missing = [f"{o}/{i}" for o, i in wanted if (o, i) not in available]
        if missing:
            raise IdentificationError(
                f"pairs {missing} are not in the frequency responses; available: "
                f"{[f'{o}/{i}' for o, i in available]}"
            )
    else:
        wanted = [
            k for k in available
            if (outputs is None or k[0] in outputs) and (inputs is None or k[1] in inputs)
        ]
    fitted: list[FitPair] = []
    excluded: list[tuple[str, str, str]] = []
    for o, i in wanted:
        fr = available[(o, i)]
        h, g2 = fr.pair(o, i)
        try:
            fitted.append(
                select_points(
                    fr.omega, h, g2, output=o, input=i, n_points=n_points,
                    coherence_min=coherence_min, band=bands.get((o, i)),
                )
            )
        except IdentificationError as exc:
            if explicit:
                raise
            excluded.append((o, i, str(exc)))
    return CostData(tuple(fitted), tuple(excluded))
