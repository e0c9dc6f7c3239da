"""Self-contained HTML report of an identification: one file, images embedded as base64 PNG.

Sections: the fit report (costs per pair, estimates ± CR bound, CR %, I %, correlations, reduction
log), a Bode overlay with coherence for every fitted pair, the CR/I bar chart, the verification time
histories with J_rms and TIC, and the identified model's flying qualities when given.
"""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

__all__ = ["figure_to_data_uri", "identification_html", "write_identification_report"]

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
"""


def figure_to_data_uri(fig: Any, *, dpi: int = 110) -> str:
    """PNG of a matplotlib figure as a ``data:image/png;base64,...`` URI."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _img(uri: str, alt: str) -> str:
    return f'<img src="{uri}" alt="{html.escape(alt)}">'


def identification_html(
    fit: Any,
    *,
    verifications: Sequence[Any] = (),
    qualities: Any = None,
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
    from ..plotting.fit import accuracy_plot, fit_bode_plot, verification_plot

    e = html.escape
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{e(title)}</title><style>{_STYLE}</style></head><body>",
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
) -> Path:
    """Write ``index.html`` (self-contained) into ``directory`` and return its path."""
    folder = Path(directory)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "index.html"
    from .._files import write_text

    write_text(
        path,
        identification_html(fit, verifications=verifications, qualities=qualities, title=title, extra=extra),
        encoding="utf-8",
    )
    return path
