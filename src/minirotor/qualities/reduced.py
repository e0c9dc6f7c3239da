"""Quasi-steady angular axes computed from a model's own matrices (seed Eqs. 9–16, Tables 3 and 7).

The seed condenses each angular axis to first order (Eqs. 9–12): the axis's rotor and
stabilizer-bar flapping states are set to steady state, "all off-axes terms are discarded", and the
rate equation becomes ṗ = (L_p)_e p + (L_δlat)_e δ_lat.  Here that procedure is applied to A and B of
any :class:`~minirotor.model.LinearModel`, not to the symbols of Fig. 4:

1. the axis subsystem: the rate state (``p``), the axis's rotor states (``b``) and, with the bar,
   its bar states (``d``); the rows and columns of A and the column of B of the axis input
   (``lat``).  Every other state and input is off-axis or translational and is discarded, as in the
   seed;
2. residualisation of the rotor and bar states (ẋ_f = 0):
   (L_p)_e = A_rr − A_rf A_ff⁻¹ A_fr,  (L_δ)_e = B_r − A_rf A_ff⁻¹ B_f;
3. "without the bar" is step 2 with the bar states left out of the subsystem (their couplings into
   the rotor removed: B_d = 0 in Fig. 4).

On the Fig. 4 structure this reproduces Eqs. 13–14 exactly (the seed's closed forms stay in
:func:`minirotor.qualities.axis_qualities` as the cross-check).  On other structures it gives what
their equations have: a direct rate damping L_p is kept, a rotor without the −τ_f p feedback adds
none, and a structure with no bar state has no "with bar" figure (:class:`AxisReduction` carries the
reason instead of a number).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError, ParameterError, QualitiesError
from ..model import LinearModel, Mode, ModelStructure, Preset, hover_structure
from ._values import ParameterSource, parameter_values

__all__ = ["AxisSpec", "AxisReduction", "FIG4_AXES", "describe_mode", "model_of", "own_time_constant", "reduce_axis",
           "time_to_double", "unstable_mode_notes", "unstable_modes"]


@dataclass(frozen=True, slots=True)
class AxisSpec:
    """Which states and input make up one angular axis of a model.

    Attributes
    ----------
    axis : str
        Label, ``"roll"`` or ``"pitch"``.
    rate : str
        The angular-rate state (``"p"``).
    input : str
        The axis control (``"lat"``).
    rotor : tuple of str
        Main-rotor flapping states of the axis (``("b",)``).
    bar : tuple of str
        Stabilizer-bar flapping states of the axis (``("d",)``).
    """

    axis: str
    rate: str
    input: str
    rotor: tuple[str, ...]
    bar: tuple[str, ...]


FIG4_AXES: Mapping[str, AxisSpec] = {
    "roll": AxisSpec("roll", "p", "lat", ("b",), ("d",)),
    "pitch": AxisSpec("pitch", "q", "lon", ("a",), ("c",)),
}
"""The axes in the state names of the seed's Fig. 4: roll p/δ_lat with b, d; pitch q/δ_lon with a, c."""


def time_to_double(rate: float) -> float:
    """ln 2 / Re λ [s], the time an unstable mode takes to double."""
    return math.log(2.0) / rate


@dataclass(frozen=True, slots=True)
class AxisReduction:
    """One axis condensed to first order from the model's matrices.

    Attributes
    ----------
    spec : AxisSpec
    stabilizer : bool
        Whether the bar states were kept (and residualised) or left out.
    states : tuple of str
        The axis subsystem (rate first).
    damping : float
        (L_p)_e, the eigenvalue of the reduced rate equation [1/s].
    control : float
        (L_δ)_e [rad/s² per full deflection].
    """

    spec: AxisSpec
    stabilizer: bool
    states: tuple[str, ...]
    damping: float
    control: float

    @property
    def steady_state_reason(self) -> str:
        """Why no steady state exists ("" when the reduced mode is stable)."""
        lam = self.damping
        if lam < 0.0:
            return ""
        what = f"the quasi-steady {self.spec.axis} mode"
        if lam == 0.0:
            return f"{what} is neutral ((L_p)_e = 0 1/s): the rate has no steady state"
        return (f"{what} is unstable, (L_p)_e = {lam:+.3g} 1/s (time to double {time_to_double(lam):.3g} s): "
                "the rate diverges and has no steady state")

    @property
    def rate_sensitivity(self) -> float | None:
        """Steady-state rate per input, −(L_δ)_e/(L_p)_e (Eq. 15); None without a steady state."""
        return None if self.damping >= 0.0 else -self.control / self.damping

    @property
    def time_constant(self) -> float | None:
        """−1/(L_p)_e [s] (Eq. 16); None without a steady state."""
        return None if self.damping >= 0.0 else -1.0 / self.damping


def reduce_axis(model: LinearModel, spec: AxisSpec, *, stabilizer: bool = True) -> AxisReduction | str:
    """Condense ``spec``'s axis of ``model`` to first order (module docstring); a reason when it cannot.

    Returns
    -------
    AxisReduction or str
        The reduction, or why the model cannot give it: no rate state, no axis input, no bar state
        (for ``stabilizer=True``), or rotor and bar states without a steady state (a singular or
        unstable block of A: a negative time constant, say).
    """
    if spec.rate not in model.states:
        return f"the model has no {spec.rate} state (states {' '.join(model.states)})"
    if spec.input not in model.inputs:
        return f"the model has no {spec.input} input (inputs {' '.join(model.inputs)})"
    rotor = [s for s in spec.rotor if s in model.states]
    bar = [s for s in spec.bar if s in model.states]
    if stabilizer and not bar:
        return (f"the model has no stabilizer-bar state ({', '.join(spec.bar)}) on the {spec.axis} axis: "
                "no 'with bar' figure")
    fast = rotor + (bar if stabilizer else [])
    r = model.states.index(spec.rate)
    f = [model.states.index(s) for s in fast]
    u = model.inputs.index(spec.input)
    A, B = model.A, model.B
    damping, control = float(A[r, r]), float(B[r, u])
    if f:
        Aff = A[np.ix_(f, f)]
        if np.linalg.cond(Aff) > 1e12:
            return (f"the flapping states {', '.join(fast)} have no steady state (their block of A is singular): "
                    "no quasi-steady reduction")
        own = np.linalg.eigvals(Aff)
        if np.any(own.real >= 0.0):
            worst = own[np.argmax(own.real)]
            return (f"the flapping states {', '.join(fast)} are not stable by themselves (eigenvalue "
                    f"{worst.real:+.3g}{worst.imag:+.3g}j 1/s of their block of A): they do not settle to a "
                    "steady state, no quasi-steady reduction")
        Arf = A[r, f]
        damping -= float(Arf @ np.linalg.solve(Aff, A[f, r]))
        control -= float(Arf @ np.linalg.solve(Aff, B[f, u]))
    return AxisReduction(spec, stabilizer, (spec.rate, *fast), damping, control)


def own_time_constant(model: LinearModel, states: Sequence[str]) -> float | None:
    """−1/A[x, x] of the first of ``states`` the model has: a flapping state's own lag [s]."""
    for s in states:
        if s in model.states:
            i = model.states.index(s)
            diag = float(model.A[i, i])
            return -1.0 / diag if diag < 0.0 else None
    return None


def _fig4_cut(values: Mapping[str, float], name: str) -> tuple[LinearModel, dict[str, str]]:
    """The seed's Fig. 4 structure cut to the angular axes whose symbols ``values`` has.

    A mapping or ParameterSet carries no structure; its symbols are those of Fig. 4, so each axis
    subsystem (rate, rotor, bar) of Fig. 4 is built from them.  An axis with none of its own symbols
    (τ_f and τ_s are shared) is left out, with the reason; one with only part of them is an error
    naming the missing ones.  Cross-couplings of the cut whose symbols are absent (A_b, B_a) are
    off-axis, discarded by the reduction anyway, and left out of the cut.
    """
    full = hover_structure()

    def symbols(kept: Sequence[str], spec: AxisSpec) -> set[str]:
        cut = full.reduced(states=kept, inputs=[spec.input], outputs=[spec.rate])
        return {p for p in cut.parameter_names if p not in cut.delays.values()}

    sets = {axis: (symbols([s.rate, *s.rotor], s), symbols([s.rate, *s.rotor, *s.bar], s))
            for axis, s in FIG4_AXES.items()}
    shared = set.intersection(*(both for _, both in sets.values()))
    # a set of symbols describes one vehicle: a bar symbol of either axis means both axes have a bar
    with_bar = any(p in values for _, (rotor_syms, all_syms) in sets.items() for p in all_syms - rotor_syms)
    states: list[str] = []
    inputs: list[str] = []
    missing: dict[str, str] = {}
    for axis, spec in FIG4_AXES.items():
        rotor_syms, all_syms = sets[axis]
        bar_syms = all_syms - rotor_syms
        own = sorted(all_syms - shared, key=lambda p: (p not in rotor_syms, p))
        if not any(p in values for p in own):
            missing[axis] = (f"the parameters have none of its symbols {', '.join(own)} "
                             f"(a model without the {axis} axis)")
            continue
        needed = sorted(rotor_syms | (bar_syms if with_bar else set()))
        absent = [p for p in needed if p not in values]
        if absent:
            raise ParameterError(
                f"parameters {absent} are missing while {[p for p in needed if p in values]} are given: "
                f"the {axis} axis (seed Fig. 4, Eqs. 9-12) needs all of {', '.join(needed)}"
                + (" (or none of the stabilizer-bar ones, for a vehicle without a bar)" if with_bar else ""))
        states += [s for s in (spec.rate, *spec.rotor, *(spec.bar if with_bar else ())) if s not in states]
        inputs.append(spec.input)
    if not states:
        raise ParameterError(
            "no angular axis can be computed: the parameters have none of Lb, Blat, Bd, Dlat (roll) "
            f"or Ma, Alon, Ac, Clon (pitch); given: {sorted(values)}")
    cut = full.reduced(states=[s for s in full.states if s in states], inputs=inputs,
                       outputs=[s for s in full.states if s in states])
    delays = set(cut.delays.values())
    for p in cut.parameter_names:
        if p not in values and p not in delays:
            cut = cut.without_parameter(p)
    mats = cut.matrices({p: (0.0 if p in delays else values[p]) for p in cut.parameter_names})
    try:
        A = np.asarray(np.linalg.solve(mats.M, mats.F), dtype=float)
        B = np.asarray(np.linalg.solve(mats.M, mats.G), dtype=float)
    except np.linalg.LinAlgError:
        raise ParameterError("a flapping time constant (tau_f or tau_s) is zero: M is singular") from None
    n = len(cut.states)
    model = LinearModel(A, B, np.eye(n), np.zeros((n, len(cut.inputs))), cut.states, cut.inputs, cut.states,
                        (), name)
    return model, missing


def model_of(source: ParameterSource | LinearModel) -> tuple[LinearModel, Mapping[str, object] | None, str,
                                                         dict[str, str]]:
    """The model whose matrices the qualities read, the source's physical data and name, and the
    reasons for the axes a set of symbols leaves out.

    A LinearModel is taken as it is; a Preset (or an identified model turned into one) is its
    structure at its parameters; a result with ``structure`` and ``parameters`` likewise; a mapping
    of symbols or a ParameterSet, which carry no structure, is read as the seed's Fig. 4 structure
    cut to the axes it has symbols of.
    """
    if isinstance(source, LinearModel):
        return source, None, source.name, {}
    if isinstance(source, Preset):
        try:
            return source.model(), source.physical, source.name, {}
        except ModelError as exc:
            raise QualitiesError(f"the model {source.name!r} cannot be built: {exc}") from None
    structure = getattr(source, "structure", None)
    values, physical, name = parameter_values(source)
    if isinstance(structure, ModelStructure):
        return LinearModel.from_parameters(structure, values, name=name), physical, name, {}
    model, missing = _fig4_cut(values, name)
    return model, physical, name, missing


def unstable_modes(model: LinearModel) -> tuple[Mode, ...]:
    """The modes of ``model`` with Re λ > 0 (integrators, λ = 0, are neutral and not listed)."""
    return tuple(m for m in model.modes() if not m.is_integrator and m.eigenvalue.real > 0.0)


def describe_mode(mode: Mode) -> str:
    """One line: eigenvalue, time to double and dominant states of an unstable mode."""
    lam = mode.eigenvalue
    eig = f"{lam.real:+.3g} ± {lam.imag:.3g}j" if mode.is_oscillatory else f"{lam.real:+.3g}"
    return (f"λ = {eig} 1/s (time to double {time_to_double(lam.real):.3g} s; "
            f"states {' '.join(mode.dominant_states[:4])})")


def unstable_mode_notes(model: LinearModel) -> tuple[str, ...]:
    """A line per unstable mode of ``model``, naming it (empty for a stable model)."""
    return tuple(f"unstable mode of the model: {describe_mode(m)}" for m in unstable_modes(model))
