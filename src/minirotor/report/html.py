"""Report of an identification: a self-contained HTML page (images embedded as base64 PNG) and its
Markdown twin, both from one document (:mod:`minirotor.report.document`).

Sections: the fit report (costs per pair, estimates ± CR bound, CR %, I %, correlations, reduction
log), a Bode overlay with coherence for every fitted pair, the CR/I bar chart, the verification time
histories with J_rms and TIC, and the identified model's flying qualities when given.
"""

from __future__ import annotations

import html
import re
from collections.abc import Callable, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from ..plotting.fit import accuracy_plot, fit_bode_plot, verification_plot
from .document import Block, Figure, Html, Paragraph, Preformatted, Section, Table, render_html, write_document

if TYPE_CHECKING:
    from matplotlib.figure import Figure as MplFigure

    from ..ident.results import FitResult
    from ..ident.verify import VerificationResult

__all__ = ["figure_to_data_uri", "identification_sections", "identification_html", "write_identification_report"]


class Summarised(Protocol):
    """A result with a text ``summary()`` (e.g. :class:`~minirotor.qualities.FlyingQualities`)."""

    def summary(self) -> str: ...

def figure_to_data_uri(fig: MplFigure, *, dpi: int = 110) -> str:
    """PNG of a matplotlib figure as a ``data:image/png;base64,...`` URI."""
    return Figure.of(fig, "", dpi=dpi).data_uri


def identification_sections(
    fit: FitResult,
    *,
    verifications: Sequence[VerificationResult] = (),
    qualities: Summarised | None = None,
    progress: Callable[[str], None] | None = None,
) -> list[Section]:
    """The identification report as a document (:mod:`minirotor.report.document`), figures drawn once.

    Parameters
    ----------
    fit : FitResult
    verifications : sequence of VerificationResult
    qualities : object with a text ``summary()``, optional
        Flying qualities of the identified model (``minirotor.qualities``); its summary is embedded.
    progress : callable(str), optional
        Called with one line per figure drawn (the command line prints it on stderr).

    Returns
    -------
    list of Section
    """
    say = progress or (lambda _m: None)
    report = fit.report()
    bode = []
    for k, p in enumerate(fit.data.pairs, 1):
        bode.append(Figure.of(fit_bode_plot(fit, output=p.output, input=p.input), f"bode-{_slug(p.label)}.png",
                              p.label))
        say(f"report: Bode plot {k}/{fit.data.n_pairs} ({p.label})")
    # every chapter has an anchor, so the page opens with a table of contents (document.render_html)
    out = [Section("Fit report", (Html(report.as_html(), report.as_markdown()),), anchor="fit"),
           Section("Frequency responses: flight data against identified model", tuple(bode), grid=True,
                   anchor="responses"),
           Section("Parameter accuracy", (Figure.of(accuracy_plot(fit), "accuracy.png", "CR and I bar chart"),),
                   anchor="accuracy")]
    if verifications:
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
        for v in verifications:
            blocks += [Preformatted(v.summary()), Figure.of(verification_plot(v), f"verify-{_slug(v.name)}.png")]
            say(f"report: verification plot ({v.name})")
        out.append(Section("Time-domain verification (VERIFY)", tuple(blocks), anchor="verification"))
    if qualities is not None:
        out.append(Section("Flying qualities of the identified model", (Preformatted(qualities.summary()),),
                           anchor="qualities"))
    return out


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


def failures_box(failures: Sequence[str], *, passed: str = "Every guideline is met.") -> str:
    """The box at the top of a report: each failed guideline, or one line saying all are met."""
    if not failures:
        return f'<div class="passed">{html.escape(passed)}</div>'
    items = "".join(f"<li>{html.escape(f)}</li>" for f in failures)
    return (f'<div class="failures"><h2>Guidelines not met ({len(failures)})</h2><ul>{items}</ul>'
            '<p class="note">Guidelines: J_ave ≤ 100, J per pair ≤ 200, CR ≤ 20 %, I ≤ 10 % (docs/method.md §5); '
            "J_rms ≤ 2 and TIC ≤ 0.3 on the outputs a manoeuvre excites (§6).</p></div>")


_BOX_STYLE = ('<style>.failures { border: 2px solid #c0392b; background: #fdf2f0; padding: .4em 1em; margin: 1em 0; }'
              ".failures h2 { color: #c0392b; margin: .2em 0; font-size: 1.15em; }"
              ".passed { border: 2px solid #2e7d32; background: #f1f8f1; padding: .4em 1em; margin: 1em 0; }</style>")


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
    """The caller's fragment first, after the contents (so the contents stay at the top of the page)."""
    return ([Section("", (Html(extra),))] if extra else []) + sections


def _intro(fit: FitResult, extra: str, verifications: Sequence[VerificationResult] = ()) -> list[Block]:
    box = Html(_BOX_STYLE + failures_box(_problems(fit, verifications)))
    return [box, Paragraph(f"generated {datetime.now(UTC):%Y-%m-%d %H:%M UTC} by minirotor; cost and accuracy "
                      "conventions of CIFER (J per pair with W_g = 1, W_p = 0.01745, coherence weighting; "
                      f"Hessian convention: {fit.accuracy.convention}).", note=True)]


def identification_html(
    fit: FitResult,
    *,
    verifications: Sequence[VerificationResult] = (),
    qualities: Summarised | None = None,
    title: str = "minirotor identification report",
    extra: str = "",
) -> str:
    """The complete HTML page of an identification (:func:`identification_sections`, rendered).

    Parameters
    ----------
    fit : FitResult
    verifications : sequence of VerificationResult
    qualities : object with a text ``summary()``, optional
    title : str
    extra : str
        An HTML fragment inserted after the title (e.g. a table of identified against true values).

    Returns
    -------
    str
    """
    sections = identification_sections(fit, verifications=verifications, qualities=qualities)
    return render_html(title, _with_extra(extra, sections), intro=_intro(fit, extra, verifications))


def write_identification_report(
    directory: str | Path,
    fit: FitResult,
    *,
    verifications: Sequence[VerificationResult] = (),
    qualities: Summarised | None = None,
    title: str = "minirotor identification report",
    extra: str = "",
    progress: Callable[[str], None] | None = None,
) -> Path:
    """Write ``index.html`` (self-contained), ``report.md`` and its PNGs into ``directory``.

    Returns
    -------
    Path
        The ``index.html`` written.
    """
    sections = identification_sections(fit, verifications=verifications, qualities=qualities, progress=progress)
    files = write_document(directory, title, _with_extra(extra, sections), intro=_intro(fit, extra, verifications))
    return files["html"]
