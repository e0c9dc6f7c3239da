"""Flight-record and start-model helpers shared by ``identify``, ``frequency``, ``verify`` and ``demo``."""

from __future__ import annotations

import argparse
from typing import Any

from ..errors import ArgumentError

RECORDS_HELP = (
    "flight records: canonical CSV/Parquet (.csv, .parquet, .pq), PX4 ULog (.ulg) or ArduPilot DataFlash "
    "(.bin; one record per SystemID test, input lat/lon/ped/col by the test's axis)"
)


def parse_pair(text: str, option: str = "--pairs") -> tuple[str, str]:
    """``OUT/IN`` -> (output, input)."""
    out, sep, inp = text.partition("/")
    if not sep or not out.strip() or not inp.strip() or "/" in inp:
        raise ArgumentError(f"{option} {text!r}: expected OUT/IN, e.g. p/lat")
    return out.strip(), inp.strip()


def parse_band(text: str) -> tuple[tuple[str, str], tuple[float, float]]:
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
