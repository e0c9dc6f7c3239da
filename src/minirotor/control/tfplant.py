"""A transfer-function fit as the design's plant (issue 20 item 9; docs/control.md).

``minirotor fit-tf RESPONSES.csv --pair p/lat --order 1/3 -o tf.json`` writes the fit
(:meth:`minirotor.ident.tfresult.TransferFunctionFit.to_dict`: ``pair``, ``numerator``,
``denominator`` highest power first and monic, ``delay_s``, the verdict); ``minirotor design tf.json``
designs the one axis that pair is (``p/lat`` roll, ``q/lon`` pitch, ``r/ped`` yaw) on it.

The rational part ``N(s)/D(s)`` becomes a state space in controllable canonical form
(``ẋ₁ = −a₁x₁ − … − aₙxₙ + u``, ``ẋₖ = xₖ₋₁``, ``y = c₁x₁ + … + cₙxₙ`` with ``N(s) = c₁sⁿ⁻¹ + … + cₙ``),
states ``x1 … xn``; the delay stays exact as the input's delay, sampled at the loop rate with the
rest (:mod:`.plant`).  The fit must be strictly proper: a rate measured at the samples has no
feed-through from the actuator.  A fit that is not trustworthy by the ``identify`` rules is refused
(its reasons named): a plant the data do not determine gives margins that mean nothing.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._typing import FloatArray
from ..errors import ArgumentError, DesignError
from ..model.linear import LinearModel
from .plant import AXES

__all__ = ["TransferFunctionPlant", "transfer_function_model", "read_tf_plant", "is_tf_file"]

TF_KEYS = ("pair", "numerator", "denominator", "delay_s")
"""What a fit-tf result has (TransferFunctionFit.to_dict)."""


def transfer_function_model(numerator: FloatArray, denominator: FloatArray, delay: float, output: str, input: str,
                            name: str = "") -> LinearModel:
    """``N(s)/D(s)·e^(−τs)`` as a :class:`LinearModel` (controllable canonical form, module notes)."""
    num = np.trim_zeros(np.asarray(numerator, dtype=float), "f")
    den = np.trim_zeros(np.asarray(denominator, dtype=float), "f")
    if den.size < 2 or not np.all(np.isfinite(den)) or not np.all(np.isfinite(num)):
        raise ArgumentError(f"denominator {denominator!r}: expected finite coefficients of order >= 1")
    if num.size == 0:
        raise ArgumentError("the numerator is zero: no plant")
    if not (math.isfinite(delay) and delay >= 0):
        raise ArgumentError(f"delay {delay!r} s; expected a finite number >= 0")
    num, den = num / den[0], den / den[0]
    n = den.size - 1
    if num.size > n:
        raise ArgumentError(f"{output}/{input}: numerator order {num.size - 1} >= denominator order {n}; the fit "
                            "must be strictly proper (a rate measured at the samples has no feed-through)")
    A = np.zeros((n, n))
    A[0] = -den[1:]
    A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    B[0, 0] = 1.0
    C = np.zeros((1, n))
    C[0, n - num.size:] = num
    states = tuple(f"x{k + 1}" for k in range(n))
    return LinearModel(A, B, C, np.zeros((1, 1)), states, (input,), (output,), (float(delay),), name)


@dataclass(frozen=True)
class TransferFunctionPlant:
    """A fit-tf result read for design: the model, its axis and where it came from."""

    model: LinearModel
    axis: str
    pair: str
    source: str
    fit: dict

    @property
    def name(self) -> str:
        return f"fit {self.pair}"

    @property
    def title(self) -> str:
        form = self.fit.get("form", "")
        return f"{self.pair} transfer-function fit{f' ({form})' if form else ''} from {Path(self.source).name}"


def is_tf_file(path: str) -> bool:
    """Whether ``path`` is a JSON file with a fit-tf result's keys (a model TOML or a preset name is not)."""
    p = Path(path)
    if p.suffix.lower() != ".json" or not p.is_file():
        return False
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(data, dict) and all(k in data for k in TF_KEYS)


def read_tf_plant(path: str) -> TransferFunctionPlant:
    """Read a fit-tf result (module notes); refuse an untrustworthy fit or a pair that is not an axis."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
        pair = str(data["pair"])
        num = np.array(data["numerator"], dtype=float)
        den = np.array(data["denominator"], dtype=float)
        delay = float(data["delay_s"])
    except (OSError, KeyError, TypeError, ValueError) as exc:
        raise ArgumentError(f"{path!r} is not a fit-tf result ({exc}); write one with minirotor fit-tf ... -o FILE.json"
                            ) from None
    output, sep, input = pair.partition("/")
    axis = next((a for a in AXES if a.rate == output and a.input == input), None)
    if not sep or axis is None:
        raise ArgumentError(f"{path!r} fits the pair {pair!r}; a plant for design is a rate per actuator: one of "
                            f"{[f'{a.rate}/{a.input}' for a in AXES]}")
    if not data.get("trustworthy", False):
        reasons = "; ".join(str(r) for r in data.get("untrustworthy_because", [])) or "no verdict in the file"
        raise DesignError(f"{path!r}: the {pair} fit is not trustworthy ({reasons}); no design on it")
    model = transfer_function_model(num, den, delay, output, input, name=f"fit {pair}")
    return TransferFunctionPlant(model, axis.name, pair, str(path), data)


def band_notes(plant: TransferFunctionPlant, evaluation) -> list[str]:  # evaluation: evaluate.Evaluation
    """Where the designed loop's crossover and margin frequencies lie against the fitted band: outside
    it a margin is the fit's extrapolation, not the data's (said, never hidden)."""
    band = plant.fit.get("band_rad_s")
    if not band or len(band) != 2:
        return [f"{plant.pair}: the fit names no band; every margin is the fit's"]
    lo, hi = float(band[0]), float(band[1])
    m = evaluation.axes[plant.axis].coupled
    out = []
    for label, w in (("crossover", m.crossover), ("gain margin", m.gain_margin_frequency),
                     ("disk margin", m.disk_margin_frequency)):
        if math.isfinite(w):
            where = "inside" if lo <= w <= hi else "outside"
            out.append(f"{plant.axis} {label} at {w:.3g} rad/s: {where} the fitted band {lo:.3g}-{hi:.3g} rad/s"
                       + ("" if where == "inside" else " (extrapolated by the fit)"))
    return out
