"""The plant the controller sees: the model sampled at the loop rate, with its delays and hold.

The controller runs at ``T = 1/loop rate``; its output is held for one period (zero-order hold) and
reaches the vehicle after each input's delay ``τ_j``.  Sampled exactly (docs/control.md §4):
with ``τ_j = k_j T + ε_j`` (``0 ≤ ε_j < T``),

``x[n+1] = Φ x[n] + Γ₀_j u_j[n − k_j] + Γ₁_j u_j[n − k_j − 1]``, ``Φ = e^{AT}``,
``Γ₀ = ∫₀^{T−ε} e^{Aσ}dσ b``, ``Γ₁ = e^{A(T−ε)} ∫₀^ε e^{Aσ}dσ b``,

so the discrete plant is ``G(z) = C (zI − Φ)⁻¹ (Γ₀ z^{−k} + Γ₁ z^{−k−1})``, exact at the samples; the
loop's margins and closed-loop eigenvalues are those of this sampled-data system.  An identified
equivalent delay was fitted to logged commands, which already carry the hold's half period: with
``delay_includes_hold`` the hold's T/2 is taken out of each delay (floored at 0) before sampling,
so it is not counted twice.

Attitudes the firmware measures (φ, θ, ψ) are added as integrals of p, q, r when the model lacks them
(ψ̇ = r about hover: the 13-state model of Fig. 4 has no heading).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from .._typing import ComplexArray, FloatArray
from ..errors import ArgumentError, ModelError
from ..model.linear import LinearModel
from .discrete import z_of

__all__ = ["AXES", "Axis", "DiscretePlant", "sampled_plant", "with_attitudes"]


@dataclass(frozen=True)
class Axis:
    """One controlled axis: its name, rate, attitude and actuator input."""

    name: str
    rate: str
    attitude: str
    input: str


AXES: tuple[Axis, ...] = (Axis("roll", "p", "phi", "lat"), Axis("pitch", "q", "theta", "lon"),
                          Axis("yaw", "r", "psi", "ped"))
"""Roll, pitch and yaw: the rate loops of AC_AttitudeControl_Heli / PX4 and their attitude loops."""


def with_attitudes(model: LinearModel) -> LinearModel:
    """The model with φ, θ, ψ added as states and outputs (φ̇ = p, θ̇ = q, ψ̇ = r) where it lacks them."""
    add = [(ax.attitude, ax.rate) for ax in AXES if ax.attitude not in model.states and ax.attitude not in
           model.outputs and (ax.rate in model.states or ax.rate in model.outputs)]
    if not add:
        return model
    A, B, C, D = (np.asarray(x) for x in (model.A, model.B, model.C, model.D))
    nx = A.shape[0]
    na = len(add)
    rows_a, rows_b = [], []
    for _, rate in add:  # the rate as a row of (C, D) (a state is its own output when not an output)
        if rate in model.outputs:
            i = model.outputs.index(rate)
            rows_a.append(C[i])
            rows_b.append(D[i])
        else:
            e = np.zeros(nx)
            e[model.states.index(rate)] = 1.0
            rows_a.append(e)
            rows_b.append(np.zeros(B.shape[1]))
    A2 = np.block([[A, np.zeros((nx, na))], [np.array(rows_a), np.zeros((na, na))]])
    if np.any(np.array(rows_b)):
        raise ModelError(f"the rates {[r for _, r in add]} have a direct feed-through from the inputs; an attitude "
                         "cannot be integrated from them")
    B2 = np.vstack([B, np.zeros((na, B.shape[1]))])
    C2 = np.block([[C, np.zeros((C.shape[0], na))], [np.zeros((na, nx)), np.eye(na)]])
    D2 = np.vstack([D, np.zeros((na, B.shape[1]))])
    names = tuple(a for a, _ in add)
    return LinearModel(A2, B2, C2, D2, (*model.states, *names), model.inputs, (*model.outputs, *names),
                       model.delays, model.name)


@dataclass(frozen=True)
class DiscretePlant:
    """A model sampled at period ``dt`` with zero-order hold and per-input delays.

    Attributes
    ----------
    model : LinearModel
        The continuous model (attitudes added), inputs scaled to the controller's normalised output
        by ``mixer_gain`` [model input per unit output].
    dt : float
        Loop period [s].
    delays : tuple[float, ...]
        The delays sampled [s], per input (after removing the hold's T/2 when it was included).
    """

    model: LinearModel
    dt: float
    delays: tuple[float, ...]
    phi: FloatArray
    gamma0: FloatArray
    gamma1: FloatArray
    shifts: tuple[int, ...]
    delay_includes_hold: bool
    mixer_gain: tuple[float, ...]
    _modal: tuple[ComplexArray, ComplexArray, ComplexArray] | None = field(repr=False, compare=False, default=None)
    _prepared: dict = field(repr=False, compare=False, default_factory=dict)

    @property
    def inputs(self) -> tuple[str, ...]:
        return self.model.inputs

    def signal_row(self, name: str) -> FloatArray:
        """The row of C for a measured signal (an output, or a state that is not an output)."""
        m = self.model
        if name in m.outputs:
            i = m.outputs.index(name)
            if np.any(m.D[i]):
                raise ModelError(f"output {name!r} has a direct feed-through from the inputs; a rate or attitude "
                                 "measured at the samples must not")
            return np.asarray(m.C[i])
        if name in m.states:
            row = np.zeros(len(m.states))
            row[m.states.index(name)] = 1.0
            return row
        raise ModelError(f"signal {name!r} is neither an output nor a state of the model "
                         f"(outputs {m.outputs}, states {m.states})")

    def response(self, omega: FloatArray, signals: Sequence[str], inputs: Sequence[str]) -> ComplexArray:
        """``G(e^{jωT})`` from each input to each signal, shape (n_signals, n_inputs, n_omega)."""
        z = z_of(omega, self.dt)
        C, idx, cv, drives = self._prepare(tuple(signals), tuple(inputs))
        nx = self.phi.shape[0]
        out = np.empty((len(signals), len(idx), z.size), dtype=complex)
        if self._modal is not None:
            lam = self._modal[0]
            for col, j in enumerate(idx):
                d0, d1 = drives[col]
                drive = d0[None, :] + d1[None, :] / z[:, None]
                res = drive / (z[:, None] - lam[None, :])  # (n_w, nx)
                out[:, col, :] = (cv @ res.T) * z[None, :] ** (-self.shifts[j])
        else:
            X = np.linalg.solve(z[:, None, None] * np.eye(nx) - self.phi,
                                np.broadcast_to(np.eye(nx), (z.size, nx, nx)))
            for col, j in enumerate(idx):
                drive = self.gamma0[:, j][None, :] + self.gamma1[:, j][None, :] / z[:, None]
                out[:, col, :] = np.einsum("sx,wxy,wy->sw", C, X, drive) * z[None, :] ** (-self.shifts[j])
        return out

    def _prepare(self, signals: tuple[str, ...], inputs: tuple[str, ...]) -> tuple:
        """``C``, the input columns and, in modal form, ``C V`` and ``V⁻¹ Γ₀,₁`` per input: the parts of
        :meth:`response` that do not depend on frequency, computed once per (signals, inputs)."""
        key = (signals, inputs)
        hit = self._prepared.get(key)
        if hit is None:
            C = np.array([self.signal_row(s) for s in signals])
            idx = [self._input(u) for u in inputs]
            cv, drives = None, []
            if self._modal is not None:
                _, V, Vinv = self._modal
                cv = C @ V  # (n_sig, nx)
                drives = [(Vinv @ self.gamma0[:, j], Vinv @ self.gamma1[:, j]) for j in idx]
            hit = self._prepared[key] = (C, idx, cv, drives)
        return hit

    def _input(self, name: str) -> int:
        if name not in self.model.inputs:
            raise ModelError(f"input {name!r} is not an input of the model {self.model.inputs}")
        return self.model.inputs.index(name)

    def state_space(self, inputs: Sequence[str]) -> tuple[FloatArray, FloatArray, list[str]]:
        """``(Φ_aug, Γ_aug, state names)`` with a delay line of ``k_j + 1`` samples per input.

        ``x_aug = [x; u_j[n−1] … u_j[n−k_j−1] per input]``; measured signals are ``C x`` (no feed-through).
        """
        idx = [self._input(u) for u in inputs]
        nx = self.phi.shape[0]
        lines = [self.shifts[j] + 1 for j in idx]
        n = nx + sum(lines)
        A = np.zeros((n, n))
        B = np.zeros((n, len(idx)))
        A[:nx, :nx] = self.phi
        names = list(self.model.states)
        pos = nx
        for col, (j, length) in enumerate(zip(idx, lines, strict=True)):
            # line[0] = u[n−1], …, line[length−1] = u[n−length]; u[n−k] is line[k−1] (k ≥ 1) or u[n] itself
            k = self.shifts[j]
            if k == 0:
                B[:nx, col] += self.gamma0[:, j]
            else:
                A[:nx, pos + k - 1] += self.gamma0[:, j]
            A[:nx, pos + k] += self.gamma1[:, j]
            B[pos, col] = 1.0
            for m in range(1, length):
                A[pos + m, pos + m - 1] = 1.0
            names += [f"{self.model.inputs[j]}[n-{m + 1}]" for m in range(length)]
            pos += length
        return A, B, names

    def state_rows(self, signals: Sequence[str], n_total: int) -> FloatArray:
        """Rows selecting ``signals`` from the augmented state of :meth:`state_space`."""
        rows = np.zeros((len(signals), n_total))
        for i, s in enumerate(signals):
            rows[i, : self.phi.shape[0]] = self.signal_row(s)
        return rows


def sampled_plant(model: LinearModel, loop_rate_hz: float, *, mixer_gain: float | Mapping[str, float],
                  delay_includes_hold: bool = False) -> DiscretePlant:
    """Sample ``model`` at ``loop_rate_hz`` with its delays (see the module notes).

    ``mixer_gain`` is the model's input per unit of the controller's normalised output (one number
    for every input, or per input name); it is required: inputs in fractions of full deflection of
    another convention are not the firmware's ±1 (docs/control.md §1).
    """
    if not (loop_rate_hz > 0 and math.isfinite(loop_rate_hz)):
        raise ArgumentError(f"loop rate {loop_rate_hz!r} Hz; expected a positive number (SCHED_LOOP_RATE)")
    gains = _mixer_gains(model, mixer_gain)
    model = with_attitudes(model)
    dt = 1.0 / loop_rate_hz
    A = np.asarray(model.A)
    B = np.asarray(model.B) * np.asarray(gains)[None, :]
    nx, nu = B.shape
    delays = tuple(max(0.0, t - dt / 2.0) if delay_includes_hold else t for t in model.delays)
    phi = scipy.linalg.expm(A * dt)
    g0 = np.zeros((nx, nu))
    g1 = np.zeros((nx, nu))
    shifts = []
    for j, tau in enumerate(delays):
        k = int(math.floor(tau / dt + 1e-9))
        eps = tau - k * dt
        if eps < 1e-9 * dt:
            eps = 0.0
        big = np.zeros((nx + 1, nx + 1))
        big[:nx, :nx] = A
        big[:nx, nx] = B[:, j]
        e_short = scipy.linalg.expm(big * (dt - eps))
        g0[:, j] = e_short[:nx, nx]
        if eps > 0.0:
            g1[:, j] = e_short[:nx, :nx] @ scipy.linalg.expm(big * eps)[:nx, nx]
        shifts.append(k)
    scaled = LinearModel(A, B, model.C, np.asarray(model.D) * np.asarray(gains)[None, :], model.states,
                         model.inputs, model.outputs, model.delays, model.name)
    lam, V = np.linalg.eig(phi)
    cond = np.linalg.cond(V)
    modal = (lam, V, np.linalg.inv(V)) if np.isfinite(cond) and cond < 1e6 else None
    return DiscretePlant(scaled, dt, delays, phi, g0, g1, tuple(shifts), delay_includes_hold, tuple(gains), modal)


MIXER_GAIN_RANGE = (1e-6, 1e6)
"""Mixer gains accepted [model input per unit of normalised output]: positive (the firmware's gains are
positive, so a model input that responds against the output needs its servo or its sign reversed
first, not a negative gain), and within six decades of 1 (beyond, a unit was mistaken)."""


def mixer_gain_error(value: float) -> str | None:
    """Why ``value`` is not a mixer gain (None when it is one): the one check of every verb and manifest."""
    lo, hi = MIXER_GAIN_RANGE
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return f"mixer gain {value!r}; expected a finite number between {lo:g} and {hi:g}"
    if value <= 0:
        return (f"mixer gain {value:g}; expected a positive number: the firmware's gains are positive, so a model "
                "input that moves against the normalised output needs its servo (or the model input's sign) reversed")
    if not lo <= value <= hi:
        return f"mixer gain {value:g}; expected {lo:g} to {hi:g} (model input per unit of the normalised output)"
    return None


def _mixer_gains(model: LinearModel, mixer_gain: float | Mapping[str, float]) -> list[float]:
    if isinstance(mixer_gain, Mapping):
        missing = [u for u in model.inputs if u not in mixer_gain]
        if missing:
            raise ArgumentError(f"mixer gain missing for inputs {missing}; give the model input per unit of the "
                                "firmware's normalised output for every input")
        values = [float(mixer_gain[u]) for u in model.inputs]
    else:
        values = [float(mixer_gain)] * len(model.inputs)
    for v in values:
        why = mixer_gain_error(v)
        if why is not None:
            raise ArgumentError(why)
    return values
