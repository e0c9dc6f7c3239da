"""Every citation in the code and docs points inside the repository (issue 10).

A user who clones minirotor has the docs folder; notes kept elsewhere (a ``shared/reference`` folder, a design
file) are not there.  So: no reference to files outside the repository, every document of the docs folder cited
exists, and every ``docs/method.md §N`` or ``docs/vehicles.md §N`` names a section that the file has.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCANNED = [p for folder in ("src", "docs", "tests", "examples", "validation", "benchmarks")
           for p in (ROOT / folder).rglob("*") if p.suffix in (".py", ".md", ".toml") and p.is_file()]
SCANNED.append(ROOT / "README.md")
# the reference notes kept outside the repository, by any path: the repository's own docs have other names
# (docs/method.md, docs/vehicles.md), so no mention of these can be mistaken for one of them
OUTSIDE = re.compile(r"sysid-method|vehicle-data\.md|DESIGN\.md|shared/reference")
DOC = re.compile(r"docs/([\w-]+\.md)")
SECTION = re.compile(r"docs/(method|vehicles)\.md`{0,2},? §\s?(\d+(?:\.\d+)?)")


def _text(path: Path) -> str:
    return path.read_text(encoding="utf-8")


def test_no_citation_of_a_file_outside_the_repository():
    hits = [f"{p.relative_to(ROOT)}:{n}: {line.strip()}" for p in SCANNED if p.name != "test_citations.py"
            for n, line in enumerate(_text(p).splitlines(), 1) if OUTSIDE.search(line)]
    assert hits == []


def test_every_cited_doc_exists():
    cited = {m for p in SCANNED for m in DOC.findall(_text(p))}
    assert {"method.md", "vehicles.md"} <= cited  # the scan does find citations
    assert sorted(c for c in cited if not (ROOT / "docs" / c).is_file()) == []


@pytest.mark.parametrize("doc", ["method", "vehicles"])
def test_every_cited_section_exists(doc):
    headings = set(re.findall(r"^#+ §(\d+(?:\.\d+)?)", _text(ROOT / "docs" / f"{doc}.md"), re.M))
    assert {"1", "2"} <= headings
    cited = {(str(p.relative_to(ROOT)), s) for p in SCANNED for d, s in SECTION.findall(_text(p)) if d == doc}
    assert cited, f"no citation of docs/{doc}.md found"
    assert sorted((p, s) for p, s in cited if s not in headings) == []
