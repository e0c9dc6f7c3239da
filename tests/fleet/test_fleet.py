"""``minirotor fleet`` (issue 22): one row per entry, a bad log fails its own row, serial = Dask = process
pool bit for bit, reruns keep finished rows, and the report names the changed flight.

The fleet is tests/fleet/conftest.py's: 3 vehicles × 3 flights of the R-50 roll axis, heli-B's third
flight with a 60 ms instead of a 20 ms lat delay, heli-C's second flight a corrupt log.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Any

import pytest

from minirotor.cli import main
from minirotor.fleets import TIMING_FIELDS, changes, fleet, map_unordered, open_executor, read_table, run_fleet
from minirotor.fleets.manifest import read_manifest

from .conftest import CHANGED, CORRUPT, DELAY

pytestmark = pytest.mark.slow


def _result(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Rows without where and how fast they ran."""
    return [{k: v for k, v in r.items() if k not in TIMING_FIELDS} for r in rows]


@pytest.fixture(scope="module")
def serial(small_fleet: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[dict[str, Any]]]:
    out = tmp_path_factory.mktemp("serial") / "fleet.parquet"
    fleet(small_fleet, output=out)
    return out, read_table(out)


def test_one_row_per_entry_and_the_corrupt_log_fails_its_own_row(serial: tuple[Path, list[dict[str, Any]]]) -> None:
    _, rows = serial
    assert [(r["vehicle"], r["flight"]) for r in rows] == [(v, f) for v in ("heli-A", "heli-B", "heli-C")
                                                         for f in ("f1", "f2", "f3")]
    bad = [r for r in rows if r["status"] != "ok"]
    assert [(r["vehicle"], r["flight"], r["status"]) for r in bad] == [(*CORRUPT, "failed")]
    assert "NUL byte" in bad[0]["error"] and "f2_sweep1.csv" in bad[0]["error"]
    for r in rows:
        if r["status"] == "ok":
            assert r["trustworthy"] is True and r["version"]
            truth = CHANGED[2] if (r["vehicle"], r["flight"]) == CHANGED[:2] else DELAY
            # the delay is identified to within 3 calibrated bounds (and 1.5 ms) of the truth on every flight
            err = abs(r["value.tau_lat"] - truth)
            assert err <= max(3 * r["bound.tau_lat"], 0.0015), (r["vehicle"], r["flight"], r["value.tau_lat"])
            assert len(json.loads(r["checksums"])) == 3  # the two sweeps of the flight and the start model


def test_the_changed_flight_and_nothing_else_is_named(serial: tuple[Path, list[dict[str, Any]]]) -> None:
    found = changes(serial[1])
    assert {(c.vehicle, c.flight, c.parameter) for c in found} == {CHANGED[:2] + ("tau_lat",)}
    assert {c.against for c in found} == {"f2", "fleet"}
    assert all(c.margin > 1 for c in found)


def test_dask_local_cluster_gives_the_serial_table_bit_for_bit(small_fleet: Path, tmp_path: Path,
                                                              serial: tuple[Path, list[dict[str, Any]]]) -> None:
    pytest.importorskip("distributed", reason='dask.distributed is the optional extra: pip install ".[fleet]"')
    out = tmp_path / "fleet.parquet"
    lines: list[str] = []
    fleet(small_fleet, output=out, workers=2, progress=lines.append)
    assert any("local Dask cluster of 2 worker processes" in line for line in lines)
    rows = read_table(out)
    assert _result(rows) == _result(serial[1])
    assert len({r["worker"] for r in rows}) >= 2  # it really ran on more than one process


def test_process_pool_without_dask_gives_the_same_rows(small_fleet: Path, monkeypatch: pytest.MonkeyPatch,
                                                       serial: tuple[Path, list[dict[str, Any]]]) -> None:
    import minirotor.fleets as fl

    monkeypatch.setattr(fl, "_dask", lambda: None)
    entries = [e.with_checksums() for e in read_manifest(small_fleet)][:3]
    lines: list[str] = []
    with open_executor(workers=2, progress=lines.append) as ex:
        rows = run_fleet(entries, executor=ex)
    assert "process pool of 2" in lines[0] and "dask.distributed is not installed" in lines[0]
    assert _result(rows) == _result(serial[1][:3])


def test_rerun_skips_every_entry_and_leaves_the_table_unchanged(small_fleet: Path, tmp_path: Path,
                                                                serial: tuple[Path, list[dict[str, Any]]]) -> None:
    out = tmp_path / serial[0].name
    out.write_bytes(serial[0].read_bytes())
    lines: list[str] = []
    fleet(small_fleet, output=out, progress=lines.append)
    assert lines == ["9 of 9 entries unchanged since the last run: kept"]
    assert out.read_bytes() == serial[0].read_bytes()


def test_an_interrupted_run_resumed_gives_the_uninterrupted_table(small_fleet: Path, tmp_path: Path,
                                                                  serial: tuple[Path, list[dict[str, Any]]]) -> None:
    out = tmp_path / "fleet.parquet"
    seen: list[str] = []

    def interrupt_at_the_fourth(line: str) -> None:
        seen.append(line)
        if len(seen) == 4:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        fleet(small_fleet, output=out, progress=interrupt_at_the_fourth)
    assert len(read_table(out)) == 3  # the three finished before Ctrl-C are on disk
    lines: list[str] = []
    fleet(small_fleet, output=out, progress=lines.append)
    assert lines[0] == "3 of 9 entries unchanged since the last run: kept"
    assert _result(read_table(out)) == _result(serial[1])


def test_a_changed_input_runs_again_and_force_recomputes_all(small_fleet: Path, tmp_path: Path,
                                                            serial: tuple[Path, list[dict[str, Any]]]) -> None:
    out = tmp_path / serial[0].name
    out.write_bytes(serial[0].read_bytes())
    text = small_fleet.read_text().replace('vehicle = "heli-A"\nflight = "f1"\nfiles = ["heli-A/f1_sweep1.csv", '
                                           '"heli-A/f1_sweep2.csv"]',
                                           'vehicle = "heli-A"\nflight = "f1"\nfiles = ["heli-A/f1_sweep1.csv"]')
    edited = small_fleet.parent / "edited.toml"
    edited.write_text(text)
    lines: list[str] = []
    rows = fleet(edited, output=out, progress=lines.append)
    assert lines[0] == "8 of 9 entries unchanged since the last run: kept" and lines[1].startswith("[1/1] heli-A/f1")
    assert len(rows) == 9 and len(json.loads(rows.iloc[0]["checksums"])) == 2


def test_cli_writes_table_and_report_naming_the_change(small_fleet: Path, tmp_path: Path,
                                                       serial: tuple[Path, list[dict[str, Any]]],
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "fleet.csv"
    assert main(["fleet", str(small_fleet), "-o", str(out), "--report", str(tmp_path / "page"), "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "9 entries" in printed and "8 trustworthy, 0 NOT TRUSTWORTHY, 1 failed" in printed
    assert re.search(r"heli-B +f3 +tau_lat +f2 ", printed) and re.search(r"heli-B +f3 +tau_lat +fleet ", printed)
    rows = read_table(out)
    for a, b in zip(_result(rows), _result(serial[1]), strict=True):  # CSV keeps 17 significant digits
        for k, v in a.items():
            w = b[k]
            if isinstance(v, float) and isinstance(w, float):
                assert v == w or (math.isnan(v) and math.isnan(w)), k
            else:
                assert v == w, k
    page = (tmp_path / "page" / "index.html").read_text()
    changed = page.split('id="changes"')[1].split("</table>")[0]
    assert "heli-B" in changed and "tau_lat" in changed and "heli-A" not in changed
    assert "heli-C" in page.split('id="not-used"')[1].split("</table>")[0]


def test_cli_refuses_a_target_that_is_not_a_fleet_table(small_fleet: Path, tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "mine.csv"
    target.write_text("a,b\n1,2\n")
    assert main(["fleet", str(small_fleet), "-o", str(target)]) == 2
    assert "is not a fleet table" in capsys.readouterr().err
    assert target.read_text() == "a,b\n1,2\n"
    log = next((small_fleet.parent / "heli-A").glob("*.csv"))
    assert main(["fleet", str(log), "--start", "r50-hover", "-o", str(log)]) == 2
    assert "input" in capsys.readouterr().err


_PROBE = """
import ctypes, ctypes.util
import numpy as np
from minirotor.fleets.engine import undo_malloc_trim
class MallInfo2(ctypes.Structure):
    _fields_ = [(n, ctypes.c_size_t) for n in ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks",
                                               "fsmblks", "uordblks", "fordblks", "keepcost")]
libc = ctypes.CDLL(ctypes.util.find_library("c"))
libc.mallinfo2.restype = MallInfo2
def mapped():  # memory maps made while a 1 MiB array is held
    before = libc.mallinfo2().hblks
    a = np.ones(1 << 17)
    during = libc.mallinfo2().hblks
    del a
    return during - before
print(mapped(), mapped(), undo_malloc_trim(), mapped())
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's mallopt and mallinfo2 (Linux)")
@pytest.mark.parametrize(("trim", "expected"), [(None, "1 0 False 0"), ("65536", "1 1 True 0")])
def test_a_dask_nannys_malloc_trim_threshold_is_undone(trim: str | None, expected: str) -> None:
    """With MALLOC_TRIM_THRESHOLD_ set (as a Dask nanny sets it), glibc maps every 1 MiB array anew
    (its dynamic mmap threshold is off): `1 1`; undo_malloc_trim puts the array back on the heap (`0`).
    Without the variable glibc raises the threshold after the first free (`1 0`) and nothing is changed."""
    env = {k: v for k, v in os.environ.items() if k != "MALLOC_TRIM_THRESHOLD_"}
    if trim is not None:
        env["MALLOC_TRIM_THRESHOLD_"] = trim
    out = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == expected


def test_local_cluster_workers_start_without_the_nannys_trim_threshold() -> None:
    pytest.importorskip("distributed", reason='dask.distributed is the optional extra: pip install ".[fleet]"')
    names = ["MALLOC_TRIM_THRESHOLD_", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS"]
    with open_executor(workers=1) as ex:
        got = dict(sorted(map_unordered(os.getenv, names, executor=ex)))
    assert got == {0: None, 1: "1", 2: "1"}


def test_a_design_per_entry_gives_the_design_verbs_gains_and_margins(small_fleet: Path, tmp_path: Path) -> None:
    """Issue 22 item 1 (and the design of issue 20): with ``design``, each trustworthy entry's row carries
    the gains and the coupled margins of minirotor.control.design_controller on its identified model,
    the same numbers as calling it directly (the uncertainty its calibrated covariance)."""
    from minirotor.control import ParameterCovariance, design_controller
    from minirotor.fleets.engine import run_entry
    from minirotor.ident.pipeline import PipelineOptions, identify
    from minirotor.model import Preset

    entries = [e.with_checksums() for e in read_manifest(small_fleet, options={"design": "ardupilot-heli",
                                                                               "mixer_gain": 1.0})]
    heli_b = [e for e in entries if e.vehicle == "heli-B"][::2]  # f1 (20 ms) and f3 (the 60 ms servo)
    rows = run_fleet(heli_b)
    assert [r["design_status"] for r in rows] == ["feasible", "feasible"]
    for r in rows:  # the spec's hard constraints (DesignSpec defaults) on the coupled loop, robust worst case
        assert r["margin.roll.phase_deg"] >= 45 and r["margin.roll.gain_db"] >= 6 and r["margin.roll.disk"] >= 0.5
        assert r["robust.roll.phase_deg"] >= 40 and r["robust.roll.gain_db"] >= 5
        assert r["margin.roll.delay_periods"] >= 2 and r["margin.roll.sensitivity_peak_db"] <= 6
    # the slower servo costs phase margin: the fleet's design columns show it
    assert rows[1]["margin.roll.phase_deg"] < rows[0]["margin.roll.phase_deg"] - 3
    # the same gains as the design verb's function on the same identified model
    e = heli_b[0]
    preset = Preset.from_file(e.start)
    from minirotor.fleets.engine import _records

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # run_entry keeps them in the result, as here
        result = identify(_records(e), preset.structure, preset.parameters, options=PipelineOptions(free_delays=True))
    fit = result.fit
    d = design_controller(fit.model, target="ardupilot-heli", mixer_gain=1.0, axes=["roll"],
                          uncertainty=(fit.structure, fit.parameters, ParameterCovariance.from_accuracy(fit.accuracy)))
    assert {k.removeprefix("gain."): v for k, v in rows[0].items() if k.startswith("gain.")} == d.parameters()
    # without a design an entry's key and columns are what they were (tables of earlier runs stay valid)
    plain = read_manifest(small_fleet)[0]
    assert "design" not in plain.options() and plain.key != entries[0].key
    assert not any(k.startswith(("gain.", "margin.", "design")) for k in run_entry(plain.with_checksums()))


def test_a_design_without_a_mixer_gain_is_refused_naming_the_entry(tmp_path: Path,
                                                                  capsys: pytest.CaptureFixture[str]) -> None:
    from minirotor.errors import ArgumentError

    (tmp_path / "a.csv").write_text("t\n")
    (tmp_path / "fleet.toml").write_text('[[entry]]\nvehicle = "v"\nflight = "f"\nfiles = ["a.csv"]\n'
                                         'start = "r50-hover"\ndesign = "ardupilot-heli"\n')
    with pytest.raises(ArgumentError, match=r"fleet.toml entry 1: design = 'ardupilot-heli' needs mixer_gain"):
        read_manifest(tmp_path / "fleet.toml")
    (tmp_path / "fleet.toml").write_text('[[entry]]\nvehicle = "v"\nflight = "f"\nfiles = ["a.csv"]\n'
                                         'start = "r50-hover"\ndesign = "betaflight"\nmixer_gain = 1\n')
    with pytest.raises(ArgumentError, match=r"design = 'betaflight'; expected one of \['ardupilot-heli', 'px4'\]"):
        read_manifest(tmp_path / "fleet.toml")
    assert main(["fleet", str(tmp_path / "fleet.toml"), "-o", str(tmp_path / "t.csv"), "--mixer-gain", "1"]) == 2
    assert "--mixer-gain 1 is the mixer gain of --design TARGET" in capsys.readouterr().err
