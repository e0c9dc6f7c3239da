"""Third catalogue, writes (docs/bad-inputs.md rows 71-79): only regular files are ever created or replaced.

Each test asserts the exit code, the message naming the value, and that no file changed (the bytes, the
file type, the link).  Devices are private clones made with ``mknod`` in the test's own folder, never the
real ``/dev/null``; the tests that need ``mknod`` skip where it is not allowed (not root).
"""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from minirotor._files import OutputError, output_transaction, write_text
from minirotor.cli import main

ROOT = Path(__file__).resolve().parents[1]
ROLL = ROOT / "examples" / "r50_roll.toml"
SIM = ["simulate", str(ROLL), "--axis", "lat", "--manoeuvre", "doublet", "--fs", "50", "--duration", "2", "--quiet"]
ENV = {**os.environ, "PYTHONPATH": str(ROOT / "src")}


def _snapshot(folder: Path) -> dict[str, tuple[str, bytes | int | str]]:
    """Every entry of ``folder`` (recursively) with its type and content: what 'no file changed' compares."""
    out: dict[str, tuple[str, bytes | int | str]] = {}
    for p in sorted(folder.rglob("*")):
        st = p.lstat()
        name = str(p.relative_to(folder))
        if stat.S_ISLNK(st.st_mode):
            out[name] = ("link", os.readlink(p))
        elif stat.S_ISCHR(st.st_mode):
            out[name] = ("chr", st.st_rdev)
        elif stat.S_ISFIFO(st.st_mode):
            out[name] = ("fifo", 0)
        elif stat.S_ISDIR(st.st_mode):
            out[name] = ("dir", 0)
        else:
            out[name] = ("file", p.read_bytes())
    return out


def _null_clone(path: Path) -> Path:
    """A private character device with /dev/null's numbers (1, 3); skips where mknod is not allowed."""
    try:
        os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    except (PermissionError, AttributeError, OSError) as exc:
        pytest.skip(f"cannot make a character device here ({exc})")
    return path


def test_row71_a_character_device_is_never_replaced_with_or_without_force(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    _null_clone(tmp_path / "null.csv")
    before = _snapshot(tmp_path)
    for extra in ([], ["--force"]):
        assert main([*SIM, "-o", "null.csv", *extra]) == 2
        err = capsys.readouterr().err
        assert "-o 'null.csv' is a character device" in err and "writes only regular files" in err, err
    assert _snapshot(tmp_path) == before  # still the device (1, 3), nothing beside it


def test_row72_a_fifo_is_never_an_output_and_never_read(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    os.mkfifo("pipe.csv")
    before = _snapshot(tmp_path)
    for extra in ([], ["--force"]):
        assert main([*SIM, "-o", "pipe.csv", *extra]) == 2
        assert "-o 'pipe.csv' is a FIFO (named pipe)" in capsys.readouterr().err
    # as an input it is refused up front: opening it would wait for a writer forever (a subprocess with a
    # timeout, so a regression fails instead of hanging the suite)
    run = subprocess.run([sys.executable, "-m", "minirotor", "frequency", "pipe.csv", "-o", "r.csv"], env=ENV,
                         cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert run.returncode == 2, run.stderr
    assert "FLIGHT 'pipe.csv' is a FIFO (named pipe), not a regular file" in run.stderr
    assert _snapshot(tmp_path) == before


def test_row72_a_fifo_read_through_parameters_from_is_refused(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    os.mkfifo("base.toml")
    Path("start.toml").write_text('[preset]\nname = "s"\nparameters_from = "base.toml"\n')
    assert main(["model", "start.toml"]) == 2
    assert "model file 'base.toml' is a FIFO (named pipe), not a regular file" in capsys.readouterr().err


def test_row73_a_device_behind_a_symbolic_link_is_never_replaced(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    _null_clone(tmp_path / "null")
    os.symlink("null", "link.csv")
    before = _snapshot(tmp_path)
    assert main([*SIM, "-o", "link.csv"]) == 2
    assert "-o 'link.csv' is a symbolic link to 'null'" in capsys.readouterr().err
    assert main([*SIM, "-o", "link.csv", "--force"]) == 2
    err = capsys.readouterr().err
    assert "-o 'link.csv' is a character device (the symbolic link points to" in err, err
    assert _snapshot(tmp_path) == before


def test_row74_format_bin_writes_through_a_symbolic_link_with_force(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    Path("real.bin").write_bytes(b"old log")
    os.symlink("real.bin", "link.bin")
    assert main(["simulate", "r50-hover", "--format", "bin", "-o", "link.bin", "--quiet"]) == 2
    assert "-o 'link.bin' is a symbolic link to 'real.bin'" in capsys.readouterr().err
    assert Path("real.bin").read_bytes() == b"old log"
    assert main(["simulate", "r50-hover", "--format", "bin", "-o", "link.bin", "--quiet", "--force"]) == 0
    assert Path("link.bin").is_symlink() and os.readlink("link.bin") == "real.bin"  # the link is kept
    assert Path("real.bin").read_bytes()[:2] == b"\xa3\x95"  # the file it points to is the new log
    assert sorted(os.listdir(".")) == ["link.bin", "real.bin"]  # no temporary file left


def test_row75_a_file_read_through_parameters_from_is_an_input(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    Path("base.toml").write_bytes(ROLL.read_bytes())
    Path("start.toml").write_text('[preset]\nname = "s"\nparameters_from = "base.toml"\n[structure]\nbase = "hover"\n'
                                  'keep_states = ["v", "p", "phi", "b", "d"]\nkeep_inputs = ["lat"]\n'
                                  'remove = ["F[p,v]"]\n')
    assert main([*SIM[:-1], "-o", "chirp.csv"]) == 0
    capsys.readouterr()
    before = _snapshot(tmp_path)
    assert main(["identify", "chirp.csv", "--start", "start.toml", "-o", "base.toml", "--force", "--no-reduce",
                 "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "-o 'base.toml' is an input of this command: 'base.toml' is read by it (as a model file)" in err, err
    # scale: the --preset file reads base.toml through parameters_from
    assert main(["scale", "R-50", "--factor", "2", "--preset", "start.toml", "-o", "base.toml", "--force"]) == 2
    assert "'base.toml' is read by it" in capsys.readouterr().err
    assert _snapshot(tmp_path) == before


def test_row75_a_column_mapping_is_an_input(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main([*SIM[:-1], "-o", "chirp.csv"]) == 0
    Path("map.csv").write_text('[columns]\ntime = { column = "time", unit = "s" }\n'
                               'lat = { column = "lat", unit = "1" }\np = { column = "p", unit = "rad/s" }\n')
    capsys.readouterr()
    before = _snapshot(tmp_path)
    # the mapping's name ends in .csv here so that it can be the responses CSV the verb writes
    assert main(["frequency", "chirp.csv", "--mapping", "map.csv", "-o", "map.csv", "--force", "--quiet"]) == 2
    assert "-o 'map.csv' is an input of this command" in capsys.readouterr().err
    assert _snapshot(tmp_path) == before


def test_row76_the_final_rename_is_exclusive_without_force(tmp_path):
    """A target created by someone else after the up-front check is never replaced: the command fails whole."""
    first, target = tmp_path / "first.txt", tmp_path / "t.txt"
    with pytest.raises(OutputError, match="was created by another process while this command ran"), \
            output_transaction():
        write_text(first, "mine")
        write_text(target, "mine too")
        target.write_text("theirs")  # the concurrent writer wins the race to the name
    assert target.read_text() == "theirs" and not first.exists()  # all or nothing: first.txt taken back
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.txt"]  # no temporary file either
    with output_transaction(force=True):  # with --force the rename replaces, as asked
        write_text(target, "forced")
    assert target.read_text() == "forced"


@pytest.mark.slow
def test_row76_two_concurrent_simulate_commands_one_output_exactly_one_succeeds(tmp_path):
    # sweeps of 60 s at 100 Hz flown by the feedback pilot: both processes pass the up-front check long
    # before either renames its file (if one is done first, the other is refused up front: still one)
    argv = [sys.executable, "-m", "minirotor", "simulate", str(ROLL), "--duration", "60", "--quiet", "-o", "same.csv"]
    runs = [subprocess.Popen([*argv, "--seed", str(seed)], env=ENV, cwd=tmp_path, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True) for seed in (1, 2)]
    results = [(p.wait(timeout=300), p.stderr.read()) for p in runs]
    for p in runs:
        p.stdout.close()
        p.stderr.close()
    codes = sorted(code for code, _ in results)
    assert codes == [0, 2], results
    loser = next(err for code, err in results if code == 2)
    assert "'same.csv'" in loser and ("exists" in loser or "created by another process" in loser), loser
    assert sorted(os.listdir(tmp_path)) == ["same.csv"]  # the winner's file, whole; no temporary file
    winner_seed = [1, 2][[code for code, _ in results].index(0)]
    again = tmp_path / "again.csv"
    assert main([*argv[3:-2], "--seed", str(winner_seed), "-o", str(again)]) == 0
    assert (tmp_path / "same.csv").read_bytes() == again.read_bytes()


_SIGNAL_SCRIPT = textwrap.dedent("""
    import os, signal, sys
    import numpy as np
    from minirotor.cli import main
    from minirotor.flight import io

    def killed(f, *a, **k):
        f.write("0,1\\n")
        os.kill(os.getpid(), signal.{name})  # arrives in the middle of writing the first record
        raise AssertionError("the signal did not interrupt the write")

    io.np.savetxt = killed
    sys.exit(main(sys.argv[1:]))
""")


@pytest.mark.parametrize("name", ["SIGTERM", "SIGHUP"])
def test_row77_sigterm_and_sighup_leave_no_temporary_file_and_no_folder(tmp_path, name):
    (tmp_path / "old.csv").write_text("old\n")
    before = _snapshot(tmp_path)
    script = _SIGNAL_SCRIPT.format(name=name)
    for out in (["--axis", "lat", "-o", "old.csv", "--force"], ["--axis", "all", "-o", "new/deeper"]):
        argv = [sys.executable, "-c", script, *SIM[:2], *SIM[4:], *out]
        run = subprocess.run(argv, env=ENV, cwd=tmp_path, capture_output=True, text=True, timeout=300)
        signum = getattr(signal, name)
        assert run.returncode == 128 + signum, run.stderr
        assert run.stderr.strip().splitlines()[-1] == (f"minirotor simulate: terminated by {name}; no output file "
                                                       "was changed")
        assert "Traceback" not in run.stderr
        assert _snapshot(tmp_path) == before  # old.csv intact, no .tmp, no new/ nor new/deeper


def test_row77_a_failing_command_removes_the_folders_it_created(tmp_path, monkeypatch, capsys):
    from minirotor.flight import io

    def full(f, *a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(io.np, "savetxt", full)
    monkeypatch.chdir(tmp_path)
    os.mkdir("kept")
    assert main([*SIM[:2], *SIM[4:], "--axis", "all", "-o", "kept/a/b"]) == 2
    assert "No space left on device" in capsys.readouterr().err
    assert _snapshot(tmp_path) == {"kept": ("dir", 0)}  # kept/ was there before; a/ and a/b/ are gone


def test_row78_a_closed_or_full_stdout_exits_2_with_a_message(tmp_path):
    for shell in (f"{sys.executable} -m minirotor {' '.join(SIM[:-1])} -o out.csv >&-",
                  f"{sys.executable} -m minirotor {' '.join(SIM[:-1])} -o out.csv --json > /dev/full",
                  f"{sys.executable} -m minirotor model r50-hover --json > /dev/full"):
        run = subprocess.run(shell, shell=True, env=ENV, cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert run.returncode == 2, (shell, run.stderr)
        assert "error: '<stdout>':" in run.stderr and "Traceback" not in run.stderr, run.stderr
        assert "Exception ignored" not in run.stderr
        assert ("closed" in run.stderr) if ">&-" in shell else ("No space left on device" in run.stderr)
        assert os.listdir(tmp_path) == []  # the record was not kept: the command failed


def test_row79_a_long_output_name_gets_a_temporary_name_that_fits(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    name = "x" * 245 + ".csv"  # 249 characters: valid (NAME_MAX 255), but not with 14 more
    assert main([*SIM, "-o", name]) == 0
    assert os.listdir(".") == [name]
