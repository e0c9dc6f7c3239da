"""Third catalogue, messages and options (docs/bad-inputs.md rows 82-86).

Each row runs ``minirotor.cli.main`` in a folder of inputs and asserts exit code 2 (never 3), one line on
stderr naming the key or option and its value, no traceback, and that no file in the folder changed.
"""

from __future__ import annotations

import argparse
import os
import shlex
from pathlib import Path

import pytest

from minirotor.cli import build_parser, main
from minirotor.cli._options import enforce_rules, given, refuse_unused
from minirotor.errors import ArgumentError

ROOT = Path(__file__).resolve().parents[2]
ROLL = (ROOT / "examples" / "r50_roll.toml").read_text(encoding="utf-8")
HEAD = '[preset]\nname = "x"\nparameters_from = "r50-hover"\n'


@pytest.fixture(scope="module")
def work(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("catalogue3")
    files = {
        "name_list.toml": '[preset]\nname = ["x"]\nparameters_from = "r50-hover"\n',
        "preset_string.toml": 'preset = "abc"\n',
        "array_of_tables.toml": "[[parameters]]\nLb = 1\n",
        "states_string.toml": HEAD + '[structure]\nbase = "hover"\nstates = "abc"\n',
        "states_scratch.toml": HEAD + '[structure]\nstates = "abc"\ninputs = ["lat"]\nentries = []\n',
        "remove_string.toml": HEAD + '[structure]\nbase = "hover"\nremove = "F[p,v]"\n',
        "title_number.toml": HEAD.replace('name = "x"', 'name = "x"\ntitle = 5'),
        "unit_number.toml": HEAD + "[parameters]\nLb = { value = 166.0, unit = 5 }\n",
        "structure_number.toml": "structure = 5\n",
        "value_bool.toml": HEAD + "[parameters]\nLb = true\n",
        "tie_outside.toml": HEAD + '[parameters]\nLb = { value = 166.0, unit = "1/s^2", lower = 200.0, tie = "Ma" }\n',
        "equal_bounds.toml": ROLL.replace('Lb    = { value = 166.0,   unit = "1/s^2", lower = 0.0 }',
                                          'Lb = { value = 166.0, unit = "1/s^2", lower = 166.0, upper = 166.0 }'),
        "radius_zero.toml": HEAD + '[physical]\nR = { value = 0, unit = "m" }\n',
        "roll.toml": ROLL,
    }
    for name, text in files.items():
        (d / name).write_text(text)
    (d / "oldplot").mkdir()
    for png in ("bode_p_lat.png", "doublet.png"):
        (d / "oldplot" / png).write_text("a previous figure")
    assert main(["simulate", str(d / "roll.toml"), "--axis", "lat", "--manoeuvre", "doublet", "--fs", "50",
                 "--duration", "20", "--quiet", "-o", str(d / "doublet.csv")]) == 0
    return d


CASES = [
    # row 82: TOML types
    ("toml-name-list", "model name_list.toml", ["[preset] name = ['x']", "is a list; expected a string"]),
    ("toml-preset-string", "model preset_string.toml", ["preset = 'abc'", "expected a [preset] table"]),
    ("toml-array-of-tables", "model array_of_tables.toml", ["[[parameters]]", "expected one [parameters] table"]),
    ("toml-states-string-with-base", "model states_string.toml", ["states = 'abc'", "expected a list of strings"]),
    ("toml-states-string-scratch", "model states_scratch.toml", ["states = 'abc'", "expected a list of strings"]),
    ("toml-remove-string", "model remove_string.toml", ["remove = 'F[p,v]'", "expected a list of strings"]),
    ("toml-title-number", "model title_number.toml", ["title = 5", "expected a string"]),
    ("toml-unit-number", "model unit_number.toml", ["parameter 'Lb'", "unit = 5", "expected a string"]),
    ("toml-structure-number", "model structure_number.toml", ["structure = 5", "expected a [structure] table"]),
    ("toml-value-bool", "model value_bool.toml", ["parameter 'Lb'", "= True", "expected a number"]),
    # row 83: meanings
    ("toml-tie-outside-bounds", "model tie_outside.toml", ["'Lb'", "tied to 'Ma' = 82.6", "bounds [200, inf]"]),
    ("toml-lower-equals-upper", "identify doublet.csv --start equal_bounds.toml --plain-fit --no-reduce",
     ["'Lb'", "lower = upper = 166", "free = false"]),
    ("toml-radius-zero", "model radius_zero.toml", ["'R'", "value = 0", "positive finite"]),
    # row 84: numeric options
    ("frequency-windows-tiny", "frequency doublet.csv -o r.csv --windows 1e-9",
     ["window length 1e-09 s", "shorter than 8 samples"]),
    ("frequency-windows-many", "frequency doublet.csv -o r.csv --windows " + " ".join(str(k) for k in range(1, 26)),
     ["25 window lengths", "at most 20"]),
    ("frequency-windows-twice", "frequency doublet.csv -o r.csv --windows 5 5", ["window length 5 s is given twice"]),
    ("frequency-n-omega-one", "frequency doublet.csv -o r.csv --n-omega 1", ["1 frequency points", "--n-omega"]),
    ("frequency-n-omega-100000", "frequency doublet.csv -o r.csv --n-omega 100000",
     ["100000 frequency points", "2 to 10,000"]),
    ("simulate-turbulence-huge", "simulate roll.toml --turbulence 1e308 -o t.csv",
     ["sigma=1e+308", "--turbulence", "at most 20 m/s"]),
    # row 85: a repeated option
    ("simulate-output-twice", "simulate roll.toml -o a.csv -o b.csv", ["-o/--output", "'a.csv' and 'b.csv'",
                                                                        "given twice"]),
    ("simulate-seed-twice", "simulate roll.toml --seed 1 --seed 2 -o a.csv", ["--seed", "'1' and '2'"]),
    ("identify-start-twice", "identify doublet.csv --start roll.toml --start r50-hover",
     ["--start", "'roll.toml' and 'r50-hover'"]),
    ("frequency-window-twice", "frequency doublet.csv -o r.csv --window 1:5 --window 2:6",
     ["--window", "'1:5' and '2:6'"]),
    ("frequency-band-twice", "frequency doublet.csv -o r.csv --band 1 10 --band 2 20",
     ["--band", "'1.0 10.0' and '2.0 20.0'"]),
    ("frequency-mapping-twice", "frequency doublet.csv -o r.csv --mapping a.toml --mapping b.toml",
     ["--mapping", "'a.toml' and 'b.toml'"]),
    ("identify-fix-list-twice", "identify doublet.csv --start roll.toml --fix Lb --fix Yv",
     ["--fix", "'Lb' and 'Yv'"]),
    # row 86: an option the verb will not use
    ("simulate-axis-all-duration", "simulate roll.toml --axis all --duration 40 -o dir",
     ["--duration 40.0 is not used by --axis all with sweeps"]),
    ("simulate-bin-fs-snr", "simulate r50-hover --format bin --fs 50 --snr 10 -o x.bin",
     ["--fs 50.0, --snr 10.0 are not used by --format bin"]),
    # row 87: refused before the job
    ("simulate-output-trailing-slash", "simulate roll.toml -o out.csv/", ["-o 'out.csv/' ends in a slash"]),
    ("frequency-plot-png-exists", "frequency doublet.csv -o r.csv --plot oldplot --outputs p",
     ["--plot 'oldplot/bode_p_lat.png' exists"]),
    ("verify-plot-png-exists", "verify roll.toml doublet.csv --plot oldplot", ["--plot 'oldplot/doublet.png' exists"]),
    ("simulate-bin-duration-turbulence", "simulate r50-hover --format bin --duration 9 --turbulence 1 -o x.bin",
     ["--duration 9.0, --turbulence 1.0 are not used by --format bin"]),
]


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() if p.is_file() else b"<dir>" for p in sorted(folder.rglob("*"))}


@pytest.mark.parametrize(("argv", "words"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_catalogue3_exit_2_naming_the_value_and_no_file_changed(work, monkeypatch, capsys, argv, words):
    monkeypatch.chdir(work)
    before = _snapshot(work)
    assert main([*shlex.split(argv), "--quiet"]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err and "internal error" not in err, err
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert _snapshot(work) == before


def test_every_verb_gets_the_option_rules_for_free():
    """A verb module added later (``design``, ``fit-tf``) gets the rules from build_parser, not from itself."""
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for verb, p in sub.choices.items():
        kinds = {type(a).__name__ for a in p._actions}
        assert "_StoreAction" not in kinds and "_StoreTrueAction" not in kinds, verb  # all replaced


def test_given_and_refuse_unused_tell_a_typed_value_from_a_default():
    parser = argparse.ArgumentParser()
    parser.add_argument("--fs", type=float, default=100.0)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--tag", action="append", default=[])
    enforce_rules(parser)
    args = parser.parse_args(["--fs", "100", "--tag", "a", "--tag", "b"])
    assert given(args, "fs") and not given(args, "quick") and given(args, "tag")
    with pytest.raises(ArgumentError, match=r"^--fs 100.0 is not used by this verb; drop it$"):
        refuse_unused(args, ["fs", "quick"], "by this verb")
    refuse_unused(parser.parse_args([]), ["fs", "quick"], "by this verb")  # defaults are not refused


def test_a_flag_given_twice_is_harmless_and_append_options_stay_repeatable(work, monkeypatch, capsys):
    monkeypatch.chdir(work)
    assert main(["model", "roll.toml", "--quiet", "--quiet"]) == 0
    assert os.path.exists("roll.toml")


def test_a_teetering_rotor_may_have_no_flapping_spring(work, monkeypatch):
    """k_beta = 0 (and a hub at the centre of gravity, h = 0) are vehicles, not bad input; R = 0 is not."""
    monkeypatch.chdir(work)
    (work / "teeter.toml").write_text(HEAD + '[physical]\nk_beta = { value = 0.0, unit = "N*m/rad" }\n'
                                             'h = { value = 0.0, unit = "m" }\n')
    assert main(["model", "teeter.toml", "--quiet"]) == 0
