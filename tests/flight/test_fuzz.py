"""Fuzzing: property tests of the field-spec and input-mapping parsers, and a bounded fuzz of the
ULog/DataFlash readers over corrupted copies (truncations, flipped bytes) of the real logs.

The fuzz is bounded twice: a fixed seed and count of cases per log, and a wall-clock budget
(:data:`BUDGET_S`) after which it stops.  Only the documented errors may escape: ``LogFormatError``
and ``RecordError`` (docs/bad-inputs.md).
"""

from __future__ import annotations

import time
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from minirotor.errors import LogFormatError, MinirotorWarning, RecordError
from minirotor.flight import dataflash, ulog
from minirotor.flight.normalise import InputMapping
from minirotor.flight.readers import describe_log, read_log
from minirotor.flight.resample import RawSignal, resample

BUDGET_S = 4.0
"""Wall-clock budget of each log's corruption fuzz [s]."""
CASES = 40
"""Corrupted copies tried per log (the budget may stop earlier)."""

names = st.text(alphabet=st.characters(codec="ascii", exclude_characters="\0"), max_size=24)


@settings(max_examples=200, deadline=None)
@given(names)
def test_dataflash_field_spec_parses_or_says_what_it_expects(spec):
    try:
        msg, inst, col = dataflash.parse_field_spec(spec)
    except ValueError as exc:
        assert "MESSAGE.Field" in str(exc)
    else:
        assert spec == f"{msg}{'' if inst is None else f'[{inst}]'}.{col}" or spec.startswith(f"{msg}[0")


@settings(max_examples=200, deadline=None)
@given(names)
def test_ulog_field_spec_parses_or_says_what_it_expects(spec):
    try:
        topic, col = ulog.parse_field_spec(spec)
    except ValueError as exc:
        assert "topic.field" in str(exc)
    else:
        assert spec in (f"{topic}.{col}", f"{topic}:0.{col}")


finite = st.floats(-1e4, 1e4, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(
    finite,
    st.floats(1e-3, 1e4),
    st.floats(1e-3, 1e4),
    st.lists(finite, min_size=1, max_size=20),
    st.booleans(),
)
def test_input_mapping_is_zero_at_trim_unit_at_limits_and_monotone(trim, below, above, xs, rev):
    m = InputMapping(trim - below, trim, trim + above, reversed=rev)
    sign = -1.0 if rev else 1.0
    np.testing.assert_allclose(
        m.to_fraction([m.minimum, trim, m.maximum]), sign * np.array([-1.0, 0.0, 1.0]), atol=1e-9
    )
    x = np.sort(np.asarray(xs))
    assert np.all(np.diff(sign * m.to_fraction(x)) >= -1e-12)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(1e-3, 1.0), min_size=4, max_size=60), finite, st.floats(-10, 10))
def test_resampling_reproduces_a_ramp_or_refuses_the_time_base(steps, offset, slope):
    t = np.cumsum(steps)
    try:
        rec = resample([RawSignal("x", t, offset + slope * t, "1")], on_gap="error")
    except RecordError as exc:  # gaps (a step > 4 median steps) or too short a common interval
        assert "gap" in str(exc) or "share no interval" in str(exc)
    else:
        np.testing.assert_allclose(
            rec["x"], offset + slope * rec.time, atol=1e-6 * (1 + abs(offset) + abs(slope))
        )


def _corruptions(data: bytes, rng: np.random.Generator):
    for k in range(CASES):
        buf = bytearray(data)
        if k % 3 == 0:
            yield bytes(buf[: int(rng.integers(0, len(buf)))])  # truncation anywhere
        else:
            n = int(rng.integers(1, 64))
            where = rng.integers(0, len(buf), n)
            for i in where:
                buf[i] ^= 1 << int(rng.integers(0, 8))  # flipped bits
            if k % 3 == 2:
                buf = buf[: int(rng.integers(len(buf) // 2, len(buf)))]
            yield bytes(buf)


def _fuzz(real_data, name, tmp_path, rng):
    original = (real_data / name).read_bytes()
    path = tmp_path / name
    start = time.perf_counter()
    outcomes = {"read": 0, "refused": 0}
    for case in _corruptions(original, rng):
        if time.perf_counter() - start > BUDGET_S:
            break
        path.write_bytes(case)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MinirotorWarning)  # warnings are documented outcomes
            try:
                describe_log(path)
                read_log(path)
                outcomes["read"] += 1
            except (LogFormatError, RecordError):
                outcomes["refused"] += 1
    return outcomes


@pytest.mark.realdata
@pytest.mark.parametrize(
    "name",
    ["arduplane_short.bin", "arduplane_bench_49s.bin", "px4_bench_disarmed.ulg", "px4_s250_quad_flight.ulg"],
)
def test_corrupted_logs_raise_only_documented_errors(real_data, tmp_path, name):
    outcomes = _fuzz(real_data, name, tmp_path, np.random.default_rng(20040101))
    assert sum(outcomes.values()) >= 5  # the budget allows a useful number of cases
