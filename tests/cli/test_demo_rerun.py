"""``minirotor demo`` run again in the same folder (issue 21, first hour): the demo owns ./minirotor-demo.

A second run used to stop after 1.6 s with "--report 'minirotor-demo/index.html' exists" though no
--report was given.  The demo now replaces its own report there, and only refuses a folder of that name
that holds something it does not write.  The job itself is replaced by a stand-in that stops it right
after the output checks (the whole demo runs in tests/cli/test_identify_cli.py).
"""

from __future__ import annotations

import pytest

from minirotor.cli import main

STARTED = "stand-in job started"
"""The stand-in job's message (an IdentificationError: exit 2 with this message, past the checks)."""


@pytest.fixture
def demo_folder(tmp_path, monkeypatch):
    """A working folder holding what a first ``minirotor demo`` left, and the job stubbed out."""
    import minirotor.ident.demo
    from minirotor.errors import IdentificationError

    def started(**_kwargs):
        raise IdentificationError(STARTED)

    monkeypatch.setattr(minirotor.ident.demo, "run_demo", started)
    monkeypatch.chdir(tmp_path)
    folder = tmp_path / "minirotor-demo"
    (folder / "figures").mkdir(parents=True)
    for name in ("index.html", "report.md", "figures/bode-p-lat.png"):
        (folder / name).write_bytes(b"from the first run")
    return folder


def test_a_second_demo_in_the_same_folder_starts(demo_folder, capsys):
    assert main(["demo", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert STARTED in err and "exists" not in err  # past the checks: no "exists" refusal


def test_the_demo_leaves_a_foreign_file_in_its_folder_alone(demo_folder, capsys):
    (demo_folder / "notes.txt").write_text("mine", encoding="utf-8")
    assert main(["demo", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "'notes.txt'" in err and "--report DIR" in err
    assert (demo_folder / "notes.txt").read_text(encoding="utf-8") == "mine"


def test_an_explicit_report_folder_is_still_refused_without_force(demo_folder, capsys):
    assert main(["demo", "--quiet", "--report", str(demo_folder)]) == 2
    err = capsys.readouterr().err
    assert "exists" in err and STARTED not in err
    assert main(["demo", "--quiet", "--report", str(demo_folder), "--force"]) == 2
    assert STARTED in capsys.readouterr().err
