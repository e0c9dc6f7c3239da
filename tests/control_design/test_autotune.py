"""ArduPilot heli AutoTune's max P (161° lag) and max D (251° lag), capped at 0.6 × max, from the model
(AC_AutoTune_Heli.cpp updating_max_gains; minirotor.control.autotune).

The analytic case: a rate integrator ``p/δ = K/s`` with a delay of 8 loop periods, sampled with the
zero-order hold, has the exact discrete response ``K T e^{−jωT/2}/(2j sin(ωT/2)) e^{−jωτ}``: phase
``−90° − ω(τ + T/2)`` and magnitude ``K T/(2 sin(ωT/2))``.  So the 161° lag lies at
``ω = 71°/(τ + T/2)`` and 251° at ``161°/(τ + T/2)``, and max P, max D follow in closed form.  The grid
(4000 points, log-spaced) is interpolated linearly in log ω: 1e-4 relative covers it (measured 1e-6).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from minirotor.control import default_controller
from minirotor.control.autotune import CAP, autotune_limits
from minirotor.control.plant import sampled_plant
from minirotor.model import LinearModel

K, TAU, RATE = 150.0, 0.02, 400.0


def _plant():
    model = LinearModel(np.zeros((1, 1)), np.array([[K]]), np.eye(1), np.zeros((1, 1)), ("p",), ("lat",), ("p",),
                        (TAU,))
    return sampled_plant(model, RATE, mixer_gain=1.0)


def test_integrator_with_delay_gives_the_closed_form_limits():
    plant = _plant()
    c = default_controller("ardupilot-heli", RATE, ("roll",))
    lim = autotune_limits(plant, c, "roll", gyro_filter=False)
    T = 1.0 / RATE
    w161, w251 = math.radians(71.0) / (TAU + T / 2), math.radians(161.0) / (TAU + T / 2)
    mag = lambda w: K * T / (2 * math.sin(w * T / 2))  # noqa: E731
    assert lim.omega_161 == pytest.approx(w161, rel=1e-4)
    assert lim.omega_251 == pytest.approx(w251, rel=1e-4)
    assert lim.max_p == pytest.approx(10 ** (-(20 * math.log10(mag(w161)) + 2.42) / 20), rel=1e-4)
    assert lim.max_d == pytest.approx(10 ** (-(20 * math.log10(w251 * mag(w251)) + 2.42) / 20), rel=1e-4)
    assert lim.cap_p == pytest.approx(CAP * lim.max_p) and lim.cap_d == pytest.approx(CAP * lim.max_d)
    assert lim.designed_p == c.gains["roll"].P
    assert any("within" in s or "ABOVE" in s for s in lim.statements())


def test_the_gyro_filter_adds_lag_and_a_plant_that_never_lags_enough_is_said():
    plant = _plant()
    c = default_controller("ardupilot-heli", RATE, ("roll",))
    assert autotune_limits(plant, c, "roll").omega_161 < autotune_limits(plant, c, "roll", gyro_filter=False).omega_161
    fast = LinearModel(np.array([[-5.0]]), np.array([[K]]), np.eye(1), np.zeros((1, 1)), ("p",), ("lat",), ("p",))
    lim = autotune_limits(sampled_plant(fast, RATE, mixer_gain=1.0), c, "roll", gyro_filter=False)
    # a first-order lag with only the hold's T/2: 161 deg needs 71 deg of hold lag, ω = 71°/(T/2) = 991 rad/s,
    # below the Nyquist frequency 1257 rad/s; 251 deg is never reached
    assert lim.omega_161 == pytest.approx(math.radians(71.0) / (0.5 / RATE), rel=0.02)
    assert math.isnan(lim.omega_251) and math.isnan(lim.max_d)
    assert any("never reaches 251 deg" in s for s in lim.statements())
