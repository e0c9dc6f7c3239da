"""The one TOML file reader of minirotor's data files (model presets, vehicle files).

Every failure names the file and what was expected, as the error class of the caller's layer
(:class:`~minirotor.errors.ModelError` for presets, :class:`~minirotor.errors.ScalingError` for
vehicles); a missing file stays a ``FileNotFoundError`` (the command line reports it as a bad path).
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from ._files import check_regular_input, note_input
from .errors import MinirotorError

__all__ = ["read_toml"]


def read_toml(path: str | Path, *, what: str, expected: str, error: type[MinirotorError]) -> dict[str, Any]:
    """The parsed content of a TOML file (tables as dicts: TOML values are dynamically typed).

    Parameters
    ----------
    path : str or Path
    what : str
        What the file is, for the messages (``"model file"``, ``"vehicle file"``).
    expected : str
        What it should be, for the messages (``"a preset TOML file with [parameters]"``).
    error : type
        The error class raised for a directory, non-UTF-8, empty or invalid file.

    Raises
    ------
    FileNotFoundError
        When the file does not exist.
    """
    path = Path(path)
    check_regular_input(path, what, error)  # a FIFO would wait forever
    note_input(path, f"a {what}")  # read: never an output of the command
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FileNotFoundError(f"{what} {str(path)!r} does not exist") from None
    except IsADirectoryError:
        raise error(f"{what} {str(path)!r} is a directory; expected {expected}") from None
    except UnicodeDecodeError as exc:
        raise error(f"{what} {str(path)!r} is not UTF-8 text (byte {exc.object[exc.start]:#04x} at offset "
                    f"{exc.start}); expected {expected}") from None
    if not text.strip():
        raise error(f"{what} {str(path)!r} is empty; expected {expected}")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{what} {str(path)!r} is not valid TOML: {exc}") from None
    except RecursionError:
        raise error(f"{what} {str(path)!r} nests tables or arrays too deeply; expected {expected}") from None
