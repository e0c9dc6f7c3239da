"""Every figure a report draws keeps its text inside the canvas, apart and off the data (issue 23).

Checked from matplotlib's own bounding boxes after a draw, in display pixels: the tight box of all
that is drawn (titles, labels, tick labels, legends, annotations) lies inside the canvas (nothing
clipped at the edge of the PNG); no two texts overlap (colliding tick labels, titles over labels,
annotations on each other); a legend inside an axes covers none of its data points, and a legend of
the figure lies outside every axes and within 16 px of one (not detached).  The figures are those of
the identification report (plotting/fit.py) and the vehicle report (plotting/qualities.py).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "ident"))
from ident_synthetic import longitudinal_structure, noisy, responses_of  # noqa: E402

from minirotor.model import load_preset  # noqa: E402

TOLERANCE_PX = 1.0
"""Boxes may touch: anti-aliased glyph edges and rounding of the layout to whole pixels."""
DETACHED_PX = 16.0
"""Farthest a figure legend may sit from the nearest axes' box (labels included) [px at 100 dpi]."""


def _boxes_overlap(a, b) -> bool:
    return (min(a.x1, b.x1) - max(a.x0, b.x0) > TOLERANCE_PX) and (min(a.y1, b.y1) - max(a.y0, b.y0) > TOLERANCE_PX)


def _drawn_texts(fig, renderer):
    """(name, window box) of every text drawn: titles, axis labels, tick labels in view, annotations."""
    out = []
    for text in (fig._suptitle, fig._supxlabel, fig._supylabel):
        if text is not None and text.get_visible() and text.get_text().strip():
            out.append((f"suptitle {text.get_text()!r}", text.get_window_extent(renderer)))
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        texts = [ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label, *ax.texts]
        for axis, limits in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
            lo, hi = min(limits), max(limits)
            for tick, loc in zip(axis.get_major_ticks(), axis.get_majorticklocs(), strict=False):
                if lo - 1e-9 * abs(hi - lo) <= loc <= hi + 1e-9 * abs(hi - lo):
                    texts += [tick.label1, tick.label2]
        for text in texts:
            if text.get_visible() and text.get_text().strip():
                out.append((f"{text.get_text()!r} in {ax.get_title() or ax.get_ylabel()!r}",
                            text.get_window_extent(renderer)))
    return out


def check_figure_text(fig) -> None:
    """The three rules of the module docstring, on a figure (drawn here on an Agg canvas)."""
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    width, height = fig.bbox.width, fig.bbox.height
    tight = fig.get_tightbbox(renderer)  # inches
    dpi = fig.dpi
    assert tight.x0 * dpi >= -TOLERANCE_PX and tight.y0 * dpi >= -TOLERANCE_PX, f"clipped at the left/bottom: {tight}"
    assert tight.x1 * dpi <= width + TOLERANCE_PX and tight.y1 * dpi <= height + TOLERANCE_PX, (
        f"clipped at the right/top: {tight} in a {width / dpi:.2f} x {height / dpi:.2f} in canvas")
    texts = _drawn_texts(fig, renderer)
    for k, (name, box) in enumerate(texts):
        assert box.x0 >= -TOLERANCE_PX and box.x1 <= width + TOLERANCE_PX, f"{name} clipped"
        assert box.y0 >= -TOLERANCE_PX and box.y1 <= height + TOLERANCE_PX, f"{name} clipped"
        for other, box2 in texts[k + 1:]:
            assert not _boxes_overlap(box, box2), f"{name} overlaps {other}"
    axes = [ax for ax in fig.axes if ax.get_visible()]
    for ax in axes:
        legend = ax.get_legend()
        if legend is None:
            continue
        lbox = legend.get_window_extent(renderer)
        for line in ax.get_lines():
            xy = line.get_transform().transform(np.column_stack(line.get_data()).astype(float))
            xy = xy[np.all(np.isfinite(xy), axis=1)]
            inside = (xy[:, 0] > lbox.x0) & (xy[:, 0] < lbox.x1) & (xy[:, 1] > lbox.y0) & (xy[:, 1] < lbox.y1)
            assert not np.any(inside), f"the legend of {ax.get_title()!r} covers {line.get_label()!r}"
        for name, box in texts:
            assert not _boxes_overlap(lbox, box), f"the legend of {ax.get_title()!r} covers {name}"
    for legend in fig.legends:
        lbox = legend.get_window_extent(renderer)
        assert lbox.x0 >= -TOLERANCE_PX and lbox.x1 <= width + TOLERANCE_PX, "figure legend clipped"
        assert lbox.y0 >= -TOLERANCE_PX and lbox.y1 <= height + TOLERANCE_PX, "figure legend clipped"
        gaps = []
        for ax in axes:
            assert not _boxes_overlap(lbox, ax.get_window_extent(renderer)), "a figure legend over an axes"
            t = ax.get_tightbbox(renderer)
            gaps.append(max(t.y0 - lbox.y1, lbox.y0 - t.y1, t.x0 - lbox.x1, lbox.x0 - t.x1, 0.0))
        assert min(gaps) <= DETACHED_PX, f"figure legend {min(gaps):.0f} px from the nearest axes"
        for name, box in texts:
            assert not _boxes_overlap(lbox, box), f"the figure legend covers {name}"


# ------------------------------------------------------------------------- identification report
@pytest.fixture(scope="module")
def fit():
    from minirotor.ident.fit import fit_parameters
    from minirotor.ident.reduction import reduce_structure

    structure, truth = longitudinal_structure(redundant=True)
    fr = noisy(responses_of(structure, truth, omega=np.geomspace(0.5, 20.0, 191)), np.random.default_rng(7))
    return reduce_structure(fit_parameters(structure, fr, truth.with_values(Xq=0.05), warn=False))


def test_fit_bode_plots_keep_their_text_in_the_canvas(fit):
    from minirotor.plotting.fit import fit_bode_plot

    for p in fit.data.pairs:
        check_figure_text(fit_bode_plot(fit, output=p.output, input=p.input))


def test_accuracy_plot_keeps_its_legend_beside_the_bars(fit):
    from minirotor.plotting.fit import accuracy_plot

    check_figure_text(accuracy_plot(fit))


def test_verification_strips_keep_their_text_apart():
    from minirotor.flight.record import FlightRecord
    from minirotor.ident.verify import verify
    from minirotor.model.manoeuvres import doublet
    from minirotor.plotting.fit import verification_plot

    model = load_preset("r50-hover").model()
    t = np.arange(0.0, 12.0, 0.02)
    u = np.zeros((4, t.size))
    u[0] = doublet(t, amplitude=0.05, start=1.0, pulse_width=0.5)
    y = dict(zip(model.outputs, model.simulate(t, u).outputs, strict=True))
    measured = ["u", "v", "w", "p", "q", "r", "phi", "theta", "ax", "ay", "az"]
    record = FlightRecord(t, {**dict(zip(model.inputs, u, strict=True)), **{o: y[o] for o in measured}},
                          name="doublet_lat")
    for outputs in (["p", "phi", "v", "ay"], measured):
        check_figure_text(verification_plot(verify(model, record, outputs=outputs)))


# ------------------------------------------------------------------------------- vehicle report
@pytest.mark.parametrize("name", ["r50-hover", "xcell-hover"])
def test_vehicle_report_figures_keep_their_text_apart_and_off_the_data(name):
    from minirotor.plotting.qualities import quasi_steady_plot, rate_responses_plot
    from minirotor.qualities import quasi_steady_model, residualize

    preset = load_preset(name)
    model = preset.model()
    residual = residualize(model, ["a", "b", "c", "d"], name="residualised a,b,c,d")
    check_figure_text(quasi_steady_plot(model, [residual, quasi_steady_model(preset, name="Eq. 12 quasi-steady")],
                                        pairs=[("p", "lat"), ("q", "lon")]))
    check_figure_text(quasi_steady_plot(model, [residual], pairs=[("r", "ped"), ("az", "col")]))
    check_figure_text(rate_responses_plot(model, pairs=[("p", "lat"), ("q", "lon"), ("r", "ped")]))


def test_compared_rate_responses_keep_their_marks_apart():
    from minirotor.plotting.qualities import compared_rate_responses_plot

    a, b = load_preset("r50-hover").model(), load_preset("xcell-hover").model()
    check_figure_text(compared_rate_responses_plot(a, b, pairs=[("p", "lat"), ("q", "lon"), ("r", "ped")],
                                                   title="r50-hover and xcell-hover: rate responses"))
