"""Margins over the identified uncertainty: draws from the calibrated Cramér–Rao covariance (docs/control.md §9).

``N`` draws (default 256, seeded: ``numpy.random.default_rng(seed)``) of the free parameters from
``N(θ̂, Σ_cal)``, ``Σ_cal`` the Gauss–Newton covariance scaled by the calibration multiple of
:mod:`minirotor.ident.accuracy` (the calibrated Cramér–Rao bounds squared on its diagonal), each draw
clipped to its parameter's bounds; a parameter without a finite bound (not determined) is held at its
estimate and named.  Every draw's model is sampled at the loop rate and the designed controller closed
around it: the worst case and the 5th percentile of each margin of each axis (loop at a time, everything
closed), and how many draws are unstable.  The draws are split into chunks evaluated by
``executor.map`` when an executor is given, in order, so the result is bit-identical with and without.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._files import write_text
from .._threads import single_threaded
from .._typing import FloatArray
from ..errors import ArgumentError, ModelError
from ..model.linear import LinearModel
from ..model.parameters import ParameterSet
from ..model.structure import ModelStructure
from .evaluate import coupled_screenings, design_grid
from .loops import is_stable
from .plant import DiscretePlant, sampled_plant
from .spec import DesignSpec
from .targets import ControllerSet

__all__ = ["ParameterCovariance", "RobustResult", "robust_margins", "METRICS"]

METRICS = ("gain_margin_db", "phase_margin_deg", "disk_margin", "delay_margin_periods", "sensitivity_peak_db")
"""The margins drawn (sensitivity peak: the worst case is the largest)."""


@dataclass(frozen=True)
class ParameterCovariance:
    """Calibrated covariance of the estimated parameters (names, estimates, covariance, in SI)."""

    names: tuple[str, ...]
    values: FloatArray
    covariance: FloatArray

    def __post_init__(self) -> None:
        n = len(self.names)
        v = np.asarray(self.values, dtype=float)
        c = np.asarray(self.covariance, dtype=float)
        if v.shape != (n,) or c.shape != (n, n):
            raise ArgumentError(f"covariance of {n} parameters needs {n} values and an {n}x{n} matrix, got "
                                f"{v.shape} and {c.shape}")
        object.__setattr__(self, "values", v)
        object.__setattr__(self, "covariance", c)

    @classmethod
    def from_accuracy(cls, accuracy) -> ParameterCovariance:  # accuracy: minirotor.ident.accuracy.Accuracy
        """From a fit's :class:`~minirotor.ident.accuracy.Accuracy`: the calibrated covariance D·C·D.

        D = diag(calibrated CR / CR) per parameter (the calibration is per parameter,
        docs/method.md), so each draw's marginal standard deviation is that parameter's calibrated
        bound and the correlations are the fit's.  A parameter without a finite bound of both kinds
        takes the median ratio of the others.
        """
        cr = np.asarray(accuracy.cramer_rao, dtype=float)
        cal = np.asarray(accuracy.calibrated_cramer_rao, dtype=float)
        finite = np.isfinite(cr) & (cr > 0) & np.isfinite(cal)
        if not np.any(finite):
            raise ArgumentError("the fit has no finite calibrated Cramér–Rao bound: no covariance to draw from")
        ratio = np.full(cr.shape, float(np.median(cal[finite] / cr[finite])))
        ratio[finite] = cal[finite] / cr[finite]
        cov = np.asarray(accuracy.covariance, dtype=float) * np.outer(ratio, ratio)
        return cls(tuple(accuracy.names), np.asarray(accuracy.values, dtype=float), cov)

    def to_json(self, path: str | Path) -> Path:
        data = {"format": "minirotor parameter covariance 1", "names": list(self.names),
                "values": [float(v) for v in self.values],
                "covariance": [[float(x) if math.isfinite(x) else None for x in row] for row in self.covariance]}
        return write_text(path, json.dumps(data, indent=1) + "\n")

    @classmethod
    def from_json(cls, path: str | Path) -> ParameterCovariance:
        try:
            data = json.loads(Path(path).read_text(encoding="utf-8"))
            names = tuple(str(n) for n in data["names"])
            values = np.array(data["values"], dtype=float)
            cov = np.array([[math.inf if x is None else x for x in row] for row in data["covariance"]], dtype=float)
        except (KeyError, TypeError, ValueError) as exc:
            raise ArgumentError(f"{str(path)!r} is not a minirotor covariance file ({exc}); write one with "
                                "minirotor identify --covariance FILE") from None
        return cls(names, values, cov)


def _draws(cov: ParameterCovariance, parameters: ParameterSet, n: int, seed: int) -> tuple[FloatArray, list[str]]:
    names = list(cov.names)
    unknown = [p for p in names if p not in parameters.names]
    if unknown:
        raise ArgumentError(f"covariance parameters {unknown} are not parameters of the model")
    diag = np.diag(cov.covariance)
    held = [p for p, d in zip(names, diag, strict=True) if not (math.isfinite(d) and d >= 0)]
    use = [i for i, p in enumerate(names) if p not in held]
    C = cov.covariance[np.ix_(use, use)]
    C = 0.5 * (C + C.T)
    w, V = np.linalg.eigh(C)
    root = V * np.sqrt(np.clip(w, 0.0, None))  # C = root rootᵀ, tolerant of rounding below zero
    rng = np.random.default_rng(seed)
    base = np.array([parameters.value(p) for p in names])
    out = np.tile(base, (n, 1))
    out[:, use] = cov.values[use] + rng.standard_normal((n, len(use))) @ root.T
    for k, p in enumerate(names):
        par = parameters[p]
        out[:, k] = np.clip(out[:, k], par.lower, par.upper)
    return out, held


def _chunk(args) -> list[dict[str, dict[str, float]] | None]:
    structure, parameters, names, rows, controller, mixer, hold, omega = args
    plants: list[DiscretePlant | None] = []
    for row in rows:
        try:
            model = LinearModel.from_parameters(structure, parameters.with_values(**dict(zip(names, row, strict=True))))
            plants.append(sampled_plant(model, controller.loop_rate_hz, mixer_gain=mixer, delay_includes_hold=hold))
        except ModelError:
            plants.append(None)
    screened = iter(coupled_screenings([p for p in plants if p is not None], controller, omega))
    results: list[dict[str, dict[str, float]] | None] = []
    for plant in plants:
        if plant is None:
            results.append(None)
            continue
        margins, eig = next(screened)
        per: dict[str, dict[str, float]] = {"_": {"stable": float(is_stable(eig))}}
        for axis, m in margins.items():
            per[axis] = {"gain_margin_db": abs(m.gain_margin_db), "phase_margin_deg": math.degrees(m.phase_margin),
                         "disk_margin": m.disk_margin, "delay_margin_periods": m.delay_margin / plant.dt,
                         "sensitivity_peak_db": m.sensitivity_peak_db}
        results.append(per)
    return results


@dataclass(frozen=True)
class RobustResult:
    """Worst case and 5th percentile of every margin per axis over the draws; unstable and failed counts."""

    draws: int
    seed: int
    unstable: int
    failed: int
    held: tuple[str, ...]
    worst: dict[str, dict[str, float]]
    percentile5: dict[str, dict[str, float]]
    values: dict[str, dict[str, FloatArray]]
    violations: dict[str, float]

    def to_dict(self) -> dict[str, object]:
        return {"draws": self.draws, "seed": self.seed, "unstable": self.unstable, "failed": self.failed,
                "held_at_estimate": list(self.held), "worst": self.worst, "percentile_5": self.percentile5,
                "violations": self.violations}


@single_threaded
def robust_margins(structure: ModelStructure, parameters: ParameterSet, covariance: ParameterCovariance,
                   controller: ControllerSet, *, mixer_gain: float | Mapping[str, float], spec: DesignSpec,
                   delay_includes_hold: bool = False, executor: Executor | None = None,
                   chunks: int = 8) -> RobustResult:
    """The designed ``controller`` on ``spec.draws`` models drawn from ``covariance`` (module notes)."""
    n = int(spec.draws)
    if n < 1:
        raise ArgumentError(f"draws = {n}; expected at least 1")
    samples, held = _draws(covariance, parameters, n, int(spec.seed))
    omega = design_grid(1.0 / controller.loop_rate_hz, 400)
    bounds = np.linspace(0, n, min(chunks, n) + 1).astype(int)
    parts = [samples[a:b] for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
    args = [(structure, parameters, covariance.names, p, controller, mixer_gain, delay_includes_hold, omega)
            for p in parts]
    mapped = executor.map(_chunk, args) if executor is not None else map(_chunk, args)
    rows = [r for part in mapped for r in part]
    ok = [r for r in rows if r is not None]
    unstable = sum(1 for r in ok if not r["_"]["stable"])
    axes = [a for a in controller.gains]
    values = {a: {k: np.array([r[a][k] for r in ok]) for k in METRICS} for a in axes}
    worst: dict[str, dict[str, float]] = {}
    p5: dict[str, dict[str, float]] = {}
    for a in axes:
        worst[a], p5[a] = {}, {}
        for k in METRICS:
            v = values[a][k]
            high_bad = k == "sensitivity_peak_db"
            worst[a][k] = float(np.max(v) if high_bad else np.min(v)) if v.size else math.nan
            p5[a][k] = float(np.percentile(v, 95 if high_bad else 5)) if v.size else math.nan
    bad: dict[str, float] = {}
    for a in axes:
        if worst[a]["phase_margin_deg"] < spec.robust_phase_margin_deg:
            bad[f"{a}: robust worst phase margin [deg]"] = spec.robust_phase_margin_deg - worst[a]["phase_margin_deg"]
        if worst[a]["gain_margin_db"] < spec.robust_gain_margin_db:
            bad[f"{a}: robust worst |gain margin| [dB]"] = spec.robust_gain_margin_db - worst[a]["gain_margin_db"]
    if unstable:
        bad["robust: unstable draws"] = float(unstable)
    return RobustResult(n, int(spec.seed), unstable, n - len(ok), tuple(held), worst, p5, values, bad)

