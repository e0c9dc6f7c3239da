"""Margins against python-control and the analytic delayed integrator; stability beyond margins (issue 20)."""

from __future__ import annotations

import math
import warnings

import control
import numpy as np
import pytest

from minirotor.control.ardupilot import ACPIDGains
from minirotor.control.check import check_loop
from minirotor.control.discrete import biquad_lowpass, constant
from minirotor.control.loops import Block, siso_loop
from minirotor.control.margins import disk_gain_db, disk_phase, loop_margins
from minirotor.control.plant import sampled_plant
from minirotor.errors import DesignError
from minirotor.model.linear import LinearModel


@pytest.mark.parametrize("K, tau", [(5.0, 0.05), (12.0, 0.02), (1.0, 0.5)])
def test_delayed_integrator_analytic(K, tau):
    """L = K e^{-tau s}/s: crossover K, PM = pi/2 - K tau, phase crossing pi/(2 tau) with GM = pi/(2 K tau),
    delay margin PM/K; the disk margin from |S - 1/2| on a fine grid."""
    w = np.geomspace(0.01, 100 / tau, 4000)

    def L(w):
        return K * np.exp(-1j * w * tau) / (1j * w)

    m = loop_margins(L, w)
    assert m.crossover == pytest.approx(K, rel=1e-9)
    assert m.phase_margin == pytest.approx(math.pi / 2 - K * tau, rel=1e-9)
    assert math.degrees(m.phase_margin) == pytest.approx(90 - math.degrees(K * tau), rel=1e-9)
    assert m.gain_margin_frequency == pytest.approx(math.pi / (2 * tau), rel=1e-9)
    assert m.gain_margin == pytest.approx(math.pi / (2 * K * tau), rel=1e-9)
    assert m.delay_margin == pytest.approx((math.pi / 2 - K * tau) / K, rel=1e-9)
    dense = np.geomspace(w[0], w[-1], 200001)
    assert m.disk_margin == pytest.approx(1 / np.max(np.abs(1 / (1 + L(dense)) - 0.5)), rel=1e-7)


def _rational_loops():
    s = control.tf("s")
    yield 40 * (s + 2) / (s * (s + 1) * (s + 10))
    yield 8 / ((s + 1) * (0.1 * s + 1) * (0.05 * s + 1))
    yield 200 * (s + 3) / (s**2 * (s + 30))  # PM from a double integrator with lead
    yield 2.0 / (s * (s**2 + 0.4 * s + 4))  # a lightly damped pair: several phase crossings


@pytest.mark.parametrize("index", range(4))
def test_rational_loops_against_python_control(index):
    L = list(_rational_loops())[index]
    gm, pm, _, wpc, wgc, _ = control.stability_margins(L, returnall=False)
    w = np.geomspace(1e-3, 1e3, 5000)
    m = loop_margins(lambda w: L(1j * w), w)
    assert m.phase_margin == pytest.approx(math.radians(pm), rel=1e-6)
    assert m.crossover == pytest.approx(wgc, rel=1e-6)
    if np.isfinite(gm):
        assert m.gain_margin == pytest.approx(gm, rel=1e-6)
        assert m.gain_margin_frequency == pytest.approx(wpc, rel=1e-6)
    else:
        assert math.isinf(m.gain_margin)
    grid = np.sort(np.concatenate([w, [m.disk_margin_frequency]]))
    dm, dgm, dpm = control.disk_margins(L, grid, skew=0.0)
    assert m.disk_margin == pytest.approx(dm, rel=1e-6)
    assert disk_gain_db(m.disk_margin) == pytest.approx(dgm, rel=1e-6)
    assert math.degrees(disk_phase(m.disk_margin)) == pytest.approx(dpm, rel=1e-6)


def _first_order_rate_plant(delay: float = 0.0) -> LinearModel:
    # p' = -4 p + 60 b ; 0.04 b' = -b + lat  (a rate response with a rotor lag)
    A = np.array([[-4.0, 60.0], [0.0, -25.0]])
    B = np.array([[0.0], [25.0]])
    return LinearModel(A, B, np.array([[1.0, 0.0]]), np.zeros((1, 1)), ("p", "b"), ("lat",), ("p",), (delay,))


def test_discrete_loop_against_python_control():
    """The sampled plant (ZOH) times AC_PID and the gyro biquad against control.c2d and python-control's
    discrete stability_margins/disk_margins on the same loop."""
    model = _first_order_rate_plant()
    plant = sampled_plant(model, 400.0, mixer_gain=1.0)
    dt = plant.dt
    g = ACPIDGains(P=0.08, I=0.3, D=0.002, FF=0.0, FLTT=0.0, FLTE=0.0, FLTD=20.0)
    blocks = [Block("lat", "p", g.from_measurement(dt, biquad_lowpass(20.0, dt)))]
    w = np.geomspace(0.05, 0.999 * math.pi / dt, 4000)
    m = loop_margins(siso_loop(plant, blocks, "lat"), w)
    Gd = control.c2d(control.ss(model.A, model.B, model.C, model.D), dt, "zoh")
    Lc = control.tf(Gd) * g.feedback(dt).to_control() * biquad_lowpass(20.0, dt).to_control()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # python-control may fall back to its FRD method; both are checked
        gm, pm, _, wpc, wgc, _ = control.stability_margins(Lc)
    assert m.phase_margin == pytest.approx(math.radians(pm), rel=1e-6)
    assert m.crossover == pytest.approx(wgc, rel=1e-6)
    assert m.gain_margin == pytest.approx(gm, rel=1e-6)
    assert m.gain_margin_frequency == pytest.approx(wpc, rel=1e-6)
    grid = np.sort(np.concatenate([w, [m.disk_margin_frequency]]))
    dm, _, _ = control.disk_margins(Lc, grid)
    assert m.disk_margin == pytest.approx(dm, rel=1e-6)


def test_sampled_plant_with_fractional_delay_matches_exact_simulation():
    """The delay-line state space of a delay of 2.4 periods reproduces LinearModel.simulate (exact ZOH)."""
    dt = 1 / 400
    model = _first_order_rate_plant(delay=2.4 * dt)
    plant = sampled_plant(model, 400.0, mixer_gain=1.0)
    A, B, _ = plant.state_space(["lat"])
    rows = plant.state_rows(["p"], A.shape[0])
    n = 200
    u = np.zeros(n)
    u[3:40] = 1.0
    x = np.zeros(A.shape[0])
    y = []
    for k in range(n):
        y.append(float(rows[0] @ x))
        x = A @ x + B[:, 0] * u[k]
    sim = model.simulate(np.arange(n) * dt, u[None, :])
    assert np.max(np.abs(np.array(y) - sim.output("p"))) < 1e-12 * np.max(np.abs(y))
    # and its frequency response equals the state space's at z = e^{jwT}
    w = np.array([1.0, 30.0, 300.0])
    z = np.exp(1j * w * dt)
    ss = np.array([rows[0] @ np.linalg.solve(zk * np.eye(A.shape[0]) - A, B[:, 0]) for zk in z])
    assert np.max(np.abs(plant.response(w, ["p"], ["lat"])[0, 0] / ss - 1)) < 1e-10


def test_delay_includes_hold_removes_half_a_period():
    model = _first_order_rate_plant(delay=0.01)
    plant = sampled_plant(model, 400.0, mixer_gain=1.0, delay_includes_hold=True)
    assert plant.delays == (pytest.approx(0.01 - 0.5 / 400),)


def test_loop_with_45_deg_phase_margin_but_unstable_closed_loop_is_refused():
    """L(s) = 150 (s + 0.1)/((s - 1)(s + 100)): both gain crossings have PM > 45 deg and the only phase
    crossing is at 0 with |L| = 0.15 (GM 16 dB), yet s^2 + 249 s - 85 has a root at +0.34: the open-loop
    pole at +1 needs an encirclement of -1 that never happens."""
    G = control.tf2ss(control.tf([150.0, 15.0], [1.0, 99.0, -100.0]))
    model = LinearModel.from_control(G, states=["x1", "x2"], inputs=["u"], outputs=["y"])
    plant = sampled_plant(model, 20000.0, mixer_gain=1.0)
    blocks = [Block("u", "y", constant(-1.0, plant.dt))]
    w = np.geomspace(0.05, 0.99 * math.pi / plant.dt, 3000)
    check = check_loop(plant, blocks, "u", w)
    assert math.degrees(check.margins.phase_margin) >= 45.0
    assert len(check.margins.crossovers) == 2
    assert not check.stable
    root = max(np.roots([1.0, 249.0, -85.0]).real)  # +0.3410 1/s
    assert math.log(np.max(np.abs(check.eigenvalues))) / plant.dt == pytest.approx(root, rel=1e-3)
    with pytest.raises(DesignError, match="unstable.*margins alone do not prove stability"):
        check.require()


def test_structured_bound_is_between_spectral_radius_and_largest_singular_value():
    """mu of a diagonal complex perturbation lies in [rho(M), sigma_max(M)]; the Osborne bound too, and for a
    diagonal matrix (decoupled loops) it is exact."""
    from minirotor.control.coupled import structured_upper_bound

    rng = np.random.default_rng(5)
    M = rng.standard_normal((50, 3, 3)) + 1j * rng.standard_normal((50, 3, 3))
    b = structured_upper_bound(M)
    rho = np.max(np.abs(np.linalg.eigvals(M)), axis=1)
    sig = np.linalg.norm(M, 2, axis=(1, 2))
    assert np.all(b >= rho * (1 - 1e-12)) and np.all(b <= sig * (1 + 1e-12))
    D = np.diag([0.3, 2.0 + 1j, -1.5])
    assert structured_upper_bound(D) == pytest.approx(np.sqrt(5.0), rel=1e-12)
    # a nearly triangular matrix has mu near its largest diagonal entry: balancing brings the off-diagonal
    # pair 100 and 1e-4 to sqrt(100 * 1e-4) = 0.1 each, sigma_max([[0.5, 0.1], [0.1, 0.4]]) = 0.56 (sigma_max(T) = 100)
    T = np.array([[0.5, 100.0], [1e-4, 0.4]])
    assert structured_upper_bound(T) == pytest.approx(np.linalg.norm([[0.5, 0.1], [0.1, 0.4]], 2), rel=1e-6)
