"""Closed-loop scenarios of the nonlinear emulators on the sampled model, and the design's figures."""

from __future__ import annotations

import math

import numpy as np
import pytest

import minirotor as mr
from minirotor.control import design_controller
from minirotor.control.simulate import closed_loop_response


@pytest.fixture(scope="module")
def design():
    return design_controller(mr.load_preset("r50-hover").model(), target="ardupilot-heli", mixer_gain=5.0)


def test_attitude_step_settles_without_saturation(design):
    r = closed_loop_response(design, "roll", "attitude", math.radians(10.0), duration=4.0)
    m = r.metrics()
    assert m["peak_output"] < 1.0  # no saturation in the design's own scenario
    assert r.attitude["roll"][-1] == pytest.approx(math.radians(10.0), rel=0.05)  # holds the commanded 10 deg
    # the linear closed loop is stable: the off-axis attitude stays small
    assert np.max(np.abs(r.attitude["pitch"])) < math.radians(3.0)


def test_small_steps_scale_linearly_and_large_ones_saturate(design):
    small = closed_loop_response(design, "roll", "attitude", math.radians(0.1), duration=1.0)
    smaller = closed_loop_response(design, "roll", "attitude", math.radians(0.05), duration=1.0)
    assert np.max(np.abs(small.attitude["roll"] - 2 * smaller.attitude["roll"])) < 1e-9
    huge = closed_loop_response(design, "roll", "disturbance", 2.0, duration=0.5)
    assert max(np.max(np.abs(u)) for u in huge.output.values()) <= 1.0 + 1e-12  # clamped at the firmware's ±1


def test_figures_draw(design):
    from minirotor.plotting.control import loop_bode_plot, response_plot, sensitivity_plot
    from minirotor.report.control import control_design_section

    r = closed_loop_response(design, "pitch", "rate", math.radians(30.0), duration=0.5)
    for fig in (loop_bode_plot(design, "roll"), sensitivity_plot(design), response_plot([r])):
        assert fig.axes
    section = control_design_section(design, [r])
    assert section.title == "Control design" and len(section.blocks) > 4
