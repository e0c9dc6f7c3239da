"""Multi-input conditioning (docs/method.md §3 and §8 test 3)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from minirotor.errors import EstimationError, PoorConditioningWarning
from minirotor.ident.conditioning import condition
from minirotor.ident.spectra import random_error, spectral_matrix

FS = 100.0
DT = 1.0 / FS
OMEGA = np.geomspace(0.5, 30.0, 120)


def _plants(omega):
    s = 1j * omega
    h1 = 36.0 / (s**2 + 3.6 * s + 36.0)  # y/x1: ω_n = 6 rad/s, ζ = 0.3
    h2 = 4.0 / (s + 2.0)  # y/x2: first order
    return h1, h2


def _two_input_record(rng, n=60_000, noise=0.05):
    """simmeon's setup: x2 = 0.2 x1 + independent noise; y = H1 x1 + H2 x2 + output noise."""
    x1 = scipy.signal.lfilter([1.0], [1.0, -0.9], rng.standard_normal(n))  # low-pass excitation
    x2 = 0.2 * x1 + scipy.signal.lfilter([1.0], [1.0, -0.9], 0.3 * rng.standard_normal(n))
    t = np.arange(n) * DT
    y1 = scipy.signal.lsim(([36.0], [1.0, 3.6, 36.0]), x1, t)[1]
    y2 = scipy.signal.lsim(([4.0], [1.0, 2.0]), x2, t)[1]
    y = y1 + y2
    y = y + noise * np.std(y) * rng.standard_normal(n)
    return np.stack([x1, x2, y])


def test_conditioning_removes_the_correlated_input_bias(rng):
    data = _two_input_record(rng)
    s = spectral_matrix([data], DT, 20.0, OMEGA, channels=("x1", "x2", "y"))
    h1, h2 = _plants(OMEGA)
    siso = s.G[0, 2] / s.G[0, 0].real
    c = condition(s, ("x1", "x2"), ("y",))
    band = OMEGA < 15.0  # the excitation is low-passed; keep where both inputs carry power
    # SISO y/x1 is biased by H2·L12 (L12 ≈ 0.2·x2/x1 correlation): > 2 dB off somewhere
    assert np.max(np.abs(20 * np.log10(np.abs(siso[band] / h1[band])))) > 2.0
    # the conditioned response recovers H1 and H2 (tolerance: 3 ε_r at n_d = 30, γ² > 0.9 → < 0.5 dB)
    np.testing.assert_allclose(20 * np.log10(np.abs(c.H[0, 0][band] / h1[band])), 0.0, atol=0.5)
    np.testing.assert_allclose(np.degrees(np.angle(c.H[0, 0][band] / h1[band])), 0.0, atol=3.0)
    # H2 sits under H1's resonance near 6 rad/s, where its partial coherence falls to 0.5: check it
    # against its own random error (4 ε_r) everywhere, and to 0.5 dB where γ²_partial ≥ 0.8
    eps = random_error(c.coherence[0, 1], s.n_independent, s.c_epsilon, c.n_conditioning)
    log_ratio = np.log(np.abs(c.H[0, 1] / h2))
    assert np.all(np.abs(log_ratio[band]) < 4 * eps[band])
    good = band & (c.coherence[0, 1] >= 0.8)
    assert good.sum() > 60
    np.testing.assert_allclose(20 * np.log10(np.abs(c.H[0, 1][good] / h2[good])), 0.0, atol=0.5)


def test_mimo_solution_equals_schur_complement_partial_spectra(rng):
    """H = G_xx⁻¹ G_xy equals G_iy·rest/G_ii·rest by explicit partitioning, for three inputs."""
    n = 20_000
    x = rng.standard_normal((3, n))
    x[1] += 0.5 * x[0]
    x[2] += 0.3 * x[1] - 0.2 * x[0]
    y = np.stack([x[0] - 0.5 * x[1] + 0.1 * rng.standard_normal(n), np.roll(x[2], 3)])
    s = spectral_matrix([np.vstack([x, y])], DT, 4.0, OMEGA, channels=("a", "b", "c", "y1", "y2"))
    c = condition(s, ("a", "b", "c"), ("y1", "y2"))
    G = np.transpose(s.G, (2, 0, 1))
    for i in range(3):
        rest = [r for r in range(3) if r != i]
        for j, out in enumerate((3, 4)):
            z = [out, i]
            gzz = G[:, z][:, :, z]
            gzr = G[:, z][:, :, rest]
            grr = G[:, rest][:, :, rest]
            schur = gzz - gzr @ np.linalg.solve(grr, np.conj(np.transpose(gzr, (0, 2, 1))))
            gyy, gii, giy = schur[:, 0, 0].real, schur[:, 1, 1].real, schur[:, 1, 0]
            np.testing.assert_allclose(c.H[j, i], giy / gii, rtol=1e-8)
            np.testing.assert_allclose(c.Gxx[j, i], gii, rtol=1e-8)
            np.testing.assert_allclose(c.Gyy[j, i], gyy, rtol=1e-8)
            np.testing.assert_allclose(c.coherence[j, i], np.abs(giy) ** 2 / (gii * gyy), rtol=1e-8)
    mimo = np.linalg.solve(G[:, :3, :3], G[:, :3, 3:])  # (n_w, n_in, n_out)
    np.testing.assert_allclose(c.H, np.transpose(mimo, (2, 1, 0)), rtol=1e-8)


def test_partial_coherence_exceeds_ordinary_when_inputs_correlate(rng):
    data = _two_input_record(rng, noise=0.02)
    s = spectral_matrix([data], DT, 20.0, OMEGA, channels=("x1", "x2", "y"))
    c = condition(s, ("x1", "x2"), ("y",))
    ordinary = s.coherence()[1, 2]  # y with x2, which is mostly x1
    band = OMEGA < 15.0
    assert np.all(c.coherence[0, 1][band] >= ordinary[band] - 1e-12)
    assert np.mean(c.coherence[0, 1][band] - ordinary[band]) > 0.2


def test_nearly_identical_inputs_warn_and_identical_inputs_raise(rng):
    n = 20_000
    x = rng.standard_normal(n)
    x2 = x + 1e-2 * rng.standard_normal(n)
    y = x + x2
    s = spectral_matrix([np.stack([x, x2, y])], DT, 4.0, OMEGA, channels=("a", "b", "y"))
    with pytest.warns(PoorConditioningWarning, match="'a' on 100 %"):
        condition(s, ("a", "b"), ("y",))
    same = spectral_matrix([np.stack([x, x, y])], DT, 4.0, OMEGA, channels=("a", "b", "y"))
    with pytest.raises(EstimationError, match="singular"):
        condition(same, ("a", "b"), ("y",), warn=False)


def _resonant_sweep(seconds=60.0):
    """A lightly damped mode (16 rad/s, ζ = 0.09) and a slow unstable pole held by no one: a 60 s
    exponential sweep 0.5-30 rad/s through ``16²/(s² + 2.9 s + 256)`` plus a slow first-order lag."""
    t = np.arange(round(seconds * FS)) * DT
    x = scipy.signal.chirp(t, 0.5 / (2 * np.pi), t[-1], 30.0 / (2 * np.pi), method="logarithmic")
    num, den = [256.0], [1.0, 2.88, 256.0]
    y = scipy.signal.lsim((num, den), x, t)[1] + scipy.signal.lsim(([0.5], [1.0, 0.3]), x, t)[1]
    return np.stack([x, y]), (lambda w: 256.0 / ((1j * w) ** 2 + 2.88j * w + 256.0) + 0.5 / (1j * w + 0.3))


def test_leakage_regressors_remove_the_sweep_leakage_bias():
    """Conditioning on the derivative-taper transforms removes the bias of tapered sweep segments: with
    10 s windows the plain H1 is off by more than 3° near the 16 rad/s mode (measured 0.48 dB / 4.4°),
    the order-2 corrected estimate within 0.15 dB / 1° (measured 0.10 dB / 0.8°); the noise-free data
    make every difference a bias.  ``H_lower`` is the order-1 estimate and q counts the regressors."""
    data, exact = _resonant_sweep()
    omega = np.geomspace(1.0, 25.0, 60)
    he = exact(omega)
    errs = {}
    for order in (0, 1, 2):
        s = spectral_matrix([data], DT, 10.0, omega, channels=("x", "y"), leakage=("x",), leakage_order=order)
        c = condition(s, ["x"], ["y"])
        assert c.n_conditioning == order
        ratio = c.H[0, 0] / he
        errs[order] = (np.abs(20 * np.log10(np.abs(ratio))), np.abs(np.degrees(np.angle(ratio))))
        if order == 2:
            lower = c.H_lower
        if order == 1:
            h1 = c.H
    np.testing.assert_allclose(lower, h1, rtol=1e-8)
    assert errs[0][1].max() > 3.0
    assert errs[2][0].max() < 0.15 and errs[2][1].max() < 1.0
    assert errs[2][0].max() < errs[0][0].max() / 3
