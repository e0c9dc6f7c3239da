"""Plots (matplotlib, Agg backend): every function takes ``ax=None`` and returns the figure.

Import the module of the plot you need: ``minirotor.plotting.bode``, ``.qualities``, ``.scaling``,
``.fit``.  Nothing outside this package imports matplotlib.
"""

from .bode import bode_plot

__all__ = ["bode_plot"]
