"""Fuzzing: property tests of the field-spec and input-mapping parsers, and a bounded fuzz of the
ULog/DataFlash readers over corrupted copies (truncations, flipped bytes) of the real logs.

The fuzz is bounded by a fixed seed and a fixed count of cases per log (:data:`CASES`), never by a
clock, so the same cases run on a fast or a busy machine.  Only the documented errors may escape:
``LogFormatError`` and ``RecordError`` (docs/bad-inputs.md).
"""

from __future__ import annotations

import contextlib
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

CASES = 40
"""Corrupted copies tried per log."""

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


def _corruptions(data: bytes, rng: np.random.Generator, cases: int = CASES):
    for k in range(cases):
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


def _fuzz(real_data, name, tmp_path, rng, cases):
    original = (real_data / name).read_bytes()
    path = tmp_path / name
    outcomes = {"read": 0, "refused": 0}
    for case in _corruptions(original, rng, cases):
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
    ("name", "cases"),
    # fewer cases for the multi-megabyte ULogs (each read of them takes ~0.3 s): bounded in cases, not time
    [("arduplane_short.bin", CASES), ("arduplane_bench_49s.bin", CASES), ("px4_bench_disarmed.ulg", 12),
     ("px4_s250_quad_flight.ulg", 20)],
)
def test_corrupted_logs_raise_only_documented_errors(real_data, tmp_path, name, cases):
    outcomes = _fuzz(real_data, name, tmp_path, np.random.default_rng(20040101), cases)
    assert sum(outcomes.values()) == cases  # every case ended in a read or a documented refusal
    assert outcomes["refused"] >= 1  # the corruptions do reach the error paths


_INT_RANGES = {
    "b": (-128, 127),
    "B": (0, 255),
    "h": (-32768, 32767),
    "H": (0, 65535),
    "i": (-(2**31), 2**31 - 1),
    "I": (0, 2**32 - 1),
    "q": (-(2**63), 2**63 - 1),
    "Q": (0, 2**64 - 1),
    "c": (-32768, 32767),
    "C": (0, 65535),
    "e": (-(2**31), 2**31 - 1),
    "E": (0, 2**32 - 1),
    "L": (-(2**31), 2**31 - 1),
}
_SCALE = {"c": 0.01, "C": 0.01, "e": 0.01, "E": 0.01, "L": 1e-7}


@st.composite
def _messages(draw):
    chars = draw(st.lists(st.sampled_from(sorted(_INT_RANGES) + ["f", "d"]), min_size=1, max_size=8))
    rows = []
    for _ in range(draw(st.integers(1, 5))):
        row = []
        for c in chars:
            if c == "f":
                row.append(
                    float(np.float32(draw(st.floats(allow_nan=False, allow_infinity=False, width=32))))
                )
            elif c == "d":
                row.append(draw(st.floats(allow_nan=False, allow_infinity=False)))
            else:
                row.append(draw(st.integers(*_INT_RANGES[c])))
        rows.append(row)
    return "".join(chars), rows


@settings(max_examples=60, deadline=None)
@given(_messages())
def test_every_format_character_round_trips_through_the_decoder(tmp_path_factory, message):
    from minirotor.flight.dfwrite import DataFlashWriter

    chars, rows = message
    columns = [f"F{i}" for i in range(len(chars))]
    w = DataFlashWriter(with_units=False)
    w.define("TEST", 90, "Q" + chars, ",".join(["TimeUS", *columns]))
    for k, row in enumerate(rows):
        w.msg("TEST", k, *row)
    log = dataflash.open_dataflash(w.write(tmp_path_factory.mktemp("fmt") / "t.bin"))
    decoded = log.message("TEST")
    fmt = log.formats["TEST"]
    for i, (c, col) in enumerate(zip(chars, columns, strict=True)):
        stored = [r[i] for r in rows]
        assert fmt.scale(col) == _SCALE.get(c, 1.0)
        if c in "fd":
            np.testing.assert_array_equal(decoded[col].astype(float), stored)
        else:
            assert [int(v) for v in decoded[col]] == stored


# ----------------------------------------------------------------------------- CSV and column mappings
_CANONICAL = ("lat", "lon", "ped", "col", "u", "v", "w", "p", "q", "r", "phi", "theta", "ax", "ay", "az")


@st.composite
def _records(draw):
    from minirotor.flight.record import FlightRecord

    n = draw(st.integers(2, 40))
    dt = draw(st.sampled_from([0.0025, 0.01, 0.02, 1 / 3]))
    t0 = draw(st.floats(-1e3, 1e3, allow_nan=False))
    names = draw(st.lists(st.sampled_from(_CANONICAL), min_size=1, max_size=5, unique=True))
    values = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
    signals = {k: np.array(draw(st.lists(values, min_size=n, max_size=n))) for k in names}
    return FlightRecord(t0 + dt * np.arange(n), signals, name="fuzz")


@settings(max_examples=60, deadline=None)
@given(_records())
def test_canonical_csv_round_trips_through_read_log(tmp_path_factory, record):
    from minirotor.flight.io import write_csv

    path = write_csv(record, tmp_path_factory.mktemp("csv") / "rec.csv")
    back = read_log(path)
    np.testing.assert_array_equal(back.time, record.time)  # %.17g text keeps every bit
    for k in record.names:
        np.testing.assert_array_equal(back[k], record[k])


@settings(max_examples=60, deadline=None)
@given(
    st.permutations(["t", "roll_rate", "stick"]),
    st.sampled_from([("deg/s", np.pi / 180), ("rad/s", 1.0), ("rpm", np.pi / 30)]),
    st.floats(0.1, 10.0),
    st.booleans(),
)
def test_column_mapping_reads_any_layout_in_si(tmp_path_factory, order, rate_unit, scale, header):
    from minirotor.flight.io import ColumnMapping

    unit, factor = rate_unit
    n = 20
    data = {"t": 0.01 * np.arange(n), "roll_rate": np.linspace(-5, 5, n), "stick": np.linspace(1100, 1900, n)}
    folder = tmp_path_factory.mktemp("map")
    lines = ([";".join(order)] if header else []) + [
        ";".join(repr(float(data[c][i])) for c in order) for i in range(n)
    ]
    (folder / "log.csv").write_text("\n".join(lines) + "\n")
    where = {c: (c if header else order.index(c)) for c in order}
    mapping = ColumnMapping.from_dict(
        {
            "header": header,
            "delimiter": ";",
            "columns": {
                "time": {"column": where["t"], "unit": "s"},
                "p": {"column": where["roll_rate"], "unit": unit, "scale": scale},
                "lat": {"column": where["stick"], "unit": "1"},
            },
        }
    )
    rec = read_log(folder / "log.csv", mapping=mapping)
    np.testing.assert_allclose(rec["p"], data["roll_rate"] * scale * factor, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(rec["lat"], data["stick"])
    assert rec.units["p"] == "rad/s"


@settings(max_examples=150, deadline=None)
@given(st.text(alphabet="0123456789.,-e\n#time pqr[]deg/s nan", max_size=200))
def test_arbitrary_csv_text_is_read_or_refused_with_a_documented_error(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("txt") / "any.csv"
    path.write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # numpy warns on empty input; the error follows
        with contextlib.suppress(LogFormatError, RecordError):
            read_log(path)


def test_options_of_autopilot_logs_are_refused_for_tables(tmp_path):
    from minirotor.flight.io import write_csv
    from minirotor.flight.record import FlightRecord

    path = write_csv(FlightRecord(np.arange(3.0), {"p": np.zeros(3)}), tmp_path / "r.csv")
    with pytest.raises(TypeError, match=r"\['fs'\] apply to autopilot logs"):
        read_log(path, fs=100.0)


def test_corrupted_systemid_logs_raise_only_documented_errors(tmp_path):
    from minirotor.flight.sysid_log import write_sysid_log
    from minirotor.flight.systemid import find_segments, read_sysid

    write_sysid_log(tmp_path / "sysid.bin", np.random.default_rng(3))
    data = (tmp_path / "sysid.bin").read_bytes()
    path = tmp_path / "bad.bin"
    rng = np.random.default_rng(20040101)
    outcomes = {"read": 0, "refused": 0}
    for case in _corruptions(data, rng):
        path.write_bytes(case)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MinirotorWarning)
            try:
                find_segments(path)
                read_sysid(path)
                outcomes["read"] += 1
            except (LogFormatError, RecordError):
                outcomes["refused"] += 1
    assert outcomes["read"] >= 2 and outcomes["refused"] >= 2  # both outcomes are exercised


FUZZ_SCRIPT = r'''
import resource, sys, warnings
import numpy as np
sys.path.insert(0, sys.argv[1])
from minirotor.flight.dfwrite import DataFlashWriter
from minirotor.errors import LogFormatError, MinirotorWarning, RecordError
from minirotor.flight.dataflash import open_dataflash, read_dataflash
from minirotor.flight.io import read_csv

rng = np.random.default_rng(20261216)
folder = sys.argv[2]
outcomes = {}
for case in range(int(sys.argv[3])):
    t = np.arange(1500) * 10_000  # 15 s at 100 Hz
    kind = case % 4
    if kind == 1:  # a time jump of 1e3 .. 1e13 us in the later part of the log
        k = int(rng.integers(1, 1500))
        t[k:] += int(10 ** rng.uniform(3, 13))
    w = DataFlashWriter()
    w.define("ATT", 71, "Qff", "TimeUS,Roll,Pitch", "sdd", "F00")
    for j, ti in enumerate(t):
        w.msg("ATT", int(ti), float(np.sin(0.01 * j)), 0.0)
    data = w.bytes()
    if kind == 0:  # a zero tail of up to 8 MiB
        data += bytes(int(rng.integers(0, 8 << 20)))
    elif kind == 2:  # a garbage tail of up to 256 KiB
        data += rng.integers(0, 256, int(rng.integers(1, 256 << 10)), dtype=np.uint8).tobytes()
    path = f"{folder}/case{case}.bin"
    with open(path, "wb") as f:
        f.write(data)
    if kind == 3:  # a CSV whose header line is up to 4 MiB long, and a sparse tail
        path = f"{folder}/case{case}.csv"
        with open(path, "w") as f:
            f.write(",".join(f"c{i} [rad/s]" for i in range(int(rng.integers(1, 300_000)))) + "\n0,1\n")
            if rng.random() < 0.5:
                f.truncate(f.tell() + (64 << 20))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MinirotorWarning)  # warnings are documented outcomes
        try:
            if kind == 3:
                read_csv(path)
            else:
                open_dataflash(path)
                read_dataflash(path, {"phi": "ATT.Roll"})
            outcome = "read"
        except (LogFormatError, RecordError) as exc:
            outcome = type(exc).__name__
    outcomes[(kind, outcome)] = outcomes.get((kind, outcome), 0) + 1
try:  # VmHWM: this process image's peak; ru_maxrss would carry the forking parent's peak across exec
    with open("/proc/self/status") as f:
        peak = next(int(line.split()[1]) for line in f if line.startswith("VmHWM:")) // 1024
except (OSError, StopIteration):
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024
print(peak)
print(sorted(outcomes.items()))
'''


def test_zero_tails_time_jumps_and_huge_headers_stay_in_bounded_memory(tmp_path):
    """24 seeded cases (bounded in examples, not in seconds): zero tails to 8 MiB, time jumps of 1e3-1e13 us,
    garbage tails, CSV header lines to 4 MiB and sparse CSV tails of 64 MiB.  Only documented errors may
    escape, and the peak memory (VmHWM, else ``resource.getrusage``, in a subprocess) stays under the issue's 500 MB
    for inputs up to 10 MB (measured: 143 MB; before, a 1e11 us jump alone took 4.6 GB).
    """
    import os
    import subprocess
    import sys
    from pathlib import Path

    here = Path(__file__).resolve().parent
    env = {**os.environ, "PYTHONPATH": str(here.parents[1] / "src")}
    run = subprocess.run([sys.executable, "-c", FUZZ_SCRIPT, str(here), str(tmp_path), "24"], env=env,
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr[-2000:]
    peak, outcomes = run.stdout.splitlines()
    assert int(peak) < 500, f"peak {peak} MB; outcomes {outcomes}"
    assert "(0, 'read')" in outcomes  # a zero tail never stops a good log from being read
