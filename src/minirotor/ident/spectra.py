"""Auto and cross spectra of every channel from one segmentation pass (FRESPID, docs/method.md §2).

For a window of N samples the records are cut into Hann-tapered segments overlapping by 80 %, each
segment is Fourier transformed at the frequencies ω_k of an arbitrary (usually log-spaced) grid,

    X(ω) = Δt Σ_n w[n] x[n] e^{-jωnΔt}                              (§2 step 3)

and the one-sided densities are averaged over the segments of all records,

    G_xy(ω) = 2/(U T_win) · mean_segments( X*(ω) Y(ω) ),   U = (1/N) Σ w²  (§2 steps 4–5).

The transform is the chirp-z transform's sum evaluated directly: one BLAS product of the segment
matrix with the tapered Fourier kernel ``Δt w[n] e^{-jω_k nΔt}`` (N × n_ω).  For the 100–300 points
of a log-spaced grid this is exact at every ω_k and faster than a CZT (whose contour must be
equally spaced, so a log grid would need one CZT per point band); :func:`zoom_transform` computes
the same sum with ``scipy.signal.ZoomFFT`` on an equally spaced grid, and the tests check that both
agree.  All channels and segments go through the product at once; the full spectral matrix
G (n_ch × n_ch × n_ω) comes out of the same pass, so every SISO, MISO and composite quantity is
derived from it without touching the time histories again.

Leakage regressors (a deviation from CIFER, docs/conventions.md "Frequency responses").  A tapered
segment of a sweep is not stationary: the response inside the segment depends on inputs before it
(the free response from the segment's initial state) and the taper changes during the response's
memory, so ``Y_w = H X_w`` does not hold.  Expanding the taper in a Taylor series over the impulse
response, ``w(t) = w(t-τ) + τ w'(t-τ) + τ²/2 w''(t-τ) + …``, gives exactly

    Y_w(ω) = H(ω) X_w(ω) + j H'(ω) X_{w'}(ω) − ½ H''(ω) X_{w''}(ω) + …,

where ``X_{w'}`` is the transform of the same segment with the derivative of the taper.  For the Hann
taper ``T w' = (π T/T_N) sin(2πn/(N-1))`` and ``T² w'' = 2π² (T/T_N)² cos(2πn/(N-1))`` (T_N = (N-1)Δt),
made dimensionless by T.  With ``leakage_order = k`` these transforms of the given channels
(normally the inputs) are added to the spectral matrix as channels ``"name'"`` (and ``"name''"``), so
that conditioning on them (:func:`~minirotor.ident.conditioning.condition`) removes the leakage and
initial-state terms to that order.  For a stationary input ``X_{w'}(ω)`` is nearly zero, so the
regressors cost degrees of freedom (counted in the random error) but do not change the estimate.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass

import numpy as np

from .._typing import ComplexArray, FloatArray, readonly
from ..errors import EstimationError
from .windows import OVERLAP, hann, overlap_error_factor, segment_starts, window_power

__all__ = [
    "SpectralMatrix",
    "FourierBasis",
    "log_omega",
    "fourier_kernel",
    "zoom_transform",
    "spectral_matrix",
    "coherence_of",
    "random_error",
    "coherence_random_error",
    "leakage_name",
    "LEAKAGE_MAX_ORDER",
]

LEAKAGE_MAX_ORDER = 2
"""Highest order of the taper's Taylor series whose leakage regressors can be formed."""

_BLOCK_VALUES = 1 << 21
"""Segment samples transformed per BLAS call (bounds peak memory to a few tens of MB)."""


MAX_N_OMEGA = 10_000
"""Most frequencies of one estimate (``--n-omega 100000`` took 8 GB; docs/bad-inputs.md row 84)."""


def log_omega(omega_min: float, omega_max: float, num: int = 200) -> FloatArray:
    """Log-spaced frequency grid [rad/s] from ``omega_min`` to ``omega_max`` inclusive."""
    if not 0 < omega_min < omega_max < np.inf:
        raise EstimationError(f"band ({omega_min}, {omega_max}) rad/s must satisfy 0 < min < max < inf")
    if not 2 <= num <= MAX_N_OMEGA:
        raise EstimationError(f"{num} frequency points (n_omega, --n-omega); expected 2 to {MAX_N_OMEGA:,} (CIFER "
                              "uses a few hundred; each costs a spectral matrix per window and record)")
    return np.geomspace(omega_min, omega_max, num)


@dataclass(frozen=True, slots=True)
class SpectralMatrix:
    """One window length's auto and cross spectra of every channel, averaged over all segments.

    Attributes
    ----------
    omega : FloatArray
        Frequencies (n_ω,) [rad/s].
    G : ComplexArray
        Spectral matrix (n_ch, n_ch, n_ω), ``G[i, j] = G_{x_i x_j}`` = 2/(U T_win)·mean(X_i* X_j)
        [unit_i·unit_j/Hz], one-sided.  Hermitian in (i, j).
    record_G : ComplexArray
        The same per record (n_records, n_ch, n_ch, n_ω); ``G`` is their segment-weighted mean.
    channels : tuple[str, ...]
        Channel names, in the order of G's first two axes.
    window : float
        Window length ``T_win = N Δt`` [s].
    n_samples : int
        Samples per window, N.
    n_segments : tuple[int, ...]
        Segments per record (n_r of §2 step 1).
    n_independent : float
        Independent windows ``n_d = T_rec/T_win`` over all records (§2 step 7).
    record_independent : tuple[float, ...]
        The same for each record.
    c_epsilon : float
        Overlap constant C_ε of the random error (:func:`~minirotor.ident.windows.overlap_error_factor`).
    leakage_order : int
        Order of the leakage regressors held among the channels (0: none).
    leakage_channels : tuple[str, ...]
        Names of the leakage regressor channels (``"lat'"``, ``"lat''"``, …), in the order of ``channels``.
    """

    omega: FloatArray
    G: ComplexArray
    record_G: ComplexArray
    channels: tuple[str, ...]
    window: float
    n_samples: int
    n_segments: tuple[int, ...]
    n_independent: float
    record_independent: tuple[float, ...]
    c_epsilon: float
    leakage_order: int = 0
    leakage_channels: tuple[str, ...] = ()

    def index(self, names: Sequence[str]) -> list[int]:
        """Positions of ``names`` among the channels (raises naming a missing one)."""
        missing = [n for n in names if n not in self.channels]
        if missing:
            raise EstimationError(f"channels {missing} are not in the spectra; have {list(self.channels)}")
        return [self.channels.index(n) for n in names]

    def coherence(self) -> FloatArray:
        """Ordinary coherence γ²_ij = |G_ij|²/(G_ii G_jj) of every channel pair (n_ch, n_ch, n_ω)."""
        return coherence_of(self.G)


def coherence_of(G: ComplexArray) -> FloatArray:
    """Ordinary coherence γ² = |G_ij|²/(G_ii G_jj) of a spectral matrix (n, n, n_ω) (§2 step 6)."""
    auto = np.real(np.einsum("iik->ik", G))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.abs(G) ** 2 / (auto[:, None, :] * auto[None, :, :])


def fourier_kernel(n_window: int, dt: float, omega: FloatArray) -> FloatArray:
    """Tapered Fourier kernel as a real matrix ``[Δt w cos(ωnΔt) | Δt w sin(ωnΔt)]`` (N, 2 n_ω).

    ``segments @ kernel`` gives ``[Re X, -Im X]`` of §2 step 3 for every segment and frequency.
    """
    return _tapered(hann(n_window) * dt, *_cos_sin(n_window, dt, omega))


def _cos_sin(n_window: int, dt: float, omega: FloatArray) -> tuple[FloatArray, FloatArray]:
    phase = np.outer(np.arange(n_window) * dt, omega)
    return np.cos(phase), np.sin(phase)


@dataclass(frozen=True, slots=True)
class FourierBasis:
    """``cos(ω_k nΔt)`` and ``sin(ω_k nΔt)``, n = 0..N-1, of one sample interval and grid.

    The windows of a database share the basis of the longest: a shorter window's rows are its first
    rows, the same numbers (``arange(N)·Δt`` and the products with ω_k do not depend on N), so the
    trigonometry (a third of the spectra's time when each window made its own) is done once.
    """

    dt: float
    omega: FloatArray
    cos: FloatArray
    sin: FloatArray

    @classmethod
    def of(cls, n_samples: int, dt: float, omega: FloatArray) -> FourierBasis:
        """The basis for windows of up to ``n_samples`` samples."""
        omega = np.asarray(omega, dtype=float)
        return cls(float(dt), omega, *_cos_sin(n_samples, dt, omega))

    def rows(self, n_window: int, dt: float, omega: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The first ``n_window`` rows (views), checking that the basis is the one of ``dt`` and ``omega``."""
        if dt != self.dt or not np.array_equal(omega, self.omega) or n_window > self.cos.shape[0]:
            raise EstimationError(f"Fourier basis of dt={self.dt!r} s, {self.omega.size} frequencies and "
                                  f"{self.cos.shape[0]} samples; asked for dt={dt!r} s, {np.size(omega)} "
                                  f"frequencies and {n_window} samples")
        return self.cos[:n_window], self.sin[:n_window]


def _tapered(taper: FloatArray, cos: FloatArray, sin: FloatArray) -> FloatArray:
    return np.concatenate([taper[:, None] * cos, taper[:, None] * sin], axis=1)


def leakage_name(channel: str, order: int) -> str:
    """Name of the leakage regressor of ``channel`` of the given order: ``"lat'"``, ``"lat''"``."""
    return channel + "'" * order


def derivative_taper(n_window: int, dt: float, order: int) -> FloatArray:
    """Hann taper's ``order``-th time derivative times ``T_win^order`` (dimensionless), n = 0..N-1."""
    theta = 2.0 * math.pi * np.arange(n_window) / (n_window - 1)
    ratio = n_window / (n_window - 1)  # T_win/T_N, T_N = (N-1)Δt
    if order == 0:
        return hann(n_window)
    if order == 1:
        return math.pi * ratio * np.sin(theta)
    if order == 2:
        return 2.0 * math.pi**2 * ratio**2 * np.cos(theta)
    raise EstimationError(f"leakage order {order}; expected 0..{LEAKAGE_MAX_ORDER}")


def zoom_transform(segments: FloatArray, dt: float, omega_first: float, omega_last: float, num: int) -> ComplexArray:
    """Tapered transform X(ω) on an equally spaced grid by ``scipy.signal.ZoomFFT`` (chirp-z).

    Parameters
    ----------
    segments : FloatArray
        Segments (..., N) [any unit].
    dt : float
        Sample interval [s].
    omega_first, omega_last : float
        First and last frequency [rad/s] (both included).
    num : int
        Number of frequencies.

    Returns
    -------
    ComplexArray
        X (..., num), equal to ``segments @ fourier_kernel`` (as complex) at those frequencies.
    """
    import scipy.signal  # 0.8 s to import: only for the chirp-z transform

    n_window = segments.shape[-1]
    fs = 1.0 / dt
    zoom = scipy.signal.ZoomFFT(
        n_window, [omega_first / (2 * math.pi), omega_last / (2 * math.pi)], num, fs=fs, endpoint=True
    )
    return dt * zoom(segments * hann(n_window))


def spectral_matrix(
    records: Sequence[FloatArray],
    dt: float,
    window: float,
    omega: FloatArray,
    *,
    channels: Sequence[str],
    overlap: float = OVERLAP,
    leakage: Sequence[str] = (),
    leakage_order: int = 0,
    basis: FourierBasis | None = None,
    executor: Executor | None = None,
) -> SpectralMatrix:
    """Auto and cross spectra of all channels for one window length, from one segmentation pass.

    Parameters
    ----------
    records : Sequence[FloatArray]
        One array (n_ch, n_samples) per record, channels in the order of ``channels``, already
        detrended.  Segments never straddle two records (no join enters the spectra).
    dt : float
        Sample interval [s], common to all records.
    window : float
        Window length [s]; rounded to ``N = round(window/dt)`` samples.
    omega : FloatArray
        Frequencies [rad/s] (any spacing).
    channels : Sequence[str]
        Channel names.
    overlap : float
        Overlap fraction r of consecutive segments (0.8, the CIFER default).
    leakage : Sequence[str]
        Channels (normally the inputs) whose derivative-taper transforms are added as leakage
        regressors (module docstring).
    leakage_order : int
        Number of derivative tapers (0 to :data:`LEAKAGE_MAX_ORDER`).
    basis : FourierBasis, optional
        ``cos(ω_k nΔt)`` and ``sin(ω_k nΔt)`` of this ``dt`` and ``omega`` for at least N samples,
        shared by the windows of a database (the first N rows are this window's: the same numbers).
    executor : concurrent.futures.Executor, optional
        Runs the records' segment passes (each a whole record, so the result does not depend on how
        many run at once).

    Returns
    -------
    SpectralMatrix
        Channels ``channels`` followed by the leakage regressors, order by order.

    Raises
    ------
    EstimationError
        If the window is longer than a record or the channel count does not match.
    """
    omega = np.asarray(omega, dtype=float)
    n_window = round(window / dt)
    if not 0 <= leakage_order <= LEAKAGE_MAX_ORDER:
        raise EstimationError(f"{leakage_order=}; expected 0..{LEAKAGE_MAX_ORDER}")
    missing = [c for c in leakage if c not in channels]
    if missing:
        raise EstimationError(f"leakage channels {missing} are not among the channels {list(channels)}")
    leak = [list(channels).index(c) for c in leakage] if leakage_order else []
    leak_names = tuple(leakage_name(channels[i], k) for k in range(1, leakage_order + 1) for i in leak)
    if set(leak_names) & set(channels):
        raise EstimationError(f"channel names {sorted(set(leak_names) & set(channels))} clash with leakage regressors")
    if basis is None:
        basis = FourierBasis.of(n_window, dt, omega)
    cos, sin = basis.rows(n_window, dt, omega)  # once for every taper: the trigonometry was a third of the time
    kernel = _tapered(hann(n_window) * dt, cos, sin)  # = fourier_kernel(n_window, dt, omega)
    # derivative-taper kernels of the leakage regressors
    kernels = [_tapered(derivative_taper(n_window, dt, k) * dt, cos, sin) for k in range(1, leakage_order + 1)]
    del cos, sin
    scale = 2.0 / (window_power(hann(n_window)) * n_window * dt)  # 2/(U T_win), §2 step 4
    n_data = len(channels)
    n_ch = n_data + len(leak_names)
    arrays = []
    for r, data in enumerate(records):
        data = np.ascontiguousarray(data, dtype=float)
        if data.ndim != 2 or data.shape[0] != n_data:
            raise EstimationError(f"record {r} has shape {data.shape}; expected ({n_data}, n_samples)")
        if n_window > data.shape[1]:
            raise EstimationError(
                f"window {window:.6g} s ({n_window} samples) is longer than record {r} "
                f"({data.shape[1] * dt:.6g} s, {data.shape[1]} samples)"
            )
        arrays.append(data)

    def one(data: FloatArray) -> tuple[ComplexArray, int]:
        return _record_sums(data, n_window, overlap, kernel, kernels, leak, n_ch)

    sums = list(executor.map(one, arrays) if executor is not None else map(one, arrays))
    counts = [n for _, n in sums]
    lengths = [data.shape[1] for data in arrays]
    total = sum(lengths)
    record_G = np.empty((len(arrays), n_ch, n_ch, omega.size), dtype=complex)
    for r, (acc, n_seg) in enumerate(sums):
        record_G[r] = np.transpose(acc, (1, 2, 0)) * (scale / n_seg)
    weights = np.asarray(counts, dtype=float) / sum(counts)
    G = np.tensordot(weights, record_G, axes=1)
    t_win = n_window * dt
    return SpectralMatrix(
        omega=readonly(omega),
        G=readonly(G),
        record_G=readonly(record_G),
        channels=tuple(channels) + leak_names,
        window=float(t_win),
        n_samples=int(n_window),
        n_segments=tuple(counts),
        n_independent=float(total * dt / t_win),
        record_independent=tuple(float(n * dt / t_win) for n in lengths),
        c_epsilon=overlap_error_factor(n_window, overlap),
        leakage_order=int(leakage_order) if leak else 0,
        leakage_channels=leak_names,
    )


def _record_sums(data: FloatArray, n_window: int, overlap: float, kernel: FloatArray, kernels: list[FloatArray],
                 leak: list[int], n_ch: int) -> tuple[ComplexArray, int]:
    """Σ over one record's segments of X_i* X_j (n_ω, n_ch, n_ch), and the number of segments."""
    n_w = kernel.shape[1] // 2
    starts = segment_starts(data.shape[1], n_window, overlap)
    view = np.lib.stride_tricks.sliding_window_view(data, n_window, axis=1)  # (n_ch, n_pos, N)
    acc = np.zeros((n_w, n_ch, n_ch), dtype=complex)
    block = max(1, _BLOCK_VALUES // (n_window * n_ch))
    for b in range(0, starts.size, block):
        seg = view[:, starts[b:b + block], :]  # (n_data, n_seg, N), a copy
        n_seg = seg.shape[1]
        rows = seg.shape[0] * n_seg
        prod = np.empty((n_ch * n_seg, 2 * n_w))  # [Re X, -Im X] of every channel and segment
        np.matmul(seg.reshape(-1, n_window), kernel, out=prod[:rows])  # one BLAS call for all channels
        if kernels:
            sub = seg[leak].reshape(-1, n_window)
            for k, kk in enumerate(kernels):
                np.matmul(sub, kk, out=prod[rows + k * sub.shape[0]:rows + (k + 1) * sub.shape[0]])
        x = np.empty((n_ch * n_seg, n_w), dtype=complex)  # Re X - j(-Im X), without complex temporaries
        x.real = prod[:, :n_w]
        np.subtract(0.0, prod[:, n_w:], out=x.imag)
        xk = np.transpose(x.reshape(n_ch, n_seg, n_w), (2, 0, 1))  # (n_w, n_ch, n_seg)
        acc += np.conj(xk) @ np.transpose(xk, (0, 2, 1))  # Σ_s X_i* X_j
    return acc, int(starts.size)


def random_error(
    coherence: FloatArray, n_independent: float, c_epsilon: float, n_conditioning: int = 0
) -> FloatArray:
    """Normalised random error of |H| (fraction) and of ∠H [rad] (docs/method.md §2 step 7).

    ``ε_r = C_ε √(1-γ²) / (|γ| √(2 (n_d - q)))``, with |γ| = √γ², n_d the independent windows and q
    the number of conditioning inputs (§3, Bendat & Piersol).

    Examples
    --------
    >>> round(float(random_error(0.6, 5, 1.0)), 3)
    0.258
    """
    dof = n_independent - n_conditioning
    if dof <= 0:
        raise EstimationError(
            f"{n_independent=:.3g} independent windows leave no degrees of freedom after conditioning on "
            f"{n_conditioning} inputs; use shorter windows or more data"
        )
    g2 = np.clip(np.asarray(coherence, dtype=float), 0.0, 1.0)
    with np.errstate(divide="ignore"):
        return c_epsilon * np.sqrt(1.0 - g2) / (np.sqrt(g2) * math.sqrt(2.0 * dof))


def coherence_random_error(coherence: FloatArray, n_independent: float, n_conditioning: int = 0) -> FloatArray:
    """Normalised random error of γ²: ``√2 (1-γ²)/(|γ| √(n_d - q))`` (docs/method.md §2 step 7)."""
    g2 = np.clip(np.asarray(coherence, dtype=float), 0.0, 1.0)
    with np.errstate(divide="ignore"):
        return math.sqrt(2.0) * (1.0 - g2) / (np.sqrt(g2) * math.sqrt(n_independent - n_conditioning))
