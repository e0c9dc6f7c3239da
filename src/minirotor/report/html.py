"""Self-contained HTML report of an identification: one file, images embedded as base64 PNG.

Layout: the title, a box listing every failed guideline (or saying that all are met), a table of
contents, then the sections: the fit report (costs per pair, estimates ± CR bound, CR %, I %,
correlations, reduction log), a Bode overlay with coherence for every fitted pair, the CR/I bar chart,
the verification time histories with J_rms and TIC, and the identified model's flying qualities when
given.  Figures are PNGs reduced to an adaptive 256-colour palette (:func:`png_bytes`), which keeps a
demo report with 25–30 figures near 1 MB (:data:`PNG_DPI`).
"""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Callable, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

__all__ = ["figure_to_data_uri", "png_bytes", "identification_html", "write_identification_report", "PNG_DPI"]

PNG_DPI = 100
"""Resolution of report figures [dots per inch]: a 7-inch figure is 700 px wide, the page's column."""

_STYLE = """
body { font-family: -apple-system, 'Segoe UI', Helvetica, Arial, sans-serif; margin: 2em auto; max-width: 1100px;
       color: #222; line-height: 1.4; }
h1 { border-bottom: 2px solid #1f4e79; padding-bottom: .2em; }
h2 { color: #1f4e79; margin-top: 1.6em; }
h3 { color: #333; margin-bottom: .3em; }
table { border-collapse: collapse; font-size: 0.9em; margin: .4em 0 1em 0; }
th, td { border: 1px solid #ccc; padding: 2px 8px; text-align: right; }
th { background: #eef3f8; }
td:first-child, th:first-child { text-align: left; }
.figs img { max-width: 100%; margin: .3em 0; }
.grid { display: grid; grid-template-columns: repeat(auto-fill, minmax(480px, 1fr)); gap: 8px; }
.note { color: #555; font-size: 0.9em; }
pre { background: #f6f6f6; padding: .6em; overflow-x: auto; }
.failures { border: 2px solid #c0392b; background: #fdf2f0; padding: .4em 1em; margin: 1em 0; }
.failures h2 { color: #c0392b; margin: .2em 0; font-size: 1.15em; }
.passed { border: 2px solid #2e7d32; background: #f1f8f1; padding: .4em 1em; margin: 1em 0; }
nav.toc { font-size: 0.9em; background: #f7f9fb; padding: .3em 1em; border: 1px solid #dde5ee; }
nav.toc a { color: #1f4e79; text-decoration: none; }
figure { margin: 0; }
figcaption { color: #555; font-size: 0.85em; }
"""


def png_bytes(fig: Any, *, dpi: int = PNG_DPI) -> bytes:
    """PNG of a matplotlib figure, quantised to an adaptive 256-colour palette (3–4× smaller; line
    plots keep their look).  Falls back to the full-colour PNG when Pillow cannot quantise it."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    try:
        from PIL import Image  # a dependency of matplotlib

        image = Image.open(io.BytesIO(buf.getvalue())).convert("RGB")
        small = io.BytesIO()
        image.quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(small, format="PNG", optimize=True)
    except (ImportError, OSError, ValueError):
        return buf.getvalue()
    return small.getvalue() if small.tell() < buf.tell() else buf.getvalue()


def figure_to_data_uri(fig: Any, *, dpi: int = PNG_DPI) -> str:
    """PNG of a matplotlib figure (:func:`png_bytes`) as a ``data:image/png;base64,...`` URI."""
    return "data:image/png;base64," + base64.b64encode(png_bytes(fig, dpi=dpi)).decode("ascii")


def failures_box(failures: Sequence[str], *, passed: str = "Every guideline is met.") -> str:
    """The box at the top of a report: each failed guideline, or one line saying all are met."""
    if not failures:
        return f'<div class="passed">{html.escape(passed)}</div>'
    items = "".join(f"<li>{html.escape(f)}</li>" for f in failures)
    return (f'<div class="failures"><h2>Guidelines not met ({len(failures)})</h2><ul>{items}</ul>'
            '<p class="note">Guidelines: J_ave ≤ 100, J per pair ≤ 200, CR ≤ 20 %, I ≤ 10 % (docs/method.md §5); '
            "J_rms ≤ 2 and TIC ≤ 0.3 on the outputs a manoeuvre excites (§6).</p></div>")


def toc(entries: Sequence[tuple[str, str]]) -> str:
    """A table of contents: (anchor, title) pairs as links."""
    links = "".join(f'<li><a href="#{html.escape(a)}">{html.escape(t)}</a></li>' for a, t in entries)
    return f'<nav class="toc"><b>Contents</b><ul>{links}</ul></nav>'


def _img(uri: str, alt: str) -> str:
    return f'<img src="{uri}" alt="{html.escape(alt)}">'


def identification_html(
    fit: Any,
    *,
    verifications: Sequence[Any] = (),
    qualities: Any = None,
    title: str = "minirotor identification report",
    extra: str = "",
    extra_toc: Sequence[tuple[str, str]] = (),
    failures: Sequence[str] = (),
    progress: Callable[[str], None] | None = None,
) -> str:
    """The complete HTML page of an identification.

    Parameters
    ----------
    fit : FitResult
    verifications : sequence of VerificationResult
    qualities : object with ``summary()``, optional
        Flying qualities of the identified model (``minirotor.qualities``); its summary is embedded.
    title : str
    extra : str
        An HTML fragment inserted after the contents (e.g. a table of identified against true values).
    extra_toc : sequence of (anchor, title)
        Contents entries of the ``extra`` fragment's headings (their ``id``).
    failures : sequence of str
        Further failed checks for the box at the top, beside the fit's and the verification's own.
    progress : callable, optional
        Called with one line per drawn figure (e.g. ``minirotor.cli._output.Progress``).

    Returns
    -------
    str
    """
    from ..plotting.fit import accuracy_plot, fit_bode_plot, verification_plot

    say = progress or (lambda message: None)
    e = html.escape
    problems = [*fit.guideline_failures(), *failures]
    for v in verifications:
        if v.j_rms > 2.0:
            problems.append(f"verification {v.name}: J_rms = {v.j_rms:.3g} > 2")
        tic = getattr(v, "largest_excited_tic", float("nan"))
        if tic == tic and tic > 0.3:  # NaN when no output is excited
            problems.append(f"verification {v.name}: TIC = {tic:.3f} > 0.3 on an excited output")
    entries = [*extra_toc, ("fit", "Fit report"), ("responses", "Frequency responses"),
               ("accuracy", "Parameter accuracy")]
    if verifications:
        entries.append(("verification", "Time-domain verification"))
    if qualities is not None:
        entries.append(("qualities", "Flying qualities"))
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{e(title)}</title><style>{_STYLE}</style></head><body>",
        f"<h1>{e(title)}</h1>",
        failures_box(problems),
        f'<p class="note">generated {datetime.now(UTC):%Y-%m-%d %H:%M UTC} by minirotor; cost and '
        "accuracy conventions of CIFER (J per pair with W_g = 1, W_p = 0.01745, coherence weighting; "
        f"Hessian convention: {e(fit.accuracy.convention)}; docs/method.md §5).</p>",
        toc(entries),
        extra,
        '<div id="fit">', fit.summary().as_html(), "</div>",
        '<h2 id="responses">Frequency responses: flight data against identified model</h2>',
        '<p class="note">Magnitude in dB of the output per unit input (SI per full deflection), phase in '
        "degrees, coherence γ²; dots: the points the fit uses.</p>",
        '<div class="grid figs">',
    ]
    n = len(fit.data.pairs)
    for k, p in enumerate(fit.data.pairs, 1):
        say(f"report: Bode plot {k}/{n} ({p.label})")
        parts.append(_img(figure_to_data_uri(fit_bode_plot(fit, output=p.output, input=p.input)), p.label))
    parts.append("</div>")
    say("report: accuracy chart")
    parts += ['<h2 id="accuracy">Parameter accuracy</h2>', '<div class="figs">',
              _img(figure_to_data_uri(accuracy_plot(fit)), "CR and I bar chart"), "</div>"]
    if verifications:
        parts.append('<h2 id="verification">Time-domain verification (VERIFY)</h2>')
        head = "<tr><th>manoeuvre</th><th>J_rms</th><th>max TIC (excited)</th><th>TIC per output</th></tr>"
        rows = "".join(
            f"<tr><td>{e(v.name)}</td><td>{v.j_rms:.3g}</td>"
            f"<td>{getattr(v, 'largest_excited_tic', float('nan')):.3f}</td><td>"
            + ", ".join(f"{o} {t:.3f}" + ("" if x else "*")
                        for o, t, x in zip(v.outputs, v.tic, getattr(v, "excited", None) or (True,) * len(v.tic),
                                           strict=True))
            + "</td></tr>"
            for v in verifications
        )
        parts.append(f"<table><thead>{head}</thead><tbody>{rows}</tbody></table>")
        parts.append('<p class="note">J_rms with unit weights per deg, deg/s, ft/s, ft/s² (the book\'s units; '
                     "guideline ≤ 1–2); TIC guideline ≤ 0.25–0.30; * not excited by the manoeuvre (TIC not "
                     "meaningful, left out).  Only output biases and input reference shifts were estimated.  "
                     "Values in SI, angles in degrees.</p>")
        parts.append('<div class="figs">')
        for k, v in enumerate(verifications, 1):
            say(f"report: verification plot {k}/{len(verifications)} ({v.name})")
            parts.append(f"<pre>{e(v.summary())}</pre>")
            parts.append(_img(figure_to_data_uri(verification_plot(v)), v.name))
        parts.append("</div>")
    if qualities is not None:
        parts.append('<h2 id="qualities">Flying qualities of the identified model</h2>')
        summary = qualities.summary()
        as_html = getattr(summary, "as_html", None)
        parts.append(as_html() if callable(as_html) else f"<pre>{e(str(summary))}</pre>")
    parts.append("</body></html>")
    return "\n".join(parts)


def write_identification_report(
    directory: str | Path,
    fit: Any,
    *,
    verifications: Sequence[Any] = (),
    qualities: Any = None,
    title: str = "minirotor identification report",
    extra: str = "",
    extra_toc: Sequence[tuple[str, str]] = (),
    failures: Sequence[str] = (),
    progress: Callable[[str], None] | None = None,
) -> Path:
    """Write ``index.html`` (self-contained) into ``directory`` and return its path.

    The keywords are those of :func:`identification_html`; ``progress`` gets one line per figure.
    """
    folder = Path(directory)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "index.html"
    text = identification_html(fit, verifications=verifications, qualities=qualities, title=title, extra=extra,
                               extra_toc=extra_toc, failures=failures, progress=progress)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)  # no half-written report
    return path
