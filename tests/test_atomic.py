"""Outputs (docs/bad-inputs.md, "Outputs"): every file is written atomically; nothing is lost.

A failed write leaves the previous file byte-identical (a writer raising mid-write, a ``ulimit -f``
size limit in a subprocess); an existing target needs ``--force``; an input is never overwritten; a
symbolic link is not written through without ``--force``; a command that fails leaves none of its
files; SIGINT exits 130 with one line; a closed stdout exits quietly.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from minirotor._files import OutputError, check_target, open_atomic, output_transaction, safe_name, write_text
from minirotor.cli import main

ROOT = Path(__file__).resolve().parents[1]
ROLL = ROOT / "examples" / "r50_roll.toml"
SIM = ["simulate", str(ROLL), "--axis", "lat", "--manoeuvre", "doublet", "--fs", "50", "--duration", "2", "--quiet"]


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def test_a_writer_raising_mid_write_leaves_the_old_file_byte_identical(tmp_path, monkeypatch):
    from minirotor.flight import io
    from minirotor.flight.record import FlightRecord

    target = tmp_path / "prev.csv"
    target.write_bytes(b"precious,bytes\n" * 1000)
    before = target.read_bytes()
    rec = FlightRecord(np.arange(100) * 0.01, {"p": np.zeros(100)})

    def broken_savetxt(f, *a, **k):
        f.write("0,1\n" * 50)  # part of the table, then the disk fails
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(io.np, "savetxt", broken_savetxt)
    with pytest.raises(OSError, match="No space left") as exc:
        io.write_csv(rec, target)
    assert exc.value.filename == str(target)  # the message names the target, not the temporary file
    assert target.read_bytes() == before and _leftovers(tmp_path) == []


def test_a_size_limited_write_leaves_the_old_file_byte_identical(tmp_path):
    """``ulimit -f 64`` (RLIMIT_FSIZE, 64 KiB) in a subprocess: exit 2 naming the path, old file intact."""
    target = tmp_path / "prev.csv"
    old = b"x" * 400_000  # the 406 KB record, cut to 64 KB before
    target.write_bytes(old)
    limit = 64 * 1024

    def limit_size():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    argv = [sys.executable, "-m", "minirotor", *SIM[:-2], "20", "--quiet", "-o", str(target), "--force"]
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    run = subprocess.run(argv, env=env, capture_output=True, text=True, preexec_fn=limit_size, cwd=tmp_path)
    assert run.returncode == 2, run.stderr
    assert f"'{target}': File too large" in run.stderr and "Traceback" not in run.stderr
    assert target.read_bytes() == old and _leftovers(tmp_path) == []


def test_an_existing_target_needs_force(tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert main([*SIM, "-o", str(out)]) == 0
    first = out.read_bytes()
    assert main([*SIM, "--seed", "3", "-o", str(out)]) == 2
    assert f"-o '{out}' exists; refusing to overwrite it; give --force" in capsys.readouterr().err
    assert out.read_bytes() == first
    assert main([*SIM, "--seed", "3", "-o", str(out), "--force"]) == 0
    assert out.read_bytes() != first and _leftovers(tmp_path) == []


def test_an_input_is_never_overwritten_even_with_force(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main([*SIM, "-o", "precious.csv"]) == 0
    before = Path("precious.csv").read_bytes()
    os.link("precious.csv", "hard.csv")
    os.symlink("precious.csv", "soft.csv")
    for target in ("precious.csv", "./precious.csv", str(tmp_path / "precious.csv"), "hard.csv", "soft.csv"):
        assert main(["frequency", "precious.csv", "-o", target, "--force"]) == 2
        assert "is an input of this command" in capsys.readouterr().err, target
    assert main(["identify", "--responses", "precious.csv", "--start", str(ROLL), "-o", str(ROLL)]) == 2
    assert "is an input of this command" in capsys.readouterr().err
    assert Path("precious.csv").read_bytes() == before


def test_a_symbolic_link_is_not_written_through_without_force(tmp_path, capsys):
    real = tmp_path / "real.csv"
    real.write_text("old\n")
    link = tmp_path / "link.csv"
    link.symlink_to(real)
    dangling = tmp_path / "dangling.csv"
    dangling.symlink_to(tmp_path / "nowhere.csv")
    for target in (link, dangling):
        assert main([*SIM, "-o", str(target)]) == 2
        assert "is a symbolic link to" in capsys.readouterr().err
    assert real.read_text() == "old\n" and not (tmp_path / "nowhere.csv").exists()
    assert main([*SIM, "-o", str(link), "--force"]) == 0  # the file the link points to is replaced
    assert link.is_symlink() and real.read_text().startswith("# name:")
    assert main([*SIM, "-o", str(dangling), "--force"]) == 0
    assert (tmp_path / "nowhere.csv").read_text().startswith("# name:")


def test_a_failing_command_leaves_none_of_its_files(tmp_path):
    done = tmp_path / "a.txt"
    with pytest.raises(OutputError, match="is a directory"), output_transaction():
        write_text(done, "first")
        write_text(tmp_path / "b.txt", "second")
        (tmp_path / "c.txt").mkdir()
        write_text(tmp_path / "c.txt", "third")  # the third target is a directory
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.txt"]  # nothing staged survives
    with output_transaction():
        write_text(done, "first")
        assert not done.exists()  # renamed into place only when the command succeeds
    assert done.read_text() == "first"
    with pytest.raises(OutputError, match="written twice"), output_transaction(force=True):
        write_text(done, "x")
        write_text(done, "y")
    assert done.read_text() == "first"


def test_report_refuses_an_existing_index_before_any_work(tmp_path, capsys):
    (tmp_path / "index.html").write_text("mine")
    assert main(["report", "r50-hover", "-o", str(tmp_path)]) == 2
    assert "index.html' exists; refusing to overwrite it" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["index.html"]


def test_sigint_exits_130_with_one_line_and_keeps_the_old_file(tmp_path, monkeypatch, capsys):
    from minirotor.flight import io

    out = tmp_path / "s.csv"
    out.write_text("old\n")

    def interrupted(f, *a, **k):
        f.write("0,1\n")
        raise KeyboardInterrupt

    monkeypatch.setattr(io.np, "savetxt", interrupted)
    assert main([*SIM, "-o", str(out), "--force"]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["minirotor simulate: interrupted; no output file was changed"]
    assert out.read_text() == "old\n" and _leftovers(tmp_path) == []


def test_a_closed_stdout_exits_quietly(tmp_path):
    """The reader of stdout goes away (``| head -1``): the read end is closed before the verb prints."""
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.Popen([sys.executable, "-m", "minirotor", "model", "r50-hover", "--json"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # long before the interpreter has imported numpy and printed
    err = proc.stderr.read().decode()
    assert proc.wait() == 141  # 128 + SIGPIPE, as a shell reports it
    assert err == ""  # no BrokenPipeError traceback, no "Exception ignored"


def test_outside_a_command_writes_are_atomic_and_overwrite(tmp_path):
    target = tmp_path / "lib.txt"
    target.write_text("old")
    os.chmod(target, 0o640)
    with open_atomic(target) as f:
        f.write("new")
    assert target.read_text() == "new" and (target.stat().st_mode & 0o777) == 0o640  # mode kept
    with pytest.raises(OutputError, match="is an input"):
        check_target(target, "-o", inputs=[target])


hostile = st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=40)


@settings(max_examples=100, deadline=None)
@given(hostile)
def test_names_from_files_become_safe_file_names(name):
    out = safe_name(name)
    assert out and "/" not in out and "\\" not in out and "\0" not in out
    assert not out.startswith(".") and all(c.isprintable() for c in out)
    assert (Path("/plots") / f"bode_{out}.png").resolve().parent == Path("/plots")


@settings(max_examples=150, deadline=None)
@given(key=hostile.filter(lambda k: k.strip() != "" or k == ""), text=hostile, number=st.floats(allow_nan=False))
def test_model_toml_round_trips_hostile_keys_and_strings(key, text, number):
    """The preset writer's keys and values (tomli-w) read back exactly through tomllib."""
    from minirotor.model.presets import _key, _value

    doc = tomllib.loads(f"{_key(key)} = {_value({'source': text, 'value': number, 'list': [text, number]})}\n")
    assert doc == {key: {"source": text, "value": number, "list": [text, number]}}


@settings(max_examples=40, deadline=None)
@given(title=hostile, notes=hostile, source=hostile)
def test_a_preset_with_hostile_title_notes_and_sources_round_trips(tmp_path_factory, title, notes, source):
    from dataclasses import replace

    from minirotor.model import Preset, load_preset

    preset = load_preset("r50-hover")
    params = preset.parameters
    first = params.names[0]
    p = replace(params[first], source=source)
    new = Preset(preset.name, title, preset.structure, type(params)([p, *(params[n] for n in params.names[1:])]),
                 preset.physical, notes, preset.structure_table)
    path = new.write(tmp_path_factory.mktemp("toml") / "hostile.toml")
    back = Preset.from_file(path)
    assert (back.title, back.notes, back.parameters[first].source) == (title, notes, source)


def test_signal_names_from_a_file_cannot_write_outside_the_plot_folder(tmp_path, monkeypatch):
    """A column named ``a/../../../escaped`` becomes ``bode_a_.._.._.._escaped_lat.png`` inside --plot."""
    from minirotor.flight.io import write_csv
    from minirotor.flight.record import FlightRecord

    monkeypatch.chdir(tmp_path)
    t = np.arange(2400) / 20.0  # 120 s: windows up to 24 s
    lat = 0.05 * np.sin(0.5 * t + 0.05 * t**2)
    (tmp_path / "in").mkdir()
    write_csv(FlightRecord(t, {"lat": lat, "a/../../../escaped": np.gradient(lat)},
                           {"lat": "1", "a/../../../escaped": "rad/s"}), tmp_path / "in" / "r.csv")
    argv = ["frequency", "in/r.csv", "--inputs", "lat", "-o", "r.csv", "--plot", "plots", "--n-omega", "10",
            "--band", "1", "10", "--quiet"]
    assert main(argv) == 0
    assert [p.name for p in (tmp_path / "plots").iterdir()] == ["bode_a_.._.._.._escaped_lat.png"]
    assert not (tmp_path.parent / "escaped_lat.png").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in", "plots", "r.csv"]
