"""Manoeuvre inputs: sweeps (Tischler and ArduPilot forms), doublets, 3-2-1-1."""

import math

import numpy as np
import pytest

from minirotor.errors import ModelError
from minirotor.model.manoeuvres import (
    ardupilot_chirp,
    ardupilot_chirp_frequency,
    doublet,
    frequency_sweep,
    multistep_3211,
    sweep_frequency,
)


def test_doublet_and_3211_shapes():
    t = np.arange(0, 10, 0.01)
    d = doublet(t, amplitude=0.1, start=1.0, pulse_width=0.5)
    assert d[(t >= 1.0) & (t < 1.5)].min() == 0.1 and d[(t >= 1.5) & (t < 2.0)].max() == -0.1
    assert abs(d.sum()) < 1e-12
    m = multistep_3211(t, amplitude=0.2, start=2.0, unit_width=0.3)
    assert np.sum(m != 0) == pytest.approx(7 * 30, abs=1)
    assert m.sum() * 0.01 == pytest.approx(0.2 * 0.3, abs=1e-9)  # +3 −2 +1 −1 units


def test_sweep_phase_is_integral_of_frequency():
    t = np.arange(0, 90, 0.001)
    kw = dict(omega_min=0.5, omega_max=20.0, duration=90.0)
    x = frequency_sweep(t, amplitude=1.0, **kw)
    w = sweep_frequency(t, dwell=2 * 2 * math.pi / 0.5, **kw)
    assert w[0] == 0.5 and w[-1] == pytest.approx(20.0, rel=5e-3)  # K(T) = 1.002
    theta = np.cumsum(w) * 0.001
    assert np.max(np.abs(x - np.sin(theta))) < 0.02  # rectangle-rule integration error at 20 rad/s


def _ardupilot_scalar(time, magnitude, fmin, fmax, record, fade_in, fade_out, const_freq):
    """Chirp::update of ArduPilot's AP_Math/chirp.cpp, line by line, for one time value."""
    w_min, w_max = 2 * math.pi * fmin, 2 * math.pi * fmax
    B = math.log(w_max / w_min)
    if time <= 0:
        window = 0.0
    elif time <= fade_in:
        window = 0.5 - 0.5 * math.cos(math.pi * time / fade_in)
    elif time <= record - fade_out:
        window = 1.0
    elif time <= record:
        window = 0.5 - 0.5 * math.cos(math.pi * (time - (record - fade_out)) / fade_out + math.pi)
    else:
        window = 0.0
    if time <= 0:
        return 0.0
    if time <= const_freq:
        return window * magnitude * math.sin(w_min * time - w_min * const_freq)
    if time <= record:
        return window * magnitude * math.sin(
            (w_min * (record - const_freq) / B) * (math.exp(B * (time - const_freq) / (record - const_freq)) - 1))
    return 0.0


def test_ardupilot_chirp_matches_reference_loop():
    args = dict(magnitude=0.1, f_start_hz=0.1, f_stop_hz=8.0, record=60.0, fade_in=5.0, fade_out=2.0, const_freq=10.0)
    t = np.arange(-1, 62, 0.0025)
    ours = ardupilot_chirp(t, **args)
    ref = np.array([_ardupilot_scalar(x, 0.1, 0.1, 8.0, 60.0, 5.0, 2.0, 10.0) for x in t])
    assert np.max(np.abs(ours - ref)) < 1e-12


def test_bad_sweep_settings_are_named():
    t = np.arange(0, 10, 0.01)
    with pytest.raises(ModelError, match="dwell"):
        frequency_sweep(t, amplitude=0.1, omega_min=0.1, omega_max=10, duration=60.0)
    with pytest.raises(ModelError, match="omega_max"):
        frequency_sweep(t, amplitude=0.1, omega_min=1, omega_max=0.5, duration=60.0)


def test_ardupilot_chirp_frequency_is_the_derivative_of_its_phase_and_settings_are_checked():
    # chirp.cpp: w_min up to const_freq, w_min exp(B (t - t_c)/(T - t_c)) to record, w_max after
    band = dict(f_start_hz=0.5, f_stop_hz=8.0, record=20.0, const_freq=4.0)
    t = np.linspace(4.0, 20.0, 160001)
    b = math.log(16.0)
    phase = math.pi * 16.0 / b * np.expm1(b * (t - 4.0) / 16.0)  # w_min (T - t_c)/B (e^... - 1)
    omega = ardupilot_chirp_frequency(t, **band)
    np.testing.assert_allclose(np.gradient(phase, t)[1:-1], omega[1:-1], rtol=1e-6)
    ends = ardupilot_chirp_frequency(np.array([-1.0, 2.0, 21.0]), **band)
    np.testing.assert_allclose(ends, [math.pi, math.pi, 16 * math.pi], rtol=1e-12)
    with pytest.raises(ModelError, match="const_freq < record"):
        ardupilot_chirp_frequency(t, **{**band, "const_freq": 25.0})
    with pytest.raises(ModelError, match="fade_in"):
        ardupilot_chirp(t, magnitude=1.0, fade_in=-1.0, fade_out=0.0, **band)
