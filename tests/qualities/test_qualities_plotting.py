"""Figs. 8-9 and Figs. 5-6 style plots: structure of the figures and PNG output."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.model import load_preset
from minirotor.qualities import frequency_metrics, quasi_steady_model, residualize


@pytest.fixture(scope="module")
def r50():
    return load_preset("r50-hover")


def test_quasi_steady_plot_draws_full_and_reduced_with_departures(r50, tmp_path):
    from minirotor.plotting.qualities import quasi_steady_plot

    model = r50.model()
    fig = quasi_steady_plot(model, [residualize(model), quasi_steady_model(r50)])
    axes = fig.get_axes()
    assert len(axes) == 4  # magnitude and phase for p/lat and q/lon
    mag = axes[0]
    assert len(mag.get_lines()) == 3 + 2  # full, two reduced, two departure markers
    labels = [t.get_text() for t in mag.get_legend().get_texts()]
    assert labels[0].startswith("full order (13 states)") and "parts at" in labels[1]
    path = tmp_path / "qs.png"
    fig.savefig(path)
    assert path.read_bytes()[:4] == b"\x89PNG"


def test_quasi_steady_plot_into_given_axes(r50):
    import matplotlib.pyplot as plt

    from minirotor.plotting.qualities import quasi_steady_plot

    fig, ax = plt.subplots(2, 1)
    model = r50.model()
    assert quasi_steady_plot(model, residualize(model), pairs=[("p", "lat")], ax=ax) is fig
    plt.close(fig)


def test_rate_response_plot_marks_rate_sensitivity_and_phase_bandwidth(r50):
    from minirotor.plotting.qualities import rate_response_plot

    model = r50.model()
    w = np.geomspace(0.3, 60.0, 300)
    metrics = frequency_metrics(model, "p", "lat")
    fig = rate_response_plot(w, model.frequency_response(w, ["p"], ["lat"])[0, 0], metrics)
    texts = [t.get_text() for ax in fig.get_axes() for t in ax.texts]
    assert any("at 1 rad/s" in t for t in texts) and any("-135 deg" in t for t in texts)


def test_rate_responses_plot_has_one_column_per_pair(r50):
    from minirotor.plotting.qualities import rate_responses_plot

    fig = rate_responses_plot(r50.model())
    assert len(fig.get_axes()) == 4
    titles = [ax.get_title() for ax in fig.get_axes()[:2]]
    assert "p/" in titles[0] and "q/" in titles[1]
