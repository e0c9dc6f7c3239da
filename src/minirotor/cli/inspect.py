"""``minirotor inspect LOG``: what a flight log holds (messages, rates, durations, SystemID tests)."""

from __future__ import annotations

import argparse
import math

FIELDS_WIDTH = 60

HELP = "list the messages, rates, durations and SystemID tests of a PX4 .ulg or ArduPilot .bin log (or a CSV record)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the verb's options."""
    parser.add_argument("log", help="the flight log (.ulg or .bin)")
    parser.add_argument("--all-fields", action="store_true", help="list every field of every message")
    parser.add_argument("--mapping", metavar="FILE", default=None, help="TOML column mapping of a CSV record")


def _num(value: float, fmt: str) -> str:
    return "-" if value is None or not math.isfinite(value) else format(value, fmt)


def _fields(fields: tuple[str, ...], everything: bool) -> str:
    names = [f for f in fields if f not in ("TimeUS", "TimeMS", "timestamp")]
    text = ", ".join(names)
    return (
        text
        if everything or len(text) <= FIELDS_WIDTH
        else text[: FIELDS_WIDTH - 4].rsplit(",", 1)[0] + ", ..."
    )


def run(args: argparse.Namespace) -> int:
    """Describe the log on stdout (text, or JSON with --json)."""
    from ..errors import MinirotorError
    from ..flight.readers import describe_log
    from ._output import print_json, table
    from ._records import cli_hint

    try:
        summary = describe_log(args.log, mapping=args.mapping)
    except MinirotorError as exc:
        hinted = cli_hint(str(exc), mapping=args.mapping is not None)
        if hinted == str(exc):
            raise
        raise type(exc)(hinted) from exc
    if args.json:
        print_json(summary.to_dict())
        return 0
    origin = " since boot" if summary.format.startswith(("PX4", "ArduPilot")) else ""
    print(
        f"{summary.path}: {summary.format}, {_num(summary.duration, '.3f')} s "
        f"(t = {_num(summary.start, '.3f')} to {_num(summary.stop, '.3f')} s{origin})"
    )
    for key, value in summary.info.items():
        if key in ("firmware", "sys_name", "ver_hw", "ver_sw"):
            print(f"  {key}: {value}")
    rows = [
        (
            m.name,
            m.count,
            _num(m.rate_hz, ".4g"),
            _num(m.duration, ".3f"),
            m.gaps,
            _fields(m.fields, args.all_fields),
        )
        for m in summary.messages
    ]
    print(table(("message", "count", "rate [Hz]", "duration [s]", "gaps", "fields"), rows))
    if summary.dropouts:
        total = sum(d for _, d in summary.dropouts)
        print(f"logger dropouts: {len(summary.dropouts)} ({total * 1e3:.4g} ms in all)")
    if summary.segments:
        print(f"SystemID tests: {len(summary.segments)}")
        seg_rows = [
            (
                s.index,
                s.axis_name,
                _num(s.start, ".3f"),
                _num(s.duration, ".3f"),
                _num(s.rate_hz, ".4g"),
                _num(s.f_start_hz, ".3g"),
                _num(s.f_stop_hz, ".3g"),
                _num(s.magnitude, ".3g"),
            )
            for s in summary.segments
        ]
        print(
            table(
                (
                    "test",
                    "axis",
                    "start [s]",
                    "duration [s]",
                    "rate [Hz]",
                    "f start [Hz]",
                    "f stop [Hz]",
                    "magnitude",
                ),
                seg_rows,
            )
        )
    elif summary.format.startswith("ArduPilot"):
        print("SystemID tests: none (no SIDD messages)")
    for note in summary.notes[:10]:
        print(f"note: {note}")
    return 0
