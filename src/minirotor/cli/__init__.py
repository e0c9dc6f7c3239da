"""The ``minirotor`` command line: one verb per job, ``--json`` on every verb.

Each verb lives in its own module ``minirotor.cli.<verb>`` that defines

* ``HELP``: a one-line description,
* ``add_arguments(parser)``: adds the verb's options to its ``argparse`` sub-parser,
* ``run(args) -> int``: does the job through the public API and returns the exit code.

Verbs are found by listing the modules of this package whose names do not start with ``_``, so a new
verb is a new file.  No algorithm lives here: only parsing, calling and formatting.
"""

from __future__ import annotations

import argparse
import importlib
import json
import pkgutil
import sys
from collections.abc import Sequence

from ..errors import MinirotorError

__all__ = ["main", "entry_point", "build_parser"]

EXIT_OK = 0
EXIT_FAILURE = 1  # the job ran but its result fails a guideline the user asked to enforce
EXIT_USAGE = 2  # bad input: a file, an option or a value that is not what was expected


def _verbs() -> list[str]:
    return sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with one sub-parser per verb module."""
    from .. import __version__

    parser = argparse.ArgumentParser(
        prog="minirotor",
        description="Flight dynamics of small-scale helicopters: identification, flying qualities, scaling.",
    )
    parser.add_argument("--version", action="version", version=f"minirotor {__version__}")
    sub = parser.add_subparsers(dest="verb", metavar="VERB")
    for name in _verbs():
        module = importlib.import_module(f"{__name__}.{name}")
        p = sub.add_parser(name, help=module.HELP, description=module.HELP)
        p.add_argument("--json", action="store_true", help="print machine-readable JSON on stdout")
        p.add_argument("--quiet", action="store_true", help="no progress output on stderr")
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``) and return the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits on --help and on usage errors
        return int(exc.code or 0)
    if args.verb is None:
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    try:
        return int(args._run(args))
    except (MinirotorError, ValueError, KeyError, FileNotFoundError, IsADirectoryError, PermissionError) as exc:
        message = str(exc) if not isinstance(exc, KeyError) or isinstance(exc, MinirotorError) else repr(exc)
        if getattr(args, "json", False):
            print(json.dumps({"error": type(exc).__name__, "message": message}))
        print(f"minirotor {args.verb}: error: {message}", file=sys.stderr)
        return EXIT_USAGE


def entry_point() -> None:
    """Console-script entry point."""
    sys.exit(main())
