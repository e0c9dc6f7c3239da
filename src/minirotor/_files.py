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
* a target that is a symbolic link is refused unless ``force``; with ``force`` the file the link
  points to is replaced and the link kept (a dangling link is written to its target's path when that
  folder exists);
* every file of the command is staged and renamed into place only when the whole command succeeded,
  so a command that fails at its fifth file leaves none of the first four.

Library calls outside a transaction write atomically and overwrite, like ``open(path, "w")``.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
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


_POLICY: contextvars.ContextVar[_Policy | None] = contextvars.ContextVar("minirotor_output_policy", default=None)


def _same(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and os.path.samefile(a, b))
    except OSError:
        return False


def check_target(path: str | Path, option: str = "", *, force: bool | None = None,
                 inputs: Iterable[str | Path] | None = None) -> Path:
    """Refuse a target that is an input (always), exists or is a symbolic link (unless ``force``).

    ``force`` and ``inputs`` default to the running :func:`output_transaction`'s; outside one a target
    is refused only if it is one of ``inputs``.  Returns the path the data will land in (the link's
    target for a forced symbolic link).
    """
    policy = _POLICY.get()
    if force is None:
        force = True if policy is None else policy.force
    given = tuple(Path(p) for p in inputs) if inputs is not None else (policy.inputs if policy else ())
    p = Path(path)
    label = f"{option} {str(p)!r}" if option else repr(str(p))
    for src in given:
        if _same(p, src):
            raise OutputError(f"{label} is an input of this command ({str(src)!r}); refusing to overwrite it "
                              "(with or without --force); choose another output name")
    if p.is_symlink():
        if not force:
            raise OutputError(f"{label} is a symbolic link to {os.readlink(p)!r}; refusing to write through it; "
                              "give --force to replace the file it points to")
        return Path(os.path.realpath(p))
    if p.is_dir():
        raise OutputError(f"{label} is a directory; expected a file name")
    if p.exists() and not force:
        raise OutputError(f"{label} exists; refusing to overwrite it; give --force to replace it")
    return p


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
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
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
        _commit(tmp, target)


def _keep_mode(target: Path, tmp: Path) -> None:
    """The new file gets the old file's permission bits, or the umask's default for a new file."""
    try:
        mode = target.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    os.chmod(tmp, mode)


def _commit(tmp: Path, target: Path) -> None:
    os.replace(tmp, target)
    with contextlib.suppress(OSError):  # make the rename itself durable
        dfd = os.open(target.parent if str(target.parent) else ".", os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)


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
    staged, policy.staged = policy.staged, []
    for tmp, target in staged:
        if commit:
            _commit(tmp, target)
        else:
            with contextlib.suppress(OSError):
                tmp.unlink()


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
