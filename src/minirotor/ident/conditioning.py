"""Multi-input conditioning (MISOSA, docs/method.md §3): responses free of correlated-input bias.

With inputs x (n_i) and outputs y (n_o), at every frequency at once:

* MIMO response ``H = G_xx⁻¹ G_xy`` (one batched solve, no explicit inverse used for H);
* conditioned spectra of input i and output j on the other inputs ("rest"), by the Schur complement:
  ``G_ii·rest = 1/[G_xx⁻¹]_ii``, ``G_iy·rest = H_iy G_ii·rest``,
  ``G_yy·rest = G_yy·x + |G_iy·rest|²/G_ii·rest`` with the residual ``G_yy·x = G_yy - G_yx G_xx⁻¹ G_xy``;
  this equals partitioning the joint matrix of [y, x_i | rest] (checked in the tests);
* partial coherence ``γ²_iy·rest = |G_iy·rest|²/(G_ii·rest G_yy·rest)``;
* multiple coherence of each input with the others, ``γ²_i:rest = 1 - G_ii·rest/G_ii``, which drives
  the :class:`~minirotor.errors.PoorConditioningWarning`.

With one input the conditioned quantities are the ordinary ones.

When the spectra hold leakage regressors (:mod:`minirotor.ident.spectra`, ``leakage_order > 0``), they
join the conditioning set: each output is conditioned on all inputs *and* on the derivative-taper
transforms of the inputs, which removes the sweep's leakage and each segment's free response to that
order; ``n_conditioning`` counts them (q = n_in - 1 + n_leakage), so the random error's degrees of
freedom ``n_d - q`` account for them.  The multiple coherence that drives the warning is that of each
input with the other *inputs* only.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._typing import ComplexArray, FloatArray, readonly
from ..errors import EstimationError, PoorConditioningWarning
from .spectra import SpectralMatrix

__all__ = ["ConditionedSpectra", "condition", "INPUT_COHERENCE_LIMIT", "INPUT_COHERENCE_FRACTION"]

INPUT_COHERENCE_LIMIT = 0.9
"""Multiple coherence of an input with the others above which it cannot be separated reliably.

docs/method.md §3 suggests warning above "about 0.5–0.7" and marks the threshold [U]; simulated
piloted sweeps with off-axis feedback reach 0.5–0.7 over wide bands and still condition to within
1 dB (tests/ident/test_frespid.py), so the warning is reserved for near-singular G_xx.
"""
INPUT_COHERENCE_FRACTION = 0.1
"""Warn when an input exceeds :data:`INPUT_COHERENCE_LIMIT` on more than this fraction of the band."""


@dataclass(frozen=True, slots=True)
class ConditionedSpectra:
    """Conditioned (partial) spectra of every output/input pair for one window.

    Shapes: ``(n_out, n_in, n_ω)`` unless stated; pair (j, i) is output j conditioned with input i on
    all other inputs.

    Attributes
    ----------
    H : ComplexArray
        Conditioned response ``G_iy·rest/G_ii·rest`` (= the element of G_xx⁻¹G_xy).
    Gxx : FloatArray
        ``G_ii·rest`` broadcast to (n_out, n_in, n_ω).
    Gyy : FloatArray
        ``G_yy·rest``.
    Gxy : ComplexArray
        ``G_iy·rest``.
    coherence : FloatArray
        Partial coherence γ²_iy·rest.
    input_coherence : FloatArray
        Multiple coherence of each input with the other inputs (n_in, n_ω).
    H_lower : ComplexArray or None
        With leakage regressors of order k ≥ 1: the response conditioned on the regressors up to order
        k - 1 only (the change ``H/H_lower`` is the size of the last leakage term); None otherwise.
    n_conditioning : int
        Number of conditioning regressors q = n_in - 1 + n_leakage.
    """

    H: ComplexArray
    Gxx: FloatArray
    Gyy: FloatArray
    Gxy: ComplexArray
    coherence: FloatArray
    input_coherence: FloatArray
    n_conditioning: int
    H_lower: ComplexArray | None = None


def condition(
    spectra: SpectralMatrix,
    inputs: Sequence[str],
    outputs: Sequence[str],
    *,
    warn: bool = True,
) -> ConditionedSpectra:
    """Condition every output on all inputs at once (MISOSA, docs/method.md §3).

    Parameters
    ----------
    spectra : SpectralMatrix
        Spectra of one window holding the input and output channels.
    inputs, outputs : Sequence[str]
        Channel names.
    warn : bool
        Emit :class:`PoorConditioningWarning` when an input's multiple coherence with the others
        exceeds :data:`INPUT_COHERENCE_LIMIT` on more than :data:`INPUT_COHERENCE_FRACTION` of the band.

    Raises
    ------
    EstimationError
        If G_xx is singular at some frequency (e.g. two identical inputs, or an input without power).
    """
    n_in = len(inputs)
    ii = spectra.index(list(inputs) + list(spectra.leakage_channels))
    oo = spectra.index(outputs)
    G = spectra.G
    gxx = np.transpose(G[np.ix_(ii, ii)], (2, 0, 1))  # (n_w, n_in, n_in)
    gxy = np.transpose(G[np.ix_(ii, oo)], (2, 0, 1))  # (n_w, n_in, n_out)
    gii = np.real(np.einsum("kii->ki", gxx))  # (n_w, n_in)
    if np.any(gii <= 0):
        bad = spectra.channels[ii[int(np.argwhere(gii <= 0)[0, 1])]]
        raise EstimationError(f"input {bad!r} has no spectral power in the band: it carries no excitation")
    # Solve on the normalised matrix (unit diagonal): same solution, conditioning independent of units.
    scale = 1.0 / np.sqrt(gii)
    a = gxx * scale[:, :, None] * scale[:, None, :]
    n_reg = len(ii)
    rhs = np.concatenate([gxy * scale[:, :, None], np.broadcast_to(np.eye(n_reg), a.shape)], axis=2)
    cond = np.linalg.cond(a)
    if not np.all(np.isfinite(cond)) or np.max(cond) > 1e12:
        k = int(np.nanargmax(np.where(np.isfinite(cond), cond, np.inf)))
        raise EstimationError(
            f"input spectral matrix of {list(inputs)} is singular at omega={spectra.omega[k]:.4g} rad/s "
            f"(condition number {cond[k]:.3g}): the inputs are linearly dependent"
        )
    sol = np.linalg.solve(a, rhs)
    h_lower = None
    if n_reg > n_in:  # one leakage order fewer: the leading block of regressors
        n_sub = n_reg - n_in
        low = np.linalg.solve(a[:, :n_sub, :n_sub], gxy[:, :n_sub] * scale[:, :n_sub, None])
        h_lower = low[:, :n_in] * scale[:, :n_in, None]
    h = sol[:, :, : len(oo)] * scale[:, :, None]  # (n_w, n_in, n_out) = G_xx⁻¹ G_xy
    inv_diag = np.real(np.einsum("kii->ki", sol[:, :, len(oo):])) * scale**2  # [G_xx⁻¹]_ii
    gii_rest = 1.0 / inv_diag  # (n_w, n_in)
    gyy = np.real(np.einsum("jjk->jk", G[np.ix_(oo, oo)])).T  # (n_w, n_out)
    gyy_all = gyy - np.real(np.einsum("kij,kij->kj", np.conj(gxy), h))  # G_yy·x, residual
    giy_rest = h * gii_rest[:, :, None]
    gyy_rest = gyy_all[:, None, :] + np.abs(giy_rest) ** 2 / gii_rest[:, :, None]
    partial = np.abs(giy_rest) ** 2 / (gii_rest[:, :, None] * gyy_rest)
    if n_reg > n_in:  # multiple coherence among the inputs only (the leakage regressors excluded)
        inv_in = np.real(np.einsum("kii->ki", np.linalg.inv(a[:, :n_in, :n_in])))
        input_coh = np.clip(1.0 - 1.0 / inv_in, 0.0, 1.0)
    else:
        input_coh = np.clip(1.0 - gii_rest / gii, 0.0, 1.0)  # multiple coherence of x_i with the rest
    h, gii_rest, gii, giy_rest, gyy_rest, partial = (
        h[:, :n_in], gii_rest[:, :n_in], gii[:, :n_in], giy_rest[:, :n_in], gyy_rest[:, :n_in], partial[:, :n_in])

    if warn and n_in > 1:
        frac = np.mean(input_coh > INPUT_COHERENCE_LIMIT, axis=0)
        correlated = np.flatnonzero(frac > INPUT_COHERENCE_FRACTION)
        if correlated.size:
            which = ", ".join(f"{inputs[i]!r} on {100 * frac[i]:.0f} %" for i in correlated.tolist())
            warnings.warn(
                f"inputs correlated with the other inputs (multiple coherence > {INPUT_COHERENCE_LIMIT}): "
                f"{which} of the band for the {spectra.window:.3g} s window; their conditioned responses "
                "are unreliable there",
                PoorConditioningWarning,
                stacklevel=2,
            )

    def pair(x: np.ndarray) -> np.ndarray:  # (n_w, n_in, n_out) -> (n_out, n_in, n_w)
        return np.ascontiguousarray(np.transpose(x, (2, 1, 0)))

    return ConditionedSpectra(
        H=readonly(pair(h)),
        Gxx=readonly(np.broadcast_to(gii_rest.T[None, :, :], (len(oo), n_in, gii.shape[0]))),
        Gyy=readonly(pair(gyy_rest)),
        Gxy=readonly(pair(giy_rest)),
        coherence=readonly(np.clip(pair(partial), 0.0, 1.0)),
        input_coherence=readonly(input_coh.T),
        n_conditioning=n_reg - 1,
        H_lower=None if h_lower is None else readonly(pair(h_lower)),
    )
