"""Resampling: interpolation accuracy, anti-aliasing without phase shift, gaps never bridged silently."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.errors import DataGapWarning, RecordError
from minirotor.flight.resample import RawSignal, find_gaps, native_rate, resample


def _jittered(rng, fs, duration, jitter):
    n = int(duration * fs)
    return np.arange(n) / fs + rng.uniform(-jitter, jitter, n) / fs


def test_cubic_interpolation_keeps_a_tone_at_fs_over_5_within_0_1_db():
    # worst case: the base falls half a step between the samples (a second signal, offset by half a
    # step, starts the base).  Linear interpolation would scale a 20 Hz tone at 100 Hz by
    # cos(pi f / fs) = -1.84 dB there; the cubic spline loses 0.08 dB and no phase.
    fs, f = 100.0, 20.0
    ta, tb = np.arange(1000) / fs, (np.arange(1000) + 0.5) / fs
    rec = resample(
        [RawSignal("p", ta, np.sin(2 * np.pi * f * ta), "rad/s"), RawSignal("q", tb, 0 * tb, "rad/s")]
    )
    assert rec.time[0] == pytest.approx(0.5 / fs)
    core = slice(20, -20)
    tt = rec.time[core]
    basis = np.stack([np.sin(2 * np.pi * f * tt), np.cos(2 * np.pi * f * tt)])
    (a, b), *_ = np.linalg.lstsq(basis.T, rec["p"][core], rcond=None)
    assert 20 * np.log10(np.hypot(a, b)) == pytest.approx(0.0, abs=0.1)
    assert np.degrees(np.arctan2(b, a)) == pytest.approx(0.0, abs=1e-6)


def test_anti_alias_removes_what_would_fold_and_keeps_the_phase_in_band(rng):
    fs_in, fs_out = 1000.0, 100.0
    t = _jittered(rng, fs_in, 20.0, jitter=0.02)
    low, high = 5.0, 140.0  # 140 Hz would alias to 40 Hz at 100 Hz
    fast = RawSignal("p", t, np.sin(2 * np.pi * low * t) + np.sin(2 * np.pi * high * t), "rad/s")
    slow_t = np.arange(int(20.0 * fs_out)) / fs_out
    slow = RawSignal("phi", slow_t, np.zeros_like(slow_t), "rad")
    rec = resample([fast, slow])
    assert rec.fs == pytest.approx(fs_out)  # default: the slowest signal's rate
    core = slice(100, -100)
    y, tt = rec["p"][core], rec.time[core]
    basis = np.stack([np.sin(2 * np.pi * low * tt), np.cos(2 * np.pi * low * tt)])
    (a, b), *_ = np.linalg.lstsq(basis.T, y, rcond=None)
    assert np.hypot(a, b) == pytest.approx(1.0, abs=0.01)  # 5 Hz is far below the 40 Hz corner
    assert np.degrees(np.arctan2(b, a)) == pytest.approx(0.0, abs=0.5)  # zero-phase filter
    alias = np.stack([np.sin(2 * np.pi * 40.0 * tt), np.cos(2 * np.pi * 40.0 * tt)])
    (c, d), *_ = np.linalg.lstsq(alias.T, y - basis.T @ [a, b], rcond=None)
    assert np.hypot(c, d) < 1e-3  # order-8 Butterworth, twice: > 60 dB down at 3.5x the corner
    assert "anti_alias" in rec.metadata["resampling"]["p"]


def test_gaps_are_found_reported_and_refused_on_request():
    t = np.concatenate([np.arange(0, 1, 0.01), np.arange(1.5, 3, 0.01)])
    gaps = find_gaps(t, name="p")
    assert len(gaps) == 1 and gaps[0].start == pytest.approx(0.99) and gaps[0].stop == pytest.approx(1.5)
    sig = RawSignal("p", t, np.sin(t), "rad/s")
    with pytest.raises(RecordError, match=r"1 gap\(s\) longer than 25 median steps.*--fill-gaps"):
        resample([sig])  # 51 steps: not bridged unless asked
    with pytest.warns(DataGapWarning, match=r"p: 510 ms at t=0.99"):
        rec = resample([sig], on_gap="fill")
    assert rec.metadata["gaps"] == [("p", pytest.approx(0.99), pytest.approx(1.5))]
    with pytest.raises(RecordError, match="1 gap"):
        resample([sig], on_gap="error")
    assert len(resample([sig], start=1.5)) == 150  # outside the gap: no warning


def test_the_base_spans_the_common_interval():
    a = RawSignal("p", np.arange(0, 10, 0.01), np.zeros(1000), "rad/s")
    b = RawSignal("q", np.arange(2, 12, 0.02), np.zeros(500), "rad/s")
    rec = resample([a, b])
    assert rec.time[0] == pytest.approx(2.0) and rec.time[-1] <= 9.99 and rec.fs == pytest.approx(50.0)
    assert rec.metadata["resampling"]["p"]["native_fs"] == pytest.approx(100.0)
    with pytest.raises(RecordError, match="share no interval"):
        resample([a, RawSignal("q", np.arange(20, 30, 0.02), np.zeros(500), "rad/s")])


def test_native_rate_is_the_median_rate():
    assert native_rate([0.0, 0.01, 0.02, 0.5, 0.51]) == pytest.approx(100.0)
