"""Bad input on the command line: one row per case, every verb.

Each row runs ``minirotor.cli.main`` and checks the contract of the README ("Bad input gives a message
naming the value and exit code 2"): exit code 2, one line ``minirotor VERB: error: ...`` on stderr that
holds the row's key words (the offending value and what was expected), no traceback, no file written,
and with ``--json`` a valid JSON error object on stdout.  Inputs are tiny (a 5-state roll preset,
60 s records at 20 Hz, exact model responses at 12 frequencies) so the whole table runs in seconds.
"""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import numpy as np
import pytest

from minirotor.cli import main

ROLL = (Path(__file__).resolve().parents[2] / "examples" / "r50_roll.toml").read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def work(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder of good and bad input files."""
    from minirotor.flight.io import write_csv
    from minirotor.flight.record import FlightRecord
    from minirotor.ident.response import FrequencyResponse
    from minirotor.model import Preset

    d = tmp_path_factory.mktemp("bad-input")
    (d / "roll.toml").write_text(ROLL)
    (d / "typo.toml").write_text(ROLL.replace('remove = ["F[p,v]"]', 'remove = ["F[p,v]"]\nadd = ["F[p,bb] = Lb"]'))
    (d / "badnum.toml").write_text(ROLL.replace("value = 166.0", 'value = "abc"'))
    (d / "badfree.toml").write_text(ROLL.replace('unit = "1/s" }', 'unit = "1/s", free = "no" }'))
    (d / "notpreset.toml").write_text('hello = "world"\n')
    (d / "broken.toml").write_text("this is [not toml\n")
    (d / "empty.toml").write_text("")
    (d / "empty.csv").write_text("")
    (d / "fake.csv").write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00binary")
    (d / "adir").mkdir()
    # the second catalogue (docs/bad-inputs.md rows 38-...): outputs, repeats, hostile files
    (d / "oldrep").mkdir()
    (d / "oldrep" / "index.html").write_text("a previous report")
    (d / "oldplot").mkdir()
    (d / "oldplot" / "turn_radius.png").write_text("a previous figure")
    (d / "link.csv").symlink_to("empty.csv")
    (d / "self.toml").write_text('[preset]\nname = "self"\nparameters_from = "self.toml"\n')
    (d / "cyc_a.toml").write_text('[preset]\nname = "a"\nparameters_from = "cyc_b.toml"\n')
    (d / "cyc_b.toml").write_text('[preset]\nname = "b"\nparameters_from = "cyc_a.toml"\n')
    (d / "deep.toml").write_text("x = " + "[" * 200_000 + "]" * 200_000 + "\n")
    mapping = ('[columns]\ntime = {{ column = "time", unit = "{unit}" }}\n'
               'p = {{ column = "p", unit = "rad/s"{extra} }}\n')
    (d / "map_deg.toml").write_text(mapping.format(unit="deg", extra=""))
    (d / "map_scale.toml").write_text(mapping.format(unit="s", extra=', scale = "abc"'))
    (d / "map_delim.toml").write_text('delimiter = ""\n' + mapping.format(unit="s", extra=""))
    (d / "map_header.toml").write_text('header = "false"\n' + mapping.format(unit="s", extra=""))
    (d / "map_column.toml").write_text(mapping.format(unit="s", extra="").replace('column = "p"', "column = true"))
    (d / "meta.csv").write_text("# metadata: [1,2,3]\ntime,p\n0,1\n0.01,2\n")
    (d / "twotime.csv").write_text("time,p,time\n0,1,0\n0.01,2,0.01\n")
    # a 60 s record at 20 Hz: a chirp on lat and the roll model's exact outputs
    model = Preset.from_file(d / "roll.toml").model()
    t = np.arange(1200) / 20.0
    lat = 0.05 * np.sin(0.5 * t + 0.3 * t**2)
    sim = model.simulate(t, lat[None, :])
    signals = {"lat": lat, **{o: sim.output(o) for o in ("v", "p", "phi", "ay")}}
    write_csv(FlightRecord(t, signals, name="chirp"), d / "chirp.csv")
    write_csv(FlightRecord(t[:5], {k: v[:5] for k, v in signals.items()}, name="tiny"), d / "tiny.csv")
    (d / "copy.csv").write_bytes((d / "chirp.csv").read_bytes())
    FrequencyResponse.from_model(model, np.geomspace(1.0, 20.0, 12), outputs=("p", "phi")).to_csv(d / "resp.csv")
    # the same record without its header row (what a logger's export often is)
    np.savetxt(d / "noheader.csv", np.column_stack([t, lat, signals["p"]]), delimiter=",")
    text = (d / "resp.csv").read_text()
    (d / "badprov.csv").write_text(text.replace("# provenance: {", "# provenance: {{", 1))
    # a NaN in H_real of the 3rd p/lat row (data row 3), and in the signal p of a flight record (row 7)
    lines = text.splitlines(keepends=True)
    k = [i for i, line in enumerate(lines) if line.startswith("p,lat,")][2]
    fields = lines[k].split(",")
    lines[k] = ",".join([*fields[:3], "nan", *fields[4:]])
    (d / "respnan.csv").write_text("".join(lines))
    rows = (d / "chirp.csv").read_text().splitlines(keepends=True)
    head = [i for i, line in enumerate(rows) if not line.startswith("#")][0]
    col = rows[head].strip().split(",").index("p")
    cells = rows[head + 8].rstrip("\n").split(",")
    cells[col] = "nan"
    rows[head + 8] = ",".join(cells) + "\n"
    (d / "nanrow.csv").write_text("".join(rows))
    (d / "headeronly.csv").write_text("".join(rows[: head + 1]))
    return d


R = "--responses resp.csv --start roll.toml --no-reduce"  # a fast identify set-up

# (id, argv, key words of the message); argv runs in the `work` folder
CASES = [
    # model / physics / qualities / report: the model argument
    ("model-unknown-name", "model nosuch", ["'nosuch'", "built-in presets"]),
    ("model-missing-file", "model missing.toml", ["'missing.toml'", "does not exist"]),
    ("model-directory", "model adir", ["'adir'", "is a directory", "expected a preset TOML file"]),
    ("model-empty-file", "model empty.toml", ["'empty.toml'", "is empty", "expected a preset TOML"]),
    ("model-png-renamed", "model fake.csv", ["'fake.csv'", "not UTF-8", "expected a preset TOML"]),
    ("model-toml-not-a-preset", "model notpreset.toml", ["['hello']", "expected preset, structure"]),
    ("model-invalid-toml", "model broken.toml", ["'broken.toml'", "not valid TOML"]),
    ("model-entry-typo", "model typo.toml", ["'F[p,bb] = Lb'", "'bb'", "not a state"]),
    ("model-value-not-a-number", "model badnum.toml", ["'Lb'", "'abc'", "expected a number"]),
    ("model-free-not-a-bool", "model badfree.toml", ["'Yv'", "'no'", "expected true or false"]),
    ("model-json-error", "model typo.toml --json", ["'bb'"]),
    ("physics-mixer-gain-nan", "physics r50-hover --mixer-gain nan", ["'K_c'", "nan", "not finite"]),
    ("qualities-scale-factor-negative", "qualities r50-hover --compare xcell-hover --scale-factor -2",
     ["scale_factor=-2.0", "positive finite"]),
    ("qualities-scale-factor-zero", "qualities r50-hover --compare xcell-hover --scale-factor 0",
     ["scale_factor=0.0", "positive finite"]),
    ("qualities-scale-factor-without-compare", "qualities r50-hover --scale-factor 2",
     ["--scale-factor 2", "--compare"]),
    ("qualities-plot-is-a-file", "qualities r50-hover --plot empty.csv", ["'empty.csv'", "expected a directory"]),
    ("qualities-unknown-compare", "qualities r50-hover --compare nosuch --json", ["'nosuch'"]),
    ("report-out-is-a-file", "report r50-hover -o empty.csv", ["'empty.csv'", "expected a directory"]),
    ("report-law-without-scale", "report r50-hover -o rep --law froude", ["--law froude", "--scale N"]),
    ("report-scale-nan", "report r50-hover -o rep --scale nan", ["N = nan", "positive finite"]),
    ("tables-plot-is-a-file", "tables --plot empty.csv", ["'empty.csv'", "expected a directory"]),
    # simulate
    ("simulate-fs-zero", "simulate roll.toml --axis lat --manoeuvre doublet --fs 0 -o s.csv", ["fs=0.0", "positive"]),
    ("simulate-fs-nan", "simulate roll.toml --axis lat --manoeuvre doublet --fs nan -o s.csv", ["fs=nan", "positive"]),
    ("simulate-fs-negative", "simulate roll.toml --axis lat --manoeuvre doublet --fs -100 -o s.csv",
     ["fs=-100.0", "positive"]),
    ("simulate-duration-negative", "simulate roll.toml --axis lat --manoeuvre doublet --duration -5 -o s.csv",
     ["duration=-5.0", "positive"]),
    ("simulate-duration-nan", "simulate roll.toml --axis lat --manoeuvre doublet --duration nan -o s.csv",
     ["duration=nan", "positive"]),
    ("simulate-snr-nan", "simulate roll.toml --axis lat --manoeuvre doublet --snr nan -o s.csv",
     ["snr_db=nan", "dB"]),
    ("simulate-delay-nan", "simulate roll.toml --axis lat --manoeuvre doublet --actuator-delay nan -o s.csv",
     ["actuator_delay=nan", "finite"]),
    ("simulate-turbulence-negative", "simulate roll.toml --axis lat --manoeuvre doublet --turbulence -1 -o s.csv",
     ["sigma=-1.0", "non-negative"]),
    ("simulate-unknown-axis", "simulate roll.toml --axis lon --manoeuvre doublet -o s.csv",
     ["'lon'", "inputs are"]),
    ("simulate-unknown-manoeuvre", "simulate roll.toml --manoeuvre barrel -o s.csv", ["'barrel'", "choose from"]),
    ("simulate-sweeps-without-all", "simulate roll.toml --axis lat --sweeps 2 -o s.csv", ["--sweeps 2", "--axis all"]),
    ("simulate-sweeps-out-of-range", "simulate roll.toml --axis all --sweeps 9 -o sims", ["sweeps_per_axis=9", "1-3"]),
    ("simulate-unknown-suffix", "simulate roll.toml --axis lat --manoeuvre doublet -o s.txt",
     ["'s.txt'", "expected .csv"]),
    ("simulate-out-is-a-directory", "simulate roll.toml --axis lat --manoeuvre doublet -o adir",
     ["'adir'", "is a directory"]),
    ("simulate-out-dir-missing", "simulate roll.toml --axis lat --manoeuvre doublet -o nodir/s.csv",
     ["'nodir'", "does not exist"]),
    ("simulate-out-under-a-file", "simulate roll.toml --axis lat --manoeuvre doublet -o empty.csv/s.csv",
     ["'empty.csv'", "not a directory"]),
    ("simulate-read-only-target", "simulate roll.toml --axis lat --manoeuvre doublet --fs 50 --duration 1 "
     "-o /sys/minirotor-qa.csv --json", ["'/sys/minirotor-qa.csv'", "ermission denied"]),
    ("simulate-bin-not-bin", "simulate r50-hover --format bin -o s.csv", ["'s.csv'", "expected a .bin"]),
    ("simulate-bin-roll-only-model", "simulate roll.toml --format bin -o s.bin", ["'roll.toml'", "lacks", "'Ma'"]),
    ("simulate-bin-manoeuvre", "simulate r50-hover --format bin --manoeuvre doublet -o s.bin",
     ["--format bin", "--manoeuvre"]),
    # frequency
    ("frequency-missing-file", "frequency missing.csv -o r.csv", ["missing.csv", "does not exist"]),
    ("frequency-directory", "frequency adir -o r.csv", ["adir", "is a directory", "expected a flight record"]),
    ("frequency-empty-file", "frequency empty.csv -o r.csv", ["empty.csv", "empty (0 bytes)"]),
    ("frequency-png-renamed", "frequency fake.csv -o r.csv --json", ["fake.csv", "not a text CSV"]),
    ("frequency-unknown-suffix", "frequency roll.toml -o r.csv", ["'.toml'", "expected one of"]),
    ("frequency-band-reversed", "frequency chirp.csv -o r.csv --band 40 0.3 --json", ["(40.0, 0.3)", "0 < min < max"]),
    ("frequency-band-zero", "frequency chirp.csv -o r.csv --band 0 10", ["(0.0, 10.0)", "0 < min < max"]),
    ("frequency-band-inf", "frequency chirp.csv -o r.csv --band 1 inf", ["(1.0, inf)", "< inf"]),
    ("frequency-window-nan", "frequency chirp.csv -o r.csv --windows nan", ["nan s", "positive and finite"]),
    ("frequency-unknown-input", "frequency chirp.csv -o r.csv --inputs bogus", ["'bogus'", "holds"]),
    ("frequency-unknown-output", "frequency chirp.csv -o r.csv --outputs bogus", ["'bogus'", "holds"]),
    ("frequency-model-without-plot", "frequency chirp.csv -o r.csv --model r50-hover", ["--model", "--plot"]),
    ("frequency-missing-mapping", "frequency chirp.csv -o r.csv --mapping missing.toml",
     ["'missing.toml'", "does not exist"]),
    ("frequency-bad-signal", "frequency chirp.csv -o r.csv --signal garbage", ["'garbage'", "NAME=FIELD"]),
    ("frequency-out-is-a-directory", "frequency chirp.csv -o adir", ["'adir'", "is a directory"]),
    ("frequency-plot-is-a-file", "frequency chirp.csv -o r.csv --plot empty.csv",
     ["'empty.csv'", "expected a directory"]),
    ("frequency-plot-all-without-plot", "frequency chirp.csv -o r.csv --plot-all", ["--plot-all", "--plot DIR"]),
    ("frequency-plot-grid-without-plot", "frequency chirp.csv -o r.csv --plot-grid", ["--plot-grid", "--plot DIR"]),
    ("frequency-window-syntax", "frequency chirp.csv -o r.csv --window 10-20", ["'10-20'", "T0:T1"]),
    ("frequency-window-reversed", "frequency chirp.csv -o r.csv --window 20:10", ["'20:10'", "after the start"]),
    ("frequency-window-outside", "frequency chirp.csv -o r.csv --window 100:200",
     ["--window 100:200", "fewer than 2 samples of every record", "chirp.csv from 0 to 59.95 s"]),
    ("frequency-unit-syntax", "frequency chirp.csv -o r.csv --unit PIDR.Act", ["'PIDR.Act'", "FIELD=UNIT"]),
    ("frequency-unit-unknown", "frequency chirp.csv -o r.csv --unit PIDR.Act=furlong", ["'furlong'", "known units"]),
    ("frequency-unit-on-a-table", "frequency chirp.csv -o r.csv --unit PIDR.Act=deg/s",
     ["--unit", ".ulg and .bin logs", "--mapping"]),
    ("frequency-header-less-csv", "frequency noheader.csv -o r.csv",
     ["is not canonical", "no header row", "--mapping FILE"]),
    # identify
    ("identify-unknown-start", f"identify {R.replace('roll.toml', 'nosuch')} -o id.toml", ["'nosuch'"]),
    ("identify-start-typo", f"identify {R.replace('roll.toml', 'typo.toml')} -o id.toml", ["'bb'", "not a state"]),
    ("identify-directory", "identify adir --start roll.toml -o id.toml", ["adir", "is a directory"]),
    ("identify-not-responses", "identify chirp.csv --responses --start roll.toml -o id.toml",
     ["chirp.csv", "not a minirotor FrequencyResponse CSV"]),
    ("identify-unknown-parameter", f"identify {R} --free Lzz -o id.toml", ["'Lzz'", "the set has"]),
    ("identify-fix-not-a-number", f"identify {R} --fix Lb=abc -o id.toml", ["'Lb=abc'", "not a number"]),
    ("identify-free-and-fix", f"identify {R} --free Lb --fix Lb -o id.toml", ["['Lb']", "--free and --fix"]),
    ("identify-band-reversed", f"identify {R} --band p/lat=40:0.3 -o id.toml --json", ["p/lat", "(40, 0.3)"]),
    ("identify-band-syntax", f"identify {R} --band p/lat=nonsense -o id.toml", ["'p/lat=nonsense'", "OUT/IN=LO:HI"]),
    ("identify-band-unknown-pair", f"identify {R} --band zz/lat=1:10 -o id.toml", ["zz/lat", "no response holds"]),
    ("identify-coherence-out-of-range", f"identify {R} --coherence-min 2 -o id.toml", ["coherence_min=2.0", "[0, 1)"]),
    ("identify-starts-zero", f"identify {R} --plain-fit --starts 0 -o id.toml", ["n_starts=0", "at least 1"]),
    ("identify-max-rise-without-reduce", f"identify {R} --max-rise 1 -o id.toml", ["--max-rise", "--no-reduce"]),
    ("identify-max-rise-nan", f"identify {R.replace('--no-reduce', '')} --max-rise nan -o id.toml",
     ["j_ave_rise_max=nan", "expected a rise of J_ave"]),
    ("identify-responses-with-mapping", f"identify {R} --mapping roll.toml -o id.toml", ["--mapping", "--responses"]),
    ("identify-out-not-toml", f"identify {R} -o id.csv", ["'id.csv'", "expected a .toml"]),
    ("identify-out-is-a-directory", f"identify {R} -o adir", ["'adir'", "is a directory"]),
    ("identify-out-dir-missing", f"identify {R} -o nodir/id.toml", ["'nodir'", "does not exist"]),
    ("identify-report-is-a-file", f"identify {R} --report empty.csv", ["'empty.csv'", "expected a directory"]),
    # verify
    ("verify-unknown-model", "verify nosuch chirp.csv", ["'nosuch'"]),
    ("verify-png-model", "verify fake.csv chirp.csv", ["'fake.csv'", "not UTF-8"]),
    ("verify-empty-record", "verify roll.toml empty.csv", ["empty.csv", "empty (0 bytes)"]),
    ("verify-unknown-output", "verify roll.toml chirp.csv --outputs bogus --json", ["'bogus'", "holds"]),
    ("verify-window-outside", "verify roll.toml chirp.csv --window :-1", ["--window :-1", "fewer than 2 samples"]),
    ("verify-plot-is-a-file", "verify roll.toml chirp.csv --plot empty.csv", ["'empty.csv'", "expected a directory"]),
    # scale / agility
    ("scale-factor-negative", "scale R-50 --factor -2 --json", ["-2.0", "positive and finite"]),
    ("scale-factor-zero", "scale R-50 --factor 0", ["0.0", "positive and finite"]),
    ("scale-factor-nan", "scale R-50 --factor nan", ["nan", "positive and finite"]),
    ("scale-unknown-law", "scale R-50 --factor 2 --law warp", ["'warp'", "choose from"]),
    ("scale-unknown-vehicle", "scale Nosuch --factor 2", ["'Nosuch'", "shipped vehicles"]),
    ("scale-exponent-without-law", "scale R-50 --factor 2 --rotor-speed-exponent 0.5",
     ["--rotor-speed-exponent", "--law rotor-speed"]),
    ("scale-unknown-characteristic", "scale R-50 --factor 2 --characteristic nosuch", ["'nosuch'", "known:"]),
    ("scale-out-not-toml", "scale R-50 --factor 2 -o scaled.csv", ["'scaled.csv'", "expected a .toml"]),
    ("scale-out-without-model", "scale R22 --factor 2 -o scaled.toml", ["-o 'scaled.toml'", "no model preset"]),
    ("scale-out-is-a-directory", "scale R-50 --factor 2 -o adir", ["'adir'", "is a directory"]),
    ("scale-plot-is-a-file", "scale R-50 --factor 2 --plot empty.csv", ["'empty.csv'", "expected a directory"]),
    ("agility-speed-nan", "agility 'CMU R-50' --speed nan --json", ["[nan]", "positive finite"]),
    ("agility-speed-negative", "agility 'CMU R-50' --speed -5", ["[-5.0]", "positive finite"]),
    ("agility-thrust-to-weight", "agility 'CMU R-50' --thrust-to-weight 0.5", ["0.5", "at least 1"]),
    # inspect
    ("inspect-missing-file", "inspect missing.bin", ["'missing.bin'", "No such file"]),
    ("inspect-directory", "inspect adir", ["adir", "is a directory"]),
    ("inspect-empty-file", "inspect empty.csv", ["empty.csv", "empty (0 bytes)"]),
    ("inspect-png-renamed", "inspect fake.csv --json", ["fake.csv", "not a text CSV"]),
    ("inspect-header-less-csv", "inspect noheader.csv", ["is not canonical", "no header row", "--mapping FILE"]),
    ("inspect-unknown-suffix", "inspect notpreset.toml", ["'.toml'", "expected one of"]),
    # demo: every check runs before the flight test is flown
    ("demo-spread-negative", "demo --spread -1 --no-report", ["--spread -1.0", "[0, 1)"]),
    ("demo-spread-nan", "demo --spread nan --no-report", ["--spread nan", "[0, 1)"]),
    ("demo-spread-too-large", "demo --spread 5 --no-report", ["--spread 5.0", "[0, 1)"]),
    ("demo-max-f-nan", "demo --max-f nan --no-report", ["--max-f nan", "F-statistic"]),
    ("demo-max-rise-nan", "demo --max-rise nan --no-report", ["--max-rise nan", "rise of J_ave"]),
    ("demo-report-and-no-report", "demo --no-report --report rdir", ["--report 'rdir'", "--no-report"]),
    ("demo-max-rise-without-reduce", "demo --no-reduce --max-rise 1 --no-report", ["--max-rise", "--no-reduce"]),
    # argparse: one line too, JSON with --json
    ("argparse-not-a-number-json", "scale R-50 --factor abc --json", ["--factor", "invalid float value: 'abc'"]),
    ("argparse-missing-option", "simulate r50-hover", ["required", "-o/--output"]),
    ("demo-report-is-a-file", "demo --report empty.csv", ["'empty.csv'", "expected a directory"]),
    # --- the second catalogue (docs/bad-inputs.md, rows 38-): outputs
    ("frequency-out-is-its-input", "frequency chirp.csv -o chirp.csv", ["'chirp.csv'", "is an input of this command"]),
    ("frequency-out-is-its-input-forced", "frequency chirp.csv -o ./chirp.csv --force",
     ["'chirp.csv'", "is an input", "with or without --force"]),
    ("identify-out-is-its-start", f"identify {R} -o roll.toml", ["'roll.toml'", "is an input of this command"]),
    ("simulate-out-exists", "simulate roll.toml --axis lat --manoeuvre doublet -o resp.csv",
     ["'resp.csv' exists", "--force"]),
    ("simulate-out-is-a-symlink", "simulate roll.toml --axis lat --manoeuvre doublet -o link.csv",
     ["'link.csv' is a symbolic link", "--force"]),
    ("report-index-exists", "report r50-hover -o oldrep", ["index.html' exists", "--force"]),
    # repeats
    ("frequency-same-file-twice", "frequency chirp.csv chirp.csv -o r.csv", ["'chirp.csv'", "the same file"]),
    ("frequency-same-content-twice", "frequency chirp.csv copy.csv -o r.csv",
     ["'copy.csv'", "byte for byte the same", "count twice"]),
    ("frequency-signal-twice", "frequency chirp.csv -o r.csv --signal p=IMU.GyrX --signal p=RATE.R",
     ["--signal 'p' is given twice"]),
    ("verify-record-too-short", "verify roll.toml tiny.csv", ["5 samples", "at least 20 samples"]),
    # tracebacks before
    ("model-parameters-from-itself", "model self.toml", ["'self.toml'", "leads back to itself"]),
    ("model-parameters-from-cycle", "model cyc_a.toml --json", ["leads back to itself", "cyc_a.toml"]),
    ("model-toml-too-deep", "model deep.toml", ["'deep.toml'", "too deeply"]),
    ("inspect-mapping-delimiter-empty", "inspect chirp.csv --mapping map_delim.toml", ["delimiter = ''"]),
    ("inspect-metadata-not-an-object", "inspect meta.csv --json", ["meta.csv", "expected a JSON object"]),
    ("scale-factor-overflows", "scale R-50 --factor 1e-308", ["--factor 1e-308", "overflows"]),
    ("scale-exponent-overflows", "scale R-50 --factor 2 --law rotor-speed --rotor-speed-exponent 1e6",
     ["--rotor-speed-exponent 1e+06", "overflows"]),
    ("frequency-n-omega-huge", "frequency chirp.csv -o r.csv --n-omega 100000000", ["--n-omega 100000000", "GiB"]),
    ("simulate-duration-huge", "simulate roll.toml --axis lat --manoeuvre doublet --duration 1e9 -o s.csv",
     ["--duration", "GiB"]),
    ("simulate-actuator-delay-huge", "simulate roll.toml --axis lat --manoeuvre doublet --actuator-delay 1e9 "
     "-o s.csv", ["actuator_delay=1000000000.0", "longer than 10 s"]),
    ("simulate-seed-negative", "simulate roll.toml --axis lat --manoeuvre doublet --seed -1 -o s.csv",
     ["seed=-1", "non-negative integer"]),
    ("agility-speed-overflows", "agility 'CMU R-50' --speed 1e308", ["--speed [1e+308]", "overflows"]),
    # messages that name the problem
    ("inspect-mapping-time-unit", "inspect chirp.csv --mapping map_deg.toml", ["'time' has unit 'deg'", "time unit"]),
    ("inspect-mapping-header-string", "inspect chirp.csv --mapping map_header.toml",
     ["header = 'false'", "true or false"]),
    ("inspect-mapping-column-bool", "inspect chirp.csv --mapping map_column.toml", ["column = True", "column name"]),
    ("inspect-mapping-scale-string", "inspect chirp.csv --mapping map_scale.toml", ["scale = 'abc'", "a number"]),
    ("inspect-two-time-columns", "inspect twotime.csv", ["twotime.csv", "'time' appears twice"]),
    # the command-line audit: nothing given is ignored, no write target found unwritable after the job
    ("identify-out-in-proc", f"identify {R} -o /proc/model.toml", ["'/proc/model.toml'",
                                                                   "cannot create a file in '/proc'"]),
    ("identify-report-in-proc", f"identify {R} --report /proc/rep", ["'/proc/rep'", "cannot create a file in"]),
    ("identify-band-for-an-unfitted-pair", f"identify {R} --pairs p/lat --band phi/lat=2:10 -o id.toml",
     ["--band 'phi/lat=2:10'", "not fitted", "--pairs fits p/lat"]),
    ("identify-band-twice", f"identify {R} --band p/lat=2:10 --band p/lat=3:12 -o id.toml",
     ["--band for pair p/lat is given twice", "'p/lat=2:10'", "'p/lat=3:12'"]),
    ("identify-fix-twice", f"identify {R} --fix Lb Lb=100 -o id.toml", ["--fix 'Lb' is given twice", "'Lb=100'"]),
    ("identify-free-twice", f"identify {R} --free Lb Lb -o id.toml", ["--free 'Lb' is given twice"]),
    ("identify-fix-empty-value", f"identify {R} --fix Lb= -o id.toml", ["'Lb='", "value ''", "not a number"]),
    ("identify-pairs-twice", f"identify {R} --pairs p/lat phi/lat p/lat -o id.toml",
     ["--pairs p/lat is given twice", "each pair once"]),
    ("identify-starts-without-plain-fit", f"identify {R} --starts 5 -o id.toml",
     ["--starts 5", "--plain-fit only", "draws its own starts"]),
    ("identify-band-all-with-responses", f"identify {R} --band-all 1 10 -o id.toml",
     ["--band-all", "with --responses", "--band OUT/IN=LO:HI"]),
    ("identify-max-evaluations-huge", f"identify {R} --max-evaluations 99999999999999999999 -o id.toml",
     ["--max-evaluations 99999999999999999999", "at most 1,000,000"]),
    ("identify-starts-huge", f"identify {R} --plain-fit --starts 1000000 -o id.toml",
     ["--starts 1000000", "from 1 to 1,000"]),
    ("identify-responses-nan", "identify --responses respnan.csv --start roll.toml --no-reduce -o id.toml",
     ["respnan.csv: data row", "pair p/lat", "H_real is 'nan'", "expected a finite number"]),
    ("tables-plot-in-proc", "tables --plot /proc/minirotor", ["'/proc/minirotor'", "cannot create a file in"]),
    ("scale-plot-in-proc", "scale R-50 --factor 2 --plot /proc/minirotor", ["'/proc/minirotor'", "cannot create"]),
    ("agility-plot-png-exists", "agility 'CMU R-50' --plot oldplot", ["'oldplot/turn_radius.png' exists", "--force"]),
    ("frequency-nan-row", "frequency nanrow.csv -o r.csv", ["nanrow.csv", "signal 'p' is not finite at row 7",
                                                             "value nan)"]),
    ("identify-bad-provenance", "identify --responses badprov.csv --start roll.toml --no-reduce -o id.toml",
     ["badprov.csv", "provenance", "not JSON"]),
]


@pytest.mark.parametrize(("argv", "words"), [pytest.param(a, w, id=i) for i, a, w in CASES])
def test_bad_input_exits_2_with_one_line_naming_the_value(work, monkeypatch, capsys, argv, words):
    for folder in ("/sys", "/proc"):
        if f" {folder}/" in f" {argv}" and not Path(folder).is_dir():
            pytest.skip(f"no {folder}: no read-only folder to write into")
    monkeypatch.chdir(work)
    before = {p.name for p in work.iterdir()}
    args = shlex.split(argv)
    code = main(args)
    out, err = capsys.readouterr()
    assert code == 2, err
    assert "Traceback" not in err
    verb = args[0]
    last = err.strip().splitlines()[-1]
    assert len(err.strip().splitlines()) == 1 or verb in ("identify", "frequency", "demo", "verify"), err
    assert last.startswith(f"minirotor {verb}: error: "), err
    for word in words:
        assert word in last, f"{word!r} not in {last!r}"
    if "--json" in args:
        doc = json.loads(out)
        assert doc["message"] and doc["error"]
    assert {p.name for p in work.iterdir()} == before, "a bad input left a file behind"


def test_quiet_silences_progress_and_progress_shows_without(work, monkeypatch, capsys):
    monkeypatch.chdir(work)
    argv = ["identify", *shlex.split(R), "-o", "quiet.toml"]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "fitting 8 free parameters (freed delays tau_lat)" in err and "wrote quiet.toml" in err  # 7 + the delay
    assert main([*argv, "--quiet", "--force"]) == 0  # the second run replaces quiet.toml: --force
    assert capsys.readouterr().err == ""
    sim = ["simulate", "roll.toml", "--axis", "lat", "--manoeuvre", "doublet", "--fs", "50", "-o", "q.csv"]
    assert main([*sim, "--quiet"]) == 0
    assert capsys.readouterr().err == ""
    assert main([*sim, "--force"]) == 0
    assert "wrote q.csv" in capsys.readouterr().err


def test_warnings_are_one_line_each(work):
    """A warning on the command line reads ``minirotor VERB: warning: Class: message``, no source line."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2] / "src")}
    argv = ["frequency", "chirp.csv", "-o", "w.csv", "--n-omega", "10", "--band", "0.3", "20", "--quiet"]
    run = subprocess.run([sys.executable, "-m", "minirotor", *argv], cwd=work, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    lines = run.stderr.strip().splitlines()
    assert lines, "a 60 s record gives a WindowWarning below 2 cycles of its longest window"
    assert all(line.startswith("minirotor frequency: warning: WindowWarning: ") for line in lines), run.stderr


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="no /proc: no folder where no file can be created")
def test_an_unwritable_target_is_refused_before_anything_is_read(work, monkeypatch, capsys):
    """``os.access`` says yes to root everywhere; the probe file says no in ``/proc`` before the job starts."""
    monkeypatch.chdir(work)
    for target in (["-o", "/proc/model.toml"], ["--report", "/proc/rep"]):
        assert main(["identify", *shlex.split(R), *target]) == 2
        err = capsys.readouterr().err
        # one line: no "read 1 frequency-response files", no "fitting ..." progress came before it
        assert err.count("\n") == 1 and "cannot create a file in '/proc'" in err, err


def test_a_csv_with_a_header_and_no_rows_gives_minirotor_s_error_only(work, monkeypatch, capsys):
    import warnings

    monkeypatch.chdir(work)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert main(["identify", "headeronly.csv", "--start", "roll.toml", "--plain-fit"]) == 2
    assert [str(w.message) for w in caught] == []  # numpy's "loadtxt: input contained no data" is not shown
    assert capsys.readouterr().err == "minirotor identify: error: headeronly.csv: no data rows\n"
