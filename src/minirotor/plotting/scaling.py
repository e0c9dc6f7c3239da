"""Scaling plots: seed Fig. 11 and design-space charts of any characteristic against N."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

from .._typing import FloatArray
from ..constants import GRAVITY
from ..errors import ArgumentError
from ..scaling.agility import turn_radius_min
from ..scaling.laws import CONSTANT_ROTOR_SPEED, FROUDE, MACH, ScalingLaw
from ..scaling.performance import (
    CHARACTERISTICS,
    scaled_characteristics,
    thrust_to_weight_curve,
    vehicle_characteristics,
)
from ..scaling.vehicles import Vehicle, load_vehicle

__all__ = ["fig11_plot", "design_space_plot", "turn_radius_plot"]

SEED_LAWS: tuple[ScalingLaw, ...] = (FROUDE, MACH, CONSTANT_ROTOR_SPEED)
# Fig. 11 line styles: Froude solid, Mach dashed, constant rotor speed dotted
LINESTYLES = {"froude": "-", "mach": "--", "rotor-speed": ":"}
SEED_VEHICLES = ("UH-1H", "R22", "R-50", "CMU R-50", "X-Cell", "MIT X-Cell")


def _axes(ax: Axes | None) -> tuple[Figure, Axes]:
    if ax is None:
        # a Figure outside pyplot's registry: nothing accumulates when scripts make many plots
        fig = Figure(figsize=(7.0, 4.5), layout="constrained")
        return fig, fig.subplots()
    return ax.figure, ax  # type: ignore[return-value]


def _log_scale_axis(ax: Axes, values: np.ndarray) -> None:
    """Log x axis with plain tick labels at 1-2-5 steps within the data range."""
    ax.set_xscale("log")
    lo, hi = float(np.min(values)), float(np.max(values))
    ticks = [t for t in (0.1, 0.2, 0.3, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0) if lo <= t <= hi]
    ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
    ax.xaxis.set_minor_formatter(NullFormatter())


def _vehicle(v: Vehicle | str) -> Vehicle:
    return v if isinstance(v, Vehicle) else load_vehicle(v)


def fig11_plot(vehicles: Sequence[Vehicle | str] = SEED_VEHICLES, *,
               references: Sequence[Vehicle | str] = ("R-50", "CMU R-50"),
               laws: Sequence[ScalingLaw] = SEED_LAWS,
               scale: np.ndarray | None = None, ax: Axes | None = None) -> Figure:
    """Seed Fig. 11: (T/W)_max against scale N relative to the R-50, with the scaling-law curves.

    Vehicles are placed at ``N = R_R50 / R`` with T_max/W from Eq. 27; each reference vehicle gets one
    curve per law, ``(T/W)_ref N^(2k-1)`` (Froude solid, Mach dashed, constant rotor speed dotted).

    Parameters
    ----------
    vehicles : sequence of Vehicle or str
        Points to plot (default: the six of Table 5).
    references : sequence of Vehicle or str
        Vehicles the law curves pass through (default the empty and CMU R-50s).
    laws : sequence of ScalingLaw
    scale : array, optional
        N values of the curves [-] (default 0.15 to 3, logarithmic).
    ax : matplotlib Axes, optional
    """
    fig, ax = _axes(ax)
    n = np.geomspace(0.15, 3.0, 200) if scale is None else np.asarray(scale, dtype=float)
    r50 = load_vehicle("R-50")
    colours = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, ref in enumerate(references):
        rv = _vehicle(ref)
        c = vehicle_characteristics(rv, reference=r50)
        if c.thrust_to_weight_max is None:
            raise ArgumentError(f"reference {rv.name!r} has no T_max/W (needs blade_area and blade_loading_max)")
        n_ref = float(_known(c.scale_ratio, "scale_ratio"))
        for lw in laws:
            tw = thrust_to_weight_curve(float(c.thrust_to_weight_max), lw, n / n_ref)
            ax.plot(n, tw, LINESTYLES.get(lw.name, "-."), color=colours[i % len(colours)], lw=1.3,
                    label=f"{lw.title or lw.name} through {rv.name}")
    top = 1.0
    for v in vehicles:
        vv = _vehicle(v)
        c = vehicle_characteristics(vv, reference=r50)
        if c.thrust_to_weight_max is None:
            raise ArgumentError(f"vehicle {vv.name!r} has no T_max/W (needs blade_area and blade_loading_max)")
        x, y = float(_known(c.scale_ratio, "scale_ratio")), float(c.thrust_to_weight_max)
        top = max(top, y)
        ax.plot(x, y, "ko", ms=5)
        ax.annotate(vv.name, (x, y), textcoords="offset points", xytext=(6, 4), fontsize=8)
    ax.axhline(1.0, color="0.6", lw=0.8)
    _log_scale_axis(ax, n)
    ax.set_ylim(0.0, 1.5 * top)
    ax.set_xlabel("scale N relative to the R-50 (R_R50 / R)")
    ax.set_ylabel("(T/W)_max")
    ax.set_title("Maximum thrust-to-weight near hover (seed Fig. 11)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    return fig


def design_space_plot(vehicle: Vehicle | str, characteristic: str = "thrust_to_weight_max", *,
                      laws: Sequence[ScalingLaw] = SEED_LAWS, scale: np.ndarray | None = None,
                      ax: Axes | None = None) -> Figure:
    """Any characteristic of :data:`~minirotor.scaling.performance.CHARACTERISTICS` against N.

    The vehicle's design is scaled over ``scale`` (default 0.2 to 5, logarithmic) by each law; the
    prototype sits at N = 1.
    """
    if characteristic not in CHARACTERISTICS:
        raise ArgumentError(f"unknown characteristic {characteristic!r}; known: {', '.join(CHARACTERISTICS)}")
    fig, ax = _axes(ax)
    v = _vehicle(vehicle)
    n = np.geomspace(0.2, 5.0, 200) if scale is None else np.asarray(scale, dtype=float)
    label, unit = CHARACTERISTICS[characteristic]
    positive = True
    for lw in laws:
        values = getattr(scaled_characteristics(v, lw, n), characteristic)
        if values is None:
            raise ArgumentError(f"{v.name!r} lacks the data for {characteristic!r}")
        positive = positive and bool(np.all(values > 0))
        ax.plot(n, values, LINESTYLES.get(lw.name, "-."), lw=1.5, label=lw.title or lw.name)
    base = getattr(vehicle_characteristics(v, reference=None), characteristic)
    ax.plot(1.0, float(base), "ko", ms=5)
    ax.annotate(v.name, (1.0, float(base)), textcoords="offset points", xytext=(6, 4), fontsize=8)
    _log_scale_axis(ax, n)
    if positive:
        ax.set_yscale("log")
    ax.set_xlabel(f"scale N relative to {v.name}")
    ax.set_ylabel(f"{label} [{unit}]")
    ax.set_title(f"{label} of the {v.name} design at scale N")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def turn_radius_plot(thrust_to_weight: dict[str, float], *, speed: np.ndarray | None = None,
                     gravity: float = GRAVITY, ax: Axes | None = None) -> Figure:
    """Minimum level turn radius (Eq. 30) against speed for named thrust margins ``{label: L̄}``.

    ``speed`` defaults to 1–20 m/s [m/s]; ``gravity`` [m/s^2].
    """
    fig, ax = _axes(ax)
    v = np.linspace(1.0, 20.0, 200) if speed is None else np.asarray(speed, dtype=float)
    for label, lbar in thrust_to_weight.items():
        ax.plot(v, turn_radius_min(v, lbar, gravity=gravity), lw=1.5, label=f"{label} (L = {lbar:.2f})")
    ax.set_xlabel("speed v [m/s]")
    ax.set_ylabel("minimum turn radius rho_min [m]")
    ax.set_title("Minimum level turn radius, Eq. 30")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def _known(x: FloatArray | None, name: str) -> FloatArray:
    """A characteristic computed for this vehicle (with a reference every vehicle has a scale ratio)."""
    if x is None:
        raise ArgumentError(f"{name} is not computed for this vehicle")
    return x
