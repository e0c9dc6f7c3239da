"""Report of an identification: a self-contained HTML page (images embedded as base64 PNG) and its
Markdown twin, both from one document (:mod:`minirotor.report.document`).

The page opens with its lead box (:func:`lead`): the pipeline's verdict, its reasons and cautions, and
inside it the guidelines the fit does not meet, in the verdict's colour.  Then the contents, the pair
selection (each excluded pair once), the caller's chapters (the demo's identified against true
values), the fit report (statistics beside the costs per pair, estimates ± CR bound, CR %, I %,
correlations, reduction log), a Bode overlay with coherence for every fitted pair, the CR/I bar chart,
the verification time histories with J_rms and TIC, and the identified model's flying qualities.
"""

from __future__ import annotations

import html
import re
from collections.abc import Callable, Sequence
from dataclasses import replace
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from .._table import md_escape
from ..plotting.fit import accuracy_plot, fit_bode_plot, verification_plot
from .document import (
    Block,
    Figure,
    Html,
    Lead,
    Paragraph,
    Preformatted,
    Section,
    Table,
    _html_block,
    _md_block,
    render_html,
    write_document,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure as MplFigure

    from ..ident.pipeline import IdentificationResult
    from ..ident.results import FitResult
    from ..ident.results import Section as ReportSection
    from ..ident.verify import VerificationResult

__all__ = ["FIGURE_DPI", "figure_to_data_uri", "identification_sections", "identification_html", "lead",
           "write_identification_report"]


class Summarised(Protocol):
    """A result with a text ``summary()`` (e.g. :class:`~minirotor.qualities.FlyingQualities`)."""

    def summary(self) -> str: ...


def figure_to_data_uri(fig: MplFigure, *, dpi: int = 110) -> str:
    """PNG of a matplotlib figure as a ``data:image/png;base64,...`` URI."""
    return Figure.of(fig, "", dpi=dpi).data_uri


def identification_sections(
    fit: FitResult,
    *,
    result: IdentificationResult | None = None,
    verifications: Sequence[VerificationResult] = (),
    qualities: Summarised | None = None,
    chapters: Sequence[Section] = (),
    appendix: Sequence[Section] = (),
    progress: Callable[[str], None] | None = None,
) -> list[Section]:
    """The identification report as a document (:mod:`minirotor.report.document`), figures drawn once.

    Parameters
    ----------
    fit : FitResult
    result : IdentificationResult, optional
        The pipeline's result (:func:`minirotor.ident.pipeline.identify`): its pair selection and any
        section of its report that the fit's own report has not (its verdict is :func:`lead`).
    verifications : sequence of VerificationResult
    qualities : object with a text ``summary()``, optional
        Flying qualities of the identified model (``minirotor.qualities``); its summary is embedded.
    chapters, appendix : sequence of Section
        The caller's chapters after the selection (e.g. the demo's identified against true values) and
        at the end.
    progress : callable(str), optional
        Called with one line per figure drawn (the command line prints it on stderr).

    Returns
    -------
    list of Section
    """
    say = progress or (lambda _m: None)
    bode = []
    for k, p in enumerate(fit.data.pairs, 1):
        bode.append(Figure.of(fit_bode_plot(fit, output=p.output, input=p.input), f"bode-{_slug(p.label)}.png",
                              p.label, dpi=FIGURE_DPI))
        say(f"report: Bode plot {k}/{fit.data.n_pairs} ({p.label})")
    out = [*_result_chapters(result, fit), *chapters]
    out += [Section("Fit report", (_fit_report(fit, excluded=result is None),), anchor="fit"),
            Section("Frequency responses: flight data against identified model", tuple(bode), grid=True,
                    anchor="responses"),
            Section("Parameter accuracy", (Figure.of(accuracy_plot(fit), "accuracy.png", "CR and I bar chart",
                                                     dpi=FIGURE_DPI),), anchor="accuracy")]
    if verifications:
        out += _verification_chapter(verifications, say)
    if qualities is not None:
        out.append(Section("Flying qualities of the identified model", (Preformatted(qualities.summary()),),
                           anchor="qualities"))
    return [*out, *appendix]


FIGURE_DPI = 100
"""Resolution of the identification report's figures: each is drawn at the size it is shown at 1280 px
(three Bode plots or two verification strips side by side), so the page does not scale its text down."""


def _report_blocks(sec: ReportSection) -> list[Block]:
    """One section of a fixed-layout report (:class:`minirotor.ident.results.Report`) as blocks."""
    blocks: list[Block] = []
    if sec.lines:
        blocks.append(Html("<ul>" + "".join(f"<li>{html.escape(x)}</li>" for x in sec.lines) + "</ul>",
                           "\n".join(f"- {md_escape(' '.join(x.split()))}" for x in sec.lines)))
    if sec.rows:
        blocks.append(Table(sec.header, sec.rows))
    return blocks


def _fragment(sec: ReportSection) -> Html:
    """A level-3 sub-section (heading and blocks) as one fragment, to be laid out beside another."""
    blocks = _report_blocks(sec)
    page = "".join(_html_block(b) for b in blocks)
    md = "\n\n".join(_md_block(b, "figures") for b in blocks)
    return Html(f"<div><h3>{html.escape(sec.title)}</h3>{page}</div>",
                f"### {md_escape(' '.join(sec.title.split()))}\n\n{md}")


_GUIDELINES = "Guidelines"
"""The fit report's section that lists failed guidelines: the page shows them in its lead box."""


def _fit_report(fit: FitResult, *, excluded: bool) -> Html:
    """The fit's report: statistics beside the costs per pair, then parameters, correlations, reduction.

    ``excluded``: keep the fit's own list of excluded pairs (a fit without a pipeline result; with one,
    the pair selection lists them, once)."""
    sections = [sec for sec in fit.report().sections if sec.title != _GUIDELINES]
    if not excluded:
        sections = [replace(sec, lines=()) if sec.title == "Costs per pair" else sec for sec in sections]
    parts = [_fragment(sec) for sec in sections]
    head, rest = parts[:2], parts[2:]
    page = '<div class="cols">' + "".join(p.html for p in head) + "</div>" + "".join(p.html for p in rest)
    return Html(page, "\n\n".join(p.markdown for p in parts))


def _result_chapters(result: IdentificationResult | None, fit: FitResult) -> list[Section]:
    """The pipeline result's own sections after its verdict: the pair selection (each excluded pair once,
    grouped by reason), then any section the fit's report has not (warnings, and whatever the pipeline
    adds), each its own chapter."""
    if result is None:
        return []
    sections = result.report().sections[1:]  # the first is the verdict: the page's lead box
    fit_titles = {sec.title for sec in fit.report().sections}
    out = []
    for k, sec in enumerate(sections):
        if k == 0:  # the pair selection
            lines = tuple(x for x in sec.lines if not x.startswith("excluded "))
            blocks = _report_blocks(replace(sec, lines=lines, rows=()))
            why: dict[str, list[str]] = {}
            for (o, i), reason in result.selection.excluded.items():
                why.setdefault(reason, []).append(f"{o}/{i}")
            if why:
                blocks.append(Table(("excluded pairs", "why"), tuple((", ".join(v), r) for r, v in why.items()),
                                    title=f"Pairs not fitted ({len(result.selection.excluded)})"))
            out.append(Section(sec.title, tuple(blocks), anchor="selection"))
        elif sec.title not in fit_titles and not sec.title.startswith("Verification"):
            out.append(Section(sec.title, tuple(_report_blocks(sec))))
    return out


def _verification_chapter(verifications: Sequence[VerificationResult],
                          say: Callable[[str], None]) -> list[Section]:
    rows = tuple((v.name, f"{v.j_rms:.3g}", f"{v.largest_excited_tic:.3f}",
                  ", ".join(f"{o} {t:.3f}" + ("" if x else "*")
                            for o, t, x in zip(v.outputs, v.tic, v.excited_flags, strict=True)))
                 for v in verifications)
    blocks: list[Block] = [
        Table(("manoeuvre", "J_rms", "max TIC (excited)", "TIC per output"), rows),
        Paragraph("J_rms with unit weights per deg, deg/s, ft/s, ft/s² (the book's units; guideline ≤ 1–2); "
                  "TIC guideline ≤ 0.25–0.30; * not excited by the manoeuvre (TIC not meaningful, left out).  "
                  "Only output biases and input reference shifts were estimated; values in SI, angles in "
                  "degrees.", note=True)]
    blocks.append(Preformatted("\n\n".join(v.summary() for v in verifications),
                               collapsed="TIC, bias and reference shift per signal of each manoeuvre"))
    figures = []
    for v in verifications:
        figures.append(Figure.of(verification_plot(v), f"verify-{_slug(v.name)}.png", v.name, dpi=FIGURE_DPI))
        say(f"report: verification plot ({v.name})")
    return [Section("Time-domain verification (VERIFY)", tuple(blocks), anchor="verification"),
            Section("", tuple(figures), grid=True, wide=True)]


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


GUIDELINE_NOTE = ("Guidelines: J_ave ≤ 100, J per pair ≤ 200, CR ≤ 20 %, I ≤ 10 % (docs/method.md §5); "
                  "J_rms ≤ 2 and TIC ≤ 0.3 on the outputs a manoeuvre excites (§6).")


def lead(fit: FitResult, result: IdentificationResult | None = None,
         verifications: Sequence[VerificationResult] = ()) -> Lead:
    """The box that opens the page: the verdict (its lines as the pipeline words them) with the failed
    guidelines inside it, in the verdict's colour; without a pipeline result, the fit's own status.

    The guideline list never contradicts the verdict: a trustworthy result's failed guidelines are
    listed as what they are (estimates the data determine poorly), not as an alarm of their own."""
    problems = _problems(fit, verifications)
    if result is not None:
        verdict = result.report().sections[0].lines
        headline, lines = (verdict[0] if verdict else result.headline()), tuple(verdict[1:])
        kind, tone = "verdict", ("good" if result.trustworthy else "bad")
    else:
        headline = (f"fit {'converged' if fit.converged else 'did NOT converge'}: J_ave = {fit.average_cost:.4g} "
                    f"over {fit.data.n_pairs} pairs, {len(fit.accuracy.names)} free parameters")
        lines, kind = (), "fit"
        tone = "good" if fit.converged and not problems else "bad"
    if not problems:
        return Lead(kind, headline, lines, tone, notes_title="Every guideline is met.", remark=GUIDELINE_NOTE)
    remark = GUIDELINE_NOTE
    if tone == "good":
        remark += "  The verdict above states what makes a result untrustworthy (its reasons, when there are any)."
    return Lead(kind, headline, lines, tone, notes_title=f"Guidelines not met ({len(problems)})",
                notes=tuple(problems), remark=remark)


def _problems(fit: FitResult, verifications: Sequence[VerificationResult]) -> list[str]:
    """Every failed guideline of the fit and of the verification (excited outputs only)."""
    out = list(fit.guideline_failures())
    for v in verifications:
        if v.j_rms > 2.0:
            out.append(f"verification {v.name}: J_rms = {v.j_rms:.3g} > 2")
        tic = v.largest_excited_tic
        if tic == tic and tic > 0.3:  # NaN when no output is excited
            out.append(f"verification {v.name}: TIC = {tic:.3f} > 0.3 on an excited output")
    return out


def _with_extra(extra: str, sections: list[Section]) -> list[Section]:
    """The caller's HTML fragment first, after the contents (so the contents stay at the top of the page)."""
    return ([Section("", (Html(extra),))] if extra else []) + sections


def _intro(fit: FitResult, result: IdentificationResult | None,
           verifications: Sequence[VerificationResult] = ()) -> list[Block]:
    return [lead(fit, result, verifications),
            Paragraph(f"generated {datetime.now(UTC):%Y-%m-%d %H:%M UTC} by minirotor; cost and accuracy "
                      "conventions of CIFER (J per pair with W_g = 1, W_p = 0.01745, coherence weighting; "
                      f"Hessian convention: {fit.accuracy.convention}).", note=True)]


def identification_html(
    fit: FitResult,
    *,
    result: IdentificationResult | None = None,
    verifications: Sequence[VerificationResult] = (),
    qualities: Summarised | None = None,
    title: str = "minirotor identification report",
    extra: str = "",
    chapters: Sequence[Section] = (),
    appendix: Sequence[Section] = (),
) -> str:
    """The complete HTML page of an identification (:func:`identification_sections`, rendered).

    Parameters
    ----------
    fit : FitResult
    result : IdentificationResult, optional
        The pipeline's result: its verdict opens the page.
    verifications : sequence of VerificationResult
    qualities : object with a text ``summary()``, optional
    title : str
    extra : str
        An HTML fragment inserted after the contents (no Markdown form; ``chapters`` have one).
    chapters, appendix : sequence of Section

    Returns
    -------
    str
    """
    sections = identification_sections(fit, result=result, verifications=verifications, qualities=qualities,
                                       chapters=chapters, appendix=appendix)
    return render_html(title, _with_extra(extra, sections), intro=_intro(fit, result, verifications))


def write_identification_report(
    directory: str | Path,
    fit: FitResult,
    *,
    result: IdentificationResult | None = None,
    verifications: Sequence[VerificationResult] = (),
    qualities: Summarised | None = None,
    title: str = "minirotor identification report",
    extra: str = "",
    chapters: Sequence[Section] = (),
    appendix: Sequence[Section] = (),
    progress: Callable[[str], None] | None = None,
) -> Path:
    """Write ``index.html`` (self-contained), ``report.md`` and its PNGs into ``directory``.

    Parameters as :func:`identification_html`.

    Returns
    -------
    Path
        The ``index.html`` written.
    """
    sections = identification_sections(fit, result=result, verifications=verifications, qualities=qualities,
                                       chapters=chapters, appendix=appendix, progress=progress)
    files = write_document(directory, title, _with_extra(extra, sections), intro=_intro(fit, result, verifications))
    return files["html"]
