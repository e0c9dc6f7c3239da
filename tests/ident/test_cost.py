"""CIFER cost (docs/method.md §5.2; §8 test 4): W_γ table, 7.57° equivalence, wrapped phase, sampling."""

from __future__ import annotations

import math

import numpy as np
import pytest

from minirotor.errors import IdentificationError
from minirotor.ident.cost import (
    PHASE_WEIGHT,
    CostData,
    FitPair,
    coherence_weight,
    select_points,
    wrap_phase_deg,
)


# §5.2 reference table, printed to 3 decimals.  Every entry is the correctly rounded value (±0.0005)
# except γ² = 0.5, where [1.58(1 − e^−0.5)]² = 0.386488 is printed 0.387 (double rounding via 0.3865);
# that entry is checked against the exact value and the table within 0.0006.
@pytest.mark.parametrize(
    ("g2", "expected"),
    [(0.3, 0.168), (0.5, 0.387), (0.6, 0.508), (0.7, 0.633), (0.8, 0.757), (0.9, 0.879), (1.0, 0.998)],
)
def test_coherence_weight_reproduces_table(g2, expected):
    tol = 6e-4 if g2 == 0.5 else 5e-4
    assert coherence_weight(g2) == pytest.approx(expected, abs=tol)


def test_coherence_weight_exact_values():
    # hand computation: 1.58·(1 − e^−0.5) = 0.621681, squared 0.386488; 1.58·(1 − e^−1) = 0.998751 → 0.997503
    assert coherence_weight(0.5) == pytest.approx(0.386488, abs=1e-6)
    assert coherence_weight(1.0) == pytest.approx(0.997503, abs=1e-6)


def test_coherence_weight_is_not_the_gamma4_bug():
    # pyAircraftIden's exp(-γ⁴) gives 0.228 at γ² = 0.6 (§5.2); ours must give 0.508.
    assert abs(coherence_weight(0.6) - 0.228) > 0.2


def test_coherence_weight_rejects_gamma_outside_unit_interval():
    with pytest.raises(ValueError, match="1.2"):
        coherence_weight([0.5, 1.2])


def _pair(n=20, g2=1.0, mag=0.0, phase=0.0):
    w = np.geomspace(1, 10, n)
    return FitPair("p", "lat", w, np.full(n, mag), np.full(n, phase), np.full(n, g2), (1.0, 10.0))


def test_one_db_costs_as_much_as_7_57_degrees():
    pair = _pair()
    one_db = pair.cost(np.full(20, 10 ** (-1 / 20), dtype=complex))  # model 1 dB below the data
    equivalent_deg = math.sqrt(1.0 / PHASE_WEIGHT)
    assert equivalent_deg == pytest.approx(7.57, abs=5e-3)  # §5.2 prints 7.57
    phase_err = pair.cost(np.exp(-1j * np.radians(equivalent_deg)) * np.ones(20))
    assert phase_err == pytest.approx(one_db, rel=1e-12)
    # J_l = (20/n) Σ W_γ · 1 dB² = 20 W_γ(1) = 19.96 for a uniform 1 dB error at full coherence
    assert one_db == pytest.approx(20 * coherence_weight(1.0), rel=1e-12)


def test_phase_error_is_wrapped():
    assert wrap_phase_deg(350.0) == pytest.approx(-10.0)
    assert wrap_phase_deg(-190.0) == pytest.approx(170.0)
    assert wrap_phase_deg(180.0) == pytest.approx(180.0)
    assert wrap_phase_deg(-180.0) == pytest.approx(180.0)
    # data phase unwrapped to -350 deg, model at +10 deg: the same angle, zero cost
    pair = _pair(phase=-350.0)
    assert pair.cost(np.exp(1j * np.radians(10.0)) * np.ones(20)) == pytest.approx(0.0, abs=1e-20)


def test_select_points_spans_coherent_band_and_drops_incoherent_points():
    w = np.geomspace(0.1, 100, 400)
    h = 1 / (1j * w + 1)
    g2 = np.where((w > 0.5) & (w < 40), 0.95, 0.2)
    g2[(w > 5) & (w < 6)] = 0.3  # a notch of low coherence inside the band
    pair = select_points(w, h, g2, output="p", input="lat")
    assert pair.band[0] == pytest.approx(w[w > 0.5][0])
    assert pair.band[1] == pytest.approx(w[w < 40][-1])
    assert np.all(pair.coherence >= 0.6)
    assert not np.any((pair.omega > 5.05) & (pair.omega < 5.95))
    assert 36 <= pair.n_points < 40  # ~2 of the 40 log points fall in the notch (plus edge interpolation)
    # magnitude interpolated in dB against log ω: within 1e-3 dB of the exact first-order lag
    exact_db = -10 * np.log10(1 + pair.omega**2)
    assert np.max(np.abs(pair.magnitude_db - exact_db)) < 1e-3
    exact_deg = -np.degrees(np.arctan(pair.omega))
    assert np.max(np.abs(pair.phase_deg - exact_deg)) < 1e-2


def test_select_points_unwraps_phase_before_interpolating():
    w = np.geomspace(1, 100, 300)
    h = np.exp(-1j * w * 0.1) / (1j * w + 1)  # delay drives the phase past -180 deg
    pair = select_points(w, h, np.ones_like(w), output="p", input="lat")
    exact = -np.degrees(np.arctan(pair.omega)) - np.degrees(0.1 * pair.omega)
    assert np.max(np.abs(pair.phase_deg - exact)) < 0.05
    assert pair.phase_deg[-1] < -500


def test_select_points_honours_band_override():
    w = np.geomspace(0.1, 100, 200)
    pair = select_points(w, 1 / (1j * w + 1), np.ones_like(w), output="p", input="lat", band=(2.0, 8.0))
    assert pair.omega[0] == pytest.approx(2.0) and pair.omega[-1] == pytest.approx(8.0)
    with pytest.raises(ValueError, match="band"):
        select_points(w, 1 / (1j * w + 1), np.ones_like(w), output="p", input="lat", band=(0.01, 8.0))


def test_select_points_without_coherent_data_names_the_pair():
    w = np.geomspace(0.1, 100, 50)
    with pytest.raises(IdentificationError, match="p/lat"):
        select_points(w, 1 / (1j * w + 1), np.full(50, 0.3), output="p", input="lat")


def test_residual_jacobian_matches_finite_differences():
    # T(s) = k e^{-s tau} / (s + a), derivatives known in closed form
    w = np.geomspace(1, 20, 20)
    s = 1j * w
    pair = FitPair("p", "lat", w, np.zeros(20), np.zeros(20), np.linspace(0.7, 1, 20), (1.0, 20.0))
    data = CostData((pair,))

    def model(theta):
        k, a, tau = theta
        t = k * np.exp(-s * tau) / (s + a)
        dt = np.stack([t / k, -t / (s + a), -s * t])
        return t, dt

    theta = np.array([3.0, 2.0, 0.02])
    t, dt = model(theta)
    jac = data.jacobian(t, dt.T)  # ∂T/∂θ stacked over the points: (n_points, n_θ)
    fd = np.empty_like(jac)
    for i in range(3):
        h = 1e-6 * abs(theta[i])
        tp, tm = theta.copy(), theta.copy()
        tp[i] += h
        tm[i] -= h
        fd[:, i] = (data.residuals(model(tp)[0]) - data.residuals(model(tm)[0])) / (2 * h)
    # central differences at a relative step of 1e-6 are good to ~1e-8 relative
    np.testing.assert_allclose(jac, fd, rtol=1e-6, atol=1e-8 * np.abs(fd).max())


def test_docstring_examples_run():
    import doctest

    import minirotor.ident.cost as module

    failures, tried = doctest.testmod(module)
    assert tried >= 2 and failures == 0


def test_select_points_names_the_frequency_of_a_non_finite_or_zero_response():
    w = np.geomspace(1.0, 10.0, 5)  # 1, 1.778, 3.162, 5.623, 10 rad/s
    h = 1 / (1j * w + 1)
    h[2], h[4] = np.nan, 0.0
    with pytest.raises(ValueError, match=r"pair p/lat: response is \(nan\+0j\) at omega = 3\.16228 rad/s "
                                         r"\(point 2 of 5; 2 such points\)"):
        select_points(w, h, np.ones(5), output="p", input="lat")


def test_a_model_response_of_exactly_zero_gives_an_infinite_residual_without_a_numpy_warning():
    """A trial step may put a zero of T on a point: J is +inf there (least_squares shrinks its step)."""
    import warnings

    w = np.geomspace(1, 20, 4)
    data = CostData((FitPair("p", "lat", w, np.zeros(4), np.zeros(4), np.ones(4), (1.0, 20.0)),))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = data.residuals(np.array([1.0, 0.0, 1.0, 1.0], dtype=complex))
    assert np.isposinf(np.abs(r[1])) and np.all(np.isfinite(np.delete(r, 1)))
