"""LinearModel: A, B, C, D with labels and per-input delays; modes, frequency response, simulation.

``A = M⁻¹F``, ``B = M⁻¹G`` (Eq. 1), ``C = H0 + H1 A``, ``D = H1 B``, and input ``j`` acts after a
pure delay ``τ_j``: ``ẋ = A x + B u(t − τ)``, ``y = C x + D u(t − τ)``.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg

from .._typing import ComplexArray, FloatArray, readonly
from ..errors import ModelError, UnstableModelWarning
from ._tfss import tf_to_ss
from .parameters import ParameterSet
from .structure import ModelStructure, SystemMatrices

__all__ = ["LinearModel", "Mode", "Simulation", "DIVERGENCE_EFOLDS", "INTEGRATOR_RTOL", "MASS_MATRIX_RCOND"]

MASS_MATRIX_RCOND = 1e-12
"""Smallest reciprocal condition number of M accepted (M singular, e.g. τ_f = 0, below it)."""

MODAL_COND_MAX = 1e6
"""Largest condition number of A's eigenvector matrix for the modal frequency response (else LU solves)."""

INTEGRATOR_RTOL = 1e-12
"""An eigenvalue with |λ| at most this times max(1 1/s, largest |λ|) is a zero eigenvalue (integrator)."""

DIVERGENCE_EFOLDS = 10.0
"""A simulation warns when max Re(λ)·duration exceeds this (growth beyond e¹⁰ ≈ 2·10⁴)."""


@dataclass(frozen=True, slots=True)
class Mode:
    """One eigenvalue (or complex pair) of A.

    Attributes
    ----------
    eigenvalue : complex
        λ [1/s]; for a pair, the one with positive imaginary part.  Exactly 0 for an integrator.
    frequency : float
        Natural frequency |λ| [rad/s] (0 for an integrator).
    damping : float or None
        Damping ratio −Re λ / |λ| (negative when unstable); None for an integrator (λ = 0), whose
        ratio is 0/0.
    time_constant : float or None
        −1/Re λ [s] (negative when unstable: the e-folding time of divergence); None for an
        integrator, which neither decays nor diverges.
    dominant_states : tuple of str
        States whose normalised eigenvector components are at least 0.3 of the largest, largest first.

    Notes
    -----
    An eigenvalue is an integrator when |λ| ≤ :data:`INTEGRATOR_RTOL` times the largest |λ| of A
    (at least 1 1/s), i.e. zero to rounding; it is stored as exactly 0.  Every other mode has float
    ``damping`` and ``time_constant``.
    """

    eigenvalue: complex
    frequency: float
    damping: float | None
    time_constant: float | None
    dominant_states: tuple[str, ...]

    @property
    def is_oscillatory(self) -> bool:
        """True for a complex pair."""
        return self.eigenvalue.imag > 0.0

    @property
    def is_stable(self) -> bool:
        """True when Re λ < 0 (an integrator is not: it is neutrally stable)."""
        return self.eigenvalue.real < 0.0

    @property
    def is_integrator(self) -> bool:
        """True for a zero eigenvalue (a pure integrator: ``damping`` and ``time_constant`` are None)."""
        return self.eigenvalue == 0

    def to_dict(self) -> dict[str, object]:
        """Plain mapping for JSON: eigenvalue, frequency [rad/s], damping, time constant [s] (None for
        an integrator), ``integrator`` flag and dominant states."""
        return {"eigenvalue": self.eigenvalue, "frequency_rad_s": self.frequency, "damping": self.damping,
                "time_constant_s": self.time_constant, "integrator": self.is_integrator,
                "dominant_states": list(self.dominant_states)}


@dataclass(frozen=True, slots=True)
class Simulation:
    """Time response of a LinearModel: outputs (n_out, n) and states (n_x, n) at ``time``."""

    time: FloatArray
    outputs: FloatArray
    states: FloatArray
    output_names: tuple[str, ...]
    state_names: tuple[str, ...]

    def output(self, name: str) -> FloatArray:
        """One output's time history."""
        if name not in self.output_names:
            raise ModelError(f"output {name!r} is not simulated; outputs are {self.output_names}")
        return self.outputs[self.output_names.index(name)]


@dataclass(frozen=True, slots=True)
class LinearModel:
    """A linear time-invariant model with named signals and per-input delays.

    Build it from a structure and parameters with :meth:`from_parameters`, or directly from matrices.
    """

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    delays: tuple[float, ...] = ()
    name: str = ""
    matrices: SystemMatrices | None = field(default=None, compare=False)
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        A, B, C, D = (np.asarray(x, dtype=float) for x in (self.A, self.B, self.C, self.D))
        nx, nu, ny = len(self.states), len(self.inputs), len(self.outputs)
        for label, mat, shape in (("A", A, (nx, nx)), ("B", B, (nx, nu)), ("C", C, (ny, nx)), ("D", D, (ny, nu))):
            if mat.shape != shape:
                raise ModelError(f"{label} has shape {mat.shape}, expected {shape} from the signal names")
            if not np.all(np.isfinite(mat)):
                raise ModelError(f"{label} has non-finite entries")
        delays = tuple(float(t) for t in self.delays) if self.delays else (0.0,) * nu
        if len(delays) != nu:
            raise ModelError(f"{len(delays)} delays given for {nu} inputs")
        if any(t < 0 or not math.isfinite(t) for t in delays):
            raise ModelError(f"delays must be finite and non-negative [s], got {delays}")
        for name, value in (("A", A), ("B", B), ("C", C), ("D", D)):
            object.__setattr__(self, name, readonly(value))
        object.__setattr__(self, "states", tuple(self.states))
        object.__setattr__(self, "inputs", tuple(self.inputs))
        object.__setattr__(self, "outputs", tuple(self.outputs))
        object.__setattr__(self, "delays", delays)

    # ---------------------------------------------------------------------------------- building
    @classmethod
    def from_parameters(
        cls, structure: ModelStructure, parameters: ParameterSet | Mapping[str, float], *, name: str = ""
    ) -> LinearModel:
        """Evaluate ``structure`` at ``parameters``: ``A = M⁻¹F``, ``B = M⁻¹G`` (Eq. 1).

        Raises
        ------
        ModelError
            When M is singular (e.g. a time constant τ_f or τ_s of zero) or a parameter is missing.
        """
        values = parameters.values() if isinstance(parameters, ParameterSet) else dict(parameters)
        mats = structure.matrices(values)
        rcond = 1.0 / np.linalg.cond(mats.M) if np.all(np.isfinite(mats.M)) else 0.0
        if not rcond > MASS_MATRIX_RCOND:
            zero_rows = [structure.states[i] for i in np.flatnonzero(np.all(np.abs(mats.M) < 1e-300, axis=1))]
            hint = f"; rows {zero_rows} of M are zero (a time constant of 0?)" if zero_rows else ""
            raise ModelError(f"M is singular (reciprocal condition {rcond:.3g}){hint}")
        A = np.asarray(np.linalg.solve(mats.M, mats.F), dtype=float)
        B = np.asarray(np.linalg.solve(mats.M, mats.G), dtype=float)
        C = mats.H0 + mats.H1 @ A
        D = mats.H1 @ B
        delays = tuple(float(values[structure.delays[u]]) if u in structure.delays else 0.0 for u in structure.inputs)
        return cls(A, B, C, D, structure.states, structure.inputs, structure.outputs, delays,
                   name or structure.name, mats)

    def _indices(self, names: Sequence[str] | None, pool: tuple[str, ...], kind: str) -> list[int]:
        if names is None:
            return list(range(len(pool)))
        if isinstance(names, str):
            names = [names]
        missing = [n for n in names if n not in pool]
        if missing:
            raise ModelError(f"{kind} {missing} not in the model's {kind}s {pool}")
        return [pool.index(n) for n in names]

    def select(self, outputs: Sequence[str] | None = None, inputs: Sequence[str] | None = None) -> LinearModel:
        """Return the model restricted to some outputs and inputs (same states)."""
        yi = self._indices(outputs, self.outputs, "output")
        ui = self._indices(inputs, self.inputs, "input")
        return LinearModel(
            self.A, self.B[:, ui], self.C[yi], self.D[np.ix_(yi, ui)], self.states,
            tuple(self.inputs[i] for i in ui), tuple(self.outputs[i] for i in yi),
            tuple(self.delays[i] for i in ui), self.name,
        )

    # ---------------------------------------------------------------------------------- analysis
    def eigenvalues(self) -> ComplexArray:
        """Eigenvalues of A [1/s], sorted by increasing |λ|."""
        lam = np.linalg.eigvals(self.A).astype(complex)
        return lam[np.lexsort((lam.imag, np.abs(lam)))]

    def modes(self) -> tuple[Mode, ...]:
        """Modes of A: one entry per real eigenvalue or complex pair, slowest first.

        A zero eigenvalue (a pure integrator, e.g. heading, or a roll model without L_v) is a Mode
        with ``eigenvalue`` 0 and ``damping`` and ``time_constant`` None (:attr:`Mode.is_integrator`).
        """
        lam, vec = np.linalg.eig(self.A)
        order = np.lexsort((lam.imag, np.abs(lam)))
        zero = INTEGRATOR_RTOL * max(1.0, float(np.abs(lam).max(initial=0.0)))
        modes = []
        for i in order:
            value = complex(lam[i])
            if value.imag < -1e-12 * max(1.0, abs(value)):
                continue  # keep the member of each pair with positive imaginary part
            if abs(value.imag) <= 1e-12 * max(1.0, abs(value)):
                value = complex(value.real, 0.0)
            mag = np.abs(vec[:, i])
            mag = mag / mag.max()
            rank = np.argsort(-mag)
            dominant = tuple(self.states[j] for j in rank if mag[j] >= 0.3)
            if abs(value) <= zero:  # an integrator: ζ = 0/0 and T = 1/0 have no meaning
                modes.append(Mode(0j, 0.0, None, None, dominant))
                continue
            wn = abs(value)
            tc = -1.0 / value.real if value.real != 0 else math.inf  # an undamped pair: no decay
            modes.append(Mode(value, wn, -value.real / wn, tc, dominant))
        return tuple(modes)

    def dc_gain(self) -> FloatArray:
        """Steady-state gain −C A⁻¹ B + D (n_out, n_in); raises when A is singular."""
        try:
            return -self.C @ np.linalg.solve(self.A, self.B) + self.D
        except np.linalg.LinAlgError:
            raise ModelError("A is singular: the model has a pure integrator, no DC gain") from None

    def frequency_response(
        self,
        omega: FloatArray,
        outputs: Sequence[str] | None = None,
        inputs: Sequence[str] | None = None,
    ) -> ComplexArray:
        """Complex response ``C (jωI − A)⁻¹ B + D`` times ``e^{−jωτ_j}``, shape (n_out, n_in, n_omega).

        Vectorised over all frequencies and pairs: through the eigen-decomposition of A (one matrix
        product), or, when A is close to defective (eigenvector condition > MODAL_COND_MAX), one
        batched LU solve.

        Parameters
        ----------
        omega : FloatArray
            Frequencies [rad/s], any shape-(n,) array.
        outputs, inputs : sequence of str, optional
            Subsets (default: all), in the order given.
        """
        omega = np.asarray(omega, dtype=float)
        if omega.ndim != 1:
            raise ModelError(f"omega must be one-dimensional [rad/s], got shape {omega.shape}")
        yi = self._indices(outputs, self.outputs, "output")
        ui = self._indices(inputs, self.inputs, "input")
        s = 1j * omega
        C, B, D = self.C[yi], self.B[:, ui], self.D[np.ix_(yi, ui)]
        modal = self._modal()
        if modal is not None:
            # A = V Λ V⁻¹: H(s) = Σ_k (C V)_k (V⁻¹B)_k / (s − λ_k) + D, one GEMM over all frequencies
            lam, V, Vinv = modal
            residues = (C @ V).T[:, :, None] * (Vinv @ B)[:, None, :]  # (nx, n_out, n_in)
            H = (1.0 / (s[:, None] - lam[None, :])) @ residues.reshape(lam.size, -1)
            H = H.T.reshape(len(yi), len(ui), omega.size) + D[:, :, None]
        else:
            # nearly defective A: batched LU solve of (sI − A) X = B over all frequencies
            nx = len(self.states)
            X = np.linalg.solve(s[:, None, None] * np.eye(nx) - self.A, np.broadcast_to(B, (omega.size, nx, len(ui))))
            H = np.einsum("ox,wxi->oiw", C, X) + D[:, :, None]
        tau = np.asarray(self.delays, dtype=float)[ui]
        if np.any(tau):
            H = H * np.exp(-s[None, None, :] * tau[None, :, None])
        return H

    def _modal(self) -> tuple[ComplexArray, ComplexArray, ComplexArray] | None:
        """Eigen-decomposition of A, cached; None when V is too ill-conditioned (cond > MODAL_COND_MAX)."""
        cache = self._cache
        if "modal" not in cache:
            lam, V = np.linalg.eig(self.A)
            cond = np.linalg.cond(V)
            cache["modal"] = (lam, V, np.linalg.inv(V)) if np.isfinite(cond) and cond < MODAL_COND_MAX else None
        return cache["modal"]

    # -------------------------------------------------------------------------------- simulation
    def simulate(
        self,
        time: FloatArray,
        inputs: FloatArray | Mapping[str, FloatArray],
        *,
        x0: FloatArray | None = None,
    ) -> Simulation:
        """Simulate with zero-order-hold inputs, discretised exactly (matrix exponential).

        Delays that are not a multiple of the step are exact too: over each step the delayed
        ZOH input switches once, and both parts are integrated with their own Γ matrix.
        Inputs are zero before ``time[0]``.

        Parameters
        ----------
        time : FloatArray
            Uniform sample times [s].
        inputs : array (n_in, n) or mapping name -> (n,)
            Input time histories; a mapping may omit inputs (they are zero).
        x0 : FloatArray, optional
            Initial state (default zero).

        Warns
        -----
        UnstableModelWarning
            When the model diverges by more than e^DIVERGENCE_EFOLDS over the span.
        """
        time = np.asarray(time, dtype=float)
        n = time.size
        if time.ndim != 1 or n < 2:
            raise ModelError(f"time must be one-dimensional with at least 2 samples, got shape {time.shape}")
        dt = (time[-1] - time[0]) / (n - 1)
        if not dt > 0 or np.max(np.abs(np.diff(time) - dt)) > 1e-6 * dt:
            raise ModelError("time must be uniform and increasing for ZOH simulation")
        nu, nx = len(self.inputs), len(self.states)
        if isinstance(inputs, Mapping):
            unknown = [k for k in inputs if k not in self.inputs]
            if unknown:
                raise ModelError(f"inputs {unknown} are not inputs of the model {self.inputs}")
            u = np.zeros((nu, n))
            for k, v in inputs.items():
                v = np.asarray(v, dtype=float)
                if v.shape != (n,):
                    raise ModelError(f"input {k!r} has shape {v.shape}, expected ({n},)")
                u[self.inputs.index(k)] = v
        else:
            u = np.asarray(inputs, dtype=float)
            if u.shape != (nu, n):
                raise ModelError(f"inputs have shape {u.shape}, expected ({nu}, {n})")
        if not np.all(np.isfinite(u)):
            raise ModelError("inputs contain non-finite values")
        x = np.zeros(nx) if x0 is None else np.asarray(x0, dtype=float).copy()
        if x.shape != (nx,):
            raise ModelError(f"x0 has shape {x.shape}, expected ({nx},)")
        growth = max(0.0, float(np.max(self.eigenvalues().real))) * (time[-1] - time[0])
        if growth > DIVERGENCE_EFOLDS:
            warnings.warn(
                f"model {self.name or '(unnamed)'} is unstable (max Re λ = "
                f"{np.max(self.eigenvalues().real):.3g} 1/s): over {time[-1] - time[0]:.3g} s the response can grow "
                f"by e^{growth:.1f}; simulate shorter records or close a loop around it",
                UnstableModelWarning,
                stacklevel=2,
            )
        phi, gam_new, gam_old, u_new, u_old = self._discretise(dt, u)
        xs = np.empty((nx, n))
        drive = gam_new @ u_new + gam_old @ u_old  # (nx, n): input contribution of each step
        for step in range(n):
            xs[:, step] = x
            x = phi @ x + drive[:, step]
        y = self.C @ xs + self.D @ _delayed_at_samples(u, self.delays, dt)
        if not np.all(np.isfinite(y)):
            raise ModelError("simulation overflowed: the model diverges over this time span")
        return Simulation(readonly(time), readonly(y), readonly(xs), self.outputs, self.states)

    def _discretise(self, dt: float, u: FloatArray) -> tuple[FloatArray, ...]:
        """Φ and per-input Γ for the delayed ZOH input (see :meth:`simulate`)."""
        nx, nu = len(self.states), len(self.inputs)
        phi = scipy.linalg.expm(self.A * dt)
        gam_new = np.zeros((nx, nu))
        gam_old = np.zeros((nx, nu))
        u_new = np.zeros_like(u)
        u_old = np.zeros_like(u)
        for j, tau in enumerate(self.delays):
            k = int(math.floor(tau / dt + 1e-9))
            eps = tau - k * dt
            if eps < 1e-9 * dt:
                eps = 0.0
            big = np.zeros((nx + 1, nx + 1))
            big[:nx, :nx] = self.A
            big[:nx, nx] = self.B[:, j]
            e_short = scipy.linalg.expm(big * (dt - eps))  # ∫_0^{dt−ε} e^{Aσ} dσ b
            gam_new[:, j] = e_short[:nx, nx]
            if eps > 0.0:
                e_eps = scipy.linalg.expm(big * eps)
                gam_old[:, j] = e_short[:nx, :nx] @ e_eps[:nx, nx]  # e^{A(dt−ε)} ∫_0^ε e^{Aσ} dσ b
            u_new[j] = _shift(u[j], k)
            u_old[j] = _shift(u[j], k + 1)
        return phi, gam_new, gam_old, u_new, u_old

    # --------------------------------------------------------------------------------- interop
    @classmethod
    def from_control(cls, system: object, *, states: Sequence[str] | None = None,
                     inputs: Sequence[str] | None = None, outputs: Sequence[str] | None = None,
                     delays: Sequence[float] = (), name: str | None = None) -> LinearModel:
        """A LinearModel from a continuous-time python-control ``StateSpace`` or ``TransferFunction``.

        A transfer function is converted to state space first (``control.ss`` of each element, stacked
        block-diagonally for a MIMO one, which python-control cannot convert without Slycot; states
        named ``x0``, ``x1`` ... unless ``states`` is given), keeping its input and output labels.

        The signal names are the system's labels unless ``states``, ``inputs``, ``outputs`` give
        them; use the canonical names (``lat``, ``p``, ``phi`` ...) to analyse it with
        :func:`minirotor.qualities.frequency_metrics` or :meth:`frequency_response`.  ``delays`` are
        per-input dead times [s] (python-control has none).

        Raises
        ------
        ModelError
            A discrete-time system, or names whose count does not match the system.
        """
        dt = getattr(system, "dt", 0)
        if dt not in (0, None):
            raise ModelError(f"the python-control system is discrete-time (dt={dt!r} s); expected continuous "
                             "time (dt=0): convert it first, e.g. with control.d2c")
        if not all(hasattr(system, m) for m in "ABCD") and hasattr(system, "num") and hasattr(system, "den"):
            import control

            labels_in = list(getattr(system, "input_labels", []) or [])
            labels_out = list(getattr(system, "output_labels", []) or [])
            realised: Any = tf_to_ss(system)
            system = control.ss(realised.A, realised.B, realised.C, realised.D, inputs=labels_in or None,
                                outputs=labels_out or None, states=[f"x{k}" for k in range(realised.nstates)],
                                name=getattr(system, "name", None))
        if not all(hasattr(system, m) for m in "ABCD"):
            raise ModelError(f"expected a python-control StateSpace or TransferFunction, got {type(system).__name__}")
        A, B, C, D = (np.atleast_2d(np.asarray(getattr(system, m), dtype=float)) for m in "ABCD")
        labels = {}
        for kind, given, attr, size in (("states", states, "state_labels", A.shape[0]),
                                        ("inputs", inputs, "input_labels", B.shape[1]),
                                        ("outputs", outputs, "output_labels", C.shape[0])):
            names = list(given) if given is not None else list(getattr(system, attr, None) or
                                                               [f"{kind[0]}{k}" for k in range(size)])
            if len(names) != size:
                raise ModelError(f"{len(names)} {kind} names {names} for a system with {size} {kind}")
            labels[kind] = tuple(str(n) for n in names)
        sys_name = getattr(system, "name", "") or ""
        return cls(A, B, C, D, labels["states"], labels["inputs"], labels["outputs"], tuple(delays),
                   sys_name if name is None else name)

    def to_control(self, *, pade_order: int = 3):  # -> control.StateSpace
        """Return a python-control ``StateSpace`` with named states, inputs and outputs.

        python-control has no pure delay in state space, so non-zero delays are replaced by Padé
        approximants of ``pade_order`` on each delayed input (their states are named
        ``<input>_pade<k>``).  Use ``pade_order=0`` to refuse delays instead (raises ModelError).
        """
        import control

        if not any(self.delays):
            return control.ss(self.A, self.B, self.C, self.D, states=list(self.states),
                              inputs=list(self.inputs), outputs=list(self.outputs), name=self.name or None)
        if pade_order <= 0:
            raise ModelError(f"model has delays {self.delays} s and pade_order={pade_order}; python-control "
                             "cannot represent pure delays")
        nx = len(self.states)
        blocks_a, blocks_b, blocks_c, blocks_d, names = [], [], [], [], []
        for j, tau in enumerate(self.delays):
            if tau > 0:
                num, den = control.pade(tau, pade_order)
                p = control.tf2ss(num, den)
                a, b, c, d = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (p.A, p.B, p.C, p.D))
                names += [f"{self.inputs[j]}_pade{k}" for k in range(a.shape[0])]
            else:
                a, b, c, d = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1))
            blocks_a.append(a)
            blocks_b.append(b)
            blocks_c.append(c)
            blocks_d.append(d)
        Ad = scipy.linalg.block_diag(*blocks_a)
        Bd = scipy.linalg.block_diag(*blocks_b)
        Cd = scipy.linalg.block_diag(*blocks_c)
        Dd = scipy.linalg.block_diag(*blocks_d)
        nd = Ad.shape[0]
        A = np.block([[self.A, self.B @ Cd], [np.zeros((nd, nx)), Ad]])
        B = np.vstack([self.B @ Dd, Bd])
        C = np.hstack([self.C, self.D @ Cd])
        D = self.D @ Dd
        return control.ss(A, B, C, D, states=[*self.states, *names], inputs=list(self.inputs),
                          outputs=list(self.outputs), name=self.name or None)


def _shift(x: FloatArray, k: int) -> FloatArray:
    """Delay a sequence by ``k`` samples, zero before the start."""
    if k <= 0:
        return x.copy()
    out = np.zeros_like(x)
    if k < x.size:
        out[k:] = x[:-k]
    return out


def _delayed_at_samples(u: FloatArray, delays: tuple[float, ...], dt: float) -> FloatArray:
    """The delayed ZOH input seen at each sample time: ``u(t_n − τ)``."""
    out = np.empty_like(u)
    for j, tau in enumerate(delays):
        k = int(math.ceil(tau / dt - 1e-9))
        out[j] = _shift(u[j], k)
    return out

