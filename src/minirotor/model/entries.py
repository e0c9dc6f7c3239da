"""One term of a system matrix as data: ``"F[a,q] = -tau_f"`` (grammar in :mod:`minirotor.model.structure`).

Kept apart from :mod:`minirotor.model.structure` so that :mod:`minirotor.model.actuators` can build
entries without importing the structure that uses it; ``minirotor.model.structure.Entry`` is this class.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Literal

from ..errors import ModelError

__all__ = ["Entry", "MatrixName", "MATRICES"]

MatrixName = Literal["M", "F", "G", "H0", "H1"]
MATRICES: tuple[str, ...] = ("M", "F", "G", "H0", "H1")
_ENTRY_RE = re.compile(
    r"^\s*(?P<m>M|F|G|H0|H1)\s*\[\s*(?P<row>\w+)\s*,\s*(?P<col>\w+)\s*\]\s*=\s*(?P<term>.+?)\s*$"
)
_TERM_RE = re.compile(
    r"^(?P<sign>[+-])?\s*(?:(?P<coef>\d+(?:\.\d*)?(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)\s*(?P<star>\*)?)?\s*"
    r"(?P<name>[A-Za-z_]\w*)?(?:\s*\*\s*(?P<name2>[A-Za-z_]\w*))?$"
)


@dataclass(frozen=True, slots=True)
class Entry:
    """One term of a system matrix: ``matrix[row, col] += coefficient * parameter``.

    ``parameter=None`` makes the entry the constant ``coefficient``; ``factor`` (a second parameter)
    makes it ``coefficient * parameter * factor``.
    """

    matrix: MatrixName
    row: str
    col: str
    coefficient: float = 1.0
    parameter: str | None = None
    factor: str | None = None

    def __post_init__(self) -> None:
        if self.matrix not in MATRICES:
            raise ModelError(f"entry matrix {self.matrix!r} is not one of {MATRICES}")
        if self.factor is not None and self.parameter is None:
            raise ModelError(f"entry {self.matrix}[{self.row},{self.col}] has a factor {self.factor!r} but no "
                             "parameter; expected parameter*factor")
        object.__setattr__(self, "coefficient", float(self.coefficient))

    @property
    def names(self) -> tuple[str, ...]:
        """The parameters of the term (none, one, or two for a product)."""
        return tuple(n for n in (self.parameter, self.factor) if n is not None)

    @property
    def position(self) -> tuple[str, str, str]:
        """``(matrix, row, col)``."""
        return (self.matrix, self.row, self.col)

    @classmethod
    def parse(cls, text: str) -> Entry:
        """Parse ``"F[a,q] = -tau_f"`` (see the module docstring for the grammar)."""
        m = _ENTRY_RE.match(text)
        if m is None:
            raise ModelError(f"cannot parse entry {text!r}; expected e.g. 'F[p,b] = Lb' or 'F[a,q] = -tau_f'")
        t = _TERM_RE.match(m["term"])
        if t is None or (t["coef"] is None and t["name"] is None) or (t["star"] and not t["name"]):
            raise ModelError(
                f"cannot parse the term {m['term']!r} of entry {text!r}; expected a number, a parameter name, "
                "number*name or name*name, with an optional sign"
            )
        coef = float(t["coef"]) if t["coef"] is not None else 1.0
        if t["sign"] == "-":
            coef = -coef
        return cls(m["m"], m["row"], m["col"], coef, t["name"], t["name2"])  # type: ignore[arg-type]

    def __str__(self) -> str:
        name = "*".join(self.names)
        if self.parameter is None:
            term = f"{self.coefficient:g}"
        elif self.coefficient == 1.0:
            term = name
        elif self.coefficient == -1.0:
            term = f"-{name}"
        else:
            term = f"{self.coefficient:g}*{name}"
        return f"{self.matrix}[{self.row},{self.col}] = {term}"


