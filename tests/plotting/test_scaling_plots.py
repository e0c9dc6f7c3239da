"""Scaling plots: Fig. 11, design-space chart, turn radius."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest

from minirotor.plotting.scaling import design_space_plot, fig11_plot, turn_radius_plot


def test_fig11_places_the_six_vehicles_and_the_law_curves():
    fig = fig11_plot()
    ax = fig.axes[0]
    points = [line for line in ax.get_lines() if line.get_marker() == "o"]
    assert len(points) == 6
    xy = {(round(float(p.get_xdata()[0]), 2), round(float(p.get_ydata()[0]), 2)) for p in points}
    assert (2.0, 3.64) in xy and (1.0, 1.12) in xy and (0.21, 1.69) in xy
    curves = [line for line in ax.get_lines() if line.get_marker() in ("None", "", None) and len(line.get_xdata()) > 2]
    assert len(curves) == 6  # three laws through each of the two R-50s
    # the Mach curve through the R-50 doubles from N = 1 to N = 2
    mach = next(c for c in curves if c.get_label() == "Mach through R-50")
    x, y = np.asarray(mach.get_xdata()), np.asarray(mach.get_ydata())
    assert np.interp(2.0, x, y) / np.interp(1.0, x, y) == pytest.approx(2.0, rel=1e-3)
    plt.close(fig)


def test_design_space_uses_the_given_axes_and_rejects_unknown_names():
    fig, ax = plt.subplots()
    assert design_space_plot("R-50", "thrust_coefficient", ax=ax) is fig
    assert len(ax.get_lines()) == 4 and ax.get_yscale() == "log"
    with pytest.raises(ValueError, match="unknown characteristic"):
        design_space_plot("R-50", "colour")
    with pytest.raises(ValueError, match="lacks the data"):
        design_space_plot("R-50", "climb_velocity_max")
    plt.close("all")


def test_turn_radius_plot():
    fig = turn_radius_plot({"X-Cell": 2.1, "R-50": 1.1}, speed=np.array([5.0, 10.0]))
    lines = fig.axes[0].get_lines()
    assert np.round(lines[0].get_ydata(), 1).tolist() == [1.4, 5.5]
    plt.close(fig)
