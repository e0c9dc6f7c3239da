"""Fleet manifests (TOML and CSV) and plain log lists: every key checked before any work."""

from __future__ import annotations

from pathlib import Path

import pytest

from minirotor.errors import ArgumentError
from minirotor.fleets import load_entries
from minirotor.fleets.manifest import read_manifest


def test_csv_manifest_resolves_paths_against_its_folder(tmp_path: Path) -> None:
    (tmp_path / "logs").mkdir()
    for name in ("a.csv", "b.csv"):
        (tmp_path / "logs" / name).write_text("time,lat,p\n0,0,0\n")
    m = tmp_path / "fleet.csv"
    m.write_text("vehicle,flight,files,start,fix,band_all\n"
                 "h1,2026-12-01,logs/a.csv;logs/b.csv,r50-hover,tau_ped=0;Kr,0.5 30\n"
                 "h1,2026-12-02,logs/b.csv,,,\n")
    entries = read_manifest(m, start="xcell-hover")
    assert [e.files for e in entries] == [(str(tmp_path / "logs/a.csv"), str(tmp_path / "logs/b.csv")),
                                          (str(tmp_path / "logs/b.csv"),)]
    assert entries[0].start == "r50-hover" and entries[1].start == "xcell-hover"  # --start is the default
    assert entries[0].fix == ("tau_ped=0", "Kr") and entries[0].band_all == (0.5, 30.0)
    a, b = (e.with_checksums() for e in entries)
    assert a.key != b.key and len(a.checksums) == 2
    assert a.key == entries[0].with_checksums().key  # the key is a function of the entry and its files


@pytest.mark.parametrize(("text", "message"), [
    ('[[entry]]\nvehicle = "h"\nflight = "f"\nfiles = ["x.csv"]\nstart = "r50-hover"\nspeed = 3\n',
     "unknown key(s) ['speed']"),
    ('[[entry]]\nvehicle = "h"\nflight = "f"\nfiles = []\nstart = "r50-hover"\n', "files is empty"),
    ('[[entry]]\nvehicle = "h"\nfiles = ["x.csv"]\nstart = "r50-hover"\n', "flight is missing"),
    ('[[entry]]\nvehicle = "h"\nflight = "f"\nfiles = "x.csv"\n', "no start model"),
    ('[[entry]]\nvehicle = 3\nflight = "f"\nfiles = ["x.csv"]\nstart = "r50-hover"\n', "vehicle = 3"),
    ('[defaults]\nstart = "r50-hover"\nseed = 1\n[[entry]]\nvehicle = "h"\nflight = "f"\nfiles = ["x"]\n',
     "[defaults] has unknown key(s) ['seed']"),
    ('entry = 3\n', "array of tables"),
    ('[[entry]]\nvehicle = "h"\nflight = "f"\nfiles = ["x"]\nstart = "r50-hover"\n'
     '[[entry]]\nvehicle = "h"\nflight = "f"\nfiles = ["y"]\nstart = "r50-hover"\n', "is also entry 1"),
    ('[[entry]]\nvehicle = "h"\nflight = "f"\nfiles = ["x"]\nstart = "r50-hover"\nwindow = "9:3"\n', "T0 < T1"),
])
def test_bad_manifests_are_refused_naming_the_key(tmp_path: Path, text: str, message: str) -> None:
    m = tmp_path / "fleet.toml"
    m.write_text(text)
    with pytest.raises(ArgumentError) as info:
        read_manifest(m)
    assert message in str(info.value)


def test_plain_logs_need_a_start_and_give_one_entry_each(tmp_path: Path) -> None:
    logs = [tmp_path / "heli-7" / f"flight{k}.csv" for k in (1, 2)]
    logs[0].parent.mkdir()
    for p in logs:
        p.write_text("time,lat,p\n0,0,0\n")
    with pytest.raises(ArgumentError, match="need --start"):
        load_entries(None, logs)
    entries = load_entries(None, logs, start="r50-hover")
    assert [(e.vehicle, e.flight) for e in entries] == [("heli-7", "flight1"), ("heli-7", "flight2")]
    with pytest.raises(ArgumentError, match="not both"):
        load_entries(tmp_path / "m.toml", logs, start="r50-hover")


_E = '[[entry]]\nvehicle = "h"\nflight = "f"\nfiles = ["x"]\nstart = "r50-hover"\ndesign = "px4"\n'


@pytest.mark.parametrize(("extra", "message"), [
    ("mixer_gain = 0\n", "mixer gain 0; expected a positive number"),
    ("mixer_gain = -2\n", "mixer gain -2; expected a positive number"),
    ("mixer_gain = 1e-300\n", "expected 1e-06 to 1e+06"),
    ("mixer_gain = nan\n", "mixer gain nan; expected a finite number"),
    ("mixer_gain = true\n", "mixer_gain = True; expected a number"),
    ('mixer_gain = 1\ndesign_spec = "nope.toml"\n', "design_spec = "),
    ('mixer_gain = 1\ndesign_spec = "bad.toml"\n', "has no [spec] table"),
    ('mixer_gain = 1\ndesign_spec = "zero.toml"\n', "spec draws = 0; expected at least 1"),
])
def test_a_bad_design_is_refused_before_any_work(tmp_path: Path, extra: str, message: str) -> None:
    """Issue 22 with issue 20's design: the mixer gain (positive, finite, within 1e-6..1e6) and the design
    spec (read whole) are checked with the manifest, naming the entry; never after the identification."""
    (tmp_path / "bad.toml").write_text("draws = 3\n")
    (tmp_path / "zero.toml").write_text("[spec]\ndraws = 0\n")
    m = tmp_path / "fleet.toml"
    m.write_text(_E + extra)
    with pytest.raises(ArgumentError) as info:
        read_manifest(m)
    assert "fleet.toml entry 1" in str(info.value) and message in str(info.value)


def test_the_command_lines_design_applies_whole_to_entries_that_name_none(tmp_path: Path) -> None:
    m = tmp_path / "fleet.toml"
    m.write_text(_E + "mixer_gain = 2\n" + _E.replace('"f"', '"g"').replace('design = "px4"\n', ""))
    own, plain = read_manifest(m, options={"design": "ardupilot-heli", "mixer_gain": 3.0})
    assert (own.design, own.mixer_gain) == ("px4", 2.0)
    assert (plain.design, plain.mixer_gain) == ("ardupilot-heli", 3.0)
    m.write_text(_E)  # an entry's own design without its mixer gain does not borrow the command line's
    with pytest.raises(ArgumentError, match="needs mixer_gain"):
        read_manifest(m, options={"design": "ardupilot-heli", "mixer_gain": 3.0})
