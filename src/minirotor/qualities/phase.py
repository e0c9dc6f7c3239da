"""The phase of a model's response on one continuous branch fixed at high frequency, and the
unstable modes a response carries: what the ADS-33 bandwidth of an unstable model reads.

The bandwidth code anchors a phase at its lowest frequency, where a stable rate response starts in
(−90°, 90°].  An unstable mode breaks that rule: a real pole at +a contributes −180° + atan(ω/a), so
an unstable roll mode starts the attitude phase at −270°, and the low-frequency anchor puts the
whole curve on the wrong branch.  A model's response has a branch that does not depend on
stability: far above every pole and zero each factor (jω − x) tends to +90° whatever the half-plane
of x, so the delay-free phase tends to angle(K) − 90° r for the relative degree r and the sign of the
high-frequency gain K.  :func:`model_phase` unwraps from there down, then adds the delay.  For a
stable minimum-phase response it is the low-frequency branch the bandwidth code has always used.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .._typing import ComplexArray, FloatArray
from ..errors import QualitiesError
from ..model import LinearModel, Mode
from .reduced import unstable_modes

__all__ = ["model_phase", "modes_in_response"]

_ANCHOR_FACTOR = 1e4
"""The anchor frequency is this times the largest of 1 rad/s, the grid's top and every |λ| of A."""
_POINTS_PER_DECADE = 400
_SLOPE_TOLERANCE = 0.02
"""|slope − round(slope)| of log|H| against log ω at the anchor allowed for an integer relative degree."""


def model_phase(model: LinearModel, output: str, input: str, omega: FloatArray) -> tuple[ComplexArray, FloatArray]:
    """The response and its continuous phase, branch fixed at high frequency [rad].

    Parameters
    ----------
    model : LinearModel
    output, input : str
        The pair, e.g. ``"p"``, ``"lat"``.
    omega : array (n,)
        Increasing positive frequencies [rad/s].

    Returns
    -------
    (H, phase)
        H (n,) with the input delay; phase (n,) [rad] with the delay's −ωτ.

    Raises
    ------
    QualitiesError
        When the delay-free response has no integer slope at the anchor frequency (a zero or pole
        beyond it), so that no branch can be fixed there.
    """
    omega = np.asarray(omega, dtype=float)
    single = model.select([output], [input])
    free = dataclasses.replace(single, delays=(), matrices=None)
    lam = np.abs(np.linalg.eigvals(model.A)) if model.A.size else np.zeros(0)
    top = _ANCHOR_FACTOR * max(1.0, float(omega[-1]), float(lam.max(initial=0.0)))
    n = max(8, int(_POINTS_PER_DECADE * math.log10(top / omega[-1])))
    w = np.concatenate([omega, np.geomspace(omega[-1], top, n)[1:]])
    H0 = free.frequency_response(w)[0, 0]
    if not np.all(np.isfinite(H0)) or np.any(H0 == 0.0):
        raise QualitiesError(f"{output}/{input} of {model.name or 'the model'} is zero or not finite on the grid")
    phase = np.unwrap(np.angle(H0))
    slope = (math.log(abs(H0[-1])) - math.log(abs(H0[-2]))) / (math.log(w[-1]) - math.log(w[-2]))
    degree = round(-slope)
    if abs(-slope - degree) > _SLOPE_TOLERANCE:
        raise QualitiesError(
            f"{output}/{input} of {model.name or 'the model'} has a log-log slope of {slope:.3f} at {top:.3g} rad/s, "
            "not an integer: a pole or zero lies beyond it, and no high-frequency phase branch can be fixed")
    gain = H0[-1] * (1j * w[-1]) ** degree  # → K, real for a real model
    target = -degree * math.pi / 2.0 + (0.0 if gain.real > 0.0 else -math.pi)
    phase = phase + 2.0 * math.pi * round((target - phase[-1]) / (2.0 * math.pi))
    tau = model.delays[model.inputs.index(input)]
    return single.frequency_response(omega)[0, 0], phase[: omega.size] - omega * tau


def modes_in_response(model: LinearModel, output: str, input: str, modes: tuple[Mode, ...] | None = None,
                      *, rtol: float = 1e-6) -> tuple[Mode, ...]:
    """The unstable modes (default) or ``modes`` of ``model`` that ``output``/``input`` carries.

    A mode is carried when its modal residue, (C v)(w B) for right and left eigenvectors v, w, is
    at least ``rtol`` of the response's magnitude scale at the mode's frequency times its distance
    from the axis (a mode cancelled by a zero, or not excited or not seen, has a zero residue).  When
    A has no complete set of eigenvectors every mode is taken as carried (the cautious answer).
    """
    modes = unstable_modes(model) if modes is None else modes
    if not modes:
        return ()
    o, u = model.outputs.index(output), model.inputs.index(input)
    lam, V = np.linalg.eig(model.A)
    if np.linalg.cond(V) > 1e12:  # a defective A (a Jordan block): no modal residues; assume carried
        return modes
    W = np.linalg.inv(V)
    carried = []
    for mode in modes:
        i = int(np.argmin(np.abs(lam - mode.eigenvalue)))
        residue = abs((model.C[o] @ V[:, i]) * (W[i] @ model.B[:, u]))
        w = max(abs(mode.eigenvalue), 1e-6)
        scale = abs(model.select([output], [input]).frequency_response(np.array([w]))[0, 0, 0])
        if residue >= rtol * scale * max(abs(mode.eigenvalue.real), 1e-12):
            carried.append(mode)
    return tuple(carried)
