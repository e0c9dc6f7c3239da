"""The fleet page's figure: one parameter's estimates per vehicle over its flights (minirotor.report.fleet)."""

from __future__ import annotations

import statistics
from collections.abc import Mapping, Sequence

from matplotlib.axes import Axes
from matplotlib.figure import Figure

__all__ = ["fleet_parameter_plot"]


def fleet_parameter_plot(name: str, estimates: Mapping[str, Sequence[tuple[str, float, float]]],
                         flagged: set[tuple[str, str]] = frozenset(), *, bounds: float = 2.0,  # type: ignore[assignment]
                         ax: Axes | None = None) -> Figure:
    """Each vehicle's estimates of ``name`` over its flights, ± ``bounds`` calibrated bounds.

    Parameters
    ----------
    name : str
    estimates : mapping vehicle -> sequence of (flight, estimate, calibrated bound)
        Flights in order.
    flagged : set of (vehicle, flight)
        Estimates that changed (ringed in red).
    bounds : float
        Half-width of the bars in calibrated bounds.
    ax : Axes, optional

    Returns
    -------
    Figure
        With the fleet median (of the vehicles' medians) and its robust ±2σ band when there are three
        vehicles or more.
    """
    if ax is None:
        fig = Figure(figsize=(4.6, 2.7), layout="constrained")
        ax = fig.add_subplot()
    else:
        fig = ax.get_figure()  # type: ignore[assignment]
    medians = [statistics.median(x for _, x, _ in e) for e in estimates.values() if e]
    if len(medians) >= 3:
        m = statistics.median(medians)
        s = 1.4826 * statistics.median(abs(x - m) for x in medians)
        ax.axhspan(m - 2 * s, m + 2 * s, color="0.9", zorder=0)
        ax.axhline(m, color="0.5", lw=0.8, zorder=1)
    x0 = 0
    ticks, labels = [], []
    for vehicle, items in estimates.items():
        xs = [x0 + k for k in range(len(items))]
        ax.errorbar(xs, [x for _, x, _ in items], yerr=[bounds * b for _, _, b in items], fmt="o-", ms=3, lw=0.8,
                    capsize=2)
        for xk, (flight, x, _) in zip(xs, items, strict=True):
            if (vehicle, flight) in flagged:
                ax.plot([xk], [x], "o", ms=9, mfc="none", mec="#c00000", mew=1.5, zorder=5)
        ticks.append(x0 + (len(items) - 1) / 2)
        labels.append(vehicle)
        x0 += len(items) + 1
    many = len(labels) > 4
    ax.set_xticks(ticks, labels, rotation=30 if many else 0, fontsize=7, ha="right" if many else "center")
    ax.set_title(name, fontsize=9)
    ax.tick_params(axis="y", labelsize=7)
    ax.grid(True, axis="y", lw=0.3)
    return fig
