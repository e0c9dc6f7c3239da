"""Everything one controller does on one sampled plant: per-axis margins, DRB/DRP, stability.

For each axis (docs/control.md §5):

* ``rate``: the rate loop alone broken at the actuator (the other blocks open), ArduPilot's and PX4's
  rate-loop view ``L = C_fb H_g G``;
* ``axis``: the loop broken at this actuator with every loop of every axis closed (loop-at-a-time),
  the coupled 13-state plant between them;
* the attitude disturbance response broken at the attitude measurement with this axis's rate loop
  closed: ``S = 1/(1 + L_o)``, DRB the lowest frequency where |S| reaches −3 dB, DRP max |S| (the
  DRB/DRP of CONDUIT; WebTools AnalyticTune's ``−1/(1 + A T_rate)``).

The closed loop with every block is checked by its eigenvalues (in z): the margins are meaningful only
when it is stable.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._typing import ComplexArray, FloatArray
from .discrete import z_of
from .loops import closed_loop_eigenvalues, closed_loop_matrix, is_stable, loop_at_a_time
from .margins import LoopMargins, loop_margins, screening_margins
from .plant import AXES, DiscretePlant
from .targets import ControllerSet, axis_named

__all__ = ["AxisEvaluation", "Evaluation", "evaluate", "coupled_screenings", "axis_screening",
           "design_grid",
           "PlantResponses", "controller_matrix"]

DRB_LEVEL = 10.0 ** (-3.0 / 20.0)
"""|S| = −3 dB: the disturbance-rejection bandwidth level."""


def design_grid(dt: float, n: int = 500, omega_min: float = 0.05) -> FloatArray:
    """A log grid from ``omega_min`` to just below the Nyquist frequency π/T [rad/s]."""
    return np.geomspace(omega_min, 0.999 * math.pi / dt, n)


class PlantResponses:
    """The sampled plant's response from the controlled inputs to the measured signals, on a grid and off it."""

    def __init__(self, plant: DiscretePlant, omega: FloatArray, signals: Sequence[str], inputs: Sequence[str]) -> None:
        self.plant = plant
        self.omega = np.asarray(omega, dtype=float)
        self.signals = list(signals)
        self.inputs = list(inputs)
        self.G = plant.response(self.omega, self.signals, self.inputs)

    def at(self, omega: FloatArray) -> ComplexArray:
        omega = np.asarray(omega, dtype=float)
        if omega.shape == self.omega.shape and np.array_equal(omega, self.omega):
            return self.G
        return self.plant.response(omega, self.signals, self.inputs)


_AXIS_CACHE: dict[tuple, tuple[ComplexArray, ComplexArray]] = {}
_AXIS_CACHE_SIZE = 512  # entries of two (n_omega,) complex arrays: 512 x 2 x 400 x 16 B = 6.6 MB at most


def _axis_responses(controller: ControllerSet, name: str, omega: FloatArray,
                    z: list[ComplexArray]) -> tuple[ComplexArray, ComplexArray]:
    """``controller.axis_responses(name, z)``, remembered by (gains, filters, rate, grid): a design search
    changes one axis at a time and the robust draws share the controller, so the other axes' responses
    are computed once (the same arrays, read-only)."""
    key = (name, controller.gains[name], controller.dt, controller.gyro_filter_hz, controller.dgyro_filter_hz,
           controller.attitude, omega.tobytes())
    small = omega.size < 16  # a crossing being refined: a point or two, not worth remembering
    hit = None if small else _AXIS_CACHE.get(key)
    if hit is not None:
        return hit
    if not z:
        z.append(z_of(omega, controller.dt))
    kr, ka = controller.axis_responses(name, z[0])
    if small:
        return kr, ka
    kr.setflags(write=False)
    ka.setflags(write=False)
    if len(_AXIS_CACHE) >= _AXIS_CACHE_SIZE:
        _AXIS_CACHE.clear()
    _AXIS_CACHE[key] = (kr, ka)
    return kr, ka


def controller_matrix(controller: ControllerSet, responses: PlantResponses | _Shape, omega: FloatArray,
                       *, only_rate: str | None = None) -> ComplexArray:
    """``K(z)`` (n_inputs, n_signals, n_omega): ``u = K y``; ``only_rate``: that axis's rate block alone."""
    omega = np.ascontiguousarray(omega, dtype=float)
    z: list[ComplexArray] = []
    K = np.zeros((len(responses.inputs), len(responses.signals), omega.size), dtype=complex)
    for name in controller.gains:
        if only_rate is not None and name != only_rate:
            continue
        ax = axis_named(name)
        kr, ka = _axis_responses(controller, name, omega, z)
        i = responses.inputs.index(ax.input)
        K[i, responses.signals.index(ax.rate)] += kr
        if only_rate is None and controller.attitude:
            K[i, responses.signals.index(ax.attitude)] += ka
    return K


@dataclass(frozen=True)
class AxisEvaluation:
    """Margins of one axis: rate loop alone, loop-at-a-time with all closed, DRB [rad/s] and DRP (ratio)."""

    axis: str
    rate: LoopMargins
    coupled: LoopMargins
    drb: float
    drp: float
    drp_frequency: float

    def to_dict(self) -> dict[str, object]:
        return {"rate_loop": self.rate.to_dict(), "loop_at_a_time": self.coupled.to_dict(),
                "drb_rad_s": self.drb, "drp_db": 20.0 * math.log10(self.drp), "drp_frequency_rad_s": self.drp_frequency}


@dataclass(frozen=True)
class Evaluation:
    """Per-axis margins and the closed loop's eigenvalues (z) and stability."""

    axes: dict[str, AxisEvaluation]
    eigenvalues: ComplexArray
    stable: bool

    @property
    def spectral_radius(self) -> float:
        return float(np.max(np.abs(self.eigenvalues))) if self.eigenvalues.size else 0.0


def _drb(omega: FloatArray, S: ComplexArray) -> float:
    mag = np.abs(S)
    above = np.flatnonzero(mag >= DRB_LEVEL)
    if above.size == 0:
        return math.inf
    i = int(above[0])
    if i == 0:
        return float(omega[0])
    # log-linear interpolation between the bracketing points
    a, b = np.log(mag[i - 1]), np.log(mag[i])
    t = (math.log(DRB_LEVEL) - a) / (b - a)
    return float(np.exp(np.log(omega[i - 1]) + t * (np.log(omega[i]) - np.log(omega[i - 1]))))


def _rate_values(controller: ControllerSet, responses: PlantResponses, axis: str, j: int, r: int) -> ComplexArray:
    K = controller_matrix(controller, responses, responses.omega, only_rate=axis)
    return -K[j, r] * responses.G[r, j]


def evaluate(plant: DiscretePlant, controller: ControllerSet, omega: FloatArray, *, refine: bool = True,
             responses: PlantResponses | None = None, axes: Sequence[str] | None = None,
             eigenvalues: bool = True) -> Evaluation:
    """Margins of every axis of ``controller`` on ``plant`` and the closed loop's eigenvalues."""
    names = list(controller.gains) if axes is None else list(axes)
    all_axes = [a for a in AXES if a.name in controller.gains]
    inputs = [a.input for a in all_axes]
    signals = [a.rate for a in all_axes] + ([a.attitude for a in all_axes] if controller.attitude else [])
    if responses is None:
        responses = PlantResponses(plant, omega, signals, inputs)

    def full(w: FloatArray) -> ComplexArray:
        G = responses.at(w)
        K = controller_matrix(controller, responses, np.asarray(w, dtype=float))
        return -np.einsum("isw,sjw->ijw", K, G)

    K_grid = controller_matrix(controller, responses, omega)
    L_grid = -np.einsum("isw,sjw->ijw", K_grid, responses.at(omega))
    out: dict[str, AxisEvaluation] = {}
    for name in names:
        ax = axis_named(name)
        j = inputs.index(ax.input)
        r = responses.signals.index(ax.rate)

        def rate_only(w: FloatArray, j: int = j, r: int = r, ax=ax) -> ComplexArray:
            G = responses.at(w)
            K = controller_matrix(controller, responses, np.asarray(w, dtype=float), only_rate=ax.name)
            return -K[j, r] * G[r, j]

        def coupled(w: FloatArray, j: int = j) -> ComplexArray:
            return loop_at_a_time(full(w), j)

        m_rate = loop_margins(rate_only, omega, refine=refine, values=_rate_values(controller, responses, ax.name, j, r))
        m_axis = loop_margins(coupled, omega, refine=refine, values=loop_at_a_time(L_grid, j))
        if controller.attitude:
            a = responses.signals.index(ax.attitude)
            K = K_grid
            G = responses.G
            inner = 1.0 - K[j, r] * G[r, j]
            Lo = -K[j, a] * G[a, j] / inner
            S = 1.0 / (1.0 + Lo)
            k = int(np.argmax(np.abs(S)))
            drb, drp, drp_w = _drb(omega, S), float(np.abs(S[k])), float(omega[k])
        else:
            drb, drp, drp_w = math.nan, math.nan, math.nan
        out[name] = AxisEvaluation(name, m_rate, m_axis, drb, drp, drp_w)
    if not eigenvalues:  # screening: stability decided later on the candidates kept
        return Evaluation(out, np.zeros(0, dtype=complex), True)
    eig = closed_loop_eigenvalues(plant, controller.realised())
    return Evaluation(out, eig, is_stable(eig))


def axis_screening(controller: ControllerSet, responses: PlantResponses, axis: str,
                   candidates: Sequence[object]) -> list[AxisEvaluation]:
    """``evaluate(..., refine=False, eigenvalues=False).axes[axis]`` for each of ``candidates`` (gains of
    ``axis``, the other axes as in ``controller``): the same arithmetic on the grid, the other axes'
    controller responses taken once (the design search's screening of its grid of gains)."""
    omega = responses.omega
    all_axes = [a for a in AXES if a.name in controller.gains]
    inputs = [a.input for a in all_axes]
    ax = axis_named(axis)
    j, r = inputs.index(ax.input), responses.signals.index(ax.rate)
    a_i = responses.signals.index(ax.attitude) if controller.attitude else -1
    K = controller_matrix(controller, responses, omega)
    K[j] = 0.0  # this axis's row is each candidate's
    G = responses.G
    z = z_of(omega, controller.dt)
    out = []
    for gains in candidates:
        c = controller.with_gains(axis, gains)  # type: ignore[arg-type]
        kr, ka = c.axis_responses(axis, z)
        Kc = K.copy()
        Kc[j, r] += kr
        if a_i >= 0:
            Kc[j, a_i] += ka
        L = -np.einsum("isw,sjw->ijw", Kc, G)
        m_rate = screening_margins(omega, -kr * G[r, j])
        m_axis = screening_margins(omega, loop_at_a_time(L, j))
        if a_i >= 0:
            inner = 1.0 - Kc[j, r] * G[r, j]
            S = 1.0 / (1.0 + (-Kc[j, a_i] * G[a_i, j] / inner))
            k = int(np.argmax(np.abs(S)))
            drb, drp, drp_w = _drb(omega, S), float(np.abs(S[k])), float(omega[k])
        else:
            drb, drp, drp_w = math.nan, math.nan, math.nan
        out.append(AxisEvaluation(axis, m_rate, m_axis, drb, drp, drp_w))
    return out


def coupled_screenings(plants: Sequence[DiscretePlant], controller: ControllerSet,
                       omega: FloatArray) -> list[tuple[dict[str, LoopMargins], ComplexArray]]:
    """The loop-at-a-time margins of every axis on the grid (``refine=False``) and the closed-loop
    eigenvalues (largest |z| first) of one controller on each of many plants (the robust draws): what
    :func:`evaluate` gives for ``coupled`` and ``eigenvalues``, without the rate loops alone and the DRB.
    The loops of every plant in one product, loop-at-a-time over all of them together, the eigenvalues of
    the stack in one call; the margins of each plant on its own."""
    if not plants:
        return []
    all_axes = [a for a in AXES if a.name in controller.gains]
    inputs = [a.input for a in all_axes]
    signals = [a.rate for a in all_axes] + ([a.attitude for a in all_axes] if controller.attitude else [])
    G = np.stack([p.response(omega, signals, inputs) for p in plants], axis=2)  # (n_sig, n_in, n_plants, n_w)
    K = controller_matrix(controller, _Shape(signals, inputs), omega)
    L = -np.einsum("isw,sjdw->ijdw", K, G)
    coupled = [loop_at_a_time(L, j) for j in range(len(all_axes))]  # each (n_plants, n_w)
    realised = controller.realised()
    matrices = [closed_loop_matrix(p, realised) for p in plants]
    if len({m.shape for m in matrices}) == 1:  # one LAPACK call per matrix, one Python call for all
        eigs = list(np.linalg.eigvals(np.stack(matrices)).astype(complex))
    else:
        eigs = [np.linalg.eigvals(m).astype(complex) for m in matrices]
    out = []
    for d in range(len(plants)):
        lam = eigs[d]
        lam = lam[np.argsort(-np.abs(lam), kind="stable")]
        out.append(({ax.name: screening_margins(omega, coupled[j][d]) for j, ax in enumerate(all_axes)}, lam))
    return out


class _Shape:
    """The signal and input names :func:`controller_matrix` lays K out by (no plant needed)."""

    def __init__(self, signals: Sequence[str], inputs: Sequence[str]) -> None:
        self.signals, self.inputs = list(signals), list(inputs)
