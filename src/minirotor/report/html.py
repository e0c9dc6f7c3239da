"""Self-contained HTML report of an identification: one file, images embedded as base64 PNG.

Sections: the fit report (costs per pair, estimates ± CR bound, CR %, I %, correlations, reduction
log), a Bode overlay with coherence for every fitted pair, the CR/I bar chart, the verification time
histories with J_rms and TIC, and the identified model's flying qualities when given.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from ..plotting.fit import accuracy_plot, fit_bode_plot, verification_plot
from .document import STYLE, Figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure as MplFigure

    from ..ident.results import FitResult
    from ..ident.verify import VerificationResult

__all__ = ["figure_to_data_uri", "identification_html", "write_identification_report"]


class Summarised(Protocol):
    """A result with a text ``summary()`` (e.g. :class:`~minirotor.qualities.FlyingQualities`)."""

    def summary(self) -> str: ...

def figure_to_data_uri(fig: MplFigure, *, dpi: int = 110) -> str:
    """PNG of a matplotlib figure as a ``data:image/png;base64,...`` URI."""
    return Figure.of(fig, "", dpi=dpi).data_uri


def _img(uri: str, alt: str) -> str:
    return f'<img src="{uri}" alt="{html.escape(alt)}">'


def identification_html(
    fit: FitResult,
    *,
    verifications: Sequence[VerificationResult] = (),
    qualities: Summarised | None = None,
    title: str = "minirotor identification report",
    extra: str = "",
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
        An HTML fragment inserted after the title (e.g. a table of identified against true values).

    Returns
    -------
    str
    """
    e = html.escape
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{e(title)}</title><style>{STYLE}</style></head><body>",
        f"<h1>{e(title)}</h1>",
        f'<p class="note">generated {datetime.now(UTC):%Y-%m-%d %H:%M UTC} by minirotor; cost and '
        "accuracy conventions of CIFER (J per pair with W_g = 1, W_p = 0.01745, coherence weighting; "
        f"Hessian convention: {e(fit.accuracy.convention)}).</p>",
        extra,
        fit.summary().as_html(),
        "<h2>Frequency responses: flight data against identified model</h2>",
        '<div class="grid figs">',
    ]
    for p in fit.data.pairs:
        parts.append(_img(figure_to_data_uri(fit_bode_plot(fit, output=p.output, input=p.input)), p.label))
    parts.append("</div>")
    parts += ["<h2>Parameter accuracy</h2>", '<div class="figs">',
              _img(figure_to_data_uri(accuracy_plot(fit)), "CR and I bar chart"), "</div>"]
    if verifications:
        parts.append("<h2>Time-domain verification (VERIFY)</h2>")
        head = "<tr><th>manoeuvre</th><th>J_rms</th>" + "<th>TIC</th>" + "</tr>"
        rows = "".join(
            f"<tr><td>{e(v.name)}</td><td>{v.j_rms:.3g}</td><td>"
            + ", ".join(f"{o} {t:.3f}" for o, t in zip(v.outputs, v.tic, strict=True))
            + "</td></tr>"
            for v in verifications
        )
        parts.append(f"<table><thead>{head}</thead><tbody>{rows}</tbody></table>")
        parts.append('<p class="note">J_rms with unit weights in deg, deg/s, ft/s, ft/s² (guideline ≤ 1–2); '
                     "TIC guideline ≤ 0.25–0.30.  Only output biases and input reference shifts were "
                     "estimated.</p>")
        parts.append('<div class="figs">')
        for v in verifications:
            parts.append(f"<pre>{e(v.summary())}</pre>")
            parts.append(_img(figure_to_data_uri(verification_plot(v)), v.name))
        parts.append("</div>")
    if qualities is not None:
        parts.append("<h2>Flying qualities of the identified model</h2>")
        parts.append(f"<pre>{e(qualities.summary())}</pre>")
    parts.append("</body></html>")
    return "\n".join(parts)


def write_identification_report(
    directory: str | Path,
    fit: FitResult,
    *,
    verifications: Sequence[VerificationResult] = (),
    qualities: Summarised | None = None,
    title: str = "minirotor identification report",
    extra: str = "",
) -> Path:
    """Write ``index.html`` (self-contained) into ``directory`` and return its path."""
    folder = Path(directory)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "index.html"
    path.write_text(
        identification_html(fit, verifications=verifications, qualities=qualities, title=title, extra=extra),
        encoding="utf-8",
    )
    return path
