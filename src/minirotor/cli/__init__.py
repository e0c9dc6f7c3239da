"""The ``minirotor`` command line: one verb per job, ``--json`` on every verb.

Each verb lives in its own module ``minirotor.cli.<verb>`` that defines

* ``HELP``: a one-line description,
* ``add_arguments(parser)``: adds the verb's options to its ``argparse`` sub-parser,
* ``run(args) -> int``: does the job through the public API and returns the exit code.

Verbs are found by listing the modules of this package whose names do not start with ``_``, so a new
verb is a new file.  No algorithm lives here: only parsing, calling and formatting.

Every verb gets the same rules without asking: an option that takes a value is given at most once and
the options typed are recorded (:mod:`minirotor.cli._options`: ``refuse_unused`` refuses one the verb
will not use); every file named on the command line must be a regular file (a FIFO or a device is
refused before anything runs); the verb runs in an output transaction (:mod:`minirotor._files`) that
SIGINT, SIGTERM and SIGHUP roll back; stdout is flushed inside it, so a closed or full stdout is an
error (exit 2) and changes no file.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import json
import os
import pkgutil
import signal
import sys
import warnings
from collections.abc import Callable, Iterator, Sequence
from typing import NoReturn

from .._files import file_kind, output_transaction
from ..errors import ArgumentError, MinirotorError
from ._options import enforce_rules

__all__ = ["main", "entry_point", "build_parser"]

EXIT_OK = 0
EXIT_FAILURE = 1  # the job ran but its result fails a guideline the user asked to enforce
EXIT_USAGE = 2  # bad input: a file, an option or a value that is not what was expected
EXIT_INTERNAL = 3  # a bug in minirotor: an exception that is not a MinirotorError nor a bad path
EXIT_INTERRUPTED = 130  # SIGINT (Ctrl-C): 128 + 2, as a shell reports it
EXIT_BROKEN_PIPE = 141  # the reader of stdout went away: 128 + SIGPIPE, as a shell reports it

OUTPUT_OPTIONS = ("output", "plot", "report", "covariance_output")
"""``argparse`` destinations of the write targets; a verb with any of them gets ``--force``."""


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
        p = sub.add_parser(name.replace("_", "-"), help=module.HELP, description=module.HELP)  # fit_tf: fit-tf
        p.add_argument("--json", action="store_true", help="print machine-readable JSON on stdout")
        p.add_argument("--quiet", action="store_true", help="no progress output on stderr")
        module.add_arguments(p)
        if {a.dest for a in p._actions} & set(OUTPUT_OPTIONS):
            p.add_argument("--force", action="store_true",
                           help="replace existing output files (an input file is never overwritten)")
        if "signal" in {a.dest for a in p._actions}:  # the verbs that resample logs
            p.add_argument("--fill-gaps", action="store_true",
                           help="interpolate across gaps longer than 25 samples (refused by default)")
        enforce_rules(p)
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
    stdout = sys.stdout
    if stdout is None:  # started with stdout closed (`>&-`): any print is an error, not a silent no-op
        _reserve_descriptor_1()
        sys.stdout = _ClosedStdout()
    elif stdout is sys.__stdout__:  # a real stream (not a test's capture): its errors name stdout
        sys.stdout = _GuardedStdout(stdout)
    try:
        with _terminations():
            return _run_verb(args)
    finally:
        warnings.formatwarning = formatwarning
        if isinstance(sys.stdout, _ClosedStdout | _GuardedStdout):
            sys.stdout = stdout


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived: raised in the main thread so the output transaction rolls back."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _raise_terminated(signum: int, frame: object) -> None:
    raise Terminated(signum)


@contextlib.contextmanager
def _terminations() -> Iterator[None]:
    """SIGTERM and SIGHUP raise :class:`Terminated` while the verb runs (main thread only)."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    names = [n for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n)]
    saved = {n: signal.signal(getattr(signal, n), _raise_terminated) for n in names}
    try:
        yield
    finally:
        for n, handler in saved.items():
            signal.signal(getattr(signal, n), handler)


def _reserve_descriptor_1() -> None:
    """Open /dev/null on a closed descriptor 1, so no file the verb opens gets it (and stray C output)."""
    try:
        os.fstat(1)
    except OSError:
        fd = os.open(os.devnull, os.O_WRONLY)
        if fd != 1:
            os.dup2(fd, 1)
            os.close(fd)


class _GuardedStdout:
    """The real stdout, whose write and flush errors (a full disk, ``EIO``) are raised naming ``<stdout>``."""

    def __init__(self, stream: object) -> None:
        self._stream = stream

    def _guard(self, call: Callable[..., object], *a: object) -> object:
        try:
            return call(*a)
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise OSError(exc.errno, f"{exc.strerror}: the output could not be written to standard output",
                          "<stdout>") from None

    def write(self, text: str) -> object:
        return self._guard(self._stream.write, text)  # type: ignore[attr-defined]

    def flush(self) -> object:
        return self._guard(self._stream.flush)  # type: ignore[attr-defined]

    def __getattr__(self, name: str) -> object:
        return getattr(self._stream, name)


class _ClosedStdout:
    """``sys.stdout`` when file descriptor 1 was closed: writing raises ``OSError(EBADF)`` naming stdout."""

    def write(self, text: str) -> int:
        import errno

        raise OSError(errno.EBADF, "standard output is closed (the command was started with >&-)", "<stdout>")

    def flush(self) -> None:
        pass

    def isatty(self) -> bool:
        return False

    def fileno(self) -> int:
        raise ValueError("standard output is closed")


MAX_FLIGHT_FILES = 200
"""Most FLIGHT files of one command (1,000 took 5 GB and more than a minute before the first message)."""

RESOURCE_ERRORS = (RecursionError, MemoryError, OverflowError)
"""Raised by the input's size or depth (a TOML nested 200,000 deep, a factor of 1e-308): bad input, exit 2."""


def _run_verb(args: argparse.Namespace) -> int:
    """Run the verb in an output transaction; its errors become one line on stderr (JSON with ``--json``).

    Bad input is a :class:`~minirotor.errors.MinirotorError` (every error minirotor raises on purpose),
    an ``OSError`` of a path the user gave, or a resource error the input's size caused: exit 2.
    Ctrl-C exits 130 and a closed stdout 141, changing no file.  Anything else is a bug in minirotor,
    not the user's fault: exit 3 with a request to report it.
    """
    try:
        _check_repeats(args)
        _check_regular_inputs(args)
        from .._threads import one_blas_thread  # every verb: one BLAS thread (minirotor._threads says why)

        with output_transaction(force=getattr(args, "force", False), inputs=_input_files(args)), _gaps(args), \
                one_blas_thread():
            code = int(args._run(args))
            _flush_stdout()  # inside the transaction: output that cannot be delivered changes no file
            return code
    except BrokenPipeError:
        return _broken_pipe()
    except (MinirotorError, OSError, *RESOURCE_ERRORS) as exc:
        if isinstance(exc, OSError) and exc.filename == "<stdout>":
            _silence_stdout()
        return _error(args, exc, _message(exc), EXIT_USAGE)
    except KeyboardInterrupt:
        print(f"minirotor {args.verb}: interrupted; no output file was changed", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Terminated as exc:
        name = signal.Signals(exc.signum).name
        print(f"minirotor {args.verb}: terminated by {name}; no output file was changed", file=sys.stderr)
        return 128 + exc.signum
    except Exception as exc:  # anything else is a bug: shown as what it is, an internal error
        message = (f"internal error: {type(exc).__name__}: {_message(exc)}; please report it with the "
                   "command line")
        return _error(args, exc, message, EXIT_INTERNAL)


def _error(args: argparse.Namespace, exc: BaseException, message: str, code: int) -> int:
    try:
        if getattr(args, "json", False) and not (isinstance(exc, OSError) and exc.filename == "<stdout>"):
            print(json.dumps({"error": type(exc).__name__, "message": message}), flush=True)
    except BrokenPipeError:
        return _broken_pipe()
    except OSError:  # stdout itself fails (full, closed): the message still goes to stderr
        _silence_stdout()
    print(f"minirotor {args.verb}: error: {message}", file=sys.stderr)
    return code


def _flush_stdout() -> None:
    """Flush stdout; a failure (``/dev/full``, a closed descriptor) is raised naming ``<stdout>``."""
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as exc:
        if exc.filename == "<stdout>":
            raise
        raise OSError(exc.errno, f"{exc.strerror}: the output could not be written to standard output",
                      "<stdout>") from None


def _silence_stdout() -> None:
    """After a failed write to stdout: drop what is buffered and point descriptor 1 at /dev/null, so the
    interpreter's final flush is quiet (no "Exception ignored" lines)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.close(devnull)
    except OSError:
        pass
    with contextlib.suppress(Exception):
        sys.stdout.flush()  # the buffer now drains into /dev/null


def _check_regular_inputs(args: argparse.Namespace) -> None:
    """Refuse up front a FIFO, device or socket named as an input: reading one may wait forever."""
    for dest, value in vars(args).items():
        if dest.startswith("_") or dest in OUTPUT_OPTIONS:
            continue
        for v in value if isinstance(value, list | tuple) else (value,):
            if isinstance(v, str) and v and (kind := file_kind(v)) is not None:
                option = "FLIGHT" if dest == "records" else f"--{dest.replace('_', '-')}" if dest not in (
                    "model", "vehicle") else dest.upper()
                raise ArgumentError(f"{option} {v!r} is {kind}, not a regular file; expected a file (a device "
                                    "or pipe is never read: it may wait forever or never end)")


def _check_repeats(args: argparse.Namespace) -> None:
    """Refuse a ``--signal NAME`` given twice, and a FLIGHT file given twice (same file or same bytes).

    A record counted twice would weigh twice as independent data (a smaller J_ave, another verdict);
    the last of two ``--signal`` options would otherwise win silently.
    """
    names: dict[str, str] = {}
    for item in getattr(args, "signal", None) or []:
        name = item.partition("=")[0].strip()
        if name in names:
            raise ArgumentError(f"--signal {name!r} is given twice ({names[name]!r} and {item!r}); expected one field "
                             "per signal")
        names[name] = item
    records = [r for r in getattr(args, "records", None) or [] if isinstance(r, str)]
    if len(records) > MAX_FLIGHT_FILES:
        raise ArgumentError(f"{len(records):,} FLIGHT files; expected at most {MAX_FLIGHT_FILES} (a flight test is "
                            "tens of records, and every record is held in memory); join or select them first")
    seen: dict[tuple[int, str], str] = {}
    sizes = [_size(path) for path in records]
    for path, size in zip(records, sizes, strict=True):
        if size is None or sizes.count(size) == 1:
            continue  # missing (the reader names it), or no other file of its size: not a repeat, not hashed
        digest = _content_key(path)
        if digest is None:
            continue  # a missing file or a directory: the reader names it
        if digest in seen:
            same = "the same file as" if _same_file(path, seen[digest]) else "byte for byte the same as"
            raise ArgumentError(f"FLIGHT {path!r} is {same} {seen[digest]!r}: one record would count twice as "
                             "independent data; give each record once")
        seen[digest] = path


def _size(path: str) -> int | None:
    """Size of a regular file, None when it is not one (a repeat has the size of the file it repeats)."""
    import os

    try:
        return os.path.getsize(path) if os.path.isfile(path) else None
    except OSError:
        return None


def _content_key(path: str) -> tuple[int, str] | None:
    """(size, SHA-256) of a file, read in blocks; None when it is not a readable file."""
    import hashlib
    import os

    try:
        if not os.path.isfile(path):
            return None
        h = hashlib.sha256()
        with open(path, "rb") as f:
            while block := f.read(1 << 20):
                h.update(block)
        return os.path.getsize(path), h.hexdigest()
    except OSError:
        return None


def _same_file(a: str, b: str) -> bool:
    import os

    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _gaps(args: argparse.Namespace) -> contextlib.AbstractContextManager[None]:
    """``--fill-gaps``: the readers interpolate across every gap (:func:`minirotor.flight.resample.gap_policy`)."""
    if not getattr(args, "fill_gaps", False):
        return contextlib.nullcontext()
    from ..flight.resample import gap_policy

    return gap_policy("fill")


def _input_files(args: argparse.Namespace) -> list[str]:
    """Every option value of ``args`` naming an existing file, but the write targets: the command's inputs."""
    import os

    found: list[str] = []
    for dest, value in vars(args).items():
        if dest.startswith("_") or dest in OUTPUT_OPTIONS:
            continue
        for v in value if isinstance(value, list | tuple) else (value,):
            if isinstance(v, str) and v and os.path.isfile(v):
                found.append(v)
    return found


def _broken_pipe() -> int:
    """stdout was closed by its reader (``| head``): stop quietly, without Python's message at exit."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # stdout is not a real file (captured in tests)
        pass
    return EXIT_BROKEN_PIPE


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
    if isinstance(exc, RecursionError):
        return f"RecursionError: an input nests or refers to itself too deeply ({exc})"
    if isinstance(exc, MemoryError):
        return f"MemoryError: the job needs more memory than there is{': ' + str(exc) if str(exc) else ''}"
    if isinstance(exc, OverflowError):
        return f"OverflowError: a value is out of the floating-point range ({exc})"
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
