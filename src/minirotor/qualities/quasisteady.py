"""Quasi-steady attitude dynamics: the rotor and stabilizer-bar states at steady state (Eqs. 9–12).

Two reductions, both returning a :class:`~minirotor.model.LinearModel`:

* :func:`quasi_steady_model`, the seed's per-axis form, from the model's matrices
  (:mod:`.reduced`).  With ḃ = ḋ = 0 and every off-axis term dropped (Eqs. 9–11), roll becomes the
  first-order Eq. 12, on Fig. 4
  ṗ = −L_b(τ_f + B_d τ_s) p + L_b(B_lat + B_d D_lat) δ_lat, and pitch likewise with M_a, A_c, A_lon,
  C_lon.  Its steady-state gain is the rate sensitivity of Table 3 (Eq. 15).
* :func:`residualize`, the general form: any chosen fast states x_f of any LinearModel are set to
  steady state (singular perturbation), keeping every coupling:

      0 = A_fs x_s + A_ff x_f + B_f u   ⇒   x_f = −A_ff⁻¹ (A_fs x_s + B_f u)
      A_r = A_ss − A_sf A_ff⁻¹ A_fs,  B_r = B_s − A_sf A_ff⁻¹ B_f
      C_r = C_s − C_f A_ff⁻¹ A_fs,    D_r = D − C_f A_ff⁻¹ B_f

  The input delays are unchanged (the reduction is linear and static in u).

Both are valid well below the eliminated modes; the seed's Figs. 8–9 show where they part from the
full model (the coupled rotor–fuselage mode).  Note that the stabilizer bar (1/τ_s ≈ 3 rad/s for the
R-50) is not fast compared with the rigid body, so its quasi-steady treatment is an approximation that
already matters near 1–3 rad/s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .._typing import FloatArray
from ..errors import ModelError, QualitiesError
from ..model import LinearModel
from ._values import ParameterSource
from .reduced import FIG4_AXES, model_of, reduce_axis

__all__ = ["DEFAULT_FAST_STATES", "quasi_steady_model", "residualize", "departure_frequency"]

DEFAULT_FAST_STATES = ("a", "b", "c", "d")
"""Rotor (a, b) and stabilizer-bar (c, d) flapping states of Fig. 4, residualised by default."""

def quasi_steady_model(source: ParameterSource | LinearModel, *, stabilizer: bool = True,
                       name: str = "") -> LinearModel:
    """The seed's quasi-steady roll and pitch rate model (Eq. 12 and its pitch analogue), from the
    model's matrices.

    States and outputs the rates of the axes the model has (``p``, ``q``); inputs their controls;
    diagonal (off-axis terms dropped, Eqs. 9–10).  Each rate equation is the axis reduced by
    :func:`~minirotor.qualities.reduced.reduce_axis`; on Fig. 4

        ṗ = −L_b (τ_f + B_d τ_s) p + L_b (B_lat + B_d D_lat) δ_lat
        q̇ = −M_a (τ_f + A_c τ_s) q + M_a (A_lon + A_c C_lon) δ_lon

    Parameters
    ----------
    source : LinearModel or Preset or Mapping[str, float] or ParameterSet
        The model (a mapping of seed symbols is read as Fig. 4, as for
        :func:`~minirotor.qualities.flying_qualities`).  The inputs keep the model's delays.
    stabilizer : bool
        False leaves the bar states out (B_d = A_c = 0), Table 3's "without" column.  An axis
        without bar states is the same either way.
    name : str
        Model name (default: the source's name with " quasi-steady").

    Returns
    -------
    LinearModel
        Its DC gain is the rate sensitivity (Eq. 15), its pole the effective damping (Eq. 13).

    Raises
    ------
    QualitiesError
        When no angular axis of the model can be reduced (the reasons named).
    """
    model, _, source_name, _ = model_of(source)
    rates, inputs, poles, gains, delays, reasons = [], [], [], [], [], []
    for spec in FIG4_AXES.values():
        r = reduce_axis(model, spec, stabilizer=stabilizer)
        if isinstance(r, str) and stabilizer and spec.rate in model.states and not any(
                b in model.states for b in spec.bar):
            r = reduce_axis(model, spec, stabilizer=False)  # no bar to keep: the axis as it is
        if isinstance(r, str):
            reasons.append(f"{spec.axis}: {r}")
            continue
        rates.append(spec.rate)
        inputs.append(spec.input)
        poles.append(r.damping)  # Eq. 13
        gains.append(r.control)  # Eq. 14
        delays.append(model.delays[model.inputs.index(spec.input)])
    if not rates:
        raise QualitiesError(f"no angular axis of {model.name or 'the model'} reduces: " + "; ".join(reasons))
    label = name or f"{source_name or model.name or 'model'} quasi-steady{'' if stabilizer else ' (no bar)'}"
    n = len(rates)
    return LinearModel(np.diag(poles), np.diag(gains), np.eye(n), np.zeros((n, n)), tuple(rates), tuple(inputs),
                       tuple(rates), tuple(delays), label)


def residualize(model: LinearModel, fast: Sequence[str] = DEFAULT_FAST_STATES, *,
                name: str = "") -> LinearModel:
    """Residualise the ``fast`` states of ``model``: ẋ_f = 0, all couplings kept.

    Parameters
    ----------
    model : LinearModel
        Any model (e.g. a preset's 13-state hover model or an identified one).
    fast : sequence of str
        States to set at steady state; default the flapping states a, b, c, d.
    name : str
        Name of the result (default: the model's name with " residualised").

    Returns
    -------
    LinearModel
        Same inputs, outputs and delays; states without ``fast``.

    Raises
    ------
    ModelError
        When a state is unknown, all states would go, or A_ff is singular (a fast subsystem with a
        pure integrator cannot be at steady state).
    """
    fast = [fast] if isinstance(fast, str) else list(fast)
    unknown = [s for s in fast if s not in model.states]
    if unknown:
        raise ModelError(f"states {unknown} to residualise are not in the model's states {model.states}")
    if len(set(fast)) != len(fast):
        raise ModelError(f"fast states {fast} contain duplicates")
    f = [model.states.index(s) for s in fast]
    keep = [i for i in range(len(model.states)) if i not in f]
    if not keep:
        raise ModelError("every state would be residualised; keep at least one")
    A, B, C, D = model.A, model.B, model.C, model.D
    Aff = A[np.ix_(f, f)]
    if np.linalg.cond(Aff) > 1e12:
        raise ModelError(f"A restricted to the fast states {fast} is singular: they have no steady state")
    # x_f = −A_ff⁻¹ (A_fs x_s + B_f u)
    Xs = np.linalg.solve(Aff, A[np.ix_(f, keep)])
    Xu = np.linalg.solve(Aff, B[f])
    Asf, Cf = A[np.ix_(keep, f)], C[:, f]
    return LinearModel(
        A[np.ix_(keep, keep)] - Asf @ Xs,
        B[keep] - Asf @ Xu,
        C[:, keep] - Cf @ Xs,
        D - Cf @ Xu,
        tuple(model.states[i] for i in keep),
        model.inputs,
        model.outputs,
        model.delays,
        name or f"{model.name or 'model'} residualised",
    )


def departure_frequency(full: LinearModel, reduced: LinearModel, output: str, input: str, *,
                        omega: FloatArray, tolerance_db: float = 1.0,
                        tolerance_phase: float = math.radians(10.0)) -> float:
    """Frequency above which ``reduced`` parts from ``full`` (seed Figs. 8–9) [rad/s].

    Starting from the frequency of best agreement, the first higher frequency at which the
    magnitudes differ by more than ``tolerance_db`` or the phases by more than ``tolerance_phase``.
    (A quasi-steady model also parts from the full one at *low* frequency when it drops the
    translational couplings, as Eq. 12 does; that lower edge is not this function's answer.)

    Parameters
    ----------
    full, reduced : LinearModel
        Both with ``output`` and ``input``.
    output, input : str
        The response, e.g. ``"p"`` and ``"lat"``.
    omega : array (n,)
        Increasing frequencies [rad/s].
    tolerance_db : float
        Magnitude tolerance [dB].
    tolerance_phase : float
        Phase tolerance [rad].

    Returns
    -------
    float
        The frequency [rad/s], or NaN when the two still agree at the highest frequency.

    Raises
    ------
    ValueError
        When the two never agree within the tolerances on ``omega``.
    """
    omega = np.asarray(omega, dtype=float)
    ratio = (reduced.frequency_response(omega, [output], [input])[0, 0]
             / full.frequency_response(omega, [output], [input])[0, 0])
    error = np.maximum(np.abs(20.0 * np.log10(np.abs(ratio))) / tolerance_db,
                       np.abs(np.angle(ratio)) / tolerance_phase)  # > 1: outside a tolerance
    best = int(np.argmin(error))
    if error[best] > 1.0:
        raise QualitiesError(
            f"{reduced.name!r} never agrees with {full.name!r} on {output}/{input} within "
            f"{tolerance_db} dB and {math.degrees(tolerance_phase):.3g} deg over omega = "
            f"[{omega[0]:.4g}, {omega[-1]:.4g}] rad/s"
        )
    above = np.flatnonzero(error[best:] > 1.0)
    return float(omega[best + above[0]]) if above.size else math.nan
