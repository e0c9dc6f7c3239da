"""``minirotor fleet``: many vehicles and flights identified in one run (minirotor.fleets), one table, what changed.

The verb only parses, checks the targets and prints: the work is :func:`minirotor.fleets.fleet`.
"""

from __future__ import annotations

import argparse

from ..errors import ArgumentError
from ._design_chapter import add_design_arguments, check_design_arguments

HELP = "identify a fleet of flight tests (a manifest, or one entry per log) into one table; --report shows changes"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``fleet``."""
    parser.add_argument("inputs", nargs="+", metavar="MANIFEST|LOG",
                        help="a manifest (.toml with [[entry]] tables, or .csv with columns vehicle, flight, files), "
                             "or log files (one entry each: vehicle = folder name, flight = file stem)")
    parser.add_argument("-o", "--output", required=True, metavar="fleet.parquet",
                        help="the table (.parquet or .csv); an existing fleet table is extended: unchanged entries "
                             "keep their rows (--force recomputes every entry)")
    parser.add_argument("--start", default=None, metavar="NAME|FILE",
                        help="start model of every entry that names none (required for plain log files)")
    parser.add_argument("--mapping", default=None, metavar="FILE", help="column mapping of plain CSV log files")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="run on N local worker processes (a Dask LocalCluster; a process pool without Dask)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on a running Dask scheduler, e.g. tcp://10.0.0.5:8786 (docs/fleet.md)")
    parser.add_argument("--report", metavar="DIR", default=None,
                        help="write an HTML page of the estimates and what changed into DIR")
    add_design_arguments(parser, "also design each entry's rate and attitude gains for this firmware (the design "
                                 "verb's --target; a manifest entry's own design = ... wins); needs --mixer-gain")
    parser.add_argument("--design-spec", default=None, metavar="spec.toml",
                        help="with --design: the design's constraints (as the design verb's --spec)")


def _is_manifest(path: str) -> bool:
    from pathlib import Path

    if Path(path).suffix.lower() == ".toml":
        return True
    if Path(path).suffix.lower() != ".csv" or not Path(path).is_file():
        return False
    with open(path, encoding="utf-8", errors="replace") as f:
        header = f.readline().lower()
    return "vehicle" in header and "files" in header


def _check_table_target(args: argparse.Namespace, inputs: list[str]) -> bool:
    """Refuse a table target that is an input, a special file or a file that is not a fleet table."""
    from pathlib import Path

    from .._files import check_target
    from ..fleets import read_table
    from ._output import check_output

    out = Path(args.output)
    if out.suffix.lower() not in (".parquet", ".csv"):
        raise ArgumentError(f"-o {args.output!r}: expected a .parquet or .csv table name")
    check_target(out, "-o", force=True, inputs=inputs)  # an input is refused first, --force or not
    resume = False
    if out.exists() and not out.is_symlink():
        if not out.is_file():
            raise ArgumentError(f"-o {args.output!r} is not a regular file; expected a fleet table name")
        read_table(out)  # refuses a file that is not a fleet table
        resume = True
    check_target(out, "-o", force=args.force or resume, inputs=inputs)
    if not resume:
        check_output(args.output, "-o")
    return resume


def run(args: argparse.Namespace) -> int:
    """Run the fleet, write the table (and report), print a summary."""
    from .._files import unstaged
    from ..fleets import changes, fleet, load_entries, read_table
    from ._output import Progress, check_output, print_json, table

    progress = Progress(args.quiet)
    manifests = [p for p in args.inputs if _is_manifest(p)]
    if manifests and len(args.inputs) > 1:
        raise ArgumentError(f"{manifests[0]!r} is a manifest; give one manifest alone, or log files")
    if args.design is None and args.design_spec is not None:
        raise ArgumentError("--design-spec belongs to a design; give --design TARGET --mixer-gain K too")
    check_design_arguments(args)
    from pathlib import Path

    if args.design_spec is not None:
        from ..fleets.manifest import _check_spec

        _check_spec("--design-spec", args.design_spec)
    spec_path = None if args.design_spec is None else str(Path(args.design_spec).resolve())
    options = {"design": args.design, "mixer_gain": args.mixer_gain, "design_spec": spec_path}
    entries = load_entries(manifests[0] if manifests else None, [] if manifests else args.inputs,
                           start=args.start, mapping=args.mapping, options=options)
    inputs = [*args.inputs, *(f for e in entries for f in (*e.files, *([e.mapping] if e.mapping else []),
                                                         *([e.design_spec] if e.design_spec else [])))]
    resume = _check_table_target(args, inputs)
    check_output(args.report, "--report", directory=True)
    if args.workers is not None and not 1 <= args.workers <= 256:
        raise ArgumentError(f"--workers {args.workers}: expected 1 to 256 worker processes")
    progress(f"{len(entries)} entries" + (f"; extending {args.output}" if resume and not args.force else ""))
    try:
        frame = fleet(manifests[0] if manifests else None, [] if manifests else args.inputs, start=args.start,
                      mapping=args.mapping, output=args.output, workers=args.workers, scheduler=args.scheduler,
                      force=args.force, design=args.design, mixer_gain=args.mixer_gain,
                      design_spec=args.design_spec, progress=progress)
    except KeyboardInterrupt:  # said here, not by the command line's "no output file was changed": the table was
        import sys

        from . import EXIT_INTERRUPTED

        print(f"minirotor fleet: interrupted; every finished entry is in {args.output}: run the same command again "
              "to go on", file=sys.stderr)
        return EXIT_INTERRUPTED
    rows = read_table(args.output)
    found = changes(rows)
    if args.report:
        from ..report.fleet import write_fleet_report

        with unstaged():
            path = write_fleet_report(args.report, rows, found)
        progress(f"wrote {path}")
    failed = [r for r in rows if r["status"] != "ok"]
    untrusted = [r for r in rows if r["status"] == "ok" and not r["trustworthy"]]
    if args.json:
        print_json({"output": args.output, "entries": len(rows), "failed": len(failed),
                    "not_trustworthy": len(untrusted), "changes": [c.to_dict() for c in found],
                    "rows": frame.to_dict(orient="records")})
        return 0
    print(f"{len(rows)} entries in {args.output}: {len(rows) - len(failed) - len(untrusted)} trustworthy, "
          f"{len(untrusted)} NOT TRUSTWORTHY, {len(failed)} failed")
    print(table(("vehicle", "flight", "status", "J_ave", "verdict"),
                [(r["vehicle"], r["flight"], r["status"], "" if r.get("j_ave") is None else f"{r['j_ave']:.4g}",
                  (r.get("headline") or r.get("error") or "")[:90]) for r in rows]))
    designed = [r for r in rows if r.get("design")]
    if designed:
        count = {s: sum(r.get("design_status") == s for r in designed) for s in ("feasible", "infeasible", "failed")}
        print(f"designs ({designed[0]['design']}): {count['feasible']} feasible, {count['infeasible']} infeasible "
              f"(constraints not met: no gains to load), {count['failed']} not designed; gain.*, margin.*, robust.* "
              f"columns of {args.output}")
    if found:
        print(f"\n{len(found)} estimates differ by more than their combined ±2 calibrated bounds:")
        print(table(("vehicle", "flight", "parameter", "against", "value", "reference", "x bounds"),
                    [(c.vehicle, c.flight, c.parameter, c.against, f"{c.value:.4g}", f"{c.reference:.4g}",
                      f"{c.margin:.2f}") for c in found]))
    else:
        print("\nno estimate differs from its previous flight or the fleet by more than the combined bounds")
    return 0
