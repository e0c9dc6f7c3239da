"""The coupled check: every loop closed on the full model (docs/control.md §7).

* closed-loop eigenvalues (z) of the sampled plant with all its delays and every axis's controller;
* loop-at-a-time margins (each actuator broken, the others closed);
* the simultaneous disk margin at the actuators: ``α = 1/max_ω μ(S − I/2)``, ``S = (I + L)⁻¹``, with μ
  for diagonal complex perturbations bounded above by ``σ̄(D M D⁻¹)`` at Osborne-balanced scalings D
  (so the reported α is a guaranteed lower bound; python-control's ``disk_margins`` computes the same
  bound with SLICOT's ab13md when slycot is installed);
* the attitude-command responses with everything closed: the off-axis ratio |θ/φ_cmd| / |φ/φ_cmd| at
  the roll crossover (and pitch into roll), the rotor's roll–pitch cross-coupling seen by the pilot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._threads import single_threaded
from .._typing import ComplexArray, FloatArray
from .discrete import z_of
from .evaluate import Evaluation, PlantResponses, controller_matrix, evaluate
from .plant import AXES, DiscretePlant
from .targets import ControllerSet

__all__ = ["CoupledCheck", "coupled_check", "structured_upper_bound", "attitude_command_response"]


def structured_upper_bound(M: ComplexArray, iterations: int = 30) -> FloatArray:
    """``σ̄(D M D⁻¹)`` with D from Osborne balancing of |M| (an upper bound of μ for diagonal complex Δ),
    for one matrix (n, n) or a stack (n_w, n, n); never above σ̄(M)."""
    M = np.asarray(M, dtype=complex)
    stack = M if M.ndim == 3 else M[None]
    n = stack.shape[-1]
    A = np.abs(stack)
    off = ~np.eye(n, dtype=bool)
    d = np.ones(stack.shape[:2])
    for _ in range(iterations):
        for i in range(n):
            ratio_row = A[:, i, :] * d[:, i:i + 1] / d  # a_ij d_i / d_j
            ratio_col = A[:, :, i] * d / d[:, i:i + 1]  # a_ji d_j / d_i
            row = np.sum(np.where(off[i][None, :], ratio_row, 0.0), axis=1)
            col = np.sum(np.where(off[i][None, :], ratio_col, 0.0), axis=1)
            ok = (row > 0) & (col > 0)
            d[ok, i] *= np.sqrt(np.sqrt(col[ok] / row[ok]))
    scaled = stack * d[:, :, None] / d[:, None, :]
    bound = np.minimum(np.linalg.norm(scaled, 2, axis=(1, 2)), np.linalg.norm(stack, 2, axis=(1, 2)))
    return bound if M.ndim == 3 else bound[0]


def attitude_command_response(controller: ControllerSet, responses: PlantResponses,
                              omega: FloatArray) -> ComplexArray:
    """``y/r`` (n_signals, n_axes, n_omega): each axis's attitude command to every measured signal."""
    G = responses.at(omega)
    K = controller_matrix(controller, responses, omega)
    z = z_of(omega, controller.dt)
    axes = [a for a in AXES if a.name in controller.gains]
    Kref = np.zeros((len(responses.inputs), len(axes), omega.size), dtype=complex)
    for c, ax in enumerate(axes):
        _, ka = controller.axis_responses(ax.name, z)
        Kref[responses.inputs.index(ax.input), c] = -ka  # u = K_att (φ − φ_cmd)
    GK = np.einsum("siw,ijw->wsj", G, K)  # frequency first: one batched solve over every frequency
    n = GK.shape[1]
    rhs = np.einsum("siw,ijw->wsj", G, Kref)
    return np.moveaxis(np.linalg.solve(np.eye(n)[None] - GK, rhs), 0, -1)


@dataclass(frozen=True)
class CoupledCheck:
    """All loops closed: eigenvalues, per-axis margins, the simultaneous disk margin, cross-coupling."""

    evaluation: Evaluation
    simultaneous_disk_margin: float
    simultaneous_disk_frequency: float
    cross_coupling: dict[str, float]

    @property
    def stable(self) -> bool:
        return self.evaluation.stable

    def to_dict(self) -> dict[str, object]:
        lam = self.evaluation.eigenvalues
        return {"stable": self.stable, "spectral_radius": self.evaluation.spectral_radius,
                "eigenvalues_z_largest": [complex(v) for v in lam[:12]],
                "axes": {a: e.to_dict() for a, e in self.evaluation.axes.items()},
                "simultaneous_disk_margin": self.simultaneous_disk_margin,
                "simultaneous_disk_frequency_rad_s": self.simultaneous_disk_frequency,
                "cross_coupling": self.cross_coupling}


@single_threaded
def coupled_check(plant: DiscretePlant, controller: ControllerSet, omega: FloatArray) -> CoupledCheck:
    """Close every loop of ``controller`` on ``plant`` and check the whole (refined margins)."""
    axes = [a for a in AXES if a.name in controller.gains]
    signals = [a.rate for a in axes] + [a.attitude for a in axes]
    responses = PlantResponses(plant, omega, signals, [a.input for a in axes])
    ev = evaluate(plant, controller, omega, responses=responses)
    K = controller_matrix(controller, responses, omega)
    L = -np.einsum("isw,sjw->ijw", K, responses.G)
    n = L.shape[0]
    S = np.linalg.inv(np.eye(n)[None] + np.moveaxis(L, -1, 0)).astype(complex)
    mus = structured_upper_bound(S - 0.5 * np.eye(n)[None])
    k = int(np.argmax(mus))
    cross: dict[str, float] = {}
    names = [a.name for a in axes]
    if "roll" in names and "pitch" in names:
        T = attitude_command_response(controller, responses, omega)
        for on, off in (("roll", "pitch"), ("pitch", "roll")):
            wc = ev.axes[on].coupled.crossover
            if not math.isfinite(wc):
                continue
            i_on = responses.signals.index(next(a.attitude for a in axes if a.name == on))
            i_off = responses.signals.index(next(a.attitude for a in axes if a.name == off))
            c = names.index(on)
            j = int(np.argmin(np.abs(np.log(omega / wc))))
            cross[f"{off}/{on} command at the {on} crossover"] = float(abs(T[i_off, c, j]) / abs(T[i_on, c, j]))
    return CoupledCheck(ev, float(1.0 / mus[k]), float(omega[k]), cross)
