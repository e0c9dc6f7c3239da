"""Two vehicles' angular flying qualities side by side with the Froude and Mach expectations
(seed Table 7).  The values are those of :func:`~minirotor.qualities.flying_qualities`; a column a
vehicle cannot give (no bar: no "with bar" figure) is None here, and the table says why.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from .._table import Table, check_format
from ..errors import QualitiesError
from ..scaling.laws import scaling_ratio
from .angular import METRICS, Axis, FlyingQualities, _fmt

__all__ = ["ComparisonRow", "QualitiesComparison", "compare_qualities"]


@dataclass(frozen=True, slots=True)
class ComparisonRow:
    """One metric of Table 7 for a reference vehicle and a model vehicle.

    Attributes
    ----------
    metric, label, unit : str
        Key of :data:`METRICS`, its label and unit.
    reference, model : float or None
        With the stabilizer bar; None when absent (the vehicle's FlyingQualities say why).
    reference_bare, model_bare : float or None
        Without the stabilizer bar.
    ratio : float or None
        model / reference, with the bar (Table 7's "Ratio w/ stabilizer") [1]; None when either is absent.
    froude, mach : float
        Ratio expected for the scale factor under Froude and Mach scaling [1].
    """

    metric: str
    label: str
    unit: str
    reference: float | None
    model: float | None
    reference_bare: float | None
    model_bare: float | None
    ratio: float | None
    froude: float
    mach: float


@dataclass(frozen=True, slots=True)
class QualitiesComparison:
    """Two vehicles' flying qualities side by side with the scaling expectations (Table 7).

    Attributes
    ----------
    reference, model : FlyingQualities
        The prototype (e.g. the R-50) and the smaller vehicle (e.g. the X-Cell).
    scale_factor : float
        N = R_reference / R_model [1] (2 for X-Cell vs R-50, Table 5).
    axis : {"roll", "pitch"}
    rows : tuple of ComparisonRow
        One row per metric of :data:`METRICS`, in Table 7's order.
    """

    reference: FlyingQualities
    model: FlyingQualities
    scale_factor: float
    axis: Axis
    rows: tuple[ComparisonRow, ...]

    def row(self, metric: str) -> ComparisonRow:
        """The row of ``metric`` (a key of :data:`METRICS`)."""
        for r in self.rows:
            if r.metric == metric:
                return r
        raise QualitiesError(f"metric {metric!r} is not one of {list(METRICS)}")

    def to_dict(self) -> dict[str, object]:
        """Plain mapping of every row, for JSON output."""
        return {
            "reference": self.reference.name,
            "model": self.model.name,
            "scale_factor": self.scale_factor,
            "axis": self.axis,
            "rows": [
                {f: getattr(r, f) for f in ComparisonRow.__slots__}
                for r in self.rows
            ],
        }

    def summary(self, format: Literal["text", "markdown"] = "text") -> str:
        """Table 7's layout: both vehicles with and without the bar, ratio, Froude and Mach."""
        a, b = self.reference.name or "reference", self.model.name or "model"
        header = ["Metric", "Unit", f"{a} w/", f"{b} w/", f"{a} w/o", f"{b} w/o", "Ratio w/",
                  "Froude", "Mach"]
        rows = [[r.label, r.unit, _fmt(r.reference), _fmt(r.model), _fmt(r.reference_bare),
                 _fmt(r.model_bare), _fmt(r.ratio), _fmt(r.froude), _fmt(r.mach)] for r in self.rows]
        title = (f"{self.axis.capitalize()} flying qualities, {b} vs {a}, scale factor N = "
                 f"{_fmt(self.scale_factor)} (seed Table 7)")
        foot = ["w/ = with stabilizer bar, w/o = without; Ratio = " f"{b}/{a} with the bar",
                "Froude ~ N^(-k/2), Mach ~ N^(-k) for a unit of time exponent k (Table 3)"]
        foot += [f"{fq.name or label}: {line}" for fq, label in ((self.reference, a), (self.model, b))
                 for line in fq.footnotes() if line.startswith(self.axis.capitalize())]
        check_format(format, ("text", "markdown"))
        return Table(tuple(header), tuple(tuple(r) for r in rows), title=title, notes=tuple(foot)).render(format)


def compare_qualities(reference: FlyingQualities, model: FlyingQualities, *, scale_factor: float,
                      axis: Axis = "roll") -> QualitiesComparison:
    """Compare two vehicles' angular flying qualities as Table 7 does.

    Parameters
    ----------
    reference, model : FlyingQualities
        Prototype and (smaller) model vehicle.
    scale_factor : float
        N = R_reference / R_model [1].
    axis : {"roll", "pitch"}
        The seed's Table 7 is the roll axis.

    Returns
    -------
    QualitiesComparison
    """
    for fq in (reference, model):  # the axis must exist; a column may be absent (no bar: no "with")
        fq.axis(axis, stabilizer=False)

    def value(fq: FlyingQualities, key: str, stabilizer: bool) -> float | None:
        q = getattr(fq, axis if stabilizer else axis + "_bare")
        return None if q is None else q.metric(key)

    rows = []
    for key, (label, unit, k) in METRICS.items():
        ref, mod = value(reference, key, True), value(model, key, True)
        rows.append(ComparisonRow(
            metric=key, label=label, unit=unit, reference=ref, model=mod,
            reference_bare=value(reference, key, False), model_bare=value(model, key, False),
            ratio=None if ref is None or mod is None else mod / ref,
            froude=scaling_ratio(k, scale_factor, "froude"),
            mach=scaling_ratio(k, scale_factor, "mach"),
        ))
    return QualitiesComparison(reference=reference, model=model, scale_factor=float(scale_factor),
                               axis=axis, rows=tuple(rows))
