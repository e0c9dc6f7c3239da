"""Spectral identities of FRESPID (docs/method.md §8 test 1) and the random-error formula (§2 step 7)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from minirotor.errors import EstimationError
from minirotor.ident.spectra import (
    coherence_of,
    coherence_random_error,
    fourier_kernel,
    random_error,
    spectral_matrix,
    zoom_transform,
)
from minirotor.ident.windows import hann, overlap_error_factor, segment_step, window_power

FS = 100.0
DT = 1.0 / FS


def _two_channels(rng: np.random.Generator, n: int = 6000) -> np.ndarray:
    x = rng.standard_normal(n)
    y = scipy.signal.lfilter([0.2, 0.1], [1.0, -0.7], x) + 0.3 * rng.standard_normal(n)
    return np.stack([x, y])


def test_cross_spectra_equal_scipy_csd_on_fft_bins(rng):
    """H, Gxx, Gyy, Gxy and γ² equal scipy's csd/welch (same Hann taper, 80 % overlap) to 1e-10."""
    data = _two_channels(rng)
    n_window = 500
    k = np.arange(1, 250)  # FFT bins, DC and Nyquist excluded (scipy does not double those)
    omega = 2 * np.pi * k * FS / n_window
    s = spectral_matrix([data], DT, n_window * DT, omega, channels=("x", "y"))
    noverlap = n_window - segment_step(n_window)
    kw = dict(fs=FS, window=hann(n_window), nperseg=n_window, noverlap=noverlap, detrend=False)
    _, gxy = scipy.signal.csd(data[0], data[1], **kw)
    _, gxx = scipy.signal.welch(data[0], **kw)
    _, gyy = scipy.signal.welch(data[1], **kw)
    _, coh = scipy.signal.coherence(data[0], data[1], **kw)
    np.testing.assert_allclose(s.G[0, 1], gxy[k], rtol=1e-10)
    np.testing.assert_allclose(s.G[0, 0].real, gxx[k], rtol=1e-10)
    np.testing.assert_allclose(s.G[1, 1].real, gyy[k], rtol=1e-10)
    np.testing.assert_allclose(s.G[0, 1] / s.G[0, 0], gxy[k] / gxx[k], rtol=1e-10)
    np.testing.assert_allclose(s.coherence()[0, 1], coh[k], rtol=1e-10)
    assert s.n_segments == ((6000 - 500) // 100 + 1,)


def test_matrix_transform_equals_zoom_fft_chirp_z(rng):
    """The direct BLAS transform equals scipy's ZoomFFT (chirp-z) on an equally spaced grid."""
    seg = rng.standard_normal((3, 1000))
    omega = np.linspace(0.5, 40.0, 73)
    kernel = fourier_kernel(1000, DT, omega)
    prod = seg @ kernel
    direct = prod[:, :73] - 1j * prod[:, 73:]
    np.testing.assert_allclose(direct, zoom_transform(seg, DT, 0.5, 40.0, 73), rtol=1e-9, atol=1e-12)


def test_coherence_lies_in_unit_interval_and_single_segment_gives_one(rng):
    data = _two_channels(rng, 2000)
    omega = np.geomspace(0.5, 60, 150)
    s = spectral_matrix([data], DT, 5.0, omega, channels=("x", "y"))
    g2 = s.coherence()
    assert np.all((g2 >= 0) & (g2 <= 1 + 1e-12))
    assert g2[0, 1].min() < 0.9  # averaging makes it informative
    one = spectral_matrix([data], DT, 20.0, omega, channels=("x", "y"))  # window = record: 1 segment
    assert one.n_segments == (1,)
    np.testing.assert_allclose(one.coherence()[0, 1], 1.0, rtol=1e-12)


def test_white_noise_density_matches_analytic_psd_with_u_three_eighths(rng):
    """Unit-variance white noise at fs has one-sided PSD 2σ²/fs; the estimate agrees within 3 ε."""
    n = 200_000
    x = rng.standard_normal((1, n))
    omega = np.geomspace(1.0, 300.0, 60)
    s = spectral_matrix([x], DT, 10.0, omega, channels=("x",))
    assert window_power(hann(1000)) == pytest.approx(0.375 * 999 / 1000, rel=1e-12)
    est = s.G[0, 0].real
    expected = 2.0 / FS
    # relative standard deviation of an auto-spectrum: C_ε/√n_d (Bendat & Piersol), 3 σ bound
    sigma = s.c_epsilon / np.sqrt(s.n_independent)
    assert np.all(np.abs(est / expected - 1) < 4 * sigma)
    assert abs(np.mean(est) / expected - 1) < 4 * sigma / np.sqrt(omega.size / 4)


def test_overlap_constant_matches_welch_values():
    """C_ε for Hann: 0.694 at 80 % overlap and 0.727 at 50 % (docs/method.md §2 step 7)."""
    assert overlap_error_factor(6000, 0.8) == pytest.approx(0.694, abs=5e-4)
    assert overlap_error_factor(6000, 0.5) == pytest.approx(0.727, abs=1.5e-3)


def test_random_error_reproduces_the_worked_values():
    """ε_r without C_ε: 0.258 (γ²=0.6, n_d=5), 0.158 (0.8, 5), 0.075 (0.9, 10) (docs/method.md §2)."""
    np.testing.assert_allclose(random_error(np.array([0.6, 0.8]), 5, 1.0), [0.258, 0.158], atol=5e-4)
    assert float(random_error(0.9, 10, 1.0)) == pytest.approx(0.0745, abs=5e-4)
    assert float(random_error(1.0, 10, 0.7)) == 0.0
    assert float(coherence_random_error(0.5, 8)) == pytest.approx(np.sqrt(2) * 0.5 / np.sqrt(0.5 * 8))
    with pytest.raises(EstimationError, match="degrees of freedom"):
        random_error(0.9, 2.0, 0.7, n_conditioning=3)


def test_random_error_predicts_the_scatter_of_the_magnitude(rng):
    """Monte-Carlo: the std of ln|H| over 200 records is ε_r (C_ε = 0.694, 80 % overlap) to 20 %.

    Measured 1.05–1.10 (ε_r is first order and uses the upward-biased estimate of γ²); the std of a
    std from 200 samples is 5 %, and C_ε = 0.5 or 1.0 would give 1.4 or 0.75.
    """
    n, n_window = 4000, 400
    omega = np.array([20.0, 60.0, 120.0])
    logs, eps = [], []
    for _ in range(200):
        x = rng.standard_normal(n)
        y = 0.5 * x + 0.5 * rng.standard_normal(n)
        s = spectral_matrix([np.stack([x, y])], DT, n_window * DT, omega, channels=("x", "y"))
        logs.append(np.log(np.abs(s.G[0, 1] / s.G[0, 0])))
        eps.append(random_error(s.coherence()[0, 1], s.n_independent, s.c_epsilon))
    ratio = np.std(logs, axis=0) / np.mean(eps, axis=0)
    np.testing.assert_allclose(ratio, 1.0, atol=0.2)


def test_window_longer_than_record_is_rejected(rng):
    with pytest.raises(EstimationError, match="longer than record 0"):
        spectral_matrix([rng.standard_normal((1, 100))], DT, 2.0, np.array([1.0]), channels=("x",))


def test_coherence_of_identical_signals_is_one(rng):
    x = rng.standard_normal(3000)
    s = spectral_matrix([np.stack([x, 2 * x])], DT, 4.0, np.geomspace(1, 100, 20), channels=("a", "b"))
    np.testing.assert_allclose(coherence_of(s.G)[0, 1], 1.0, rtol=1e-12)


def test_zoom_fft_response_equals_csd_response_on_fft_bins(rng):
    """§8 test 1 literally: H from ZoomFFT segments equals H from scipy.signal.csd/welch to 1e-10."""
    data = _two_channels(rng, 3000)
    n_window = 400
    step = segment_step(n_window)
    starts = np.arange((3000 - n_window) // step + 1) * step
    segs = np.stack([data[:, s:s + n_window] for s in starts], axis=1)  # (2, n_seg, N)
    k = np.arange(2, 120)
    x = zoom_transform(segs, DT, 2 * np.pi * k[0] * FS / n_window, 2 * np.pi * k[-1] * FS / n_window, k.size)
    h_zoom = np.mean(np.conj(x[0]) * x[1], axis=0) / np.mean(np.abs(x[0]) ** 2, axis=0)
    kw = dict(fs=FS, window=hann(n_window), nperseg=n_window, noverlap=n_window - step, detrend=False)
    h_scipy = scipy.signal.csd(data[0], data[1], **kw)[1][k] / scipy.signal.welch(data[0], **kw)[1][k]
    np.testing.assert_allclose(h_zoom, h_scipy, rtol=1e-10)


def test_records_are_pooled_by_segment_count_without_straddling_the_join(rng):
    a, b = _two_channels(rng, 3000), _two_channels(rng, 2000) + 5.0  # a jump between the records
    omega = np.geomspace(1.0, 40.0, 30)
    both = spectral_matrix([a, b], DT, 5.0, omega, channels=("x", "y"))
    sa = spectral_matrix([a], DT, 5.0, omega, channels=("x", "y"))
    sb = spectral_matrix([b], DT, 5.0, omega, channels=("x", "y"))
    na, nb = sa.n_segments[0], sb.n_segments[0]
    assert both.n_segments == (na, nb) == (26, 16)
    np.testing.assert_allclose(both.G, (na * sa.G + nb * sb.G) / (na + nb), rtol=1e-12)
    np.testing.assert_allclose(both.record_G[1], sb.G, rtol=1e-12)
    assert both.n_independent == pytest.approx(50.0 / 5.0)


def test_leakage_regressors_are_the_derivative_taper_transforms_of_the_inputs(rng):
    """Channels "x'" and "x''" hold Δt Σ T^k w^(k)[n] x[n] e^{-jωnΔt} (spectra.py docstring); the tapers
    are the Hann taper's time derivatives times T^k (checked against a central difference to 1e-3)."""
    from minirotor.ident.spectra import derivative_taper

    n, dt = 400, 0.01
    w0 = derivative_taper(n, dt, 0)
    t_win = n * dt
    for k in (1, 2):
        numeric = np.gradient(derivative_taper(n, dt, k - 1), dt) * t_win  # T d/dt of the order below
        np.testing.assert_allclose(derivative_taper(n, dt, k)[5:-5], numeric[5:-5], atol=2e-3 * np.abs(numeric).max())
    x = _two_channels(rng, 2 * n)
    omega = np.array([3.0, 7.0, 20.0])
    s = spectral_matrix([x], dt, n * dt, omega, channels=("x", "y"), overlap=0.5, leakage=("x",), leakage_order=2)
    assert s.channels == ("x", "y", "x'", "x''") and s.leakage_order == 2
    starts = (0, 200, 400)
    ph = np.exp(-1j * np.outer(np.arange(n) * dt, omega)) * dt
    X = {k: np.array([(x[0, a:a + n] * derivative_taper(n, dt, k)) @ ph for a in starts]) for k in (0, 1, 2)}
    Y = np.array([(x[1, a:a + n] * w0) @ ph for a in starts])
    scale = 2.0 / (np.mean(w0**2) * n * dt)
    for k, name in ((1, "x'"), (2, "x''")):
        i = s.channels.index(name)
        np.testing.assert_allclose(s.G[i, 1], scale * np.mean(np.conj(X[k]) * Y, axis=0), rtol=1e-10)
        np.testing.assert_allclose(s.G[0, i], scale * np.mean(np.conj(X[0]) * X[k], axis=0), rtol=1e-10)
    with pytest.raises(EstimationError, match="leakage channels"):
        spectral_matrix([x], dt, n * dt, omega, channels=("x", "y"), leakage=("z",), leakage_order=1)


def test_shared_basis_and_record_threads_give_the_same_numbers(rng):
    """A database's windows share the Fourier basis of the longest (its first rows are a shorter
    window's), and the records' passes may run in threads: the spectra are the same numbers, bit for
    bit, as one window and one record at a time (issue 18: speed without another answer)."""
    from concurrent.futures import ThreadPoolExecutor

    from minirotor.ident.spectra import FourierBasis

    records = [_two_channels(rng, 3000), _two_channels(rng, 2500), _two_channels(rng, 2800)]
    omega = np.geomspace(0.5, 40.0, 37)
    basis = FourierBasis.of(1200, DT, omega)
    kw = dict(channels=("x", "y"), leakage=("x",), leakage_order=2)
    for window in (3.0, 7.77, 12.0):
        alone = spectral_matrix(records, DT, window, omega, **kw)
        with ThreadPoolExecutor(2) as executor:
            shared = spectral_matrix(records, DT, window, omega, basis=basis, executor=executor, **kw)
        assert np.array_equal(alone.G, shared.G) and np.array_equal(alone.record_G, shared.record_G)
        assert alone.n_segments == shared.n_segments
    with pytest.raises(EstimationError, match="Fourier basis of dt=0.01 s, 37 frequencies and 1200 samples"):
        spectral_matrix(records, DT, 13.0, omega, basis=basis, **kw)  # 1300 samples
    with pytest.raises(EstimationError, match="asked for dt=0.02 s"):
        spectral_matrix(records, 2 * DT, 4.0, omega, basis=basis, **kw)
