"""Controllers around a sampled plant: broken loops, MIMO loops and closed-loop eigenvalues.

A controller is a set of :class:`Block` s, each a discrete transfer function from one measured signal
(a rate or an attitude) to one actuator input, summed at the input: ``u_j = Σ K_js(z) y_s``.  With
the rate loop of an axis, ``K = −C_fb H_g`` (ArduPilot) and with its attitude loop ``K = −ANG_P F_T (C_fb
+ C_ff)`` (:mod:`.ardupilot`, :mod:`.px4`).  Broken at the actuator (negative-feedback convention),
the loop is ``L = −Σ_s K_js G_sj`` for one input, ``L = −K G`` for several; the loop at one input
with the others closed is ``L_jj − L_jo (I + L_oo)⁻¹ L_oj`` (loop-at-a-time).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .._typing import ComplexArray, FloatArray
from ..errors import ArgumentError
from .discrete import DiscreteTF, z_of
from .plant import DiscretePlant

__all__ = ["Block", "Realised", "siso_loop", "mimo_loop", "loop_at_a_time", "closed_loop_matrix", "closed_loop_eigenvalues",
           "is_stable", "STABILITY_TOLERANCE"]

STABILITY_TOLERANCE = 1e-9
"""A closed loop is stable when every eigenvalue has |z| < 1 − this (a neutral mode is not stable)."""


@dataclass(frozen=True)
class Block:
    """``u[input] += tf(z) · y[signal]``."""

    input: str
    signal: str
    tf: DiscreteTF


def _check(plant: DiscretePlant, blocks: Sequence[Block]) -> None:
    for b in blocks:
        if abs(b.tf.dt - plant.dt) > 1e-12 * plant.dt:
            raise ArgumentError(f"block {b.signal}->{b.input} runs at {b.tf.dt} s, the plant is sampled at {plant.dt} s")


def siso_loop(plant: DiscretePlant, blocks: Sequence[Block], input: str) -> Callable[[FloatArray], ComplexArray]:
    """The loop broken at ``input``, only the blocks acting on it closed: ``L = −Σ K_s G_s,input``."""
    _check(plant, blocks)
    mine = [b for b in blocks if b.input == input]
    if not mine:
        raise ArgumentError(f"no controller block acts on input {input!r}")
    signals = sorted({b.signal for b in mine})

    def loop(omega: FloatArray) -> ComplexArray:
        omega = np.asarray(omega, dtype=float)
        G = plant.response(omega, signals, [input])[:, 0, :]
        z = z_of(omega, plant.dt)
        total = np.zeros(omega.size, dtype=complex)
        for b in mine:
            total += b.tf(z) * G[signals.index(b.signal)]
        return -total

    return loop


def mimo_loop(plant: DiscretePlant, blocks: Sequence[Block], inputs: Sequence[str]) -> Callable[[FloatArray],
                                                                                                 ComplexArray]:
    """``L(ω) = −K G`` broken at every input in ``inputs``, shape (n_in, n_in, n_omega)."""
    _check(plant, blocks)
    signals = sorted({b.signal for b in blocks})
    inputs = list(inputs)

    def loop(omega: FloatArray) -> ComplexArray:
        omega = np.asarray(omega, dtype=float)
        z = z_of(omega, plant.dt)
        G = plant.response(omega, signals, inputs)  # (n_sig, n_in, n_w)
        K = np.zeros((len(inputs), len(signals), omega.size), dtype=complex)
        for b in blocks:
            if b.input in inputs:
                K[inputs.index(b.input), signals.index(b.signal)] += b.tf(z)
        return -np.einsum("isw,sjw->ijw", K, G)

    return loop


def loop_at_a_time(L: ComplexArray, j: int) -> ComplexArray:
    """The loop at input ``j`` with the others closed, from ``L`` (n, n, n_omega)."""
    n = L.shape[0]
    others = [i for i in range(n) if i != j]
    if not others:
        return L[j, j]
    if len(others) == 1:  # 1 + L_oo is a number per frequency
        o = others[0]
        return L[j, j] - L[j, o] * L[o, j] / (1.0 + L[o, o])
    if len(others) == 2:  # (I + L_oo)⁻¹ in closed form: a batched LAPACK solve of 2x2 systems costs 10x more
        a, b = others
        m11, m12, m21, m22 = 1.0 + L[a, a], L[a, b], L[b, a], 1.0 + L[b, b]
        det = m11 * m22 - m12 * m21
        x1 = (m22 * L[a, j] - m12 * L[b, j]) / det
        x2 = (m11 * L[b, j] - m21 * L[a, j]) / det
        return L[j, j] - (L[j, a] * x1 + L[j, b] * x2)
    Loo = np.moveaxis(L[np.ix_(others, others)], -1, 0)
    Ljo = np.moveaxis(L[j, others], -1, 0)  # (n_w, n-1)
    Loj = np.moveaxis(L[others, j], -1, 0)
    eye = np.eye(len(others))
    x = np.linalg.solve(eye[None] + Loo, Loj[..., None])[..., 0]
    return L[j, j] - np.einsum("wk,wk->w", Ljo, x)


@dataclass(frozen=True)
class Realised:
    """One axis controller as a state space: ``u[input] = (A, B, C, D)`` driven by ``signals``."""

    input: str
    signals: tuple[str, ...]
    ss: tuple[FloatArray, FloatArray, FloatArray, FloatArray]


def closed_loop_matrix(plant: DiscretePlant, controllers: Sequence[Realised]) -> FloatArray:
    """The closed-loop state matrix of the sampled plant (with its delay lines) and every controller."""
    inputs = sorted({c.input for c in controllers}, key=plant.inputs.index)
    A, B, _ = plant.state_space(inputs)
    n = A.shape[0]
    nk = sum(c.ss[0].shape[0] for c in controllers)
    M = np.zeros((n + nk, n + nk))
    M[:n, :n] = A
    pos = n
    for c in controllers:
        Ak, Bk, Ck, Dk = c.ss
        rows = plant.state_rows(list(c.signals), n)  # y = rows · x
        col = B[:, inputs.index(c.input)][:, None]  # x⁺ += col · u
        k = Ak.shape[0]
        M[:n, :n] += col @ (Dk @ rows)
        if k:
            M[:n, pos:pos + k] += col @ Ck
            M[pos:pos + k, pos:pos + k] = Ak
            M[pos:pos + k, :n] = Bk @ rows
        pos += k
    return M


def closed_loop_eigenvalues(plant: DiscretePlant, controllers: Sequence[Realised]) -> ComplexArray:
    """Eigenvalues (in z) of :func:`closed_loop_matrix`, largest |z| first."""
    lam = np.linalg.eigvals(closed_loop_matrix(plant, controllers)).astype(complex)
    return lam[np.argsort(-np.abs(lam), kind="stable")]


def is_stable(eigenvalues: ComplexArray) -> bool:
    """Every |z| < 1 − :data:`STABILITY_TOLERANCE`."""
    return bool(np.all(np.abs(eigenvalues) < 1.0 - STABILITY_TOLERANCE))
