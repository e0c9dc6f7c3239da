"""Plots (matplotlib, Agg backend): every function takes ``ax=None`` and returns the figure."""

from .bode import bode_plot

__all__ = ["bode_plot"]
