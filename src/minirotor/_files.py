"""Every file minirotor writes goes through here: a temporary file in the target's folder, renamed into place.

:func:`open_atomic` writes to a temporary file next to the target, flushes and ``fsync``\\ s it, and
renames it over the target (``os.replace``, atomic on POSIX) only when the writer finished without an
exception.  A failed or interrupted write (an exception, ``KeyboardInterrupt``, a full disk, a
``ulimit -f`` size limit) removes the temporary file and leaves the previous target byte-identical.

The command line runs each verb inside :func:`output_transaction`, which adds a policy
(docs/bad-inputs.md, "Outputs"):

* a target that exists is refused unless ``force`` (``--force``);
* a target that is one of the command's input files is refused always, ``--force`` or not (compared by
  resolved path and by ``os.path.samefile``, so a hard link or a ``./`` spelling is caught too);
* every file the command reads is an input too: a file read through ``parameters_from``, a column
  mapping or a vehicle file announces itself with :func:`note_input`, and a planned target that turns
  out to be read is refused at that moment, before the job;
* a target that is a symbolic link is refused unless ``force``; with ``force`` the file the link
  points to is replaced and the link kept (a dangling link is written to its target's path when that
  folder exists);
* only regular files are ever created or replaced: a character or block device, a FIFO or a socket
  (also behind a symbolic link) is refused with or without ``force``;
* every file of the command is staged and renamed into place only when the whole command succeeded,
  so a command that fails at its fifth file leaves none of the first four, nor a folder it created
  (:func:`make_directory`);
* without ``force`` the final rename is an exclusive creation (``os.link`` of the temporary file to
  the target, which fails if the target exists), so of two commands writing one new target at once,
  exactly one succeeds and the other changes nothing.

Library calls outside a transaction write atomically and overwrite, like ``open(path, "w")``.
"""

from __future__ import annotations

import contextlib
import contextvars
import errno
import os
import stat
import tempfile
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from .errors import ArgumentError, MinirotorError

__all__ = [
    "OutputError",
    "open_atomic",
    "write_text",
    "write_bytes",
    "save_figure",
    "check_target",
    "output_transaction",
    "make_directory",
    "note_input",
    "check_regular_input",
    "file_kind",
    "safe_name",
    "unstaged",
]


class OutputError(MinirotorError, ValueError):
    """A write target is refused: it exists (without ``--force``), is an input, or is a symbolic link."""


@dataclass
class _Policy:
    force: bool
    inputs: tuple[Path, ...]
    staged: list[tuple[Path, Path]] = field(default_factory=list)
    reads: list[Path] = field(default_factory=list)  # files read during the command (note_input)
    planned: list[tuple[Path, str]] = field(default_factory=list)  # targets checked so far, with their labels
    created: list[Path] = field(default_factory=list)  # folders the command created (make_directory)


_POLICY: contextvars.ContextVar[_Policy | None] = contextvars.ContextVar("minirotor_output_policy", default=None)


def _same(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and os.path.samefile(a, b))
    except OSError:
        return False


def file_kind(path: str | Path, *, follow: bool = True) -> str | None:
    """``"a character device"``, ``"a block device"``, ``"a FIFO (named pipe)"`` or ``"a socket"``; else None.

    None for a regular file, a directory, a missing path (or a dangling link).  ``follow`` follows a
    symbolic link to what it points to.
    """
    try:
        mode = os.stat(path).st_mode if follow else os.lstat(path).st_mode
    except (OSError, ValueError):
        return None
    for test, name in ((stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return None


def check_regular_input(path: str | Path, what: str, error: type[MinirotorError] | None = None) -> None:
    """Refuse to read a device, FIFO or socket (reading a FIFO waits for a writer forever).

    ``what`` names the file in the message (``"FLIGHT"``, ``"model file"``); ``error`` is the class
    raised (default :class:`~minirotor.errors.ArgumentError`).
    """
    kind = file_kind(path)
    if kind is not None:
        raise (error or ArgumentError)(f"{what} {str(path)!r} is {kind}, not a regular file; expected a file "
                                       "(a device or pipe is never read: it may wait forever or never end)")


def note_input(path: str | Path, via: str = "") -> None:
    """Record that the running command reads ``path``: it is an input, never an output.

    A target already planned (checked by :func:`check_target`) that is this file is refused at once,
    before the job runs.  ``via`` says what the file is read as, for the message (``"a model file"``).
    Outside an :func:`output_transaction` nothing happens.
    """
    policy = _POLICY.get()
    if policy is None:
        return
    p = Path(path)
    if not os.path.isfile(p):
        return
    for target, label in policy.planned:
        if _same(target, p):
            how = f" (as {via})" if via else ""
            raise OutputError(f"{label} is an input of this command: {str(p)!r} is read by it{how}; refusing to "
                              "overwrite it (with or without --force); choose another output name")
    policy.reads.append(p)


def check_target(path: str | Path, option: str = "", *, force: bool | None = None,
                 inputs: Iterable[str | Path] | None = None) -> Path:
    """Refuse a target that is an input or not a regular file (always), exists or is a symbolic link
    (unless ``force``).

    ``force`` and ``inputs`` default to the running :func:`output_transaction`'s (its inputs and the
    files read so far, :func:`note_input`); outside one a target is refused only if it is one of
    ``inputs`` or a special file.  Returns the path the data will land in (the link's target for a
    forced symbolic link).
    """
    policy = _POLICY.get()
    if force is None:
        force = True if policy is None else policy.force
    given = tuple(Path(p) for p in inputs) if inputs is not None else (
        (*policy.inputs, *policy.reads) if policy else ())
    p = Path(path)
    label = f"{option} {str(p)!r}" if option else repr(str(p))
    for src in given:
        if _same(p, src):
            raise OutputError(f"{label} is an input of this command ({str(src)!r}); refusing to overwrite it "
                              "(with or without --force); choose another output name")
    landing = p
    if p.is_symlink():
        if not force:
            raise OutputError(f"{label} is a symbolic link to {os.readlink(p)!r}; refusing to write through it; "
                              "give --force to replace the file it points to")
        landing = Path(os.path.realpath(p))
    kind = file_kind(landing)
    if kind is not None:
        behind = f" (the symbolic link points to {str(landing)!r})" if landing != p else ""
        raise OutputError(f"{label} is {kind}{behind}; minirotor writes only regular files and never replaces a "
                          "device, pipe or socket (with or without --force); choose a file name")
    if landing.is_dir():
        raise OutputError(f"{label} is a directory; expected a file name")
    if p.exists() and not force and landing == p:
        raise OutputError(f"{label} exists; refusing to overwrite it; give --force to replace it")
    if policy is not None and not any(_same(landing, t) for t, _ in policy.planned):
        policy.planned.append((landing, label))
    return landing


@contextlib.contextmanager
def open_atomic(path: str | Path, mode: str = "w", *, encoding: str | None = "utf-8",
                newline: str | None = None) -> Iterator[IO[Any]]:
    """Open a temporary file for writing that replaces ``path`` when the ``with`` block succeeds.

    ``mode`` is ``"w"`` (text, ``encoding``, ``newline``) or ``"wb"``.  Inside an
    :func:`output_transaction` the target is checked (:func:`check_target`) and the rename waits
    for the end of the transaction.  An ``OSError`` without a file name (``File too large``, ``No space
    left on device``) is raised again naming the target.
    """
    if mode not in ("w", "wb"):
        raise ArgumentError(f"open_atomic mode {mode!r}; expected 'w' or 'wb'")
    target = check_target(path)
    policy = _POLICY.get()
    if policy is not None and any(_same(target, t) for _, t in policy.staged):
        raise OutputError(f"{str(path)!r} is written twice by this command; expected distinct output names")
    folder = target.parent if str(target.parent) else Path(".")
    try:  # the temporary name stays within NAME_MAX (255) for any valid target name
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name[:200]}.", suffix=".tmp", dir=folder)
    except OSError as exc:  # name the target, not the temporary file
        raise OSError(exc.errno, f"{exc.strerror} (cannot create a file in {str(folder)!r})", str(path)) from None
    tmp = Path(tmp_name)
    try:
        kwargs: dict[str, Any] = {} if mode == "wb" else {"encoding": encoding, "newline": newline}
        with os.fdopen(fd, mode, **kwargs) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        _keep_mode(target, tmp)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        if isinstance(exc, OSError) and exc.filename is None and exc.errno is not None:
            raise OSError(exc.errno, exc.strerror, str(path)) from exc
        raise
    if policy is not None:
        policy.staged.append((tmp, target))
    else:
        _commit(tmp, target, exclusive=False)


def _keep_mode(target: Path, tmp: Path) -> None:
    """The new file gets the old file's permission bits, or the umask's default for a new file."""
    try:
        mode = target.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    os.chmod(tmp, mode)


_NO_HARD_LINKS = (errno.EPERM, errno.EOPNOTSUPP, errno.ENOTSUP, errno.EXDEV, errno.EMLINK, errno.ENOSYS)


def _commit(tmp: Path, target: Path, *, exclusive: bool) -> None:
    """Rename ``tmp`` to ``target``; ``exclusive``: only if ``target`` does not exist, atomically.

    The exclusive rename is ``os.link`` (which fails if the target exists) then removing the temporary
    name; on a file system without hard links the name is reserved by ``O_CREAT | O_EXCL`` first.
    Raises :class:`OutputError` when another process created the target meanwhile (``tmp`` is kept:
    the caller deletes it).  A target that became a device or pipe meanwhile is never replaced.
    """
    kind = file_kind(target, follow=False)
    if kind is not None:
        raise OutputError(f"{str(target)!r} is {kind}; minirotor writes only regular files")
    if exclusive:
        try:
            os.link(tmp, target)
        except FileExistsError:
            raise _created_meanwhile(target) from None
        except OSError as exc:
            if exc.errno not in _NO_HARD_LINKS:
                raise
            try:
                os.close(os.open(target, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600))
            except FileExistsError:
                raise _created_meanwhile(target) from None
            os.replace(tmp, target)
        else:
            os.unlink(tmp)
    else:
        os.replace(tmp, target)
    with contextlib.suppress(OSError):  # make the rename itself durable
        dfd = os.open(target.parent if str(target.parent) else ".", os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)


def _created_meanwhile(target: Path) -> OutputError:
    return OutputError(f"{str(target)!r} was created by another process while this command ran; refusing to "
                       "overwrite it; give --force to replace it")


def make_directory(path: str | Path) -> Path:
    """``mkdir -p path``; inside an :func:`output_transaction` the folders it creates are removed again
    (when empty) if the command fails or is interrupted."""
    p = Path(path)
    missing = []
    for folder in (p, *p.parents):
        if folder.exists() or not str(folder) or str(folder) == ".":
            break
        missing.append(folder)
    policy = _POLICY.get()
    for folder in reversed(missing):
        try:
            folder.mkdir()
        except FileExistsError:  # made meanwhile by someone else: not ours
            continue
        if policy is not None:
            policy.created.append(folder)
    if not p.is_dir():
        raise OutputError(f"{str(p)!r} is not a directory; expected a folder for the output files")
    return p


def write_text(path: str | Path, text: str, *, encoding: str = "utf-8", newline: str | None = None) -> Path:
    """Write ``text`` to ``path`` atomically (:func:`open_atomic`); return the path."""
    with open_atomic(path, "w", encoding=encoding, newline=newline) as f:
        f.write(text)
    return Path(path)


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (:func:`open_atomic`); return the path."""
    with open_atomic(path, "wb") as f:
        f.write(data)
    return Path(path)


FIGURE_FORMATS = ("png", "pdf", "svg", "svgz", "eps", "ps", "jpg", "jpeg", "tif", "tiff", "webp")
"""Figure file suffixes :func:`save_figure` writes (matplotlib's formats; none means PNG)."""


def check_figure_name(path: str | Path, option: str) -> None:
    """Refuse, before any work, a figure name whose suffix is no figure format."""
    fmt = Path(path).suffix.lstrip(".").lower()
    if fmt and fmt not in FIGURE_FORMATS:
        raise ArgumentError(f"{option} {str(path)!r}: .{fmt} is no figure format; expected one of "
                            f"{', '.join('.' + f for f in FIGURE_FORMATS)}")


def save_figure(fig: Any, path: str | Path, **kwargs: Any) -> Path:
    """``fig.savefig`` into ``path`` atomically; the format comes from the suffix (default PNG)."""
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    with open_atomic(path, "wb") as f:
        fig.savefig(f, format=fmt, **kwargs)
    return path


@contextlib.contextmanager
def output_transaction(*, force: bool = False, inputs: Sequence[str | Path] = ()) -> Iterator[None]:
    """Stage every :func:`open_atomic` write of the block; rename them all into place at its end.

    An exception in the block (``KeyboardInterrupt`` included) deletes the staged files and leaves every
    target as it was, except ``BrokenPipeError``: the reader of stdout went away after the job was done,
    so its files are kept.
    """
    policy = _Policy(force, tuple(Path(p) for p in inputs if os.path.isfile(p)))
    token = _POLICY.set(policy)
    try:
        yield
    except BrokenPipeError:
        _finish(policy, commit=True)
        raise
    except BaseException:
        _finish(policy, commit=False)
        raise
    else:
        _finish(policy, commit=True)
    finally:
        _POLICY.reset(token)


def _finish(policy: _Policy, *, commit: bool) -> None:
    """Rename every staged file into place (exclusively without ``force``), or delete them all.

    A commit that fails part-way (a target created meanwhile by another process) removes the files it
    had created, deletes the rest of the staged files and raises: all or nothing.
    """
    staged, policy.staged = policy.staged, []
    done: list[Path] = []
    try:
        if commit:
            for tmp, target in staged:
                if any(_same(target, r) for r in policy.reads):
                    raise OutputError(f"{str(target)!r} is an input of this command (read by it); refusing to "
                                      "overwrite it (with or without --force); choose another output name")
                _commit(tmp, target, exclusive=not policy.force)
                done.append(target)
            commit_ok = True
        else:
            commit_ok = False
    except BaseException:
        if not policy.force:  # every done target was created by this command: take it back
            for target in done:
                with contextlib.suppress(OSError):
                    target.unlink()
        commit_ok = False
        raise
    finally:
        for tmp, _ in staged:
            with contextlib.suppress(OSError):
                tmp.unlink()
        if not commit_ok:
            for folder in reversed(policy.created):
                with contextlib.suppress(OSError):
                    folder.rmdir()  # only when empty: never a file of someone else


_UNSAFE = frozenset('/\\:*?"<>|')


def safe_name(name: str, *, max_length: int = 80) -> str:
    """A file-name part from a name read from a file: no path separators, no ``..``, no control characters.

    Letters, digits and ``-_.+=,[]()`` pass (unicode letters too); every other character becomes ``_``;
    leading dots are dropped so the result is never hidden, ``.`` or ``..``; the empty result is ``_``.
    """
    out = "".join(c if (c.isalnum() or c in "-_.+=,[]()") and c not in _UNSAFE and c.isprintable() else "_"
                  for c in str(name))
    out = out.lstrip(".")[:max_length]
    return out or "_"


@contextlib.contextmanager
def unstaged() -> Iterator[None]:
    """Writes in the block are renamed into place when each file is complete, even inside an
    :func:`output_transaction`: for a journal that must survive an interruption (the fleet table,
    rewritten after every finished entry).  Each write is still atomic; the target checks of the
    transaction are the caller's to make before the job."""
    token = _POLICY.set(None)
    try:
        yield
    finally:
        _POLICY.reset(token)
