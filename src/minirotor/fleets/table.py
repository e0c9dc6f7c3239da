"""The fleet table (one row per entry) on disk, and what changed between flights and across the fleet.

The table is a Parquet file (``.parquet``, through pyarrow) or a CSV file (``.csv``): the fixed columns
of :data:`~minirotor.fleets.engine.ROW_FIELDS`, then per parameter ``value.NAME``, ``bound.NAME`` and
``determined.NAME``, and with designs :data:`~minirotor.fleets.engine.DESIGN_FIELDS`, ``gain.PARAM``,
``margin.AXIS.METRIC`` and ``robust.AXIS.METRIC``.  Lists (reasons, files, checksums, options) are JSON
text in their cell, so the table reads the same in pandas, a spreadsheet or DuckDB.

**What changed** (:func:`changes`).  Only rows that are ``ok``, trustworthy and whose parameter is
determined take part.  With b the calibrated ±1σ Cramér–Rao bound of each estimate:

* *against the vehicle's previous flight* (the previous entry of that vehicle in manifest order):
  flagged when |x₂ − x₁| > 2·(b₁ + b₂), i.e. the two ±2-bound intervals do not overlap.  For two
  estimates of one true value with honest bounds this happens with probability below 0.5 % per
  parameter (|z| > 2√2 for equal bounds), so a fleet of a few hundred comparisons is not drowned in
  false alarms, while a real change of a few bounds stands out;
* *against the fleet*: the fleet value of a parameter is the median m of the vehicles' medians and its
  spread s = 1.4826·MAD of those medians (a robust σ); an entry is flagged when
  |x − m| > 2·(b + 1.2533·s/√n) (its ±2-bound interval misses the ±2σ interval of the median of n
  vehicles).  This names a vehicle that differs from the others by more than what its own bounds and
  the median's uncertainty allow; a real spread of the fleet (different airframes) shows as flags too,
  which is what the comparison is for.
"""

from __future__ import annotations

import io
import json
import math
import statistics
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._files import write_bytes, write_text
from ..errors import ArgumentError, MissingDependencyError
from .engine import DESIGN_FIELDS, ROW_FIELDS

__all__ = ["Change", "changes", "parameter_names", "read_table", "table_bytes", "to_frame", "write_table",
           "CHANGE_BOUNDS"]

CHANGE_BOUNDS = 2.0
"""Each estimate's interval is ±2 calibrated bounds (module docstring)."""
_MAD = 1.4826  # σ of a normal sample from its median absolute deviation
_MEDIAN_SE = 1.2533  # standard error of a median over that of a mean (√(π/2))


def _pandas() -> Any:
    try:
        import pandas as pd
    except ImportError:
        raise MissingDependencyError('the fleet table needs pandas: pip install "minirotor[fleet]"') from None
    return pd


def parameter_names(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """The parameters of the rows, in first-seen order."""
    return list(dict.fromkeys(k.removeprefix("value.") for r in rows for k in r if k.startswith("value.")))


_DESIGN_PREFIXES = ("gain.", "margin.", "robust.")


def columns(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    names = parameter_names(rows)
    out = [*ROW_FIELDS, *(f"{kind}.{n}" for n in names for kind in ("value", "bound", "determined"))]
    if any("design" in r for r in rows):  # entries with a design (engine.design_row), first-seen order
        out += [*DESIGN_FIELDS, *dict.fromkeys(k for r in rows for k in r if k.startswith(_DESIGN_PREFIXES))]
    return out


def to_frame(rows: Sequence[Mapping[str, Any]]) -> Any:
    """The rows as a pandas DataFrame, columns in table order (missing cells are None/NaN)."""
    pd = _pandas()
    cols = columns(rows)
    frame = pd.DataFrame([{c: r.get(c) for c in cols} for r in rows], columns=cols)
    for c in cols:  # a column of None and bools stays object; say so explicitly for the readers
        if c.startswith("determined.") or c == "trustworthy":
            frame[c] = frame[c].astype("object")
    return frame


def table_bytes(rows: Sequence[Mapping[str, Any]], path: str | Path) -> bytes:
    """The table in the format of ``path``'s suffix (``.parquet`` or ``.csv``)."""
    suffix = Path(path).suffix.lower()
    frame = to_frame(rows)
    if suffix == ".csv":
        return frame.to_csv(index=False).encode("utf-8")
    if suffix == ".parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise MissingDependencyError('a .parquet fleet table needs pyarrow: pip install "minirotor[fleet]" '
                                         "(or write -o fleet.csv)") from None
        buf = io.BytesIO()
        frame.to_parquet(buf, index=False)
        return buf.getvalue()
    raise ArgumentError(f"fleet table {str(path)!r}: expected a .parquet or .csv file name")


def write_table(path: str | Path, rows: Sequence[Mapping[str, Any]]) -> Path:
    """Write the table atomically (a temporary file renamed into place)."""
    data = table_bytes(rows, path)
    return write_bytes(path, data) if Path(path).suffix.lower() == ".parquet" else write_text(path, data.decode())


def _clean(value: Any) -> Any:
    if value is None:
        return None
    if isinstance(value, float) and math.isnan(value):
        return None
    if hasattr(value, "item"):  # numpy scalars
        value = value.item()
        if isinstance(value, float) and math.isnan(value):
            return None
    return value


def read_table(path: str | Path) -> list[dict[str, Any]]:
    """The rows of a fleet table written by :func:`write_table` (refused if it is not one)."""
    pd = _pandas()
    path = Path(path)
    suffix = path.suffix.lower()
    try:
        if suffix == ".csv":
            frame = pd.read_csv(path, dtype=str, keep_default_na=False)
        elif suffix == ".parquet":
            frame = pd.read_parquet(path)
        else:
            raise ArgumentError(f"fleet table {str(path)!r}: expected a .parquet or .csv file")
    except (ValueError, OSError) as exc:
        if isinstance(exc, ArgumentError):
            raise
        raise ArgumentError(f"{str(path)!r} exists and is not a fleet table ({exc}); refusing to overwrite it: "
                            "choose another -o") from None
    missing = [c for c in ("key", "vehicle", "flight", "status") if c not in frame.columns]
    if missing:
        raise ArgumentError(f"{str(path)!r} exists and is not a fleet table (no column {missing}); refusing to "
                            "overwrite it: choose another -o")
    rows = [{k: _clean(v) for k, v in r.items()} for r in frame.to_dict(orient="records")]
    if suffix == ".csv":
        rows = [_typed(r) for r in rows]
    return rows


def _typed(row: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in row.items():
        if v in ("", None):
            out[k] = None
        elif k == "trustworthy" or k.startswith("determined."):
            out[k] = v == "True"
        elif k.startswith(("value.", "bound.", *_DESIGN_PREFIXES)) or k in ("j_ave", "elapsed_s"):
            out[k] = float(v)
        elif k in ("n_pairs", "n_free"):
            out[k] = int(float(v))
        else:
            out[k] = v
    return out


@dataclass(frozen=True, slots=True)
class Change:
    """An estimate that differs from its vehicle's previous flight (``against`` = that flight) or from the
    fleet (``against`` = ``"fleet"``) by more than the combined ±2 bounds (module docstring)."""

    vehicle: str
    flight: str
    parameter: str
    against: str
    value: float
    reference: float
    margin: float
    """|x − reference| over the combined ±2 bounds (> 1 when flagged)."""

    def to_dict(self) -> dict[str, Any]:
        return {"vehicle": self.vehicle, "flight": self.flight, "parameter": self.parameter,
                "against": self.against, "value": self.value, "reference": self.reference, "margin": self.margin}


def _usable(row: Mapping[str, Any], name: str) -> tuple[float, float] | None:
    if row.get("status") != "ok" or not row.get("trustworthy") or not row.get(f"determined.{name}"):
        return None
    x, b = row.get(f"value.{name}"), row.get(f"bound.{name}")
    if x is None or b is None or not (math.isfinite(x) and math.isfinite(b)):
        return None
    return float(x), float(b)


def changes(rows: Sequence[Mapping[str, Any]]) -> list[Change]:
    """Every flagged difference (module docstring), by vehicle, flight and parameter."""
    out: list[Change] = []
    names = parameter_names(rows)
    vehicles = list(dict.fromkeys(str(r["vehicle"]) for r in rows))
    for name in names:
        per_vehicle: dict[str, list[float]] = {}
        for v in vehicles:
            previous: tuple[str, float, float] | None = None
            for r in rows:
                if r["vehicle"] != v:
                    continue
                got = _usable(r, name)
                if got is None:
                    continue
                x, b = got
                per_vehicle.setdefault(v, []).append(x)
                if previous is not None:
                    flight, x0, b0 = previous
                    limit = CHANGE_BOUNDS * (b + b0)
                    if abs(x - x0) > limit:
                        out.append(Change(v, str(r["flight"]), name, flight, x, x0, abs(x - x0) / limit))
                previous = (str(r["flight"]), x, b)
        medians = [statistics.median(xs) for xs in per_vehicle.values()]
        if len(medians) < 3:
            continue  # a fleet of one or two vehicles has no median to compare with
        m = statistics.median(medians)
        s = _MAD * statistics.median(abs(x - m) for x in medians)
        se = _MEDIAN_SE * s / math.sqrt(len(medians))
        for r in rows:
            got = _usable(r, name)
            if got is None:
                continue
            x, b = got
            limit = CHANGE_BOUNDS * (b + se)
            if limit > 0 and abs(x - m) > limit:
                out.append(Change(str(r["vehicle"]), str(r["flight"]), name, "fleet", x, m, abs(x - m) / limit))
    order = {(str(r["vehicle"]), str(r["flight"])): k for k, r in enumerate(rows)}
    return sorted(out, key=lambda c: (order.get((c.vehicle, c.flight), 0), c.against == "fleet", c.parameter))


def json_list(cell: Any) -> list[Any]:
    """A list held as JSON text in a cell (``[]`` for an empty cell)."""
    if cell in (None, ""):
        return []
    try:
        value = json.loads(cell)
    except (TypeError, ValueError):
        return [cell]
    return value if isinstance(value, list) else [value]
