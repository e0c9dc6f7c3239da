"""Minimal-structure state spaces of each axis's controller, for closed-loop eigenvalues.

The frequency responses add the blocks of an axis (rate and attitude feedback) as transfer functions;
realising each block separately would duplicate the shared integrator, and the copy that the loop
cannot see would sit at z = 1.  So each axis is realised as the firmware computes it, one state
space with inputs ``(rate, attitude)`` and output ``u``, every filter and the integrator once:

* ArduPilot: ``rt = −ANG_P φ``; ``t_f = F_T rt``; ``e = t_f − H_g p``; ``u = C_fb e + C_ff t_f``;
* PX4: ``sp = −ATT_P φ``; ``e = sp − F_G p``; ``u = K(P + I T/(z−1)) e + FF sp − K D F_DG (1 − z⁻¹)/T p``.
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray
from .ardupilot import ACPIDGains
from .discrete import DiscreteTF, biquad_lowpass, difference
from .px4 import PX4RateGains

__all__ = ["StateSpace", "axis_state_space"]

StateSpace = tuple[FloatArray, FloatArray, FloatArray, FloatArray]


def _with_input(ss: StateSpace, row: FloatArray) -> StateSpace:
    """``ss`` driven by ``row · v`` of a vector input ``v``."""
    A, B, C, D = ss
    row = np.asarray(row, dtype=float)[None, :]
    return A, B @ row, C, D @ row


def _series(first: StateSpace, second: StateSpace) -> StateSpace:
    """``second ∘ first``."""
    A1, B1, C1, D1 = first
    A2, B2, C2, D2 = second
    n1, n2 = A1.shape[0], A2.shape[0]
    A = np.block([[A1, np.zeros((n1, n2))], [B2 @ C1, A2]])
    B = np.vstack([B1, B2 @ D1])
    C = np.hstack([D2 @ C1, C2])
    return A, B, C, D2 @ D1


def _sum(a: StateSpace, b: StateSpace, sign: float = 1.0) -> StateSpace:
    """``a + sign·b`` (same inputs)."""
    A1, B1, C1, D1 = a
    A2, B2, C2, D2 = b
    n1, n2 = A1.shape[0], A2.shape[0]
    A = np.block([[A1, np.zeros((n1, n2))], [np.zeros((n2, n1)), A2]])
    return A, np.vstack([B1, B2]), np.hstack([C1, sign * C2]), D1 + sign * D2


def _ss(tf: DiscreteTF) -> StateSpace:
    return tf.state_space()


def axis_state_space(gains: ACPIDGains | PX4RateGains, dt: float, gyro_hz: float, dgyro_hz: float,
                     attitude: bool) -> StateSpace:
    """The axis controller ``u = f(rate, attitude)`` as one discrete state space (inputs ``[rate, attitude]``)."""
    k_att = gains.ANG_P if isinstance(gains, ACPIDGains) else gains.ATT_P
    att_row = np.array([0.0, -k_att if attitude else 0.0])
    rate_row = np.array([1.0, 0.0])
    if isinstance(gains, ACPIDGains):
        target = _with_input(_ss(gains.target_filter(dt)), att_row)
        measured = _with_input(_ss(biquad_lowpass(gyro_hz, dt)), rate_row)
        error = _sum(target, measured, -1.0)
        return _sum(_series(error, _ss(gains.feedback(dt))), _series(target, _ss(gains.feedforward(dt))))
    measured = _with_input(_ss(biquad_lowpass(gyro_hz, dt)), rate_row)
    setpoint = (np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), att_row[None, :])
    error = _sum(setpoint, measured, -1.0)
    out = _series(error, _ss(gains.error_path(dt)))
    out = _sum(out, (np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), gains.FF * att_row[None, :]))
    deriv = _with_input(_ss(biquad_lowpass(dgyro_hz, dt) * difference(dt) * (gains.K * gains.D)), rate_row)
    return _sum(out, deriv, -1.0)
