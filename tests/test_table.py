"""The one table renderer (minirotor._table): the same cells as text, Markdown and HTML."""

import numpy as np
import pytest

from minirotor._table import Table, check_format, is_numeric
from minirotor.errors import ArgumentError

T = Table(("symbol", "value", "unit"), (("Lb", "166", "1/s^2"), ("tau_f", "−0.046", "s")),
          title="Parameters", notes=("seed Table 1",))


def test_text_aligns_numbers_right_and_text_left():
    assert T.render("text").splitlines() == [
        "Parameters", "", "symbol   value  unit", "------  ------  -----",
        "Lb         166  1/s^2", "tau_f   −0.046  s", "", "seed Table 1"]
    assert Table.of(("a", "b"), [("x", 1.5)], align="right").render() == "a    b\n-  ---\nx  1.5"


def test_markdown_and_html_show_the_same_cells():
    md = T.render("markdown").splitlines()
    assert md[:4] == ["**Parameters**", "", "| symbol | value | unit |", "|---|---:|---|"]
    assert md[4:] == ["| Lb | 166 | 1/s^2 |", "| tau_f | −0.046 | s |", "", "- seed Table 1"]
    html = T.render("html")
    assert html.startswith("<h4>Parameters</h4>\n<table><thead><tr><th>symbol</th><th>value</th>")
    assert '<td>−0.046</td><td class="text">s</td>' in html and '<li>seed Table 1</li>' in html
    m = Table(("", "u"), (("u", "·"),), matrix=True)
    assert '<td class="zero">·</td>' in m.render("html") and "|---|:---:|" in m.render("markdown")


def test_cells_are_formatted_once_and_bad_tables_are_refused():
    assert Table.of(("x",), [(np.float64(1 / 3),), (2,)], floatfmt=".3g").rows == (("0.333",), ("2",))
    assert [is_numeric(c) for c in ("12 %", "n/a", "·", "3 s", "−1e-3", "p/lat")] == [True] * 5 + [False]
    with pytest.raises(ArgumentError, match="row 0 has 1 cells, the header 2"):
        Table(("a", "b"), (("1",),))
    with pytest.raises(ArgumentError, match="format 'pdf' is not 'text' or 'markdown'"):
        check_format("pdf", ("text", "markdown"))
    with pytest.raises(ValueError, match="format 'rtf'"):  # ArgumentError is a ValueError
        T.render("rtf")
