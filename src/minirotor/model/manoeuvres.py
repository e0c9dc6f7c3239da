"""Pilot-input manoeuvres for flight tests and simulation: step, doublet, 3-2-1-1, frequency sweeps.

Every function takes the sample times [s] and returns the input [fraction of full deflection] at
those times, zero outside the manoeuvre.  Sweeps follow Tischler & Remple's exponential form with
a low-frequency dwell, or ArduPilot's SystemID chirp exactly (``AP_Math/chirp.cpp``).
"""

from __future__ import annotations

import math

import numpy as np

from .._typing import FloatArray
from ..errors import ModelError

__all__ = [
    "step",
    "doublet",
    "multistep_3211",
    "frequency_sweep",
    "sweep_frequency",
    "ardupilot_chirp",
    "ardupilot_chirp_frequency",
    "TISCHLER_C1",
    "TISCHLER_C2",
]

TISCHLER_C1 = 4.0
"""Exponent of the automated sweep K(t) = C2 (e^{C1 t/T} − 1) (Tischler & Remple, ch. 5)."""
TISCHLER_C2 = 0.0187
"""Scale of K(t); with C1 = 4, K(T) = 1.002, so the sweep ends at ω_max."""


def _time(time: FloatArray) -> FloatArray:
    t = np.asarray(time, dtype=float)
    if t.ndim != 1:
        raise ModelError(f"time must be one-dimensional [s], got shape {t.shape}")
    return t


def _positive(**values: float) -> None:
    for k, v in values.items():
        if not (math.isfinite(v) and v > 0):
            raise ModelError(f"{k}={v!r} must be a positive number")


def step(time: FloatArray, *, amplitude: float, start: float = 0.0, duration: float = math.inf) -> FloatArray:
    """A step of ``amplitude`` from ``start`` [s] lasting ``duration`` [s]."""
    t = _time(time)
    _positive(duration=duration)
    return np.where((t >= start) & (t < start + duration), float(amplitude), 0.0)


def doublet(time: FloatArray, *, amplitude: float, start: float, pulse_width: float) -> FloatArray:
    """``+amplitude`` for ``pulse_width`` [s], then ``−amplitude`` for ``pulse_width``."""
    t = _time(time)
    _positive(pulse_width=pulse_width)
    return _pulses(t, amplitude, start, pulse_width, (1, -1))


def multistep_3211(time: FloatArray, *, amplitude: float, start: float, unit_width: float) -> FloatArray:
    """The 3-2-1-1 multistep: +A for 3Δ, −A for 2Δ, +A for Δ, −A for Δ (Δ = ``unit_width`` [s])."""
    t = _time(time)
    _positive(unit_width=unit_width)
    return _pulses(t, amplitude, start, unit_width, (1, 1, 1, -1, -1, 1, -1))


def _pulses(t: FloatArray, amplitude: float, start: float, width: float, signs: tuple[int, ...]) -> FloatArray:
    k = np.floor((t - start) / width + 1e-9).astype(int)  # sample times on a pulse edge belong to the later pulse
    inside = (k >= 0) & (k < len(signs))
    out = np.zeros_like(t)
    out[inside] = amplitude * np.asarray(signs, dtype=float)[k[inside]]
    return out


def sweep_frequency(
    time: FloatArray, *, omega_min: float, omega_max: float, duration: float, dwell: float = 0.0
) -> FloatArray:
    """Instantaneous frequency [rad/s] of :func:`frequency_sweep` at ``time``.

    ω(t) = ω_min during the dwell, then ω_min + K(τ)(ω_max − ω_min), K(τ) = C2(e^{C1 τ/T} − 1), with
    τ = t − start − dwell and T = duration − dwell.
    """
    t = _time(time)
    sweep = duration - dwell
    tau = np.clip(t - dwell, 0.0, sweep)
    k = TISCHLER_C2 * np.expm1(TISCHLER_C1 * tau / sweep)
    return omega_min + k * (omega_max - omega_min)


def frequency_sweep(
    time: FloatArray,
    *,
    amplitude: float,
    omega_min: float,
    omega_max: float,
    duration: float,
    start: float = 0.0,
    dwell_cycles: float = 2.0,
) -> FloatArray:
    """Exponential frequency sweep with a low-frequency dwell (Tischler & Remple, ch. 5).

    ``amplitude·sin θ(t)``: θ̇ = ω_min for ``dwell_cycles`` periods of ω_min, then the exponential
    sweep of :func:`sweep_frequency` up to ``omega_max`` at ``start + duration``.  The phase is
    continuous; the input is zero outside ``[start, start + duration)``.

    Parameters
    ----------
    time : FloatArray
        Sample times [s].
    amplitude : float
        Input amplitude [fraction of full deflection].
    omega_min, omega_max : float
        Sweep band [rad/s].
    duration : float
        Total length including the dwell [s] (≥ 90 s recommended, docs/method.md §1).
    start : float
        Start time [s].
    dwell_cycles : float
        Number of full periods at ``omega_min`` before the sweep (ArduPilot's guidance: 2).
    """
    t = _time(time)
    _positive(omega_min=omega_min, omega_max=omega_max, duration=duration)
    if omega_max <= omega_min:
        raise ModelError(f"omega_max={omega_max} must exceed omega_min={omega_min} [rad/s]")
    dwell = dwell_cycles * 2.0 * math.pi / omega_min
    if dwell >= duration:
        raise ModelError(
            f"the dwell of {dwell_cycles} cycles at {omega_min} rad/s takes {dwell:.3g} s, "
            f"longer than duration={duration} s"
        )
    local = t - start
    sweep = duration - dwell
    tau = np.clip(local - dwell, 0.0, sweep)
    # θ = ω_min t + (ω_max − ω_min) C2 [ (T/C1)(e^{C1 τ/T} − 1) − τ ]
    theta = omega_min * np.clip(local, 0.0, duration) + (omega_max - omega_min) * TISCHLER_C2 * (
        sweep / TISCHLER_C1 * np.expm1(TISCHLER_C1 * tau / sweep) - tau
    )
    inside = (local >= 0.0) & (local < duration)
    return np.where(inside, amplitude * np.sin(theta), 0.0)


def _chirp_settings(f_start_hz: float, f_stop_hz: float, record: float, const_freq: float) -> None:
    _positive(f_start_hz=f_start_hz, f_stop_hz=f_stop_hz, record=record)
    if not 0 <= const_freq < record:
        raise ModelError(
            f"chirp const_freq={const_freq!r} s, record={record!r} s: need 0 <= const_freq < record "
            "(SID_T_CONST shorter than SID_T_REC)"
        )


def ardupilot_chirp(
    time: FloatArray,
    *,
    magnitude: float,
    f_start_hz: float,
    f_stop_hz: float,
    record: float,
    fade_in: float,
    fade_out: float,
    const_freq: float,
) -> FloatArray:
    """ArduPilot's SystemID chirp (``AP_Math/chirp.cpp``, ``Chirp::update``), vectorised.

    ``time`` is measured from the start of the manoeuvre [s].  Window: raised-cosine fade-in over
    ``fade_in`` and fade-out over ``fade_out``; constant frequency ω_min for ``const_freq`` seconds
    (output ``sin(ω_min t − ω_min t_c)``), then ``sin((ω_min (T − t_c)/B)(e^{B(t − t_c)/(T − t_c)} − 1))``
    with B = ln(ω_max/ω_min).  Parameter names follow ArduPilot's ``SID_*`` options (Hz, s); the
    instantaneous frequency is :func:`ardupilot_chirp_frequency`.
    """
    t = _time(time)
    _chirp_settings(f_start_hz, f_stop_hz, record, const_freq)
    if not (math.isfinite(fade_in) and fade_in >= 0 and math.isfinite(fade_out) and fade_out >= 0):
        raise ModelError(f"chirp fade_in={fade_in!r} s, fade_out={fade_out!r} s must be >= 0")
    w_min, w_max = 2 * math.pi * f_start_hz, 2 * math.pi * f_stop_hz
    window = np.zeros_like(t)
    if fade_in > 0:
        m = (t > 0) & (t <= fade_in)
        window[m] = 0.5 - 0.5 * np.cos(math.pi * t[m] / fade_in)
    window[(t > fade_in) & (t <= record - fade_out)] = 1.0
    if fade_out > 0:
        m = (t > record - fade_out) & (t <= record) & (t > fade_in)
        window[m] = 0.5 - 0.5 * np.cos(math.pi * (t[m] - (record - fade_out)) / fade_out + math.pi)
    out = np.zeros_like(t)
    dwell = (t > 0) & (t <= const_freq)
    out[dwell] = np.sin(w_min * t[dwell] - w_min * const_freq)
    swept = (t > const_freq) & (t <= record)
    if math.isclose(w_min, w_max):
        out[swept] = np.sin(w_min * t[swept])
    else:
        b = math.log(w_max / w_min)
        span = record - const_freq
        out[swept] = np.sin((w_min * span / b) * np.expm1(b * (t[swept] - const_freq) / span))
    return window * magnitude * out


def ardupilot_chirp_frequency(
    time: FloatArray, *, f_start_hz: float, f_stop_hz: float, record: float, const_freq: float
) -> FloatArray:
    """Instantaneous frequency [rad/s] of :func:`ardupilot_chirp` (``Chirp::get_frequency_rads``).

    ω_min up to ``const_freq``, then ω_min e^{B(t − t_c)/(T − t_c)} up to ``record``, ω_max after it
    (B = ln(ω_max/ω_min)); ArduCopter logs it in ``SIDD.F`` [Hz].
    """
    t = _time(time)
    _chirp_settings(f_start_hz, f_stop_hz, record, const_freq)
    w_min, w_max = 2 * math.pi * f_start_hz, 2 * math.pi * f_stop_hz
    omega = np.full_like(t, w_min)
    swept = (t > const_freq) & (t <= record)
    if not math.isclose(w_min, w_max):
        omega[swept] = w_min * np.exp(math.log(w_max / w_min) * (t[swept] - const_freq) / (record - const_freq))
    omega[t > record] = w_max
    return omega
