"""Flying-qualities plots: full vs quasi-steady Bode (seed Figs. 8–9) and rate responses with their
gain at 1 rad/s and −135° phase bandwidth marked (Figs. 5–6), and the rate sensitivity of Tables 3
and 7 (the quasi-steady steady state, Eq. 15) as a level: the same value the tables print.

Degrees, dB and the figure live only here; the numbers come from :mod:`minirotor.qualities`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .. import units
from .._typing import ComplexArray, FloatArray
from ..errors import ParameterError, QualitiesError
from ..model import LinearModel
from ..qualities.angular import flying_qualities
from ..qualities.bandwidth import GAIN_OMEGA, FrequencyMetrics, frequency_metrics
from ..qualities.phase import model_phase
from ..qualities.quasisteady import departure_frequency

__all__ = ["quasi_steady_plot", "rate_response_plot", "rate_responses_plot", "compared_rate_responses_plot",
           "table_rate_sensitivity"]

_LABELS = {"lat": r"\delta_{lat}", "lon": r"\delta_{lon}", "ped": r"\delta_{ped}", "col": r"\delta_{col}"}
_STYLES = ("--", "-.", ":")


def _axes_grid(ax: Sequence[Axes] | np.ndarray | None, n_columns: int) -> tuple[Figure, np.ndarray]:
    if ax is None:
        # a Figure outside pyplot's registry: nothing accumulates when scripts make many plots
        fig = Figure(figsize=(5.2 * n_columns, 6.4), layout="constrained")
        grid = fig.subplots(2, n_columns, sharex="col", squeeze=False)
        return fig, grid
    grid = np.asarray(ax, dtype=object).reshape(2, n_columns)
    return grid[0, 0].figure, grid


def _unwrapped_deg(H: ComplexArray) -> FloatArray:
    phase = np.unwrap(np.angle(H))
    phase -= 2 * np.pi * np.round(phase[0] / (2 * np.pi))  # lowest-frequency phase in [-180, 180]
    return units.deg(phase)


def quasi_steady_plot(full: LinearModel, reduced: LinearModel | Sequence[LinearModel], *,
                      pairs: Sequence[tuple[str, str]] = (("p", "lat"), ("q", "lon")),
                      omega: FloatArray | None = None, tolerance_db: float = 1.0,
                      ax: Sequence[Axes] | np.ndarray | None = None) -> Figure:
    """Bode plots of the full-order and quasi-steady models, as the seed's Figs. 8–9.

    One column per (output, input) pair: magnitude [dB] above, phase [deg] below, against ω
    [rad/s].  A vertical line marks where each reduced model parts from the full one
    (:func:`~minirotor.qualities.departure_frequency`, ``tolerance_db`` or 10°).

    Parameters
    ----------
    full : LinearModel
        The full-order model (e.g. the 13-state preset or identified model).
    reduced : LinearModel or sequence of LinearModel
        Quasi-steady models (``quasi_steady_model``, ``residualize``), labelled by their names.
    pairs : sequence of (output, input)
        Responses to draw; default p/δ_lat and q/δ_lon.
    omega : array, optional
        Frequencies [rad/s]; default 0.1–100 rad/s.
    tolerance_db : float
        Magnitude tolerance of the departure marker [dB].
    ax : array of Axes, optional
        2 × len(pairs) axes to draw in (magnitude row, phase row); new figure when None.

    Returns
    -------
    matplotlib.figure.Figure
    """
    models = [reduced] if isinstance(reduced, LinearModel) else list(reduced)
    w = np.geomspace(0.1, 100.0, 600) if omega is None else np.asarray(omega, dtype=float)
    fig, grid = _axes_grid(ax, len(pairs))
    for column, (output, inp) in enumerate(pairs):
        mag_ax, phase_ax = grid[0, column], grid[1, column]
        H = full.frequency_response(w, [output], [inp])[0, 0]
        mag_ax.semilogx(w, units.db(H), "k-", lw=1.6, label=f"full order ({len(full.states)} states)")
        phase_ax.semilogx(w, _unwrapped_deg(H), "k-", lw=1.6)
        for k, model in enumerate(models):
            style = _STYLES[k % len(_STYLES)]
            Hr = model.frequency_response(w, [output], [inp])[0, 0]
            try:
                departs = departure_frequency(full, model, output, inp, omega=w, tolerance_db=tolerance_db)
            except ValueError:  # never within tolerance: no band of agreement to mark
                departs = math.nan
            where = f", parts at {departs:.2g} rad/s" if math.isfinite(departs) else ""
            (line,) = mag_ax.semilogx(w, units.db(Hr), style, lw=1.4,
                                      label=f"{model.name or 'reduced'} ({len(model.states)} states){where}")
            phase_ax.semilogx(w, _unwrapped_deg(Hr), style, lw=1.4, color=line.get_color())
            if math.isfinite(departs):
                for a in (mag_ax, phase_ax):
                    a.axvline(departs, color=line.get_color(), ls=":", lw=1.0)
        label = _LABELS.get(inp, inp)
        mag_ax.set_title(f"${output}/{label}$", fontsize=11)
        mag_ax.set_ylabel("magnitude [dB]")
        phase_ax.set_ylabel("phase [deg]")
        phase_ax.set_xlabel(r"frequency $\omega$ [rad/s]")
        for a in (mag_ax, phase_ax):
            a.grid(True, which="both", alpha=0.3)
        mag_ax.legend(fontsize=8, loc="best")
    # the seed's Figs. 8-9 are the angular responses p/lat and q/lon; other pairs are not in them
    seed = " (seed Figs. 8-9)" if all(p in (("p", "lat"), ("q", "lon")) for p in pairs) else ""
    shown = ", ".join(f"{o}/{i}" for o, i in pairs)
    fig.suptitle(f"{full.name or 'model'}: {shown}, full order vs quasi-steady{seed}", fontsize=11)
    return fig


def rate_response_plot(omega: FloatArray, H: ComplexArray, metrics: FrequencyMetrics, *,
                       label: str = "", rate_sensitivity: float | None = None, phase: FloatArray | None = None,
                       ax: Sequence[Axes] | np.ndarray | None = None) -> Figure:
    """A rate response with its gain at 1 rad/s and −135° phase bandwidth marked (Figs. 5–6).

    Parameters
    ----------
    omega : array (n,)
        Frequencies [rad/s].
    H : complex array (n,)
        Rate response, e.g. p/δ_lat [rad/s per full deflection].
    metrics : FrequencyMetrics
        From :func:`~minirotor.qualities.frequency_metrics` for the same response.
    label : str
        Legend label of the curve.
    rate_sensitivity : float, optional
        The rate sensitivity of Tables 3 and 7 (Eq. 15, the quasi-steady steady state) [rad/s per
        full deflection], drawn as a dotted level; the value the qualities table prints.
    phase : array (n,), optional
        The phase of ``H`` on its branch [rad] (a model's: :func:`~minirotor.qualities.model_phase`);
        default ``H`` unwrapped from its lowest frequency.
    ax : pair of Axes, optional
        (magnitude, phase) axes; new figure when None.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, grid = _axes_grid(None if ax is None else np.asarray(ax, dtype=object).reshape(2, 1), 1)
    mag_ax, phase_ax = grid[0, 0], grid[1, 0]
    (line,) = mag_ax.semilogx(omega, units.db(H), lw=1.6, label=label or f"{metrics.output}/{metrics.input}")
    phase_ax.semilogx(omega, _unwrapped_deg(H) if phase is None else units.deg(phase), lw=1.6,
                      color=line.get_color())
    gain = metrics.gain_at_1rad_s
    if math.isfinite(gain):
        mag_ax.plot([GAIN_OMEGA], [units.db(gain)], "o", color=line.get_color())
        mag_ax.annotate(f"|H| {gain:.3g} rad/s at 1 rad/s", (GAIN_OMEGA, float(units.db(gain))),
                        textcoords="offset points", xytext=(6, 6), fontsize=8)
    if rate_sensitivity is not None and math.isfinite(rate_sensitivity) and rate_sensitivity > 0:
        mag_ax.axhline(float(units.db(rate_sensitivity)), color=line.get_color(), ls=":", lw=1.0,
                       label=f"rate sensitivity {rate_sensitivity:.3g} rad/s (Table 3, Eq. 15: steady state)")
    if math.isfinite(metrics.phase_bandwidth):
        phase_ax.plot([metrics.phase_bandwidth], [-135.0], "o", color=line.get_color())
        phase_ax.annotate(f"-135 deg at {metrics.phase_bandwidth:.3g} rad/s", (metrics.phase_bandwidth, -135.0),
                          textcoords="offset points", xytext=(6, 6), fontsize=8)
    phase_ax.axhline(-135.0, color="0.5", ls=":", lw=1.0)
    mag_ax.set_ylabel("magnitude [dB]")
    phase_ax.set_ylabel("phase [deg]")
    phase_ax.set_xlabel(r"frequency $\omega$ [rad/s]")
    for a in (mag_ax, phase_ax):
        a.grid(True, which="both", alpha=0.3)
    mag_ax.legend(fontsize=8)
    return fig


def rate_responses_plot(model: LinearModel, *, pairs: Sequence[tuple[str, str]] = (("p", "lat"), ("q", "lon")),
                        omega: FloatArray | None = None,
                        ax: Sequence[Axes] | np.ndarray | None = None) -> Figure:
    """A model's rate responses side by side with their Figs. 5–6 markers (one column per pair).

    Parameters
    ----------
    model : LinearModel
        A preset or identified model.
    pairs : sequence of (output, input)
        Rate responses; default p/δ_lat and q/δ_lon.
    omega : array, optional
        Frequencies to draw [rad/s]; default 0.3–60 rad/s.  The metrics use the dense default grid.
    ax : array of Axes, optional
        2 × len(pairs) axes; new figure when None.

    Returns
    -------
    matplotlib.figure.Figure
    """
    w = np.geomspace(0.3, 60.0, 400) if omega is None else np.asarray(omega, dtype=float)
    fig, grid = _axes_grid(ax, len(pairs))
    for column, (output, inp) in enumerate(pairs):
        H, phase = model_phase(model, output, inp, w)
        rate_response_plot(w, H, frequency_metrics(model, output, inp), ax=grid[:, column], phase=phase,
                           rate_sensitivity=table_rate_sensitivity(model, output, inp),
                           label=f"{model.name or 'model'} {output}/{inp}")
        grid[0, column].set_title(f"${output}/{_LABELS.get(inp, inp)}$", fontsize=11)
    fig.suptitle(f"{model.name or 'model'}: rate responses, gain at 1 rad/s, rate sensitivity (Table 3) and "
                 "-135 deg bandwidth (seed Figs. 5-6)", fontsize=11)
    return fig


def table_rate_sensitivity(model: LinearModel, output: str, input: str) -> float | None:
    """The Table 3 rate sensitivity of the axis of ``output``/``input`` (with the bar when the model has
    one), as :func:`~minirotor.qualities.flying_qualities` gives it; None when absent or not an axis."""
    axis = {("p", "lat"): "roll", ("q", "lon"): "pitch"}.get((output, input))
    if axis is None:
        return None
    try:
        fq = flying_qualities(model)
    except (ParameterError, QualitiesError):  # neither angular axis in the model
        return None
    q = getattr(fq, axis) or getattr(fq, axis + "_bare")
    return None if q is None else q.rate_sensitivity


def compared_rate_responses_plot(first: LinearModel, second: LinearModel, *,
                                 pairs: Sequence[tuple[str, str]] = (("p", "lat"), ("q", "lon")),
                                 title: str = "") -> Figure:
    """Two models' rate responses on the same axes, one column per pair, with both sets of markers.

    Where the two models mark the same metric, the higher marker's label goes above it and the lower
    one's below, so the labels of the two never lie on each other.
    """
    fig = rate_responses_plot(first, pairs=pairs)
    grid = np.asarray(fig.axes[: 2 * len(pairs)], dtype=object).reshape(2, len(pairs))
    before = [len(ax.texts) for ax in grid.flat]
    rate_responses_plot(second, pairs=pairs, ax=grid)
    for ax, n in zip(grid.flat, before, strict=True):
        texts = list(ax.texts)
        for a, b in zip(texts[:n], texts[n:2 * n], strict=False):
            upper, lower = (a, b) if a.xy[1] >= b.xy[1] else (b, a)
            upper.xyann, lower.xyann = (6, 6), (6, -14)
    fig.suptitle(title or f"{first.name or 'model'} and {second.name or 'model'}: rate responses, gain at 1 rad/s "
                 "and -135 deg crossing (seed Figs. 5-6)", fontsize=10)
    return fig
