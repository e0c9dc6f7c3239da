"""The controllers in discrete time: transfer functions against the step-by-step emulators (issue 20 item 1).

AC_PID's transfer function is derived here a second time, from the difference equations of
libraries/AC_PID/AC_PID.cpp written out by hand in z, and with python-control's own algebra; the
emulator must follow it on sine inputs to 1e-6 (amplitude, phase).
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
import scipy.signal

from minirotor.control.ardupilot import HELI_LEAK_RATE, ACPIDEmulator, ACPIDGains, Biquad, sqrt_controller
from minirotor.control.discrete import biquad_lowpass, lowpass, lowpass_alpha, z_of
from minirotor.control.px4 import PX4RateEmulator, PX4RateGains

DT = 1.0 / 400.0
GAINS = ACPIDGains(P=0.08, I=0.15, D=0.004, FF=0.2, D_FF=0.001, FLTT=15.0, FLTE=30.0, FLTD=25.0, IMAX=10.0,
                   ILMI=10.0)
FREQS_HZ = (0.3, 2.0, 7.0, 25.0, 80.0)


def _hand_derived(g: ACPIDGains, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """C_fb and the target path written out from the difference equations, independently of the library.

    e_f[n] = e_f[n-1] + a_E (e[n] - e_f[n-1])          -> E_f = a_E / (1 - (1 - a_E) z^-1) E
    I[n] = I[n-1] + I T e_f[n]                           -> I T / (1 - z^-1)
    d[n] = d[n-1] + a_D ((e_f[n] - e_f[n-1]) / T - d[n-1]) -> a_D (1 - z^-1) / (T (1 - (1 - a_D) z^-1))
    t_f[n] = t_f[n-1] + a_T (t[n] - t_f[n-1]);  ff = FF t_f + D_FF (t_f[n] - t_f[n-1]) / T
    """
    a = {k: DT / (DT + 1 / (2 * math.pi * f)) for k, f in (("T", g.FLTT), ("E", g.FLTE), ("D", g.FLTD))}
    w = 1 / z
    fe = a["E"] / (1 - (1 - a["E"]) * w)
    fd = a["D"] * (1 - w) / (DT * (1 - (1 - a["D"]) * w))
    fb = fe * (g.P + g.I * DT / (1 - w) + g.D * fd)
    ft = a["T"] / (1 - (1 - a["T"]) * w)
    return fb, ft * (fb + g.FF + g.D_FF * (1 - w) / DT)


def test_ac_pid_transfer_function_matches_hand_derivation_and_python_control():
    w = 2 * math.pi * np.geomspace(0.1, 199.0, 300)
    z = z_of(w, DT)
    fb, tgt = _hand_derived(GAINS, z)
    # the library's transfer functions (polynomial algebra of DiscreteTF): expanded polynomials with the
    # integrator's pole at z = 1 lose about log10(1/|z - 1|) = 3 digits at 0.1 Hz, hence 1e-10, not 1e-12
    assert np.max(np.abs(GAINS.feedback(DT)(z) / fb - 1)) < 1e-10
    assert np.max(np.abs(GAINS.from_target(DT)(z) / tgt - 1)) < 1e-10
    # python-control's algebra on the same pieces
    zc = control.tf([1.0, 0.0], [1.0], DT)
    lp = [lowpass_alpha(DT, f) * zc / (zc - (1 - lowpass_alpha(DT, f))) for f in (GAINS.FLTE, GAINS.FLTD)]
    c = lp[0] * (GAINS.P + GAINS.I * DT * zc / (zc - 1) + GAINS.D * lp[1] * (zc - 1) / (DT * zc))
    assert np.max(np.abs(c(z) / fb - 1)) < 1e-10
    assert np.max(np.abs(GAINS.feedback(DT).to_control()(z) / fb - 1)) < 1e-10
    # the closed-form fast path of the design search
    kr, ka = GAINS.responses(z, DT, 0.0)  # factored form, as the hand derivation: to rounding
    assert np.max(np.abs(kr / -fb - 1)) < 1e-13
    assert np.max(np.abs(ka / (-GAINS.ANG_P * tgt) - 1)) < 1e-13


def _sine_fit(y: np.ndarray, n: np.ndarray, omega: float) -> complex:
    """Complex amplitude of the sinusoid at omega in y (with an offset: the integrator's constant)."""
    X = np.column_stack([np.sin(omega * n * DT), np.cos(omega * n * DT), np.ones(n.size)])
    c, *_ = np.linalg.lstsq(X, y, rcond=None)
    return complex(c[0], c[1])  # y = Im(A e^{jωt}) with A = c0 + j c1 for x = sin


@pytest.mark.parametrize("f_hz", FREQS_HZ)
def test_ac_pid_emulator_follows_transfer_function_on_sines(f_hz):
    """Gain and phase of the emulator (linear regime) equal C(e^{jωT}) to 1e-6 relative, for the
    measurement path (target 0) and the target path (measurement 0)."""
    omega = 2 * math.pi * f_hz
    periods = max(6, int(math.ceil(6 * 400 / f_hz / 400)))
    n_settle = int(2.0 / DT)  # 2 s: the filters' transients (slowest pole 0.9 at 15 Hz) decay below 1e-40
    n = np.arange(n_settle + int(round(periods * 400 / f_hz)))
    x = 1e-3 * np.sin(omega * n * DT)
    z = np.exp(1j * omega * DT)
    for path, expected in (("measurement", -GAINS.feedback(DT)(z)), ("target", GAINS.from_target(DT)(z))):
        emu = ACPIDEmulator(GAINS, DT, leaky_i=False)
        y = emu.run(x if path == "target" else np.zeros_like(x), x if path == "measurement" else np.zeros_like(x))
        tail = slice(n_settle, None)
        got = _sine_fit(y[tail], n[tail], omega) / 1e-3
        assert abs(got / expected - 1) < 1e-6, (path, f_hz, got, expected)


def test_ac_pid_emulator_equals_the_transfer_function_sample_by_sample():
    """lfilter of C_fb from rest equals the emulator from rest to rounding (1e-12 of the output scale)."""
    rng = np.random.default_rng(3)
    x = np.concatenate([[0.0], 1e-2 * rng.standard_normal(2000)])
    emu = ACPIDEmulator(GAINS, DT, leaky_i=False)
    y = emu.run(np.zeros_like(x), x)
    tf = -GAINS.feedback(DT)
    ref = scipy.signal.lfilter(tf.num, tf.den, x)
    assert np.max(np.abs(y - ref)) < 1e-12 * max(1.0, np.max(np.abs(ref)))


def test_gyro_filter_emulated_matches_its_transfer_function():
    x = np.sin(0.37 * np.arange(800))
    bq = Biquad(20.0, DT)
    bq.reset(0.0)
    y = np.array([bq.apply(v) for v in x])
    tf = biquad_lowpass(20.0, DT)
    assert np.max(np.abs(y - scipy.signal.lfilter(tf.num, tf.den, x))) < 1e-12
    # a Butterworth: -3 dB at the cut-off (bilinear with pre-warping: exact at f_c)
    assert abs(abs(tf.response(np.array([2 * math.pi * 20.0]))[0]) - 2 ** -0.5) < 1e-12


def test_lowpass_alpha_is_calc_lowpass_alpha_dt():
    # alpha = T/(T + 1/(2 pi f)); 20 Hz at 400 Hz: 0.0025 / (0.0025 + 0.0079577) = 0.23905
    assert lowpass_alpha(DT, 20.0) == pytest.approx(0.0025 / (0.0025 + 1 / (2 * math.pi * 20)), rel=1e-15)
    assert lowpass_alpha(DT, 20.0) == pytest.approx(0.239057, abs=1e-6)
    assert lowpass_alpha(DT, 0.0) == 1.0
    assert lowpass(0.0, DT).num == (1.0,) and lowpass(0.0, DT).den == (1.0, 0.0)


def test_heli_leaky_integrator_decays_two_percent_per_call_beyond_ilmi():
    g = ACPIDGains(P=0.0, I=0.2, D=0.0, FF=0.0, IMAX=0.4, ILMI=0.05, FLTT=0.0, FLTE=0.0, FLTD=0.0)
    emu = ACPIDEmulator(g, DT, leaky_i=True)
    emu.step(0.0, 0.0)
    emu.integrator = 0.3
    for k in range(1, 101):
        emu.step(0.0, 0.0)  # zero error: only the leak acts
        assert emu.integrator == pytest.approx(0.05 + 0.25 * (1 - HELI_LEAK_RATE) ** k, rel=1e-12)
    emu.integrator = 0.04  # inside ILMI: no leak
    emu.step(0.0, 0.0)
    assert emu.integrator == 0.04
    emu.integrator = -0.3
    emu.step(0.0, 0.0)
    assert emu.integrator == pytest.approx(-0.05 - 0.25 * 0.98, rel=1e-12)


def test_ac_pid_imax_clamp_limit_freeze_pdmx_and_output_clamp():
    g = ACPIDGains(P=0.5, I=2.0, D=0.0, FF=0.0, IMAX=0.1, ILMI=0.0, FLTT=0.0, FLTE=0.0, FLTD=0.0, PDMX=0.2)
    emu = ACPIDEmulator(g, DT, leaky_i=False)
    for _ in range(400):
        out = emu.step(1.0, 0.0)  # error 1 rad/s
    assert emu.integrator == pytest.approx(0.1)  # IMAX
    assert emu.last["P"] == pytest.approx(0.2)  # |P + D| clamped to PDMX
    assert out == pytest.approx(0.3)
    big = ACPIDEmulator(g.with_values(PDMX=0.0, IMAX=1.0), DT, leaky_i=False)
    big.step(0.0, 0.0)
    out = big.step(5.0, 0.0)  # P e = 2.5: output clamped to +1, limit set
    assert out == 1.0 and big.limited
    frozen = big.integrator
    big.step(5.0, 0.0)  # still limited and the error would grow the integrator: frozen
    assert big.integrator == frozen
    big.step(-5.0, 0.0)  # the error now shrinks it: it moves
    assert big.integrator < frozen


@pytest.mark.parametrize("f_hz", FREQS_HZ)
def test_px4_emulator_follows_transfer_function_on_sines(f_hz):
    g = PX4RateGains(P=0.12, I=0.25, D=0.004, FF=0.05, K=1.3, INT_LIM=10.0)
    omega = 2 * math.pi * f_hz
    n_settle = int(2.0 / DT)
    n = np.arange(n_settle + int(round(8 * 400 / f_hz)))
    amp = 1e-4  # PX4's i_factor 1 - (e/400 deg/s)^2 departs from 1 by 2e-10 at this amplitude
    x = amp * np.sin(omega * n * DT)
    z = np.exp(1j * omega * DT)
    for path in ("measurement", "target"):
        emu = PX4RateEmulator(g, DT, gyro_cutoff_hz=40.0, dgyro_cutoff_hz=20.0)
        y = np.array([emu.step(s, m) for s, m in zip(x if path == "target" else 0 * x,
                                                     x if path == "measurement" else 0 * x, strict=True)])
        got = _sine_fit(y[n_settle:], n[n_settle:], omega) / amp
        expected = (g.from_measurement(DT, 40.0, 20.0) if path == "measurement" else g.from_target(DT))(z)
        assert abs(got / expected - 1) < 1e-6, (path, f_hz, got, expected)
        kr, ka = g.responses(np.array([z]), DT, 40.0, 20.0)  # factored against expanded polynomials (1e-10)
        if path == "measurement":
            assert abs(kr[0] / expected - 1) < 1e-10
        else:
            assert abs(ka[0] / (-g.ATT_P * expected) - 1) < 1e-10


def test_px4_integrator_state_is_clamped_after_k():
    g = PX4RateGains(P=0.0, I=1.0, D=0.0, K=2.0, INT_LIM=0.3)
    emu = PX4RateEmulator(g, DT)
    for _ in range(2000):
        emu.step(0.5, 0.0)
    assert emu.integral == pytest.approx(0.3)  # MC_RR_INT_LIM bounds K·I·∫e


def test_sqrt_controller_linear_then_square_root():
    p, acc = 4.5, 10.0
    lin = acc / p**2
    assert sqrt_controller(0.5 * lin, p, acc, 0.0) == pytest.approx(p * 0.5 * lin)
    # continuous at the boundary, value and slope (sqrt(2 a (e - l/2)) has slope a/sqrt(a l) = p there)
    assert sqrt_controller(lin * (1 + 1e-9), p, acc, 0.0) == pytest.approx(p * lin, rel=1e-6)
    assert sqrt_controller(4 * lin, p, acc, 0.0) == pytest.approx(math.sqrt(2 * acc * 3.5 * lin))
    assert sqrt_controller(-4 * lin, p, acc, 0.0) == pytest.approx(-math.sqrt(2 * acc * 3.5 * lin))
    assert sqrt_controller(1e-3, p, acc, 1.0 / 400) == pytest.approx(p * 1e-3)
    assert sqrt_controller(1.0, 1000.0, 0.0, 0.01) == pytest.approx(100.0)  # never past the error in one step
