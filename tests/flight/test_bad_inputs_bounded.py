"""The second catalogue of bad inputs (docs/bad-inputs.md, rows 22-...): unbounded work, smeared data,
silent wrong answers in the readers.  One test per row, named after it.
"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

from minirotor.errors import DamagedLogWarning, DataGapWarning, EstimationError, LogFormatError, RecordError
from minirotor.flight.dataflash import open_dataflash, read_dataflash
from minirotor.flight.dfwrite import DataFlashWriter
from minirotor.flight.io import ColumnMapping, read_csv
from minirotor.flight.readers import describe_log
from minirotor.flight.resample import MAX_TIME_STEP, RawSignal, gap_policy, resample

SRC = Path(__file__).resolve().parents[2] / "src"
PEAK = """def peak_mb():
    # VmHWM: the peak RSS of this process image (ru_maxrss would carry the forking parent's peak across exec)
    try:
        with open("/proc/self/status") as f:
            return next(int(line.split()[1]) for line in f if line.startswith("VmHWM:")) // 1024
    except (OSError, StopIteration):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024
"""


def _att_log(tmp_path, times_us, *, name="att.bin"):
    w = DataFlashWriter()
    w.define("ATT", 71, "Qff", "TimeUS,Roll,Pitch", "sdd", "F00")
    for k, t in enumerate(times_us):
        w.msg("ATT", int(t), float(np.sin(0.05 * k)), 0.0)
    return w.write(tmp_path / name)


def _good_log(tmp_path, name="att.bin"):
    return _att_log(tmp_path, np.arange(2000) * 10_000, name=name)  # 20 s at 100 Hz


# ------------------------------------------------------------------------------- zero and garbage tails
def test_row22_dataflash_zero_tail_is_skipped_with_a_warning_naming_the_bytes(tmp_path):
    path = _good_log(tmp_path)
    clean = open_dataflash(path)
    padded = tmp_path / "padded.bin"
    padded.write_bytes(path.read_bytes() + bytes(3 << 20))  # 3 MiB of zeros, as after a power loss
    with pytest.warns(DamagedLogWarning, match=r"ends in \d+ zero bytes .*skipped") as rec:
        log = open_dataflash(padded)
    skipped = int(str(rec[0].message).split("ends in ")[1].split()[0])
    # all but the 528 bytes after the last non-zero byte (ZERO_TAIL_KEPT: a last message may end in
    # zero fields); the last ATT message itself ends in up to 8 zero bytes (Pitch = 0.0)
    assert (3 << 20) - 528 <= skipped <= (3 << 20) - 528 + 8
    assert log.count("ATT") == clean.count("ATT") == 2000  # the same messages as the unpadded log
    assert "zero bytes" in log.parser_notes[-1]


def test_row23_dataflash_garbage_tail_warns_how_many_bytes_were_skipped(tmp_path):
    path = _good_log(tmp_path)
    garbage = tmp_path / "garbage.bin"
    rng = np.random.default_rng(1)
    garbage.write_bytes(path.read_bytes() + rng.integers(0, 256, 200_000, dtype=np.uint8).tobytes())
    with pytest.warns(DamagedLogWarning, match=r"\d+ damaged bytes skipped .*first at offset \d+"):
        log = open_dataflash(garbage)
    assert log.count("ATT") >= 2000


def test_row24_the_magic_is_checked_before_the_file_is_read(tmp_path, monkeypatch):
    bad = tmp_path / "big.bin"
    with bad.open("wb") as f:  # 1 GiB sparse file with a wrong header: refused on its first bytes
        f.write(b"NOPE")
        f.truncate(1 << 30)
    import minirotor.flight.tail as tail

    read = []
    real_open = Path.open

    def spy(self, *a, **k):
        fh = real_open(self, *a, **k)
        orig = fh.read
        fh.read = lambda n=-1: read.append(n) or orig(n)
        return fh

    monkeypatch.setattr(tail.Path, "open", spy)
    with pytest.raises(LogFormatError, match=r"not an ArduPilot DataFlash log \(starts with b'NOPE"):
        open_dataflash(bad)
    assert read == [4]  # only the magic was read


def test_row25_a_padded_log_is_read_in_bounded_memory(tmp_path):
    """Peak memory (VmHWM, else resource.getrusage, in a subprocess) for a log padded with 64 MiB of zeros.

    Measured: 118 MB peak for the padded log against 117 MB unpadded (the interpreter, numpy, scipy and
    pymavlink take ~115 MB); before, 1 MiB of zeros cost 337 MB.  The bound is the issue's 300 MB.
    """
    path = _good_log(tmp_path)
    padded = tmp_path / "padded64.bin"
    with padded.open("wb") as f:
        f.write(path.read_bytes())
        f.truncate(path.stat().st_size + (64 << 20))
    script = "import resource, warnings\n" + PEAK + textwrap.dedent(f"""
        from minirotor.flight.dataflash import open_dataflash, message_table
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            log = open_dataflash({str(padded)!r})
            message_table(log)
        print(peak_mb(), log.count("ATT"), len(w))
    """)
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    out = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True)
    peak_mb, count, n_warnings = map(int, out.stdout.split())
    assert count == 2000 and n_warnings == 1
    assert peak_mb < 300, f"peak {peak_mb} MB"


def test_row26_ulog_zero_tail_is_skipped_with_a_warning(real_data, tmp_path):
    from minirotor.flight.ulog import open_ulog

    src = real_data / "px4_s250_quad_flight.ulg"
    padded = tmp_path / "padded.ulg"
    padded.write_bytes(src.read_bytes() + bytes(1 << 20))
    with pytest.warns(DamagedLogWarning, match=r"ends in \d+ zero bytes"):
        log = open_ulog(padded)
    assert set(log.topics) == set(open_ulog(src).topics)


# ---------------------------------------------------------------------------------------- time jumps
def test_row27_a_time_jump_is_an_error_naming_the_sample_not_nan_rows(tmp_path):
    t = np.arange(400) * 10_000
    t[200:] += 10**11  # 1e11 us = 27.8 h jump in the second half (a corrupt TimeUS)
    path = _att_log(tmp_path, t)
    words = r"'phi' \(ATT.Roll\): time jumps by 100000 s at sample 200 \(t=1.99 s then 100002 s\).*not resampled"
    with pytest.raises(RecordError, match=words):
        read_dataflash(path, {"phi": "ATT.Roll"})
    assert MAX_TIME_STEP == 3600.0


def test_row28_an_array_over_1_gib_is_refused_naming_the_option():
    t = np.arange(0, 100, 0.01)
    sig = RawSignal("p", t, np.sin(t), "rad/s")
    with pytest.raises(RecordError, match=r"would need .* GiB .*caused by fs \(--fs\)"):
        resample([sig], fs=1e8)  # 1e10 samples


# ---------------------------------------------------------------------------------------------- gaps
def _gap_signal():
    t = np.concatenate([np.arange(0, 10, 0.01), np.arange(1010, 1020, 0.01)])  # a 1000 s dropout
    return RawSignal("p", t, np.sin(t), "rad/s")


def test_row29_a_long_gap_is_never_interpolated_unless_asked():
    words = r"1 gap\(s\) longer than 25 median steps, the first in p: 1000.01 s from t=9.99"
    with pytest.raises(RecordError, match=words):
        resample([_gap_signal()])
    with gap_policy("fill"), pytest.warns(DataGapWarning, match="interpolated across"):
        rec = resample([_gap_signal()])  # --fill-gaps
    assert rec.metadata["gaps"] == [("p", pytest.approx(9.99), pytest.approx(1010.0))]


def test_row30_a_linear_mapping_does_not_smear_across_a_gap_and_inspect_counts_it(tmp_path):
    t = np.concatenate([np.arange(0, 10, 0.01), np.arange(1010, 1020, 0.01)])
    csv = tmp_path / "gap.csv"
    csv.write_text("t,rate\n" + "".join(f"{a:.17g},{np.sin(a):.17g}\n" for a in t))
    mapping = tmp_path / "map.toml"
    mapping.write_text('resample = "linear"\n[columns]\ntime = { column = "t", unit = "s" }\n'
                       'p = { column = "rate", unit = "rad/s" }\n')
    with pytest.raises(RecordError, match=r"gap\(s\).*the longest 1000.01 s from t=9.99 s.*does not interpolate"):
        read_csv(csv, mapping=mapping)
    summary = describe_log(csv, mapping=mapping)
    assert [m.gaps for m in summary.messages] == [1]  # inspect reports the gap after mapping


# ------------------------------------------------------------------------------------ column mappings
MAP = 'header = {header}\n{extra}[columns]\ntime = {{ column = {tcol}, unit = "{tunit}" }}\n' \
      'p = {{ column = {pcol}, unit = "rad/s"{scale} }}\n'


def _mapping(**kw):
    spec = {"header": "true", "extra": "", "tcol": '"t"', "tunit": "s", "pcol": '"p"', "scale": ""} | kw
    return ColumnMapping.from_dict(__import__("tomllib").loads(MAP.format(**spec)), source="m.toml")


@pytest.mark.parametrize(("kw", "words"), [
    ({"tunit": "deg"}, r"'time' has unit 'deg' \(SI 'rad'\); expected a time unit"),
    ({"header": '"false"'}, r"header = 'false'; expected true or false"),
    ({"pcol": "true"}, r"'p' has column = True; expected a column name"),
    ({"scale": ', scale = "abc"'}, r"'p' has scale = 'abc'; expected a number"),
    ({"extra": 'delimiter = ""\n'}, r"delimiter = ''; expected one character"),
], ids=["time-unit", "header-string", "column-bool", "scale-string", "delimiter-empty"])
def test_row31_a_mapping_value_of_the_wrong_kind_is_named(kw, words):
    with pytest.raises(RecordError, match=words):
        _mapping(**kw)


def test_row32_a_second_time_column_is_refused(tmp_path):
    csv = tmp_path / "two.csv"
    csv.write_text("time,p,time\n0,1,5\n0.01,2,6\n")
    with pytest.raises(RecordError, match=r"column 'time' appears twice"):
        read_csv(csv)


def test_row33_metadata_that_is_not_an_object_and_a_bom(tmp_path):
    csv = tmp_path / "meta.csv"
    csv.write_text("# metadata: [1,2,3]\ntime,p\n0,1\n0.01,2\n")
    with pytest.raises(LogFormatError, match=r"meta.csv: '# metadata:' line is list '\[1,2,3\]'; expected a JSON"):
        read_csv(csv)
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf# name: with-bom\ntime,p\n0,1\n0.01,2\n0.02,3\n")
    rec = read_csv(bom)  # the byte-order mark is dropped, the comment read
    assert rec.name == "with-bom" and len(rec) == 3


def test_row34_a_sparse_or_binary_csv_is_refused_before_parsing(tmp_path):
    sparse = tmp_path / "sparse.csv"
    with sparse.open("wb") as f:
        f.write(b"time,p\n0,1\n")
        f.truncate(1 << 30)  # 1 GiB of holes: read as zeros
    with pytest.raises(LogFormatError, match=r"a NUL byte at offset \d+ of 1073741824 bytes"):
        read_csv(sparse)


# ------------------------------------------------------------------------------------- responses CSV
def _responses(tmp_path):
    from minirotor.ident.response import FrequencyResponse
    from minirotor.model import load_preset

    model = load_preset(Path(__file__).resolve().parents[2] / "examples" / "r50_roll.toml").model()
    path = tmp_path / "resp.csv"
    FrequencyResponse.from_model(model, np.geomspace(1, 10, 4), outputs=("p", "phi")).to_csv(path)
    return path


def test_row35_each_responses_pair_has_its_omega_read(tmp_path):
    from minirotor.ident.response import FrequencyResponse

    path = _responses(tmp_path)
    lines = path.read_text().splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith("phi,lat,"))
    fields = lines[k].split(",")
    fields[2] = "1.5"  # the second pair's first frequency differs from the first pair's
    lines[k] = ",".join(fields)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(EstimationError, match=r"resp.csv: pair phi/lat has its own omega grid, different from p/lat"):
        FrequencyResponse.from_csv(path)


def test_row36_bad_provenance_and_short_rows_name_the_file(tmp_path):
    from minirotor.ident.response import FrequencyResponse

    path = _responses(tmp_path)
    text = path.read_text()
    bad = tmp_path / "prov.csv"
    bad.write_text(text.replace("# provenance: {", "# provenance: {{", 1))
    with pytest.raises(EstimationError, match=r"prov.csv: the '# provenance:' line is not JSON"):
        FrequencyResponse.from_csv(bad)
    lines = text.splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith("p,lat,"))
    lines[k] = ",".join(lines[k].split(",")[:4])
    short = tmp_path / "short.csv"
    short.write_text("\n".join(lines) + "\n")
    with pytest.raises(EstimationError, match=r"short.csv: data row 1 .*expected 10 fields"):
        FrequencyResponse.from_csv(short)


# --------------------------------------------------------------------------------------------- layers
def test_row37_no_format_reader_imports_the_dispatcher():
    """flight.readers dispatches to the format readers; none of them imports it back (no import cycle)."""
    flight = SRC / "minirotor" / "flight"
    for name in ("ulog.py", "dataflash.py", "systemid.py", "signals.py", "resample.py", "io.py", "tail.py"):
        tree = ast.parse((flight / name).read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                assert node.module != "readers", f"{name} imports .readers"


def test_dataflash_damage_notes_stay_bounded(tmp_path):
    """pymavlink prints one line per damaged byte; they are counted as they arrive, not kept."""
    from minirotor.flight.tail import DamageNotes as _Notes

    notes = _Notes()
    for k in range(100_000):
        notes.write(f"bad header 0x00 0x00 at {1000 + k}\n")
    notes.write("unknown msg type 0xd4 (212) at 5000\n")
    assert notes.bad == 100_000 and notes.first_bad == 1000 and notes.stopped_at == 5000
    assert notes.summary() == ("100000 damaged bytes skipped (no message header), the first at offset 1000",
                               "unknown msg type 0xd4 (212) at 5000")
    assert json.dumps(list(notes.other))  # a handful of lines, not 100,000
    assert len(notes.other) == 1
    warnings.simplefilter("default")
