"""Per-axis constrained design of the rate and attitude gains (docs/control.md §6).

For each axis in turn (roll, pitch, yaw; twice round, the other axes closed at their latest gains):

1. feed-forward from the quasi-steady rate sensitivity: ``FF = 1/|G_qs|`` with ``|G_qs|`` the largest
   |rate/input| of the model with its flapping states residualised (seed Eqs. 9–12) over 1 rad/s to
   half the rotor frequency, in the firmware's normalised units (the mixer gain included);
2. the integrator at a fifth of the crossover target: ``I = P ω_t/5`` (the PI zero costs about 11° at
   the crossover);
3. ``P``, ``D`` and the attitude gain (ANG_P / MC_ROLL_P) from a deterministic search over a log grid
   followed by scipy's SLSQP, minimising ``(ln ω_c/ω_t)² − 0.05 K_att/K_att,max`` (reach the crossover
   target, then the stiffest attitude loop) subject to every hard constraint of :class:`DesignSpec`
   on the rate loop and on the loop-at-a-time with everything closed, the DRP bound, and closed-loop
   stability; gains inside the firmware's ranges (bounds).

The crossover target ``ω_t`` is ``min(ω_135/2, ω_loop/25)``: ``ω_135`` where the bare-airframe rate
response's phase first reaches −135° above its peak (the rotor's lag and the delays show there), ``ω_loop = 2π f_loop``.
A design that meets every constraint is ``feasible``; one that cannot lists each violated constraint and
by how much (:attr:`AxisDesign.violations`) and is never exported.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.optimize

from .._typing import FloatArray
from ..errors import ModelError
from ..model.linear import LinearModel
from ..qualities.quasisteady import DEFAULT_FAST_STATES, residualize
from .ardupilot import ACPIDGains
from .evaluate import Evaluation, PlantResponses, axis_screening, design_grid, evaluate
from .plant import AXES, DiscretePlant, with_attitudes
from .spec import DesignSpec
from .targets import ControllerSet, Gains, axis_named

__all__ = ["AxisDesign", "constraint_values", "violations", "crossover_target", "quasi_steady_gain",
           "design_axes", "DesignSearch"]


def quasi_steady_gain(model: LinearModel, rate: str, input: str, omega_hi: float, mixer_gain: float) -> float:
    """``|G_qs|``: max |rate/input| of the flapping-residualised model over [1, ω_hi] rad/s, per unit of
    normalised output (×``mixer_gain``)."""
    fast = [s for s in DEFAULT_FAST_STATES if s in model.states]
    reduced = residualize(model, fast) if fast and len(fast) < len(model.states) else model
    w = np.geomspace(1.0, max(omega_hi, 1.5), 200)
    H = reduced.frequency_response(w, outputs=[rate] if rate in reduced.outputs else None, inputs=[input])
    if rate not in reduced.outputs:
        raise ModelError(f"the model has no output {rate!r} (outputs {reduced.outputs})")
    return float(np.max(np.abs(H[0, 0]))) * abs(mixer_gain)


def crossover_target(plant: DiscretePlant, rate: str, input: str, loop_rate_hz: float) -> tuple[float, float]:
    """``(ω_t, ω_135)``: the default crossover target and the bare-airframe −135° frequency [rad/s]."""
    w = design_grid(plant.dt, 800, 0.5)
    H = plant.response(w, [rate], [input])[0, 0] * np.sign(plant.mixer_gain[plant.inputs.index(input)])
    ph = np.unwrap(np.angle(H))
    top = int(np.argmax(ph))  # from the phase's peak: an unstable or velocity-coupled response starts near -180
    ph -= 2 * math.pi * np.round(ph[top] / (2 * math.pi))
    below = top + np.flatnonzero(ph[top:] <= -3 * math.pi / 4)
    w135 = float(w[below[0]]) if below.size else float(w[-1])
    return min(w135 / 2.0, 2 * math.pi * loop_rate_hz / 25.0), w135


def constraint_values(ev: Evaluation, axis: str, spec: DesignSpec, dt: float) -> dict[str, float]:
    """Each hard constraint as ``value − bound`` (≥ 0 when met), in the constraint's own unit.

    The margins are those of the loop broken at this axis's actuator with every loop closed (the loop
    the vehicle flies with); the rate loop alone is reported, not constrained (in hover its own closed
    loop keeps the unstable translational modes, so its margins alone prove nothing).
    """
    a = ev.axes[axis]
    m = a.coupled
    out: dict[str, float] = {}
    gm = abs(m.gain_margin_db) if math.isfinite(m.gain_margin_db) else math.inf
    out["|gain margin| [dB]"] = gm - spec.gain_margin_db
    pm = math.degrees(m.phase_margin) if math.isfinite(m.phase_margin) else math.inf
    out["phase margin [deg]"] = pm - spec.phase_margin_deg
    out["disk margin"] = m.disk_margin - spec.disk_margin
    out["delay margin [loop periods]"] = m.delay_margin / dt - spec.delay_margin_periods
    out["sensitivity peak [dB]"] = spec.sensitivity_peak_db - m.sensitivity_peak_db
    if math.isfinite(a.drp):
        out["attitude DRP [dB]"] = spec.drp_db - 20 * math.log10(a.drp)
    out["closed loop: 1 - spectral radius [1e-3]"] = (1.0 - ev.spectral_radius) * 1e3
    return out


def violations(values: Mapping[str, float]) -> dict[str, float]:
    """The constraints not met and by how much (positive shortfall)."""
    return {k: -v for k, v in values.items() if v < 0}


_SCALE = {"dB": 1.0, "deg": 10.0, "disk": 0.1, "periods": 1.0, "1e-3": 1.0}


def _normalised(values: Mapping[str, float]) -> FloatArray:
    out = []
    for k, v in values.items():
        unit = next((u for key, u in (("[dB]", "dB"), ("[deg]", "deg"), ("periods", "periods"),
                                      ("1e-3", "1e-3")) if key in k), "disk")
        out.append(min(v, 1e3) / _SCALE[unit])
    return np.array(out)


@dataclass(frozen=True)
class AxisDesign:
    """The designed gains of one axis, its constraint values and what binds."""

    axis: str
    gains: Gains
    crossover_target: float
    omega_135: float
    quasi_steady_gain: float
    constraints: dict[str, float]
    crossover: float
    range_violations: dict[str, float] = field(default_factory=dict)

    @property
    def violations(self) -> dict[str, float]:
        return {**violations(self.constraints), **self.range_violations}

    @property
    def feasible(self) -> bool:
        return not self.violations

    @property
    def binding(self) -> list[str]:
        """The violated constraints, worst (normalised) first; or the active ones (within 2 %) when met."""
        if self.violations:
            keys = list(self.violations)
            norm = _normalised({k: -v for k, v in self.violations.items()})
            return [keys[i] for i in np.argsort(norm)]
        return [k for k, v in self.constraints.items() if v < 0.02 * max(1.0, abs(v) + 1.0)]

    def to_dict(self) -> dict[str, object]:
        return {"gains": self.gains.to_dict(), "crossover_target_rad_s": self.crossover_target,
                "omega_135_rad_s": self.omega_135, "quasi_steady_gain_rad_s_per_unit": self.quasi_steady_gain,
                "crossover_rad_s": self.crossover, "constraints": self.constraints, "feasible": self.feasible,
                "violations": self.violations, "binding": self.binding}


class DesignSearch:
    """The search over one axis's (P, D, attitude gain) with the other axes fixed."""

    def __init__(self, plant: DiscretePlant, controller: ControllerSet, axis: str, spec: DesignSpec,
                 omega: FloatArray, responses: PlantResponses, target: float) -> None:
        self.plant, self.controller, self.axis, self.spec = plant, controller, axis, spec
        self.omega, self.responses, self.target = omega, responses, target
        self.ranges = controller.ranges
        self.att = controller.attitude_gain_name

    def gains(self, x: Sequence[float]) -> Gains:
        P, D, K = (float(v) for v in x)
        g = self.controller.gains[self.axis]
        return g.with_values(P=P, D=D, I=min(P * self.target / 5.0, self.ranges["I"][1]), **{self.att: K})

    def evaluate(self, x: Sequence[float], *, refine: bool = False,
                 eigenvalues: bool = True) -> tuple[Evaluation, dict[str, float]]:
        ctl = self.controller.with_gains(self.axis, self.gains(x))
        ev = evaluate(self.plant, ctl, self.omega, refine=refine, responses=self.responses, axes=[self.axis],
                      eigenvalues=eigenvalues)
        cons = constraint_values(ev, self.axis, self.spec, self.plant.dt)
        if not eigenvalues:
            cons.pop("closed loop: 1 - spectral radius [1e-3]")
        return ev, cons

    def objective(self, ev: Evaluation, x: Sequence[float]) -> float:
        wc = ev.axes[self.axis].rate.crossover
        miss = math.log(wc / self.target) ** 2 if math.isfinite(wc) and wc > 0 else 25.0
        return miss - 0.05 * float(x[2]) / self.ranges[self.att][1]

    def bounds(self) -> list[tuple[float, float]]:
        (p0, p1), (d0, d1), (k0, k1) = self.ranges["P"], self.ranges["D"], self.ranges[self.att]
        return [(max(p0, p1 * 1e-3), p1), (d0, d1), (max(k0, 0.5), k1)]

    def run(self, start: Sequence[float] | None = None) -> tuple[list[float], Evaluation, dict[str, float]]:
        """Screen a log grid on the margins, keep the best candidate whose closed loop is stable, polish
        it with SLSQP (kept only when it stays feasible and improves the objective).  A feasible ``start``
        (the previous round's gains) replaces the screening."""
        (p0, p1), (d0, d1), (k0, k1) = self.bounds()
        if start is not None:
            ev, cons = self.evaluate(list(start))
            if not violations(cons):
                return self._polish((list(start), ev, cons))
        grid = [[float(P), float(D), float(K)] for P in np.geomspace(p0, p1, 7)
                for D in [d0, *np.geomspace(max(d1 * 3e-3, d0 + 1e-9), d1, 4)] for K in np.linspace(k0, k1, 4)]
        ranked = []
        for x, a in zip(grid, axis_screening(self.controller, self.responses, self.axis,
                                             [self.gains(x) for x in grid]), strict=True):
            ev = Evaluation({self.axis: a}, np.zeros(0, dtype=complex), True)
            cons = constraint_values(ev, self.axis, self.spec, self.plant.dt)
            cons.pop("closed loop: 1 - spectral radius [1e-3]")
            worst = min(float(np.min(_normalised(cons))), 0.0)
            ranked.append((-worst, self.objective(ev, x), x))
        ranked.sort(key=lambda r: (r[0], r[1]))
        chosen = None
        for _, _, x in ranked[:12]:  # stability of the best screened candidates, in order
            ev, cons = self.evaluate(x)
            if cons["closed loop: 1 - spectral radius [1e-3]"] > 0:
                chosen = (x, ev, cons)
                break
        if chosen is None:
            x = ranked[0][2]
            chosen = (x, *self.evaluate(x))
        return self._polish(chosen)

    def _polish(self, chosen: tuple[list[float], Evaluation, dict[str, float]]
                ) -> tuple[list[float], Evaluation, dict[str, float]]:
        (p0, p1), (d0, d1), (k0, k1) = self.bounds()
        x0 = np.array(chosen[0])
        scale = np.array([p1, max(d1, 1e-6), k1])
        lower, upper = np.array([b[0] for b in self.bounds()]), np.array([b[1] for b in self.bounds()])

        seen: dict[bytes, tuple[Evaluation, dict[str, float]]] = {}

        def at(u: FloatArray) -> tuple[list[float], Evaluation, dict[str, float]]:
            # SLSQP asks for the objective and the constraints at the same points (and its finite
            # differences step both alike): one evaluation each (the objective needs no eigenvalues,
            # the constraints do; the margins are the same)
            x = np.asarray(u, dtype=float) * scale
            key = x.tobytes()
            if key not in seen:
                seen[key] = self.evaluate(list(x))
            return list(x), *seen[key]

        def fun(u: FloatArray) -> float:
            x, ev, _ = at(u)
            return self.objective(ev, x)

        def constraints(u: FloatArray) -> FloatArray:
            return _normalised(at(u)[2])

        if not violations(chosen[2]):
            res = scipy.optimize.minimize(fun, x0 / scale, method="SLSQP",
                                          bounds=list(zip(lower / scale, upper / scale, strict=True)),
                                          constraints=[{"type": "ineq", "fun": constraints}],
                                          options={"maxiter": 8, "ftol": 1e-4})
            x1 = np.clip(res.x * scale, lower, upper)
            ev1, c1 = self.evaluate(list(x1), refine=True)
            if not violations(c1) and self.objective(ev1, list(x1)) <= fun(x0 / scale):
                return [float(v) for v in x1], ev1, c1
        ev, c = self.evaluate(list(x0), refine=True)
        return [float(v) for v in x0], ev, c


def design_axes(model: LinearModel, plant: DiscretePlant, controller: ControllerSet, spec: DesignSpec,
                axes: Sequence[str], *, rounds: int = 2,
                progress: Callable[[str], None] | None = None
                ) -> tuple[ControllerSet, dict[str, AxisDesign], list[str]]:
    """Design every axis in ``axes`` in turn (``rounds`` times round); returns the controller, per-axis results
    and notes."""
    omega = design_grid(plant.dt, 300)
    all_axes = [a for a in AXES if a.name in controller.gains]
    signals = [a.rate for a in all_axes] + [a.attitude for a in all_axes]
    responses = PlantResponses(plant, omega, signals, [a.input for a in all_axes])
    full = with_attitudes(model)
    info: dict[str, tuple[float, float, float]] = {}
    notes: list[str] = []
    for name in axes:
        ax = axis_named(name)
        k = plant.mixer_gain[plant.inputs.index(ax.input)]
        target, w135 = crossover_target(plant, ax.rate, ax.input, controller.loop_rate_hz)
        if spec.crossover_rad_s > 0:
            target = spec.crossover_rad_s
        gqs = quasi_steady_gain(full, ax.rate, ax.input, w135 / 2.0, k)
        info[name] = (target, w135, gqs)
        ff = 1.0 / gqs if gqs > 0 else 0.0
        lo, hi = controller.ranges["FF"]
        if not lo <= ff <= hi:
            notes.append(f"{name}: FF = 1/|G_qs| = {ff:.4g} is outside its range [{lo:g}, {hi:g}]; set to "
                         f"{min(max(ff, lo), hi):g} (the margins include it)")
            ff = min(max(ff, lo), hi)
        g = controller.gains[name]
        if isinstance(g, ACPIDGains):
            g = g.with_values(FF=ff)
        else:
            g = g.with_values(FF=ff, K=1.0)
        controller = controller.with_gains(name, g)
    results: dict[str, AxisDesign] = {}
    for r in range(rounds):
        for name in axes:
            target, w135, gqs = info[name]
            if progress:
                progress(f"design: {name} axis, round {r + 1} of {rounds} (crossover target {target:.3g} rad/s)")
            search = DesignSearch(plant, controller, name, _tightened(spec), omega, responses, target)
            previous = results.get(name)
            x, ev, cons = search.run(None if previous is None else _vector(previous.gains, controller))
            controller = controller.with_gains(name, search.gains(x))
            results[name] = AxisDesign(name, controller.gains[name], target, w135, gqs, cons,
                                       ev.axes[name].coupled.crossover, _range_violations(controller, name))
    return controller, results, notes


def _vector(gains: Gains, controller: ControllerSet) -> list[float]:
    g = gains.to_dict()
    return [g["P"], g["D"], g[controller.attitude_gain_name]]


DESIGN_MARGIN = {"gain_margin_db": 0.25, "phase_margin_deg": 1.0, "disk_margin": 0.02, "delay_margin_periods": 0.1,
                 "sensitivity_peak_db": -0.25, "drp_db": -0.25}
"""How much inside each bound the search aims (the final check uses the bounds themselves on a finer grid,
with every axis at its final gains)."""


def _tightened(spec: DesignSpec) -> DesignSpec:
    return replace(spec, **{k: getattr(spec, k) + v for k, v in DESIGN_MARGIN.items()})


def _range_violations(controller: ControllerSet, axis: str) -> dict[str, float]:
    out = {}
    for key, value in controller.gains[axis].to_dict().items():
        if key in controller.ranges:
            lo, hi = controller.ranges[key]
            if value < lo - 1e-12:
                out[f"{key} inside its range [{lo:g}, {hi:g}]"] = lo - value
            elif value > hi + 1e-12:
                out[f"{key} inside its range [{lo:g}, {hi:g}]"] = value - hi
    return out

