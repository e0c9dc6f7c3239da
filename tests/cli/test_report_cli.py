"""``minirotor report``: the vehicle report in HTML, Markdown and JSON (seed Tables 3, 4, 7; Figs. 5-9)."""

from __future__ import annotations

import base64
import contextlib
import io
import json
import math
import re
import struct
from html.parser import HTMLParser

import pytest

from minirotor.cli import main
from minirotor.scaling.laws import SEED_TABLE4, TABLE4_QUANTITIES
from minirotor.scaling.tables import SEED_TABLE7

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
METRIC_ORDER = ("damping", "control_sensitivity", "rate_sensitivity", "time_constant")
# Two Table 7 entries do not follow from Table 1 at their printed precision (R-50 control sensitivity
# without the bar, 11.6 not 11.5; the time-constant ratio, 0.49 not 0.48): see
# tests/qualities/test_qualities_angular.py, which documents both.
KNOWN_MISPRINTS = {("control_sensitivity", 2), ("time_constant", 4)}
# the seed's printed text of each Table 7 entry, to know its printed precision
TABLE7_TEXT = {
    "damping": ("-48", "-98", "-7.6", "-17", "2.0", "1.4", "2"),
    "control_sensitivity": ("27.5", "175", "11.5", "134", "6.4", "2", "4"),
    "rate_sensitivity": ("0.58", "1.8", "1.5", "8.1", "3.1", "1.4", "2"),
    "time_constant": ("0.021", "0.010", "0.13", "0.06", "0.48", "0.7", "0.5"),
}


def _run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    """One run of ``report r50-hover --compare xcell-hover --json`` (figures are the slow part: ~8 s)."""
    folder = tmp_path_factory.mktemp("report")
    code, out, err = _run(["report", "r50-hover", "--compare", "xcell-hover", "-o", str(folder), "--json"])
    assert code == 0, err
    return folder, json.loads(out)


def _consistent(shown: str, value: float, text: str) -> bool:
    """``shown`` (3 significant figures) agrees with the seed's ``text`` to the printed precision.

    The report prints three significant figures, finer than the seed; its number must lie within half a
    unit of the seed's last printed digit (plus the report's own rounding) of the printed value.
    """
    decimals = len(text.split(".")[1]) if "." in text else 0
    number = float(shown)
    own = 0.5 * 10 ** (math.floor(math.log10(abs(number))) - 2) if number else 0.0
    return abs(number - value) <= 0.5 * 10 ** -decimals + own + 1e-12


def _table7_rows_markdown(md: str) -> list[list[str]]:
    block = md.split("(seed Table 7)**", 1)[1].strip().splitlines()
    rows = [line for line in block if line.startswith("|")]
    return [[c.strip() for c in r.strip("|").split("|")] for r in rows[2:6]]


class _Tables(HTMLParser):
    """Every <table> of a page as rows of cell texts, with the <h4> title before it."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: list[tuple[str, list[list[str]]]] = []
        self._title = ""
        self._in: str | None = None
        self._text = ""

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self.tables.append((self._title, []))
        elif tag == "tr" and self.tables:
            self.tables[-1][1].append([])
        elif tag in ("td", "th", "h4"):
            self._in, self._text = tag, ""

    def handle_endtag(self, tag):
        if tag == "h4" and self._in == "h4":
            self._title = self._text
        elif tag in ("td", "th") and self._in == tag:
            self.tables[-1][1][-1].append(self._text)
        if tag == self._in:
            self._in = None

    def handle_data(self, data):
        if self._in:
            self._text += data


def _check_table7(rows: list[list[str]]) -> None:
    assert [r[0] for r in rows] == ["Effective damping", "Control sensitivity", "Rate sensitivity",
                                    "Rate response time constant"]
    for metric, row in zip(METRIC_ORDER, rows, strict=True):
        for column, (shown, value, text) in enumerate(zip(row[2:], SEED_TABLE7[metric], TABLE7_TEXT[metric],
                                                          strict=True)):
            if (metric, column) in KNOWN_MISPRINTS:
                continue
            assert _consistent(shown, value, text), (metric, column, shown, text)


@pytest.mark.slow  # draws the report's figures (~8 s once per module)
def test_report_writes_html_and_markdown_with_seed_table7(compared):
    folder, _ = compared
    md = (folder / "report.md").read_text(encoding="utf-8")
    rows = _table7_rows_markdown(md)
    _check_table7(rows)
    assert rows[0][2:4] == ["-47.7", "-97.6"]  # roll damping with the bar: seed -48 and -98
    parser = _Tables()
    parser.feed((folder / "index.html").read_text(encoding="utf-8"))
    html_rows = [t for title, t in parser.tables if title.endswith("(seed Table 7)")]
    assert len(html_rows) == 1
    assert html_rows[0][0][2:4] == ["r50-hover w/", "xcell-hover w/"]
    assert html_rows[0][1:] == rows  # the same digits in both renderings
    _check_table7(html_rows[0][1:])


@pytest.mark.slow  # draws the report's figures (~8 s once per module)
def test_json_table7_matches_the_seed_to_printed_precision(compared):
    _, data = compared
    roll = data["comparisons"][0]
    assert roll["axis"] == "roll" and roll["scale_factor"] == pytest.approx(2.0)  # R 1.52/0.76 m, Table 5
    for r in roll["rows"]:
        values = (r["reference"], r["model"], r["reference_bare"], r["model_bare"], r["ratio"], r["froude"],
                  r["mach"])
        for column, (value, text) in enumerate(zip(values, TABLE7_TEXT[r["metric"]], strict=True)):
            if (r["metric"], column) in KNOWN_MISPRINTS:
                continue
            decimals = len(text.split(".")[1]) if "." in text else 0
            assert format(value, f".{decimals}f") == text, (r["metric"], column, value)
    assert data["comparisons"][1]["axis"] == "pitch"
    assert data["vehicle"]["name"] == "r50-hover" and data["compare"]["name"] == "xcell-hover"


@pytest.mark.slow  # draws the report's figures (~8 s once per module)
def test_embedded_pngs_decode_and_the_page_needs_no_other_file(compared):
    folder, data = compared
    page = (folder / "index.html").read_text(encoding="utf-8")
    uris = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', page)
    files = sorted((folder / "figures").glob("*.png"))
    assert len(uris) == len(files) == len(data["files"]["figures"]) >= 5
    for uri in uris:
        png = base64.b64decode(uri, validate=True)
        assert png[:8] == PNG_SIGNATURE
        width, height = struct.unpack(">II", png[16:24])  # IHDR
        assert 600 <= width <= 2500 and 300 <= height <= 1500, (width, height)
    assert sorted(base64.b64decode(u) for u in uris) == sorted(p.read_bytes() for p in files)
    # self-contained: every src and href is a data URI or an anchor in the page
    for ref in re.findall(r'(?:src|href)="([^"]*)"', page):
        assert ref.startswith(("data:", "#")), ref
    # the Markdown links the same figures, relative to report.md
    md = (folder / "report.md").read_text(encoding="utf-8")
    links = re.findall(r"!\[[^\]]*\]\((figures/[^)]+\.png)\)", md)
    assert sorted(links) == sorted(f"figures/{p.name}" for p in files)


@pytest.mark.slow  # draws the report's figures (~8 s once per module)
def test_report_shows_parameters_with_sources_modes_and_bandwidths(compared):
    folder, data = compared
    md = (folder / "report.md").read_text(encoding="utf-8")
    v = data["vehicle"]
    assert v["title"] in md and "Angular parameters" in md  # the preset's title and notes
    for name, p in v["parameters"].items():  # every parameter with its unit and source
        assert f"| {name} | " in md and p["source"] in md
    xcell = data["compare"]["parameters"]
    assert xcell["Xu"]["derived"] and not xcell["Lb"]["derived"]  # Mach-scaled R-50 value vs seed Table 1
    assert re.search(r"\| Xu \| -0\.1009 \| 1/s \| free \| derived \|", md)
    assert not v["parameters"]["Lb"]["derived"]
    # modes: one row per real eigenvalue or complex pair, 13 eigenvalues in all (13 states of Fig. 4)
    assert sum(2 if m["eigenvalue"][1] > 0 else 1 for m in v["modes"]) == 13
    for m in v["modes"]:
        re_, im = m["eigenvalue"]
        assert (f"| {re_:.4g} ± {im:.4g}j |" if im > 0 else f"| {re_:.4g} |") in md
    # Figs. 5-6 metrics: rate sensitivity, -135 deg crossing and ADS-33 bandwidth of p/lat
    p_lat = v["frequency"][0]
    ads = p_lat["ads33"]
    assert (f"| p/lat | {p_lat['gain_at_1rad_s']:.3g} | rad/s | {p_lat['phase_bandwidth']:.3g} | "
            f"{ads['omega_180']:.3g} |") in md
    assert [f["output"] for f in v["frequency"]] == ["p", "q", "r"]
    # heave sensitivity at 1 rad/s: the seed's Fig. 10 / Eq. 28 a_z,max of 11 m/s^2, within 10 %
    assert v["heave_sensitivity_m_s2"] == pytest.approx(11.0, rel=0.1)
    # Table 1 parentheses: Eq. 7 gives tau_f 0.0473 s for the R-50 (seed prints 0.048)
    tau_f = next(r for r in v["physics"]["rows"] if r["symbol"] == "tau_f")
    assert f"{tau_f['predicted']:.2g}" == "0.047" and "| tau_f | s | 0.046 | 0.04731 |" in md
    # the Fig. 4 matrices, symbolic: tau_f on M's diagonal, -tau_f at F[b,p]
    assert "| b | · | · | -tau_f |" in md


@pytest.mark.slow  # draws the report's figures (~8 s once per module)
def test_report_markdown_carries_no_timestamp(compared):
    import datetime

    folder, _ = compared
    md = (folder / "report.md").read_text(encoding="utf-8")
    today = datetime.datetime.now(datetime.UTC)
    assert today.strftime("%Y-%m-%d") not in md and " UTC" not in md


@pytest.mark.slow  # draws four figures (~5 s)
def test_scaled_report_froude_ratios_follow_table4(tmp_path):
    code, out, err = _run(["report", "xcell-hover", "--scale", "2", "--law", "froude", "-o", str(tmp_path),
                           "--json"])
    assert code == 0, err
    s = json.loads(out)["scaled"]
    assert s["law"] == "froude" and s["scale"] == 2.0
    for q in TABLE4_QUANTITIES:  # seed Table 4, Froude column
        assert s["table4"][q] == SEED_TABLE4[q][0]
    # a Froude model's flying qualities scale exactly as Table 3's Froude column
    for c in s["comparisons"]:
        for r in c["rows"]:
            assert r["ratio"] == pytest.approx(r["froude"], rel=1e-9), (c["axis"], r["metric"])
    ch = s["vehicle"]["characteristics"]
    assert ch["froude_number"]["ratio"] == pytest.approx(1.0, rel=1e-9)  # Froude similarity, Eq. 17
    assert ch["tip_mach"]["ratio"] == pytest.approx(2.0 ** -0.5, rel=1e-9)  # tip speed ~ N^-1/2
    assert ch["thrust_to_weight_max"]["ratio"] == pytest.approx(1.0, rel=1e-9)  # N^(2k-1), k = 1/2
    assert s["vehicle"]["prototype"] == "MIT X-Cell"  # the preset's airframe (W = 75.6 N)
    # Froude scaling is exact similarity (g scales to itself): every frequency of the model times sqrt(N),
    # every time / sqrt(N) (Eq. 19).  Tolerance 1e-4: crossings interpolated on a 600-per-decade grid.
    proto = {f["output"]: f["ads33"] for f in json.loads(out)["vehicle"]["frequency"]}
    for f in s["model"]["frequency"]:
        a, b = proto[f["output"]], f["ads33"]
        assert b["omega_bw_phase"] / a["omega_bw_phase"] == pytest.approx(2.0 ** 0.5, rel=1e-4), f["output"]
        if a["omega_180"] is not None:
            assert b["omega_180"] / a["omega_180"] == pytest.approx(2.0 ** 0.5, rel=1e-4)
            assert b["phase_delay"] / a["phase_delay"] == pytest.approx(2.0 ** -0.5, rel=1e-3)
    md = (tmp_path / "report.md").read_text(encoding="utf-8")
    assert "## At scale N = 2 (Froude)" in md and "(seed Table 4)" in md and "(seed Tables 5-6" in md


def test_scaling_a_model_without_vehicle_data_scales_the_model_only(tmp_path):
    from minirotor.model import load_preset
    from minirotor.report.vehicle import vehicle_report

    preset = load_preset("r50-hover")
    path = tmp_path / "my-heli.toml"
    path.write_text(preset.to_toml().replace('name = "r50-hover"', 'name = "my-heli"'), encoding="utf-8")
    report = vehicle_report(path, scale=2.0, law="mach")
    assert report.scaled.vehicle is None
    data = report.to_dict()["scaled"]
    assert data["model"]["parameters"]["Lb"]["value"] == pytest.approx(4.0 * 166.0)  # 1/s^2 ~ N^2 (Mach)
    assert data["model"]["parameters"]["Lb"]["derived"]


def test_a_model_without_both_angular_axes_still_gets_its_report(tmp_path):
    from minirotor.model import Preset, load_preset
    from minirotor.model.parameters import ParameterSet
    from minirotor.report.vehicle import vehicle_report

    r50 = load_preset("r50-hover")  # cut down to the roll axis: v p phi b d, input lat
    structure = r50.structure.reduced(states=["v", "p", "phi", "b", "d"], inputs=["lat"])
    used = set(structure.parameter_names)
    roll = Preset("roll-only", "R-50 roll axis", structure,
                  ParameterSet([q for k, q in r50.parameters.items() if k in used]), r50.physical)
    report = vehicle_report(roll)
    v = report.vehicle
    # Table 3's roll column needs only the roll symbols; the pitch axis is named as missing
    assert v.qualities.axes == ("roll",) and v.qualities.roll.damping == pytest.approx(-47.7, rel=1e-3)
    assert "no pitch flying qualities" in v.notes[-1] and "no q state" in v.notes[-1]
    assert [(m.output, m.input) for m in v.metrics] == [("p", "lat")] and math.isnan(v.heave_sensitivity)
    assert v.physics.row("Lb").predicted == pytest.approx((471.0 + 680.0 * 0.57) / 5.98)  # Eq. 6, Table 2
    cmp = vehicle_report(roll, compare="xcell-hover").comparisons  # the roll axis both models have
    assert [c.axis for c in cmp] == ["roll"]
    row = cmp[0].row("rate_sensitivity")  # Eq. 15 with the bar, Table 7: R-50 0.58 (2 figures), X-Cell
    assert row.reference == pytest.approx(0.58, rel=1e-2)
    assert row.model == pytest.approx((0.42 + 1.15 * 0.11) / (0.052 + 1.15 * 0.22), rel=1e-12)


def test_unknown_model_exits_2_with_a_clear_message(tmp_path):
    folder = tmp_path / "out"
    code, out, err = _run(["report", "no-such-heli", "-o", str(folder)])
    assert code == 2
    assert "'no-such-heli'" in err and "r50-hover" in err  # names the value and the built-in presets
    assert not folder.exists()  # nothing written
    code, _, err = _run(["report", "r50-hover", "--compare", "nope", "-o", str(folder)])
    assert code == 2 and "'nope'" in err


def test_bad_scale_and_law_exit_2(tmp_path):
    code, _, err = _run(["report", "r50-hover", "--scale", "0", "-o", str(tmp_path)])
    assert code == 2 and "N = 0.0" in err
    code, _, err = _run(["report", "r50-hover", "--scale", "2", "--law", "rotor-speed", "-o", str(tmp_path)])
    assert code == 2 and "rotor-speed" in err


def test_document_escapes_cells_in_both_renderings():
    from minirotor.report.document import Figure, Section, Table, render_html, render_markdown

    t = Table(("a", "b"), (("x|y", "<b>"),), title="T")
    s = [Section("S", (t, Figure(PNG_SIGNATURE, "f.png", "cap")), anchor="s")]
    assert "| x\\|y | &lt;b&gt; |" in render_markdown("R", s)  # raw HTML would render in a Markdown viewer
    page = render_html("R", s)
    assert "&lt;b&gt;" in page and "<b>" not in page.split("<body>", 1)[1]
    assert 'href="#s"' in page and base64.b64encode(PNG_SIGNATURE).decode() in page
    with pytest.raises(ValueError, match="row 0 has 1 cells"):
        Table(("a", "b"), (("x",),))
