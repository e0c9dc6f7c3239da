"""Discrete transfer functions in z⁻¹ and the firmware's filters (docs/control.md §2).

A :class:`DiscreteTF` is ``b(z⁻¹)/a(z⁻¹)`` with ``a[0] = 1`` at a sample period ``dt``; it is
evaluated at ``z = e^{jωT}`` (vectorised over frequency), combined in series and in parallel, and
realised as a state space for closed-loop eigenvalues.  The filters are those of the firmware:

* the first-order low-pass of ArduPilot's ``calc_lowpass_alpha_dt`` (libraries/Filter/LowPassFilter.cpp,
  used by libraries/AC_PID/AC_PID.cpp for FLTT/FLTE/FLTD): ``y += α (x − y)`` with
  ``α = T/(T + 1/(2π f))``, so ``H(z) = α/(1 − (1 − α) z⁻¹)``; a cut-off of 0 is no filter;
* the second-order Butterworth biquad of ``LowPassFilter2p`` (libraries/Filter/LowPassFilter2p.cpp,
  ArduPilot's INS_GYRO_FILTER; PX4's ``math::LowPassFilter2p`` for IMU_GYRO_CUTOFF/IMU_DGYRO_CUTOFF),
  bilinear with pre-warping: ``Ω = tan(π f T)``, ``c = 1 + 2 cos(π/4) Ω + Ω²``, ``b = Ω²/c (1, 2, 1)``,
  ``a = (1, 2(Ω² − 1)/c, (1 − 2 cos(π/4) Ω + Ω²)/c)``.

Frequencies are in Hz here only because the firmware's parameters are (FLTT, INS_GYRO_FILTER ...);
every other frequency is in rad/s.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .._typing import ComplexArray, FloatArray
from ..errors import ArgumentError

__all__ = ["DiscreteTF", "lowpass_alpha", "lowpass", "biquad_lowpass", "biquad_coefficients", "unit_delay",
           "integrator", "difference", "constant", "z_of"]


def z_of(omega: FloatArray, dt: float) -> ComplexArray:
    """``z = e^{jωT}`` at frequencies ``omega`` [rad/s] for the sample period ``dt`` [s]."""
    return np.exp(1j * np.asarray(omega, dtype=float) * dt)


@dataclass(frozen=True)
class DiscreteTF:
    """``H(z) = (b0 + b1 z⁻¹ + …)/(1 + a1 z⁻¹ + …)`` at sample period ``dt`` [s]."""

    num: tuple[float, ...]
    den: tuple[float, ...]
    dt: float

    def __post_init__(self) -> None:
        num = tuple(float(x) for x in self.num) or (0.0,)
        den = tuple(float(x) for x in self.den)
        if not den or den[0] == 0.0:
            raise ArgumentError(f"denominator {den} must start with a non-zero coefficient")
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise ArgumentError(f"sample period {self.dt!r} s; expected a positive finite number")
        if not all(math.isfinite(x) for x in (*num, *den)):
            raise ArgumentError(f"non-finite coefficients in {num} / {den}")
        a0 = den[0]
        object.__setattr__(self, "num", tuple(x / a0 for x in num))
        object.__setattr__(self, "den", tuple(x / a0 for x in den))

    def __call__(self, z: ComplexArray) -> ComplexArray:
        """Evaluate at complex ``z`` (any shape)."""
        w = 1.0 / np.asarray(z, dtype=complex)
        out: ComplexArray = np.asarray(np.polyval(self.num[::-1], w) / np.polyval(self.den[::-1], w), dtype=complex)
        return out

    def response(self, omega: FloatArray) -> ComplexArray:
        """``H(e^{jωT})`` at ``omega`` [rad/s]."""
        return self(z_of(omega, self.dt))

    def _same_dt(self, other: DiscreteTF) -> None:
        if not math.isclose(self.dt, other.dt, rel_tol=1e-12):
            raise ArgumentError(f"sample periods differ: {self.dt} s and {other.dt} s")

    def __mul__(self, other: DiscreteTF | float) -> DiscreteTF:
        if not isinstance(other, DiscreteTF):
            return DiscreteTF(tuple(float(other) * b for b in self.num), self.den, self.dt)
        self._same_dt(other)
        return DiscreteTF(tuple(np.convolve(self.num, other.num)), tuple(np.convolve(self.den, other.den)), self.dt)

    __rmul__ = __mul__

    def __add__(self, other: DiscreteTF | float) -> DiscreteTF:
        if not isinstance(other, DiscreteTF):
            other = constant(float(other), self.dt)
        self._same_dt(other)
        left = np.convolve(self.num, other.den)
        right = np.convolve(other.num, self.den)
        n = max(left.size, right.size)
        num = _padded(left, n) + _padded(right, n)
        return DiscreteTF(tuple(num), tuple(np.convolve(self.den, other.den)), self.dt)

    __radd__ = __add__

    def __neg__(self) -> DiscreteTF:
        return self * -1.0

    def __sub__(self, other: DiscreteTF | float) -> DiscreteTF:
        return self + (-other if isinstance(other, DiscreteTF) else -float(other))

    def z_polynomials(self) -> tuple[FloatArray, FloatArray]:
        """Numerator and denominator in descending powers of z, of equal length (proper form)."""
        n = max(len(self.num), len(self.den))
        return _padded(np.asarray(self.num, dtype=float), n), _padded(np.asarray(self.den, dtype=float), n)

    def state_space(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """A controllable-canonical realisation ``(A, B, C, D)``: ``x⁺ = A x + B e``, ``y = C x + D e``."""
        num, den = self.z_polynomials()
        n = den.size - 1
        d = num[0]
        if n == 0:
            return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[d]])
        A = np.zeros((n, n))
        A[0, :] = -den[1:]
        A[1:, :-1] = np.eye(n - 1)
        B = np.zeros((n, 1))
        B[0, 0] = 1.0
        C = (num[1:] - d * den[1:])[None, :]
        return A, B, C, np.array([[d]])

    def poles(self) -> ComplexArray:
        """Roots of the denominator in z."""
        return np.roots(self.z_polynomials()[1]).astype(complex)

    def to_control(self):  # -> control.TransferFunction
        """The same transfer function as a discrete python-control ``TransferFunction``."""
        import control

        num, den = self.z_polynomials()
        return control.tf(num, den, self.dt)


def constant(gain: float, dt: float) -> DiscreteTF:
    """A static gain."""
    return DiscreteTF((gain,), (1.0,), dt)


def unit_delay(dt: float) -> DiscreteTF:
    """``z⁻¹``."""
    return DiscreteTF((0.0, 1.0), (1.0,), dt)


def integrator(dt: float, *, current: bool = True) -> DiscreteTF:
    """Forward-Euler sum ``T z/(z − 1)`` (``current``: this sample's input counts) or ``T/(z − 1)``."""
    return DiscreteTF((dt,) if current else (0.0, dt), (1.0, -1.0), dt)


def difference(dt: float) -> DiscreteTF:
    """Backward difference ``(1 − z⁻¹)/T``."""
    return DiscreteTF((1.0 / dt, -1.0 / dt), (1.0,), dt)


def _padded(x: FloatArray, n: int) -> FloatArray:
    """``x`` followed by zeros to length ``n`` (``np.pad`` costs 20 µs a call; the design search calls it often)."""
    return x if x.size >= n else np.concatenate([x, np.zeros(n - x.size)])


def lowpass_alpha(dt: float, cutoff_hz: float) -> float:
    """ArduPilot's ``calc_lowpass_alpha_dt``: ``T/(T + 1/(2π f))``; 1 (no filter) for ``f ≤ 0``."""
    if cutoff_hz < 0 or not math.isfinite(cutoff_hz):
        raise ArgumentError(f"filter cut-off {cutoff_hz!r} Hz; expected a finite value >= 0 (0 = no filter)")
    if cutoff_hz == 0.0:
        return 1.0
    return dt / (dt + 1.0 / (2.0 * math.pi * cutoff_hz))


@functools.lru_cache(maxsize=256)
def lowpass(cutoff_hz: float, dt: float) -> DiscreteTF:
    """The first-order low-pass ``α/(1 − (1 − α) z⁻¹)`` (identity for a cut-off of 0)."""
    alpha = lowpass_alpha(dt, cutoff_hz)
    return DiscreteTF((alpha,), (1.0, alpha - 1.0), dt)


@functools.lru_cache(maxsize=256)
def biquad_coefficients(cutoff_hz: float, dt: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """``(b, a)`` of the LowPassFilter2p Butterworth biquad; ``((1, 0, 0), (1, 0, 0))`` for no filter.

    A cut-off of 0, or at or above the Nyquist frequency, disables the filter, as the firmware does.
    """
    if cutoff_hz < 0 or not math.isfinite(cutoff_hz):
        raise ArgumentError(f"filter cut-off {cutoff_hz!r} Hz; expected a finite value >= 0 (0 = no filter)")
    if cutoff_hz == 0.0 or cutoff_hz * dt >= 0.5:
        return (1.0, 0.0, 0.0), (1.0, 0.0, 0.0)
    ohm = math.tan(math.pi * cutoff_hz * dt)
    q = 2.0 * math.cos(math.pi / 4.0)
    c = 1.0 + q * ohm + ohm * ohm
    b0 = ohm * ohm / c
    return (b0, 2.0 * b0, b0), (1.0, 2.0 * (ohm * ohm - 1.0) / c, (1.0 - q * ohm + ohm * ohm) / c)


@functools.lru_cache(maxsize=256)
def biquad_lowpass(cutoff_hz: float, dt: float) -> DiscreteTF:
    """The LowPassFilter2p biquad as a transfer function."""
    b, a = biquad_coefficients(cutoff_hz, dt)
    return DiscreteTF(b, a, dt)
