"""COMPOSITE (docs/method.md §4): one response from the estimates of several window lengths.

CIFER chooses, at each frequency, the composite spectra (G_xx,c, G_yy,c, Re G_xy,c, Im G_xy,c) that
minimise

    J(ω) = Σ_i W_i [ ((G_xx,c - G_xx,i)/Ḡ_xx)² + ((G_yy,c - G_yy,i)/Ḡ_yy)²
                     + ((Re G_xy,c - Re G_xy,i)/|Ḡ_xy|)² + ((Im G_xy,c - Im G_xy,i)/|Ḡ_xy|)²
                     + 5 ((γ²_c - γ²_i)/γ̄²)² ],     γ²_c = |G_xy,c|²/(G_xx,c G_yy,c),

with weights ``W_i = (ε_i/ε_min)^-4`` from each window's random error and reference values
``Ḡ = Σ W_i² G_i / Σ W_i²`` (the form of pyAircraftIden ``CompositeWindow.py``; constants [U]).
Deviation, documented as §4 advises: the real and imaginary cross-spectrum terms are normalised by
|Ḡ_xy| instead of Re Ḡ_xy and Im Ḡ_xy, which vanish at phases of 0°, ±90°, 180°.

Normalisation (a deviation, docs/conventions.md): before the fit each window's spectra are divided
by its own input auto-spectrum, ``(1, G_yy,i/G_xx,i, G_xy,i/G_xx,i = H_i)``.  Fitted raw, a window counts
roughly as ``W_i G_xx,i``; for a sweep the long windows' input spectra at the highest frequencies
(which sit in the last seconds of a record, under the tail of the last segment's taper) are 15–100×
smaller than the short windows', so the shortest window would win there with its smearing whatever
the random errors say.  Normalised, each window's pull on the composite is set by W_i alone, so a
resonance is as sharp as the windows with the smallest random error resolve it.  The composite
spectra reported are the fitted normalised ones times the W²-weighted reference input spectrum Ḡ_xx
(H and γ² do not depend on that common factor).

Outliers: at each point a window whose response differs from that of the most coherent window (among
those whose random error is within :data:`REFERENCE_ERROR_RATIO` of the smallest) by more
than :data:`OUTLIER_SIGMAS` combined random errors (and more than :data:`BIAS_TOLERANCE`) is left out,
faded smoothly to zero weight at twice that limit so that no step appears where it turns outlier.
The most coherent window is the reference because bias (smearing of a peak, leakage near a slow mode)
shows as lost coherence, while noise lowers every window's coherence alike.  Normalised, a window's
pull grows with its |H_i|; a window whose conditioning broke down where it has almost no input power
(e.g. +30 dB at the top of a sweep) would otherwise move the composite even at a weight of 10⁻³.  At
a resonance this leaves out the short windows that smear it even where their many segments give them
the smallest random error.

Coherence (a deviation, docs/conventions.md): the composite's γ²_c is the fitted one lifted to the
most coherent window the composite is consistent with, ``γ²_fit + max_i c_i (γ²_i - γ²_fit)⁺``, with
c_i in [0, 1] how consistent window i is (1 within the outlier limit, fading to 0 at twice it, times
its admission).  The random error stays that of the fit.  Why: windows of one record differ in
coherence for reasons that are not noise.  A short window of a sweep averages many segments in which
the input has no power at ω; their output noise enters G_yy and lowers γ², while the H estimate and
its random error ε ∝ √(1-γ²)/(|γ|√n_d) are unchanged by them (with a fraction f of excited segments
(1-γ²)/γ² grows by 1/f and n_d by 1/f: the product does not move).  The weighted fit alone followed
the short window, 0.01–0.08 below the longer windows on a real roll chirp.  The lifted γ²_c is never
below that of a consistent, fully admitted window, and never above the most coherent admitted one.
``G_yy,c`` is reported consistent with it (``|G_xy,c|²/(G_xx,c γ²_c)``).

A window joins gradually above its lowest usable frequency (:func:`composite_admitted`), so that no
step appears where it joins.

The minimisation is a 4-unknown nonlinear least-squares problem per frequency and pair.  Here all of
them are solved together: damped Gauss–Newton steps whose 4×4 normal equations are assembled and
solved as one batched ``numpy.linalg.solve`` over every (pair, frequency), with step halving where
the cost does not fall.  There is no Python loop over frequencies or pairs, and no optimiser call per
point.  Windows are used only above their lowest usable frequency (2 cycles in the window).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._typing import ComplexArray, FloatArray, readonly

__all__ = ["CompositeSpectra", "composite", "admission", "bias_flags", "ADMISSION_RATIO", "WEIGHT_POWER",
           "COHERENCE_WEIGHT", "OUTLIER_SIGMAS", "composite_admitted", "BIAS_TOLERANCE", "BIAS_SIGMAS",
           "COMPARABLE_WEIGHT", "CORRECTION_SIGMAS", "REFERENCE_ERROR_RATIO"]

WEIGHT_POWER = 4.0
"""Exponent of ``W_i = (ε_i/ε_min)^-p`` (pyAircraftIden; marked [U] in docs/method.md §4)."""
COHERENCE_WEIGHT = 5.0
"""Relative weight of the coherence term in J (docs/method.md §4 step 4)."""
OUTLIER_SIGMAS = 3.0
"""A window whose response differs from the most coherent window's by more than this many combined random
errors (and more than :data:`BIAS_TOLERANCE`) is faded out of the composite at that point (smoothly, to
zero weight at twice that limit)."""
REFERENCE_ERROR_RATIO = 2.0
"""The reference window of the outlier test is the most coherent one whose random error is at most this
multiple of the smallest.  Measured on the simulated R-50 (one sweep per axis): at 39 rad/s a_x/δlon's
48 s window (5 segments, conditioning broken down: +16 dB) had γ² 0.65 by chance and ε 3.1× the
3.14 s window's (γ² 0.45, right to 0.2 dB); as the reference it made the good window the outlier."""
BIAS_TOLERANCE = 0.0576
"""Bias worth flagging, as |ln(H_a/H_b)|: 0.5 dB of magnitude (ln 10^(0.5/20)) or 3.3° of phase."""
_MAX_ITER = 50
_MAX_HALVINGS = 12
_TOL = 1e-10


@dataclass(frozen=True, slots=True)
class CompositeSpectra:
    """Composite spectra, response, coherence and random error, shaped like one window's input."""

    H: ComplexArray
    Gxx: FloatArray
    Gyy: FloatArray
    Gxy: ComplexArray
    coherence: FloatArray
    random_error: FloatArray
    weights: FloatArray
    """W_i per window (n_windows, ..., n_ω) times its admission, zero where a window is not used."""
    iterations: int
    candidates: FloatArray
    """The weights before windows inconsistent with the most accurate one were left out."""
    normalised: FloatArray
    """The fitted normalised spectra (G_xx,c, G_yy,c, Re G_xy,c, Im G_xy,c)/Ḡ_xx, shape (4, ..., n_ω)."""


def _cost(theta: np.ndarray, spectra: np.ndarray, refs: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """J and γ²_c at every point (column): ``spectra`` (G_xx, G_yy, Re G_xy, Im G_xy, γ²) per window,
    ``refs`` the scales (Ḡ_xx, Ḡ_yy, |Ḡ_xy|, γ̄²)."""
    gxx, gyy, re, im, g2 = spectra
    sx, sy, sr, sg = refs
    a, b, c, d = theta
    g2c = (c * c + d * d) / (a * b)
    r = (
        ((a - gxx) / sx) ** 2 + ((b - gyy) / sy) ** 2 + ((c - re) / sr) ** 2 + ((d - im) / sr) ** 2
        + COHERENCE_WEIGHT * ((g2c - g2) / sg) ** 2
    )
    return np.sum(w * r, axis=0), g2c


def _gauss_newton(theta: np.ndarray, spectra: np.ndarray, refs: np.ndarray,
                  w: np.ndarray) -> tuple[np.ndarray, int]:
    """Minimise J at every point (columns) at once; only points not yet converged are iterated.

    The cost of a point at the start of an iteration is the one of the step it accepted in the last
    (the same numbers: the same function of the same θ), so J is evaluated once per halving only.
    """
    theta = theta.copy()
    active = np.arange(theta.shape[1])
    cost: np.ndarray | None = None  # J at the active points
    iterations = 0
    for iterations in range(1, _MAX_ITER + 1):  # noqa: B007 - a loop over iterations, not frequencies
        th = theta[:, active]
        spec, ref, wa = spectra[..., active], refs[:, active], w[:, active]
        gxx, gyy, re, im, g2 = spec
        sx, sy, sr, sg = ref
        a, b, c, d = th
        if cost is None:
            cost, g2c = _cost(th, spec, ref, wa)
        else:
            g2c = (c * c + d * d) / (a * b)  # as _cost has it
        scales = np.stack([sx, sy, sr, sr])
        wsum = np.sum(wa, axis=0)
        grad_g = np.stack([-g2c / a, -g2c / b, 2 * c / (a * b), 2 * d / (a * b)])  # ∂γ²_c/∂θ
        res_g = np.sum(wa * (g2c - g2), axis=0)
        lin = np.stack([np.sum(wa * (a - gxx), axis=0), np.sum(wa * (b - gyy), axis=0),
                        np.sum(wa * (c - re), axis=0), np.sum(wa * (d - im), axis=0)]) / scales**2
        grad = lin + COHERENCE_WEIGHT * res_g * grad_g / sg**2  # ½ ∂J/∂θ
        normal = (COHERENCE_WEIGHT * wsum / sg**2)[:, None, None] * np.einsum("ik,jk->kij", grad_g, grad_g)
        normal += (wsum / scales**2).T[:, None, :] * np.eye(4)  # Gauss–Newton ½ ∂²J/∂θ²
        step = -np.linalg.solve(normal, grad.T[:, :, None])[:, :, 0].T
        alpha = np.ones(active.size)
        done = np.zeros(active.size, dtype=bool)
        accepted = cost.copy()  # J after the accepted steps
        todo = np.arange(active.size)  # the points whose step is not accepted yet
        for _ in range(_MAX_HALVINGS):  # step halving where the cost does not fall, at those points only
            base = th[:, todo]
            trial = base + alpha[todo] * step[:, todo]
            ok = (trial[0] > 0) & (trial[1] > 0)
            t_cost, _ = _cost(np.where(ok, trial, base), spec[..., todo], ref[:, todo], wa[:, todo])
            good = ok & (t_cost <= cost[todo])
            th[:, todo[good]] = trial[:, good]
            done[todo[good]] = True
            accepted[todo[good]] = t_cost[good]
            todo = todo[~good]
            if todo.size == 0:
                break
            alpha[todo] /= 2
        change = np.max(np.abs(alpha * step) / scales, axis=0)
        theta[:, active] = th
        going = done & (change > _TOL)  # points whose step failed or is tiny have converged
        active, cost = active[going], accepted[going]
        if active.size == 0:
            break
    return theta, iterations


def composite(
    Gxx: FloatArray,
    Gyy: FloatArray,
    Gxy: ComplexArray,
    coherence: FloatArray,
    error: FloatArray,
    usable: np.ndarray,
    *,
    c_epsilon: FloatArray,
    n_dof: FloatArray,
) -> CompositeSpectra:
    """Merge per-window spectra into the composite of docs/method.md §4, for all pairs and ω at once.

    Parameters
    ----------
    Gxx, Gyy : FloatArray
        Input and output auto-spectra per window, shape (n_windows, ..., n_ω) (conditioned ones for
        MISO responses).
    Gxy : ComplexArray
        Cross-spectra, same shape.
    coherence : FloatArray
        (Partial) coherence γ² per window, same shape.
    error : FloatArray
        Random error ε_i per window (fraction), same shape.
    usable : numpy.ndarray
        Admission of window i at each point, (n_windows, n_ω) or broadcastable: boolean, or a factor
        in [0, 1] that multiplies the window's weight (0: not used).  Every ω must have at least one
        usable window.
    c_epsilon : FloatArray
        Overlap constant C_ε of each window (n_windows,).
    n_dof : FloatArray
        Degrees of freedom ``n_d - q`` of each window (n_windows,).

    Returns
    -------
    CompositeSpectra
        With ``H = G_xy,c/G_xx,c``, the composite coherence γ²_c (module docstring, "Coherence") and
        the random error of the window that dominates the weights at each point, evaluated with the
        fitted coherence γ²_fit:
        ε_c = C_ε √(1-γ²_fit)/(|γ_fit| √(2 (n_d - q))) of that window (a choice; [U] in §4).
    """
    raw_xx = np.asarray(Gxx, dtype=float)
    admit = np.broadcast_to(np.asarray(usable, dtype=float), raw_xx.shape)
    if np.any((admit < 0) | (admit > 1)) or not np.all(np.isfinite(admit)):
        raise ValueError("composite: usable must be boolean or an admission factor in [0, 1]")
    use = admit > 0
    if not np.all(np.any(use, axis=0)):
        raise ValueError("composite: some frequencies have no usable window")
    with np.errstate(divide="ignore", invalid="ignore"):  # normalise each window by its G_xx (docstring)
        gxy = np.where(use, np.asarray(Gxy, dtype=complex) / raw_xx, 0.0)
        gyy = np.where(use, np.asarray(Gyy, dtype=float) / raw_xx, 1.0)
    gxx = np.ones_like(raw_xx)
    g2 = np.where(use, np.asarray(coherence, dtype=float), 0.0)
    eps = np.where(use, np.nan_to_num(np.asarray(error, dtype=float), nan=np.inf), np.inf)
    # where every usable window has zero coherence (ε = ∞), weigh the usable windows equally
    eps = np.where(np.all(~np.isfinite(eps), axis=0) & use, 1.0, eps)
    eps_min = np.min(eps, axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.where(np.isfinite(eps), admit * (eps / eps_min) ** -WEIGHT_POWER, 0.0)
        # windows inconsistent with the most coherent one (beyond OUTLIER_SIGMAS random errors and the
        # tolerance) carry a bias of their own: they are left out, not averaged in (module docstring)
        # the reference: the most coherent window among those of comparable random error (least biased;
        # a few-segment window whose coherence is high by chance where its conditioning broke down does
        # not qualify: module docstring)
        eligible = (w > 0) & (eps <= REFERENCE_ERROR_RATIO * eps_min)
        ref = np.argmax(np.where(eligible, g2, -1.0), axis=0)[None]
        best_h = np.take_along_axis(gxy, ref, axis=0)[0]
        best_eps = np.take_along_axis(eps, ref, axis=0)[0]
        dev = np.abs(np.log(gxy / best_h))
        candidates = w
        limit = np.maximum(BIAS_TOLERANCE, OUTLIER_SIGMAS * np.hypot(eps, best_eps))
        x = np.clip(np.nan_to_num(dev / limit, nan=np.inf) - 1.0, 0.0, 1.0)  # 0 within the limit, 1 at twice it
        fade = 1.0 - x * x * (3.0 - 2.0 * x)  # faded out smoothly: no step where a window turns outlier
        consistent = np.where(w > 0, admit * fade, 0.0)
        w = w * fade
    w2 = w**2
    w2sum = np.sum(w2, axis=0)
    ref_xx = np.sum(w2 * gxx, axis=0) / w2sum
    ref_yy = np.sum(w2 * gyy, axis=0) / w2sum
    ref_xy = np.sum(w2 * gxy, axis=0) / w2sum
    ref_g2 = np.abs(ref_xy) ** 2 / (ref_xx * ref_yy)
    tiny = np.finfo(float).tiny
    sr = np.maximum(np.abs(ref_xy), tiny)
    sg = np.maximum(ref_g2, 1e-6)
    shape = ref_xx.shape
    n_win = gxx.shape[0]

    def flat(x: np.ndarray, per_window: bool) -> np.ndarray:
        x = np.broadcast_to(x, (n_win, *shape) if per_window else shape)
        return x.reshape(n_win, -1) if per_window else x.reshape(-1)

    spectra = np.stack([flat(x, True) for x in (gxx, gyy, gxy.real, gxy.imag, g2)])
    refs = np.stack([flat(x, False) for x in (ref_xx, ref_yy, sr, sg)])
    wf = flat(w, True)
    theta = np.stack([ref_xx.reshape(-1), ref_yy.reshape(-1), ref_xy.real.reshape(-1), ref_xy.imag.reshape(-1)])
    theta, iterations = _gauss_newton(theta, spectra, refs, wf)
    theta = theta.reshape(4, *shape)
    fitted = theta
    g2c = (theta[2] ** 2 + theta[3] ** 2) / (theta[0] * theta[1])
    a, b, c, d = theta
    g2c = np.clip(g2c, 0.0, 1.0)
    # the reported coherence: lifted to the most coherent consistent window (module docstring, "Coherence")
    lift = np.max(consistent * np.maximum(g2 - g2c, 0.0), axis=0)
    coh = np.clip(g2c + lift, 0.0, 1.0)
    level = np.sum(w2 * np.where(use, raw_xx, 0.0), axis=0) / w2sum  # Ḡ_xx: back to spectral units
    h_c = (c + 1j * d) / a
    gxy_c = h_c * level
    a = level
    with np.errstate(divide="ignore", invalid="ignore"):  # G_yy,c consistent with the reported γ²_c
        b = np.where(coh > 0, np.abs(gxy_c) ** 2 / (level * coh), b / theta[0] * level)
    best = np.argmax(w, axis=0)  # the window of largest weight dominates
    c_eps = np.asarray(c_epsilon, dtype=float)[best]
    dof = np.asarray(n_dof, dtype=float)[best]
    with np.errstate(divide="ignore"):
        err = c_eps * np.sqrt(1.0 - g2c) / (np.sqrt(g2c) * np.sqrt(2.0 * dof))
    return CompositeSpectra(
        H=readonly(h_c),
        Gxx=readonly(a),
        Gyy=readonly(b),
        Gxy=readonly(gxy_c),
        coherence=readonly(coh),
        random_error=readonly(err),
        weights=readonly(w),
        iterations=int(iterations),
        candidates=readonly(candidates),
        normalised=readonly(fitted),
    )


ADMISSION_RATIO = 1.5
"""A window joins gradually from its lowest usable frequency ω_low (2 cycles) to ``ADMISSION_RATIO · ω_low``
(3 cycles), smoothly in log ω, so that no step appears where it joins (:func:`composite_admitted`)."""


def admission(omega: FloatArray, lowest: FloatArray, ratio: float = ADMISSION_RATIO) -> FloatArray:
    """Admission S in [0, 1] of each window (n_windows, n_ω): a smoothstep in log ω.

    0 at and below the window's lowest usable frequency, 1 above ``ratio`` times it, ``3s² - 2s³``
    between (s the position in log ω).

    Examples
    --------
    >>> [round(float(v), 3) for v in admission(np.array([0.9, 1.0, 1.2247, 1.5, 2.0]), np.array([1.0]))[0]]
    [0.0, 0.0, 0.5, 1.0, 1.0]
    """
    omega = np.asarray(omega, dtype=float)
    lowest = np.asarray(lowest, dtype=float)
    s = np.clip(np.log(omega[None, :] / lowest[:, None]) / np.log(ratio), 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def composite_admitted(
    Gxx: FloatArray,
    Gyy: FloatArray,
    Gxy: ComplexArray,
    coherence: FloatArray,
    error: FloatArray,
    admit: FloatArray,
    *,
    c_epsilon: FloatArray,
    n_dof: FloatArray,
) -> CompositeSpectra:
    """The composite with windows that join gradually (admission ``admit`` in [0, 1], (n_windows, ..., n_ω)).

    The composite of all admitted windows at full weight, C, is corrected for each joining window i
    (0 < S_i < 1) by ``-(1 - S_i) (C - C_{-i})``, where C_{-i} leaves window i out: the result moves
    linearly with each window's admission from the composite without it to the composite with it.  A
    joining window is usually far more accurate than the others (its weight (ε_i/ε_min)^-4 is decades
    larger), so scaling its weight by S would hand the point over within one or two frequencies; the
    linear blend spreads the hand-over over the whole ramp.  Where window i is the only one admitted,
    it is used as it is.  C_{-i} is evaluated only at the points where window i joins.
    """
    a = np.broadcast_to(np.asarray(admit, dtype=float), np.shape(Gxx))
    use = a > 0
    full = composite(Gxx, Gyy, Gxy, coherence, error, use, c_epsilon=c_epsilon, n_dof=n_dof)
    fields = ("H", "Gxx", "Gyy", "coherence", "random_error", "normalised", "weights", "candidates")
    out = {f: np.array(getattr(full, f)) for f in fields}
    n_win = a.shape[0]
    flat_a = a.reshape(n_win, -1)
    flat_use = use.reshape(n_win, -1)
    xx, yy, g2, err = (
        np.broadcast_to(np.asarray(x, dtype=float), a.shape).reshape(n_win, -1) for x in (Gxx, Gyy, coherence, error)
    )
    xy = np.broadcast_to(np.asarray(Gxy, dtype=complex), a.shape).reshape(n_win, -1)
    iterations = full.iterations
    for i in range(n_win):  # the windows (a few), each vectorised over its joining points
        cols = (flat_a[i] > 0) & (flat_a[i] < 1) & np.any(np.delete(flat_use, i, axis=0), axis=0)
        if not np.any(cols):
            continue
        keep = flat_use[:, cols].copy()
        keep[i] = False
        sub = composite(
            xx[:, cols], yy[:, cols], xy[:, cols], g2[:, cols], err[:, cols], keep, c_epsilon=c_epsilon, n_dof=n_dof
        )
        iterations = max(iterations, sub.iterations)
        factor = 1.0 - flat_a[i, cols]
        for f in fields:
            whole = np.asarray(getattr(full, f))
            lead = whole.shape[: whole.ndim - a.ndim + 1]  # (4,) for normalised, (n_win,) for weights, ()
            target = out[f].reshape(lead + (-1,))
            target[..., cols] -= factor * (whole.reshape(lead + (-1,))[..., cols] - np.asarray(getattr(sub, f)))
            out[f] = target.reshape(whole.shape)
    H, gxx = out["H"], out["Gxx"]
    return CompositeSpectra(
        H=readonly(H),
        Gxx=readonly(gxx),
        Gyy=readonly(out["Gyy"]),
        Gxy=readonly(H * gxx),
        coherence=readonly(np.clip(out["coherence"], 0.0, 1.0)),
        random_error=readonly(out["random_error"]),
        weights=readonly(out["weights"]),
        iterations=iterations,
        candidates=readonly(out["candidates"]),
        normalised=readonly(out["normalised"]),
    )


BIAS_SIGMAS = 3.0
"""Disagreement between windows of comparable accuracy beyond this many combined random errors is a bias."""
COMPARABLE_WEIGHT = 0.5
"""Windows whose weight is at least this fraction of the largest at a point are of comparable accuracy."""
CORRECTION_SIGMAS = 2.0
"""A last leakage term larger than this many random errors (and than the tolerance) is not noise."""


def bias_flags(
    h_windows: ComplexArray,
    error: FloatArray,
    comp: CompositeSpectra,
    correction: FloatArray,
    uncovered: np.ndarray,
) -> np.ndarray:
    """Points of the composite whose bias is known or suspected to exceed their random error.

    A point (…, n_ω) is flagged when any of these holds (docs/conventions.md):

    (a) ``uncovered``: it lies below the lowest usable frequency (2 cycles) of every window;
    (b) two windows of comparable accuracy (weight, before outliers are left out, ≥
        :data:`COMPARABLE_WEIGHT` of the largest) differ by more than :data:`BIAS_TOLERANCE` and by
        more than :data:`BIAS_SIGMAS` times their combined random error ``√(ε_i² + ε_k²)``, measured
        as ``|ln(H_i/H_k)|`` (log magnitude and phase);
    (c) the last leakage term of the windows that make the point (``correction``, the weight-averaged
        ``|ln(H^(k)/H^(k-1))|`` of each window's order-k leakage correction) exceeds
        :data:`BIAS_TOLERANCE` and :data:`CORRECTION_SIGMAS` times the composite random error: the
        correction series has not converged there, so its remainder cannot be bounded.  Windows without
        a leakage correction do not enter (c).

    Parameters
    ----------
    h_windows : ComplexArray
        Each window's response (n_windows, ..., n_ω).
    error : FloatArray
        Each window's random error ε_i, same shape.
    comp : CompositeSpectra
        The composite (its weights and random error).
    correction : FloatArray
        ``|ln(H^(k)/H^(k-1))|`` of each window, same shape; NaN for windows without leakage regressors.
    uncovered : numpy.ndarray
        Bool (n_ω,): below every window's lowest usable frequency.

    Returns
    -------
    numpy.ndarray
        Bool, shape of ``comp.H``.
    """
    w = np.asarray(comp.weights)
    cand = np.asarray(comp.candidates)  # before the composite left inconsistent windows out
    comparable = (cand > 0) & (cand >= COMPARABLE_WEIGHT * np.max(cand, axis=0))
    h = np.asarray(h_windows, dtype=complex)
    eps = np.nan_to_num(np.asarray(error, dtype=float), nan=np.inf, posinf=np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        lnh = np.log(np.where(comparable, h, np.nan))
        spread = np.zeros(comp.H.shape, dtype=bool)
        n_win = h.shape[0]
        for a in range(n_win):  # pairs of windows (a few), each vectorised over pairs and frequencies
            for b in range(a + 1, n_win):
                d = np.abs(lnh[a] - lnh[b])
                limit = np.maximum(BIAS_TOLERANCE, BIAS_SIGMAS * np.hypot(eps[a], eps[b]))
                spread |= comparable[a] & comparable[b] & (d > limit)
        corr = np.asarray(correction, dtype=float)
        has = np.isfinite(corr) & (w > 0)
        wsum = np.sum(np.where(has, w, 0.0), axis=0)
        mean_corr = np.sum(np.where(has, w * np.nan_to_num(corr), 0.0), axis=0) / wsum
        eps_c = np.nan_to_num(np.asarray(comp.random_error, dtype=float), nan=np.inf)
        unconverged = (wsum > 0) & (mean_corr > np.maximum(BIAS_TOLERANCE, CORRECTION_SIGMAS * eps_c))
    return np.broadcast_to(np.asarray(uncovered, dtype=bool), comp.H.shape) | spread | unconverged
