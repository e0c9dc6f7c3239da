"""``minirotor identify``: frequency responses from flight records, then the DERIVID fit."""

from __future__ import annotations

import argparse
from typing import Any

from ..errors import ArgumentError

HELP = "identify model parameters from flight records or logs (CIFER-style frequency-domain fit)"

RECORDS_HELP = (
    "flight records: canonical CSV/Parquet (.csv, .parquet, .pq), PX4 ULog (.ulg) or ArduPilot DataFlash "
    "(.bin; one record per SystemID test, input lat/lon/ped/col by the test's axis)"
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``identify``."""
    parser.add_argument("records", nargs="+", metavar="FLIGHT",
                        help=f"{RECORDS_HELP}, or frequency-response CSV files with --responses")
    parser.add_argument("--start", required=True, metavar="NAME|FILE",
                        help="starting model: a preset name (e.g. r50-hover) or a preset/structure TOML file")
    parser.add_argument("--free", nargs="+", default=[], metavar="NAME", help="parameters to free")
    parser.add_argument("--fix", nargs="+", default=[], metavar="NAME[=VALUE]",
                        help="parameters to fix (at VALUE, in SI, if given)")
    parser.add_argument("--reduce", action=argparse.BooleanOptionalAction, default=True,
                        help="run the structure-reduction loop (default on)")
    parser.add_argument("--max-rise", type=float, default=None, metavar="DJ",
                        help="largest accepted rise of J_ave per removed parameter (default "
                             "minirotor.ident.reduction.J_AVE_RISE_MAX)")
    parser.add_argument("--responses", action="store_true",
                        help="the files are frequency-response CSV files (FrequencyResponse.to_csv)")
    add_log_arguments(parser)
    parser.add_argument("--band-all", nargs=2, type=float, metavar=("MIN", "MAX"), default=(0.3, 40.0),
                        help="band [rad/s] of the frequency-response estimate (default 0.3 40)")
    parser.add_argument("--inputs", nargs="+", default=None, metavar="NAME", help="inputs to fit (default all)")
    parser.add_argument("--outputs", nargs="+", default=None, metavar="NAME", help="outputs to fit (default all)")
    parser.add_argument("--band", action="append", default=[], metavar="OUT/IN=LO:HI",
                        help="fitted band of one pair [rad/s], e.g. p/lat=2:40 (repeatable)")
    parser.add_argument("--coherence-min", type=float, default=0.6, help="coherence threshold γ² (default 0.6)")
    parser.add_argument("--starts", type=int, default=1, help="number of starts (±30 %% perturbations)")
    parser.add_argument("--hessian", choices=["gauss-newton", "full", "residual-variance"], default="gauss-newton",
                        help="Hessian convention of the CR bounds (default gauss-newton, H = ½∂²J/∂θ²)")
    parser.add_argument("-o", "--output", metavar="model.toml", default=None,
                        help="write the identified model (preset TOML format)")
    parser.add_argument("--report", metavar="DIR", default=None, help="write an HTML report into DIR")


def _parse_band(text: str) -> tuple[tuple[str, str], tuple[float, float]]:
    try:
        pair, rng = text.split("=")
        out, inp = pair.split("/")
        lo, hi = (float(x) for x in rng.split(":"))
    except ValueError:
        raise ArgumentError(f"--band {text!r}: expected OUT/IN=LO:HI, e.g. p/lat=2:40") from None
    return (out.strip(), inp.strip()), (lo, hi)


def load_start(spec: str) -> Any:
    """A preset from its name or TOML file."""
    from pathlib import Path

    from ..model import Preset, load_preset

    path = Path(spec)
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise FileNotFoundError(f"start model file {spec!r} not found")
        return Preset.from_file(path)
    return load_preset(spec)


def apply_free_fix(parameters: Any, free: list[str], fix: list[str]) -> Any:
    """Free and fix parameters as the command line asks."""
    both = sorted(set(free) & {item.partition("=")[0] for item in fix})
    if both:
        raise ArgumentError(f"parameters {both} are given to both --free and --fix; expected one or the other")
    for item in fix:
        name, _, value = item.partition("=")
        if value:
            try:
                number = float(value)
            except ValueError:
                raise ArgumentError(
                    f"--fix {item!r}: value {value!r} is not a number; expected NAME=VALUE in SI"
                ) from None
            parameters = parameters.with_values(**{name: number})
        parameters = parameters.fix(name)
    for name in free:
        parameters = parameters.free(name)
    return parameters


def add_log_arguments(parser: argparse.ArgumentParser) -> None:
    """``--mapping`` (CSV) and ``--signal`` (logs), shared by frequency, identify and verify."""
    parser.add_argument("--mapping", metavar="FILE", default=None,
                        help="TOML column/unit mapping for non-canonical CSV files (e.g. header-less logs)")
    parser.add_argument("--signal", action="append", default=[], metavar="NAME=FIELD",
                        help="logs: read FIELD as signal NAME, added to the defaults (repeatable), e.g. "
                             "lat=RCOU.C1 or lat=actuator_controls_0.control[0]")


def read_records(paths: list[str], mapping: str | None, signals: list[str] | None = None) -> list[tuple[str, Any]]:
    """(file, record) pairs: every record of each file (a SystemID log gives one per test).

    ``mapping`` applies to the CSV tables among ``paths``, ``signals`` (``NAME=FIELD``) to the logs.
    """
    from ..flight.readers import log_format, read_flight_records

    named = {}
    for item in signals or []:
        name, sep, spec = item.partition("=")
        if not sep or not name.strip() or not spec.strip():
            raise ArgumentError(f"--signal {item!r}: expected NAME=FIELD, e.g. lat=RCOU.C1")
        named[name.strip()] = spec.strip()
    logs = {p for p in paths if log_format(p) in ("ulog", "dataflash")}
    if mapping is not None and logs == set(paths):
        raise ArgumentError(f"--mapping applies to CSV tables, not to the logs {sorted(logs)}; use --signal NAME=FIELD")
    out = []
    for p in paths:
        if p in logs:
            records = read_flight_records(p, **({"signals": named} if named else {}))
        elif named:
            raise ArgumentError(f"--signal applies to .ulg and .bin logs, not to {p}; use --mapping for tables")
        else:
            records = read_flight_records(p, mapping=mapping)
        out.extend((p, r) for r in records)
    return out


def record_label(path: str, record: Any, several: bool) -> str:
    """The file's name, with the record's when the file holds several (SystemID tests)."""
    from pathlib import Path

    return f"{Path(path).name}:{record.name}" if several else Path(path).name


def _rise(args: argparse.Namespace) -> dict[str, float]:
    return {} if args.max_rise is None else {"j_ave_rise_max": args.max_rise}


def run(args: argparse.Namespace) -> int:
    """Estimate frequency responses, fit, reduce, write the model and report."""
    from ..ident.fit import FitOptions, fit_parameters
    from ..ident.reduction import reduce_structure
    from ._output import Progress, check_output, print_json

    check_output(args.output, "-o")
    check_output(args.report, "--report", directory=True)
    if args.output is not None and not args.output.lower().endswith(".toml"):
        raise ArgumentError(f"-o {args.output!r}: the identified model is a preset TOML file; expected a .toml name")
    if not args.reduce and args.max_rise is not None:
        raise ArgumentError("--max-rise sets the structure-reduction loop, which --no-reduce switches off")
    if args.responses and (args.mapping is not None or args.signal):
        raise ArgumentError("--mapping and --signal read flight records; with --responses the files are "
                         "frequency-response CSV files")
    progress = Progress(args.quiet)
    preset = load_start(args.start)
    structure = preset.structure
    start = apply_free_fix(preset.parameters, args.free, args.fix)
    bands = dict(_parse_band(b) for b in args.band)
    if args.responses:
        from ..ident.response import FrequencyResponse

        responses = [FrequencyResponse.from_csv(p) for p in args.records]
        progress(f"read {len(responses)} frequency-response files")
    else:
        from ..flight.readers import group_records
        from ..ident.frespid import estimate_frequency_responses

        records = [r for _, r in read_records(args.records, args.mapping, args.signal)]
        groups = group_records(records, args.inputs or structure.inputs, args.outputs or structure.outputs,
                               source=", ".join(args.records))
        responses = []
        for inputs, outputs, group in groups:
            progress(f"estimating frequency responses of {list(outputs)} to {list(inputs)} from {len(group)} records")
            responses.append(estimate_frequency_responses(group, inputs, outputs, band=tuple(args.band_all)))
        used = {id(r) for *_, group in groups for r in group}
        unused = [r.name for r in records if id(r) not in used]
        if unused:
            progress(f"left out {', '.join(unused)}: none of the model's inputs with one of its outputs")
    options = FitOptions(coherence_min=args.coherence_min, bands=bands, n_starts=args.starts,
                         convention=args.hessian)
    sel_out = args.outputs or structure.outputs
    sel_in = args.inputs or structure.inputs
    responses = [r.select([y for y in r.outputs if y in sel_out], [u for u in r.inputs if u in sel_in])
                 for r in responses]
    progress(f"fitting {len(start.free_names)} free parameters")
    fit = fit_parameters(structure, responses, start, options=options, warn=False)
    progress(f"converged: J_ave = {fit.average_cost:.4g} ({fit.n_evaluations} evaluations, {fit.elapsed:.2f} s)")
    if args.reduce:
        fit = reduce_structure(fit, progress=progress, warn=False, **_rise(args))
        progress(f"reduced: J_ave = {fit.average_cost:.4g}, {len(fit.accuracy.names)} free parameters")
    if args.output:
        identified = fit.to_preset(name=f"{preset.name}-identified")
        # keep the start preset's physical data (thrust, inertias, ...) beside the identified values
        preset.with_parameters(identified.parameters, name=identified.name, notes=identified.notes).write(args.output)
        progress(f"wrote {args.output}")
    if args.report:
        from ..report.html import write_identification_report

        path = write_identification_report(args.report, fit)
        progress(f"wrote {path}")
    if args.json:
        print_json(fit.as_dict())
    else:
        print(fit.summary().as_text())
    return 0
