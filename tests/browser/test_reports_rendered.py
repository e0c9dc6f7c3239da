"""Every HTML report kind, rendered in headless Chromium at 1280 × 800 and 390 × 844, checked as a
reader sees it (issue 23): the lead box (verdict or model headline) first and in the first screen,
nothing over it, no sideways scrolling, every figure loaded and shown no smaller than its smallest
text allows, the headings are the contents, and the page height within its kind's budget.

The checks find the lead box by its attributes (``data-lead``, ``data-headline``: report/document.py),
never by its wording, so the verdict's lines may change.  Measured in the page by layout.js; one
render per kind and width a session (conftest.py), its first screen kept as a PNG under the pytest
temporary folder (``browser-shots*``).
"""

from __future__ import annotations

import re
import struct

import pytest
from browser_kinds import HOSTILE_TITLE, KINDS, PROJECT, WIDTHS

from minirotor.report.document import READABLE_TEXT_PX

CASES = [pytest.param(k, w, id=f"{k}-{w.name}") for k in KINDS for w in WIDTHS]
IDENTIFICATION = [pytest.param(k, w, id=f"{k}-{w.name}") for k in KINDS if KINDS[k].identification for w in WIDTHS]
PX = 0.5
"""Tolerance of a layout comparison [CSS px]: boxes are placed on sub-pixel positions."""


def _rgb(css: str) -> tuple[int, ...]:
    return tuple(int(x) for x in re.findall(r"\d+", css)[:3])


@pytest.mark.slow
@pytest.mark.parametrize(("kind", "width"), CASES)
def test_the_lead_box_opens_the_page_in_the_first_screen(rendered, kind, width):
    page = rendered(kind, width)
    assert page["viewport"] == {"width": width.width, "height": width.height}  # the phone's viewport rules apply
    lead = page["lead"]
    assert page["leads"] == 1 and lead is not None, "one element with data-lead"
    assert lead["firstAfterTitle"], f"the first block after the title is {page['firstAfterTitle']}"
    head = lead["headline"]["box"]
    assert head["height"] > 0 and head["top"] >= 0 and head["bottom"] <= width.height + PX, head
    assert lead["box"]["top"] < width.height / 2  # the box starts in the upper half of the first screen
    assert page["overlaps"] == [], "elements drawn over the lead box"
    png = page["screenshot"].read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and struct.unpack(">II", png[16:24]) == (width.width, width.height)


@pytest.mark.slow
@pytest.mark.parametrize(("kind", "width"), IDENTIFICATION)
def test_the_verdict_box_agrees_with_the_result_and_holds_the_guidelines(rendered, kind, width):
    page = rendered(kind, width)
    lead, data = page["lead"], page["data"]
    assert lead["kind"] == "verdict" and lead["id"] == "verdict"
    tone = "good" if data["trustworthy"] else "bad"
    assert tone in lead["className"].split()
    red, green = _rgb(lead["border"])[0], _rgb(lead["border"])[1]
    assert (green > red) if data["trustworthy"] else (red > green), lead["border"]
    assert page["guidelinesOutsideLead"] == 0  # no guideline box of another colour beside the verdict
    if not data["trustworthy"]:  # the README: such a page says NOT TRUSTWORTHY first
        assert lead["headline"]["text"].startswith("NOT TRUSTWORTHY")
    for pair in data["selection"]["excluded"]:  # each excluded pair listed once
        assert len(re.findall(rf"(?<![\w/]){re.escape(pair)}(?![\w/])", page["text"])) == 1, pair


@pytest.mark.slow
@pytest.mark.parametrize(("kind", "width"), CASES)
def test_no_sideways_scrolling(rendered, kind, width):
    page = rendered(kind, width)
    assert page["page"]["width"] <= width.width, page["wide"]


@pytest.mark.slow
@pytest.mark.parametrize(("kind", "width"), CASES)
def test_every_figure_loads_and_its_text_stays_readable(rendered, kind, width):
    images = rendered(kind, width)["images"]
    assert images
    for image in images:
        assert image["complete"] and min(image["natural"]) > 0, image["alt"]
        assert image["visible"], image["alt"]
        scale = image["shown"][0] / image["natural"][0]
        assert scale <= 1.0 + 1e-3, f"{image['alt']} drawn larger than its pixels (blurred): x{scale:.2f}"
        assert image["textPx"], f"{image['alt']}: no data-text-px"
        assert image["textPx"] * scale >= READABLE_TEXT_PX - 0.05, (
            f"{image['alt']}: smallest text {image['textPx'] * scale:.1f} px at x{scale:.2f}")


@pytest.mark.slow
@pytest.mark.parametrize(("kind", "width"), CASES)
def test_the_headings_are_the_contents(rendered, kind, width):
    page = rendered(kind, width)
    headings = page["headings"]
    assert headings[0]["level"] == 1 and [h["level"] for h in headings].count(1) == 1
    chapters = [h for h in headings if h["level"] == 2]
    assert chapters and all(h["id"] for h in chapters)
    assert page["toc"] == [{"href": f"#{h['id']}", "text": h["text"]} for h in chapters]
    first = headings.index(chapters[0])
    assert all(h["level"] == 2 for h in headings[1:first + 1])  # no sub-heading before the first chapter
    tops = [h["top"] for h in headings if h["visible"]]
    assert tops == sorted(tops)


@pytest.mark.slow
@pytest.mark.parametrize("kind", list(KINDS))
def test_page_height_within_the_budget_of_its_kind(rendered, kind):
    height = rendered(kind, WIDTHS[0])["page"]["height"]
    assert height <= KINDS[kind].budget_px, f"{kind}: {height} px at 1280 px wide"


@pytest.mark.slow
@pytest.mark.parametrize("width", WIDTHS, ids=[w.name for w in WIDTHS])
def test_a_hostile_title_is_shown_as_text(rendered, width):
    page = rendered("report-hostile", width)
    assert page["scripts"] == 0 and all(link.startswith("#") for link in page["links"])
    assert page["title"].endswith(HOSTILE_TITLE)  # the h1 holds the title as text, markup and all
    assert HOSTILE_TITLE.splitlines()[0] in page["text"]


def test_a_hostile_title_is_inert_in_the_markdown(hostile_vehicle_report):
    # no browser needed: report.md escapes what a Markdown viewer would turn into a link, a heading or HTML
    folder, _ = hostile_vehicle_report
    md = (folder / "report.md").read_text(encoding="utf-8")
    assert "javascript:alert(1)" in md  # the title is there, as text
    links = re.findall(r"(!?)(?<!\\)\[[^\]]*(?<!\\)\]\(([^)]*)\)", md)
    assert links and all(bang == "!" and target.startswith("figures/") for bang, target in links), (
        "a live link other than the report's own figures")
    assert "<script" not in md and "<" not in md.replace("&lt;", "")
    for line in md.splitlines():
        assert not re.match(r"^ {0,3}#+ *Injected", line), line
        if line.startswith("#"):
            assert re.match(r"^#{1,3} (minirotor vehicle report|Model|Modes|System|On-axis|Flying|Physical)",
                            line), line
    html = (folder / "index.html").read_text(encoding="utf-8")
    assert "<script" not in html and 'href="javascript' not in html


def test_the_readme_shows_the_demo_reports_first_screen():
    readme = (PROJECT / "README.md").read_text(encoding="utf-8")
    assert "](docs/demo-report.png)" in readme and "tests/browser/chromium.py" in readme  # and how to remake it
    png = (PROJECT / "docs" / "demo-report.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and struct.unpack(">II", png[16:24]) == (1280, 800)
