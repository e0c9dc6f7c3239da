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
import warnings
from collections.abc import Callable, Sequence
from typing import NoReturn

from ..errors import MinirotorError

__all__ = ["main", "entry_point", "build_parser"]

EXIT_OK = 0
EXIT_FAILURE = 1  # the job ran but its result fails a guideline the user asked to enforce
EXIT_USAGE = 2  # bad input: a file, an option or a value that is not what was expected
EXIT_INTERNAL = 3  # a bug in minirotor: an exception that is not a MinirotorError nor a bad path


class _UsageError(Exception):
    """An option argparse refuses (unknown choice, not a number, missing): raised instead of exiting."""

    def __init__(self, prog: str, message: str) -> None:
        super().__init__(message)
        self.prog = prog


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise _UsageError(self.prog, message)


def _verbs() -> list[str]:
    return sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with one sub-parser per verb module."""
    from .._version import __version__

    parser = _Parser(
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
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits on --help and --version
        return int(exc.code or 0)
    except _UsageError as exc:  # one line, and still JSON with --json
        if "--json" in argv:
            print(json.dumps({"error": "UsageError", "message": str(exc)}))
        print(f"{exc.prog}: error: {exc} (see {exc.prog} --help)", file=sys.stderr)
        return EXIT_USAGE
    if args.verb is None:
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    formatwarning = warnings.formatwarning
    warnings.formatwarning = _warning_format(args.verb)
    try:
        return _run_verb(args)
    finally:
        warnings.formatwarning = formatwarning


def _run_verb(args: argparse.Namespace) -> int:
    """Run the verb; its errors become one line on stderr (and a JSON object with ``--json``).

    Bad input is a :class:`~minirotor.errors.MinirotorError` (every error minirotor raises on purpose)
    or an ``OSError`` of a path the user gave: exit 2.  Anything else is a bug in minirotor, not the
    user's fault: exit 3 with a request to report it.
    """
    try:
        return int(args._run(args))
    except (MinirotorError, OSError) as exc:
        return _error(args, exc, _message(exc), EXIT_USAGE)
    except Exception as exc:  # anything else is a bug: shown as what it is, an internal error
        message = (f"internal error: {type(exc).__name__}: {_message(exc)}; please report it with the "
                   "command line")
        return _error(args, exc, message, EXIT_INTERNAL)


def _error(args: argparse.Namespace, exc: BaseException, message: str, code: int) -> int:
    if getattr(args, "json", False):
        print(json.dumps({"error": type(exc).__name__, "message": message}))
    print(f"minirotor {args.verb}: error: {message}", file=sys.stderr)
    return code


def _message(exc: BaseException) -> str:
    """One line naming the value: ``OSError`` as ``'path': reason``, ``KeyError`` with its key quoted."""
    if isinstance(exc, OSError) and not isinstance(exc, MinirotorError) and exc.filename is not None:
        reason = exc.strerror or str(exc)
        if isinstance(exc, FileExistsError):
            reason += " (expected a directory, or a path to create one)"
        elif isinstance(exc, NotADirectoryError):
            reason += " (a parent of the path is a file)"
        return f"{str(exc.filename)!r}: {reason}"
    if isinstance(exc, KeyError) and not isinstance(exc, MinirotorError):
        return repr(exc)
    return " ".join(str(exc).splitlines())


def _warning_format(verb: str) -> Callable[..., str]:
    """``warnings.formatwarning`` of the verbs: one line ``minirotor VERB: warning: Class: message``."""
    def format_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                       line: str | None = None) -> str:
        return f"minirotor {verb}: warning: {category.__name__}: {message}\n"

    return format_warning


def entry_point() -> None:
    """Console-script entry point."""
    sys.exit(main())
