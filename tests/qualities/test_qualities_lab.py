"""Laboratory tests: pendulum inertias, rotor stiffness and mixer gain, checked against simulated physics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from minirotor.qualities.lab import (
    bifilar_pendulum_inertia,
    compound_pendulum_inertia,
    fit_slope,
    mixer_gain,
    rotor_stiffness,
    torsion_stiffness,
    torsional_pendulum_inertia,
)

G = 9.81


def simulated_period(stiffness_of_angle, inertia, amplitude=0.02):
    """Period of I theta'' = -M(theta) from an ODE integration: mean spacing of downward zero crossings."""
    sol = solve_ivp(lambda t, y: [y[1], -stiffness_of_angle(y[0]) / inertia], (0.0, 40.0),
                    [amplitude, 0.0], rtol=1e-11, atol=1e-13, dense_output=True, max_step=0.01)
    t = np.linspace(0.0, 40.0, 400001)
    theta = sol.sol(t)[0]
    idx = np.flatnonzero((theta[:-1] > 0) & (theta[1:] <= 0))
    crossings = t[idx] - theta[idx] * (t[idx + 1] - t[idx]) / (theta[idx + 1] - theta[idx])
    return float(np.mean(np.diff(crossings)))


def test_compound_pendulum_recovers_the_blade_flapping_inertia():
    # a blade of 1.5 kg, cg 0.6 m from the hinge, I_beta 1.18 kg m^2 (R-50, Table 2)
    m, l, inertia = 1.5, 0.6, 1.18
    period = simulated_period(lambda th: m * G * l * math.sin(th), inertia)
    # small amplitude 0.02 rad: the sin nonlinearity lengthens the period by 2.5e-5 relative
    assert compound_pendulum_inertia(period, m, l, g=G) == pytest.approx(inertia, rel=1e-4)


def test_bifilar_pendulum_recovers_inertia_from_exact_geometry():
    # Exact bifilar geometry: yawing by theta lifts the body by L - sqrt(L^2 - D^2 sin^2(theta/2)), so the
    # restoring moment is m g dh/dtheta; the simple formula must recover I from the simulated period.
    m, D, L, inertia = 68.0, 0.8, 2.0, 5.98  # an R-50-sized fuselage, I_xx of Table 2

    def moment(th):
        s = D * math.sin(th / 2.0)
        return m * G * (D**2 * math.sin(th) / 4.0) / math.sqrt(L**2 - s**2)

    period = simulated_period(moment, inertia)
    assert bifilar_pendulum_inertia(period, m, D, L, g=G) == pytest.approx(inertia, rel=1e-3)


def test_torsional_pendulum_calibration_and_platform_removal():
    kappa, platform, vehicle, reference = 12.0, 0.05, 0.35, 0.2  # N m/rad, kg m^2
    period = lambda inertia: 2 * math.pi * math.sqrt(inertia / kappa)  # noqa: E731
    t0, t_ref, t_veh = period(platform), period(platform + reference), period(platform + vehicle)
    k = torsion_stiffness(reference, t_ref, empty_period=t0)
    assert k == pytest.approx(kappa, rel=1e-12)
    assert torsional_pendulum_inertia(t_veh, k, empty_period=t0) == pytest.approx(vehicle, rel=1e-12)
    with pytest.raises(ValueError, match="empty_period"):
        torsional_pendulum_inertia(1.0, k, empty_period=2.0)


def test_rotor_stiffness_recovers_k_beta_within_its_standard_error(rng):
    k_beta, arm = 471.0, 0.7  # N m/rad (R-50, Table 2), load 0.7 m out on the blade
    force = np.linspace(-40.0, 40.0, 15)
    deflection = force * arm / k_beta + 0.002 + rng.normal(0.0, 5e-4, force.size)  # offset, gauge noise
    fit = rotor_stiffness(force, deflection, arm=arm)
    assert fit.n_points == 15 and fit.standard_error > 0
    # deflection noise enters x, a small errors-in-variables bias (~1e-3 relative) well inside 4 SE
    assert abs(fit.slope - k_beta) < 4 * fit.standard_error
    assert fit.slope == pytest.approx(k_beta, rel=0.03)


def test_mixer_gain_is_the_ratio_of_gearing_slopes(rng):
    # 13.6 full deflections per radian of bar flap: the R-50 value implied by Table 1 (A_c/A_lon)
    per_stick = 0.12  # rad of blade pitch per full stick
    bar = np.radians(np.linspace(-10, 10, 9))
    stick = np.linspace(-1, 1, 9)
    k = mixer_gain(bar, 13.6 * per_stick * bar, stick, per_stick * stick + 0.01)
    assert k == pytest.approx(13.6, rel=1e-10)
    with pytest.raises(ValueError, match="does not vary"):
        fit_slope(np.ones(4), np.arange(4.0))
    with pytest.raises(ValueError, match="stick"):
        mixer_gain(bar, bar, stick, np.zeros(9))


@pytest.mark.parametrize(
    "call",
    [
        lambda: compound_pendulum_inertia(0.0, 1.0, 0.5),
        lambda: bifilar_pendulum_inertia(1.0, -1.0, 0.5, 1.0),
        lambda: rotor_stiffness([1, 2, 3], [0.1, 0.2, 0.3], arm=0.0),
        lambda: fit_slope([1, 2], [1, 2]),
    ],
)
def test_bad_lab_data_are_rejected(call):
    with pytest.raises(ValueError):
        call()
