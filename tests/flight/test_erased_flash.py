"""Third catalogue, erased-flash tails (docs/bad-inputs.md row 80): any constant filler is found as fast as zeros.

Erased NAND flash reads 0xFF, not 0x00; some loggers pad with 0x01.  Before, 2 MiB of 0xFF after a
DataFlash log took 11 s (pymavlink walks it byte by byte) and 200 MiB ran past 60 s.  The time of a
200 MiB tail is measured in ``benchmarks/bench_padded_log.py`` (no wall-clock assertion here); the memory
is asserted in a subprocess, as for the zero tail (row 25), against the issue's 300 MB.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from minirotor.errors import DamagedLogWarning
from minirotor.flight.dataflash import open_dataflash
from minirotor.flight.dfwrite import DataFlashWriter
from minirotor.flight.tail import read_without_filler_tail

SRC = Path(__file__).resolve().parents[2] / "src"
PEAK = """def peak_mb():
    try:
        with open("/proc/self/status") as f:
            return next(int(line.split()[1]) for line in f if line.startswith("VmHWM:")) // 1024
    except (OSError, StopIteration):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024
"""


def _att_log(path: Path) -> Path:
    w = DataFlashWriter()
    w.define("ATT", 71, "Qff", "TimeUS,Roll,Pitch", "sdd", "F00")
    for k in range(2000):  # 20 s at 100 Hz
        w.msg("ATT", 10_000 * k, float(np.sin(0.05 * k)), 0.25)
    return w.write(path)


def _pad(src: Path, dst: Path, filler: int, n: int) -> Path:
    block = bytes([filler]) * (1 << 20)
    with dst.open("wb") as f:
        f.write(src.read_bytes())
        for _ in range(n >> 20):
            f.write(block)
        f.write(bytes([filler]) * (n & ((1 << 20) - 1)))
    return dst


@pytest.mark.parametrize(("filler", "words"), [(0xFF, "0xFF bytes of erased flash"),
                                               (0x01, "bytes of the constant filler 0x01")])
def test_row80_a_dataflash_filler_tail_is_skipped_with_a_warning_naming_it(tmp_path, filler, words):
    clean_path = _att_log(tmp_path / "att.bin")
    clean = open_dataflash(clean_path)
    padded = _pad(clean_path, tmp_path / "padded.bin", filler, 3 << 20)
    with pytest.warns(DamagedLogWarning, match=rf"ends in \d+ {words} \(from offset") as rec:
        log = open_dataflash(padded)
    skipped = int(str(rec[0].message).split("ends in ")[1].split()[0])
    assert skipped == (3 << 20) - 528  # all of the tail but ZERO_TAIL_KEPT (the log's last byte is no filler)
    assert log.count("ATT") == clean.count("ATT") == 2000  # the same messages as the unpadded log
    assert all(np.array_equal(a, b) for a, b in zip(log.field("ATT.Roll")[:2], clean.field("ATT.Roll")[:2],
                                                     strict=True))


def test_row80_a_few_equal_bytes_at_the_end_are_no_tail(tmp_path):
    """A log that ends in a short run of one byte value (fewer than ``keep``) loses nothing."""
    path = tmp_path / "x.bin"
    path.write_bytes(b"\xa3\x95" + bytes(range(200)) + b"\xff" * 100)
    data, tail, filler, _ = read_without_filler_tail(path, b"\xa3\x95", "a log", "0xA3 0x95", keep=528)
    assert data == path.read_bytes() and tail == 0 and filler == 0xFF


@pytest.mark.slow
@pytest.mark.parametrize("filler", [0xFF, 0x01])
def test_row80_a_dataflash_with_64_mib_of_filler_is_read_in_bounded_memory(tmp_path, filler):
    padded = _pad(_att_log(tmp_path / "att.bin"), tmp_path / "padded.bin", filler, 64 << 20)
    script = "import resource, warnings\n" + PEAK + textwrap.dedent(f"""
        from minirotor.flight.dataflash import open_dataflash, message_table
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            log = open_dataflash({str(padded)!r})
            message_table(log)
        print(peak_mb(), log.count("ATT"), len(w))
    """)
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    out = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True,
                         timeout=600)
    peak_mb, count, n_warnings = map(int, out.stdout.split())
    assert count == 2000 and n_warnings == 1  # the one DamagedLogWarning naming the tail
    assert peak_mb < 300, f"peak {peak_mb} MB"


@pytest.mark.parametrize("filler", [0xFF, 0x01])
def test_row80_a_ulog_filler_tail_is_skipped_with_a_warning(real_data, tmp_path, filler):
    from minirotor.flight.ulog import open_ulog

    src = real_data / "px4_s250_quad_flight.ulg"
    padded = _pad(src, tmp_path / "padded.ulg", filler, 2 << 20)
    with pytest.warns(DamagedLogWarning, match=r"ends in \d+ (0xFF|bytes of the constant filler 0x01)"):
        log = open_ulog(padded)
    clean = open_ulog(src)
    assert set(log.topics) == set(clean.topics)
    t, q, _, _ = log.field("sensor_gyro.x")
    t0, q0, _, _ = clean.field("sensor_gyro.x")
    assert np.array_equal(t, t0) and np.array_equal(q, q0)  # every sample of the unpadded log


# ------------------------------------------------------------ damage inside a log (docs/bad-inputs.md 101-102)
def test_row101_a_dataflash_fmt_redefined_half_way_reads_only_the_last_layout(tmp_path):
    w = DataFlashWriter()
    w.define("ATT", 71, "Qff", "TimeUS,Roll,Pitch", "sdd", "F00")
    for k in range(500):
        w.msg("ATT", 10_000 * k, 10.0, 20.0)
    w._formats.pop("ATT")  # a second firmware's layout of the same type, as in two concatenated logs
    w.define("ATT", 71, "Qfff", "TimeUS,Roll,Pitch,Yaw", "sddd", "F000")
    for k in range(500, 1000):
        w.msg("ATT", 10_000 * k, 30.0, 40.0, 50.0)
    path = w.write(tmp_path / "redef.bin")
    with pytest.warns(DamagedLogWarning, match=r"FMT of message type 71 \('ATT'\) is redefined at offset \d+ "
                                               r"\(format 'Qff' -> 'Qfff'\); the 500 messages before it"):
        log = open_dataflash(path)
    t, roll, _, _ = log.field("ATT.Roll")
    assert len(t) == 500 and np.allclose(roll, np.radians(30.0))  # only the second layout, decoded right
    assert t[0] == pytest.approx(5.0)
    assert any("redefined" in line for line in log.parser_notes)  # `inspect` reports it too


def _ulog_messages(raw: bytes) -> list[tuple[int, int]]:
    """(offset, type) of every message after the 16-byte ULog header."""
    import struct

    out, offset = [], 16
    while offset + 3 <= len(raw):
        size, kind = struct.unpack_from("<HB", raw, offset)
        out.append((offset, kind))
        offset += 3 + size
    return out


def test_row102_ulog_damage_is_reported_with_what_was_read(real_data, tmp_path):
    import struct

    from minirotor.flight.ulog import open_ulog

    raw = (real_data / "px4_s250_quad_flight.ulg").read_bytes()
    clean = open_ulog(real_data / "px4_s250_quad_flight.ulg")
    two = tmp_path / "two.ulg"
    two.write_bytes(raw + raw)  # a logger that appended a second flight to the file
    with pytest.warns(DamagedLogWarning, match=rf"a second ULog starts at offset {len(raw)} \(two logs "
                                               r"concatenated\); only the first"):
        log = open_ulog(two)
    assert np.array_equal(log.field("sensor_gyro.x")[0], clean.field("sensor_gyro.x")[0])  # the first, whole
    data = [o for o, kind in _ulog_messages(raw) if kind == ord("D")]
    bad = bytearray(raw)
    struct.pack_into("<H", bad, data[len(data) // 2], 65535)  # a data message's size field of 65535
    damaged = tmp_path / "size.ulg"
    damaged.write_bytes(bytes(bad))
    with pytest.warns(DamagedLogWarning, match=r"corrupt messages .* were skipped .*; read \d+ data samples of "
                                               r"\d+ topics around them"):
        log = open_ulog(damaged)
    assert 0 < len(log.field("sensor_gyro.x")[0]) < len(clean.field("sensor_gyro.x")[0])  # (before: silent)
