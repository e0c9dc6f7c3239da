"""The seed's electronic stabilizer bar: rate feedback on the flybarless model that flies like the bar.

The seed notes that "the effect of the stabilizer bar can be obtained by the use of a simple feedback
loop".  In the quasi-steady reduction (seed Eq. 11) the bar adds ``B_d τ_s`` to the disc's lag per unit
rate and ``B_d D_lat`` to its cyclic gain (``C_lon``, ``A_c`` for pitch).  On the model without the bar
(``B_d = A_c = 0``: the bar no longer moves the rotor), the feedback ``δ = K_ff δ_cmd − K_p p`` gives
``b = −(τ_f + B_lat K_p) p + B_lat K_ff δ_cmd``, so

``K_p = B_d τ_s / B_lat`` and ``K_ff = 1 + B_d D_lat / B_lat``

reproduce the bar-equipped vehicle's Table 7 damping, rate sensitivity and time constant exactly in the
quasi-steady model.  The bar acts through its own lag τ_s (its flapping, seed Eq. 3), and the bandwidth
depends on it: without the lag the −135° bandwidth of the R-50's roll doubles (44 against 20.5 rad/s).
So the feedback goes through the same lag, as an electronic flybar does (ArduPilot: the error filter
FLTE at 1/(2π τ_s) Hz): ``δ = δ_cmd + (K_ff − 1) f − K_p e`` with ``τ_s ė = p − e``, ``τ_s ḟ = δ_cmd − f``.
On the full model without the bar (rotor dynamics and the other axes kept) the rate sensitivity at
1 rad/s, the −135° phase bandwidth and the ADS-33 bandwidth are compared with the bar's
(tests/control_design/test_flybar.py).  In the firmware's units, with the mixer gain ``k``: P = K_p/k
per rad/s through FLTE = 1/(2π τ_s) Hz.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ArgumentError
from ..model.linear import LinearModel
from ..model.presets import Preset
from ..qualities import flying_qualities, frequency_metrics

__all__ = ["ElectronicBar", "electronic_bar"]

_SYMBOLS = {"roll": ("p", "lat", "Blat", "Bd", "Dlat"), "pitch": ("q", "lon", "Alon", "Ac", "Clon")}


@dataclass(frozen=True)
class ElectronicBar:
    """Rate-feedback gains per axis and the metrics of the bar-equipped and the fed-back flybarless models."""

    gains: dict[str, tuple[float, float]]  # axis -> (K_p [input per rad/s], K_ff [1])
    with_bar: dict[str, dict[str, float]]
    flybarless: dict[str, dict[str, float]]
    table7: dict[str, dict[str, float]]

    def to_dict(self) -> dict[str, object]:
        return {"gains": {a: {"K_p": kp, "K_ff": kff} for a, (kp, kff) in self.gains.items()},
                "with_bar": self.with_bar, "flybarless_with_feedback": self.flybarless, "table7": self.table7}


def _metrics(model: LinearModel, rate: str, input: str) -> dict[str, float]:
    m = frequency_metrics(model, rate, input, omega=np.geomspace(0.1, 200.0, 3000))
    return {"gain_at_1rad_s": m.gain_at_1rad_s, "phase_bandwidth_rad_s": m.phase_bandwidth,
            "ads33_bandwidth_rad_s": m.ads33.omega_bw}


def electronic_bar(preset: Preset, axes: tuple[str, ...] = ("roll", "pitch")) -> ElectronicBar:
    """The flybarless equivalent of ``preset``'s stabilizer bar (module notes)."""
    values = preset.parameters.values()
    missing = [s for a in axes for s in _SYMBOLS[a][2:] + ("tau_s",) if s not in values]
    if missing:
        raise ArgumentError(f"{preset.name!r} has no stabilizer-bar parameters {sorted(set(missing))}: nothing to replace")
    full = preset.model()
    bare = LinearModel.from_parameters(preset.structure, preset.parameters.with_values(Bd=0.0, Ac=0.0))
    n, m = len(bare.states), len(bare.inputs)
    # two filter states per axis: the lagged rate e and the lagged command f (time constant tau_s)
    k = 2 * len(axes)
    A = np.zeros((n + k, n + k))
    A[:n, :n] = bare.A
    Bcl = np.zeros((n + k, m))
    Bcl[:n] = bare.B
    gains: dict[str, tuple[float, float]] = {}
    tau_s = values["tau_s"]
    for i, axis in enumerate(axes):
        rate, inp, cyc, bar, bar_cyc = _SYMBOLS[axis]
        kp = values[bar] * tau_s / values[cyc]
        kff = 1.0 + values[bar] * values[bar_cyc] / values[cyc]
        gains[axis] = (kp, kff)
        j = bare.inputs.index(inp)
        e, f = n + 2 * i, n + 2 * i + 1
        b = np.asarray(bare.B[:, j])
        # delta = delta_cmd + (K_ff - 1) f - K_p e ;  tau_s e' = -e + p ;  tau_s f' = -f + delta_cmd
        A[:n, e] -= b * kp
        A[:n, f] += b * (kff - 1.0)
        A[e, :n] = np.asarray(bare.C[bare.outputs.index(rate)]) / tau_s
        A[e, e] = A[f, f] = -1.0 / tau_s
        Bcl[f, j] = 1.0 / tau_s
    C = np.hstack([bare.C, np.zeros((len(bare.outputs), k))])
    closed = LinearModel(A, Bcl, C, bare.D, (*bare.states, *(f"{x}_{a}" for a in axes for x in ("e", "f"))),
                         bare.inputs, bare.outputs, bare.delays, f"{preset.name} flybarless with rate feedback")
    fq = flying_qualities(preset)
    with_bar, fb, t7 = {}, {}, {}
    for axis in axes:
        rate, inp = _SYMBOLS[axis][:2]
        q = fq.axis(axis, stabilizer=True)  # type: ignore[arg-type]
        if q.rate_sensitivity is None or q.time_constant is None:
            raise ArgumentError(f"{preset.name!r}: the {axis} axis has no quasi-steady rate sensitivity or time "
                                "constant with the bar (seed Table 3): nothing to reproduce")
        t7[axis] = {"rate_sensitivity_rad_s": float(q.rate_sensitivity), "time_constant_s": float(q.time_constant)}
        with_bar[axis] = _metrics(full, rate, inp)
        fb[axis] = _metrics(closed, rate, inp)
        kp, _ = gains[axis]
        cyclic, tau_f = float(values[_SYMBOLS[axis][2]]), float(values["tau_f"])
        spring = float(values["Lb" if axis == "roll" else "Ma"])
        fb[axis]["quasi_steady_time_constant_s"] = 1.0 / (spring * (tau_f + cyclic * kp))
    return ElectronicBar(gains, with_bar, fb, t7)
