"""The report document model (minirotor.report.document): one document, an HTML page and its Markdown twin."""

from matplotlib.figure import Figure as MplFigure

from minirotor.report.document import (
    Figure,
    Html,
    Paragraph,
    Preformatted,
    Section,
    Table,
    png_bytes,
    render_html,
    render_markdown,
    write_document,
)


def _figure() -> MplFigure:
    fig = MplFigure(figsize=(2, 1))
    fig.subplots().plot([0, 1], [0, 1])
    return fig


def test_blocks_render_in_both_formats():
    png = png_bytes(_figure())
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    sections = [Section("", (Html("<h2>Fit</h2>", "## Fit"),)),
                Section("Figures", (Figure(png, "a.png", "first"), Figure(png, "b.png")), grid=True),
                Section("Text", (Preformatted("J = 1.0\n  x"), Paragraph("note", note=True),
                                 Table(("a", "b"), (("x", "1"),))), level=3, anchor="text")]
    page = render_html("T", sections)
    assert "<h2></h2>" not in page and page.count("<h2") == 2  # Fit (its own) and Figures; none untitled
    assert '<div class="grid figs">\n<img src="data:image/png;base64,' in page
    assert "<pre>J = 1.0\n  x</pre>" in page and '<p class="note">note</p>' in page
    assert '<h3 id="text">Text</h3>' in page and "<table>" in page
    md = render_markdown("T", sections)
    assert md.splitlines()[:3] == ["# T", "", "## Fit"]
    assert "![first](figures/a.png)\n\n*first*" in md and "![](figures/b.png)" in md
    assert "```text\nJ = 1.0\n  x\n```" in md and "*note*" in md and "| x | 1 |" in md


def test_write_document_writes_each_figure_once(tmp_path):
    fig = Figure.of(_figure(), "only.png", "c")
    files = write_document(tmp_path / "out", "T", [Section("S", (fig, Html("<b>x</b>")))])
    assert files["figures"] == [tmp_path / "out" / "figures" / "only.png"]
    assert files["figures"][0].read_bytes() == fig.png
    assert files["html"].read_text().count(fig.data_uri) == 1
    assert "<b>x</b>" not in files["markdown"].read_text()  # an HTML-only fragment has no Markdown form
