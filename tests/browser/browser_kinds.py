"""The report kinds the browser tests render, their page-height budgets, and the two screens."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

PROJECT = Path(__file__).resolve().parents[2]
EXAMPLES = PROJECT / "examples"
LAYOUT_JS = (Path(__file__).resolve().parent / "layout.js").read_text(encoding="utf-8")

HOSTILE_TITLE = "[click me](javascript:alert(1))\n# Injected heading <script>alert(2)</script> `x`"
"""A model title a report must show as the text it is: a live link, a heading and a script if it did not."""


@dataclass(frozen=True)
class Width:
    """A screen: 1280 × 800 (a laptop) or 390 × 844 (a phone, with the phone's viewport rules)."""

    name: str
    width: int
    height: int
    mobile: bool


WIDTHS = (Width("desktop", 1280, 800, False), Width("phone", 390, 844, True))


@dataclass(frozen=True)
class Kind:
    """A report kind: the fixture that builds it and its page-height budget at 1280 px."""

    fixture: str
    budget_px: int
    identification: bool


KINDS = {
    # the budget for the demo (it was ~29,000 px: half of it verification strips)
    "demo": Kind("demo_run", 12_000, True),
    # 19 Bode plots, no verification: the demo less its verification and truth chapters
    "identify-xcell": Kind("xcell_identification", 9_000, True),
    # one pair, three parameters
    "identify-tradheli": Kind("tradheli_identification", 4_000, True),
    # two vehicles: parameters, modes, matrices (folded), figures, Table 7
    "report-compare": Kind("vehicle_report_compared", 12_000, False),
    "report-scale": Kind("vehicle_report_scaled", 12_000, False),
    "report-hostile": Kind("hostile_vehicle_report", 10_000, False),
}
