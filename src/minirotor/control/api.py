"""``design_controller``: from a model to gains with margins, checked coupled, ready to export.

The steps (docs/control.md): sample the plant at the loop rate with its delays (:mod:`.plant`); start
from the vehicle's current gains (a parameter file) or the firmware's defaults; design every axis
(:mod:`.design`); close every loop and check the whole (:mod:`.coupled`); choose INPUT_TC; and, given
the parameter covariance, the robust check over draws (:mod:`.robust`).  Nothing is exported unless
every constraint is met on the nominal coupled loop (:meth:`ControllerDesign.require`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace

import numpy as np

from .._threads import single_threaded
from ..errors import ArgumentError, DesignError
from ..model.linear import LinearModel
from ..model.parameters import ParameterSet
from ..model.structure import ModelStructure
from ..qualities.bandwidth import bandwidth
from .ardupilot import ACPIDGains
from .coupled import CoupledCheck, attitude_command_response, coupled_check
from .design import AxisDesign, constraint_values, design_axes, violations
from .evaluate import PlantResponses, design_grid
from .params import ardupilot_names, px4_names
from .plant import AXES, DiscretePlant, sampled_plant
from .px4 import PX4RateGains
from .robust import ParameterCovariance, RobustResult, robust_margins
from .spec import DesignSpec
from .targets import TARGETS, ControllerSet, default_controller

__all__ = ["ControllerDesign", "design_controller", "controller_from_params", "INPUT_TC_RANGE", "demands"]

INPUT_TC_RANGE = (0.05, 0.5)
"""ATC_INPUT_TC from "very crisp" to "very soft" (AC_AttitudeControl.cpp parameter documentation)."""


def controller_from_params(target: str, axes: Sequence[str], params: Mapping[str, float] | None,
                           version: str = "4.6") -> ControllerSet:
    """The vehicle's present controller: the firmware's defaults overridden by ``params``.

    ArduPilot: SCHED_LOOP_RATE, INS_GYRO_FILTER, ATC_RAT_*, ATC_ANG_*_P, ATC_INPUT_TC; PX4:
    IMU_GYRO_RATEMAX, IMU_GYRO_CUTOFF, IMU_DGYRO_CUTOFF, MC_*RATE_*, MC_*_INT_LIM, MC_*_P.
    """
    params = dict(params or {})
    if target == "ardupilot-heli":
        rate = params.get("SCHED_LOOP_RATE", 400.0)
    elif target == "px4":
        rate = params.get("IMU_GYRO_RATEMAX", 400.0)
    else:
        raise ArgumentError(f"target {target!r}; expected one of {list(TARGETS)}")
    if not rate > 0:
        raise ArgumentError(f"loop rate {rate!r} Hz in the parameter file; expected a positive number")
    base = default_controller(target, float(rate), tuple(axes))
    gains = {}
    for name in axes:
        g = base.gains[name]
        names = ardupilot_names(name, version) if target == "ardupilot-heli" else px4_names(name)
        given = {k: params[p] for k, p in names.items() if p in params}
        gains[name] = g.with_values(**given)
    if target == "ardupilot-heli":
        return replace(base, gains=gains, gyro_filter_hz=params.get("INS_GYRO_FILTER", base.gyro_filter_hz),
                       input_tc=params.get("ATC_INPUT_TC", base.input_tc))
    return replace(base, gains=gains, gyro_filter_hz=params.get("IMU_GYRO_CUTOFF", base.gyro_filter_hz),
                   dgyro_filter_hz=params.get("IMU_DGYRO_CUTOFF", base.dgyro_filter_hz))


@dataclass(frozen=True)
class ControllerDesign:
    """A designed controller with every check.  ``feasible`` only when every constraint is met."""

    controller: ControllerSet
    present: ControllerSet
    axes: dict[str, AxisDesign]
    coupled: CoupledCheck
    spec: DesignSpec
    plant: DiscretePlant
    pilot: dict[str, dict[str, float]] = field(default_factory=dict)
    robust: RobustResult | None = None
    notes: tuple[str, ...] = ()

    @property
    def nominal_violations(self) -> dict[str, float]:
        out = {}
        for name, a in self.axes.items():
            cons = constraint_values(self.coupled.evaluation, name, self.spec, self.plant.dt)
            out.update({f"{name}: {k}": v for k, v in violations(cons).items()})
            out.update({f"{name}: {k}": v for k, v in a.range_violations.items()})
        if not self.coupled.stable:
            out["coupled closed loop: spectral radius above 1"] = self.coupled.evaluation.spectral_radius - 1.0
        return out

    @property
    def robust_violations(self) -> dict[str, float]:
        return {} if self.robust is None else dict(self.robust.violations)

    @property
    def feasible(self) -> bool:
        return not self.nominal_violations and not self.robust_violations

    def require(self) -> None:
        """Raise :class:`DesignError` naming what binds and by how much unless :attr:`feasible`."""
        bad = {**self.nominal_violations, **self.robust_violations}
        if bad:
            worst = "; ".join(f"{k} short by {v:.3g}" for k, v in bad.items())
            raise DesignError(f"the design does not meet its constraints ({worst}); nothing is exported")

    def parameters(self, version: str = "4.6") -> dict[str, float]:
        """The designed parameters by firmware name (every designed gain; see :func:`params.changed`)."""
        out: dict[str, float] = {}
        for name in self.axes:
            g = self.controller.gains[name].to_dict()
            names = ardupilot_names(name, version) if self.controller.target == "ardupilot-heli" else px4_names(name)
            keys = ("P", "I", "D", "FF", "ANG_P") if self.controller.target == "ardupilot-heli" else \
                ("P", "I", "D", "FF", "K", "ATT_P")
            out.update({names[k]: g[k] for k in keys})
        if self.controller.target == "ardupilot-heli":
            out["ATC_INPUT_TC"] = self.controller.input_tc
        return out

    def to_dict(self) -> dict[str, object]:
        return {
            "target": self.controller.target, "loop_rate_hz": self.controller.loop_rate_hz,
            "feasible": self.feasible, "violations": {**self.nominal_violations, **self.robust_violations},
            "mixer_gain": list(self.plant.mixer_gain), "delays_s": list(self.plant.delays),
            "delay_includes_hold": self.plant.delay_includes_hold,
            "controller": self.controller.to_dict(), "present": self.present.to_dict(),
            "axes": {a: d.to_dict() for a, d in self.axes.items()}, "coupled": self.coupled.to_dict(),
            "pilot": self.pilot, "spec": self.spec.to_dict(),
            "robust": None if self.robust is None else self.robust.to_dict(),
            "notes": list(self.notes),
        }


def _pilot(controller: ControllerSet, plant: DiscretePlant, omega: np.ndarray) -> tuple[float, dict]:
    """INPUT_TC = 1/ω_BW of the closed attitude loop (clipped to INPUT_TC_RANGE): the pilot's shaping no
    faster than the loop follows; and the ADS-33 bandwidth and phase delay of the pilot response
    T_pilot = T_att/(TC s + 1) (qualities.bandwidth, attitude response, ACAH rule)."""
    axes = [a for a in AXES if a.name in controller.gains]
    responses = PlantResponses(plant, omega, [a.rate for a in axes] + [a.attitude for a in axes],
                               [a.input for a in axes])
    T = attitude_command_response(controller, responses, omega)
    info: dict[str, dict[str, float]] = {}
    tcs = []
    for c, ax in enumerate(axes):
        if ax.name == "yaw":
            continue
        Tatt = T[responses.signals.index(ax.attitude), c]
        try:
            bw = bandwidth(omega, Tatt, response="attitude", response_type="acah")
        except Exception:  # noqa: BLE001 - a loop whose phase never reaches -135 deg has no bandwidth
            continue
        tcs.append(1.0 / bw.omega_bw)
        info[ax.name] = {"attitude_bandwidth_rad_s": bw.omega_bw}
    tc = float(np.clip(max(tcs), *INPUT_TC_RANGE)) if tcs else controller.input_tc
    for c, ax in enumerate(axes):
        if ax.name not in info:
            continue
        Tp = T[responses.signals.index(ax.attitude), c] / (tc * 1j * omega + 1)
        try:
            bw = bandwidth(omega, Tp, response="attitude", response_type="acah")
            info[ax.name].update({"pilot_bandwidth_rad_s": bw.omega_bw, "pilot_phase_delay_s": bw.phase_delay})
        except Exception:  # noqa: BLE001
            pass
    return tc, info


@single_threaded
def design_controller(model: LinearModel, *, target: str, mixer_gain: float | Mapping[str, float],
                      axes: Sequence[str] = ("roll", "pitch", "yaw"), params: Mapping[str, float] | None = None,
                      spec: DesignSpec | None = None, version: str = "4.6", delay_includes_hold: bool = False,
                      uncertainty: tuple[ModelStructure, ParameterSet, ParameterCovariance] | None = None,
                      executor: Executor | None = None,
                      progress: Callable[[str], None] | None = None) -> ControllerDesign:
    """Design the rate and attitude gains of ``axes`` for ``model`` (see the module notes).

    ``mixer_gain``: the model's input per unit of the firmware's normalised output (required: 1 for a
    model identified against RATE.ROut/POut/YOut, docs/control.md §1).  ``params``: the vehicle's
    present parameters (loop rate, filters, gains), defaults otherwise.
    """
    spec = DesignSpec() if spec is None else spec
    axes = tuple(axes)
    for a in axes:
        ax = next((x for x in AXES if x.name == a), None)
        if ax is None:
            raise ArgumentError(f"axis {a!r}; expected some of {[x.name for x in AXES]}")
        if ax.input not in model.inputs or (ax.rate not in model.outputs and ax.rate not in model.states):
            raise ArgumentError(f"axis {a!r} needs input {ax.input!r} and rate {ax.rate!r}; the model has inputs "
                                f"{model.inputs} and outputs {model.outputs}")
    # every axis the model has is closed (the vehicle flies with all of them); only ``axes`` are designed
    flown = tuple(x.name for x in AXES if x.input in model.inputs and (x.rate in model.outputs or x.rate in model.states))
    present = controller_from_params(target, flown, params, version)
    plant = sampled_plant(model, present.loop_rate_hz, mixer_gain=mixer_gain, delay_includes_hold=delay_includes_hold)
    notes: list[str] = []
    nominal = spec
    robust = None
    for attempt in range(3):
        design = _design_once(model, plant, present, nominal, axes, target, progress)
        if uncertainty is None:
            break
        if progress:
            progress(f"design: robust check over {spec.draws} draws (seed {spec.seed})")
        robust = robust_margins(*uncertainty, design.controller, mixer_gain=mixer_gain, spec=spec,
                                delay_includes_hold=delay_includes_hold, executor=executor)
        pm_short = max([v for k, v in robust.violations.items() if "phase margin" in k], default=0.0)
        gm_short = max([v for k, v in robust.violations.items() if "gain margin" in k], default=0.0)
        if not robust.violations or attempt == 2 or (pm_short == 0 and gm_short == 0):
            break
        nominal = replace(nominal, phase_margin_deg=nominal.phase_margin_deg + pm_short + 1.0,
                           gain_margin_db=nominal.gain_margin_db + gm_short + 0.5)
        notes.append(f"robust worst case short (phase {pm_short:.3g} deg, gain {gm_short:.3g} dB): re-designed with "
                     f"nominal bounds {nominal.phase_margin_deg:.4g} deg, {nominal.gain_margin_db:.4g} dB")
    return replace(design, spec=spec, robust=robust, notes=(*notes, *design.notes))


def _design_once(model: LinearModel, plant: DiscretePlant, present: ControllerSet, spec: DesignSpec,
                 axes: tuple[str, ...], target: str, progress: Callable[[str], None] | None) -> ControllerDesign:
    controller, results, notes = design_axes(model, plant, present, spec, axes, progress=progress)
    omega = design_grid(plant.dt, 600)
    tc, pilot = _pilot(controller, plant, omega) if target == "ardupilot-heli" else (present.input_tc, {})
    controller = replace(controller, input_tc=tc)
    if progress:
        progress("design: coupled check with every loop closed")
    check = coupled_check(plant, controller, omega)
    if target == "ardupilot-heli" and not pilot:
        notes.append(f"ATC_INPUT_TC: the closed attitude loop has no ADS-33 bandwidth (its phase never reaches "
                     f"-135 deg); kept at {tc:g} s")
    for name, a in results.items():
        g = controller.gains[name]
        if isinstance(g, ACPIDGains) and math.isfinite(a.crossover):
            notes.append(f"{name}: heli wiki rule I = FF would give I = {g.FF:.4g}; designed I = {g.I:.4g} "
                         f"(PI zero at a fifth of the crossover target)")
        if isinstance(g, PX4RateGains):
            notes.append(f"{name}: MC_*RATE_K = 1, gains absolute")
    return ControllerDesign(controller, present, results, check, spec, plant, pilot, None, tuple(notes))


def demands(design: ControllerDesign) -> dict[str, dict[str, float]]:
    """What each designed axis demands of the hardware to keep its margins (docs/control.md §6).

    From the crossover ω_c and the phase margin PM of the loop with every loop closed: a loop rate of at
    least 25 ω_c/2π Hz (the crossover target's cap, ω_t ≤ 2π f/25); a gyro low-pass of at least 8 ω_c
    (the biquad then costs under 10° at ω_c); a servo bandwidth ω_s (as a first-order lag) of at least
    ω_c/tan(PM − 45°), so that the servo's lag atan(ω_c/ω_s) fits in the margin above 45°.
    """
    out = {}
    for name, ev in design.coupled.evaluation.axes.items():
        m = ev.coupled
        wc = m.crossover
        spare = m.phase_margin - math.radians(design.spec.phase_margin_deg)
        out[name] = {"crossover_rad_s": wc, "loop_rate_hz_min": 25.0 * wc / (2 * math.pi),
                     "gyro_filter_hz_min": 8.0 * wc / (2 * math.pi),
                     "servo_bandwidth_rad_s_min": wc / math.tan(spare) if spare > 0 else math.inf}
    return out
