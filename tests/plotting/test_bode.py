"""Bode plot with coherence panel and model overlay."""

from __future__ import annotations

import numpy as np

from minirotor.ident.response import FrequencyResponse
from minirotor.model import load_preset
from minirotor.plotting.bode import bode_plot


def test_bode_plot_draws_three_panels_and_the_model(tmp_path):
    model = load_preset("r50-hover").model()
    omega = np.geomspace(0.5, 40, 80)
    exact = FrequencyResponse.from_model(model, omega, outputs=["p"], inputs=["lat"])
    g2 = np.linspace(0.2, 1.0, 80)[None, None, :]
    est = FrequencyResponse(omega, exact.H * 1.05, g2, 0.1 * np.ones_like(g2), ("p",), ("lat",), "composite")
    fig = bode_plot(est, model=model, units=("rad/s", "1"))
    mag, ph, coh = fig.axes
    assert len(mag.lines) == 3  # faint, coherent, model
    model_db = mag.lines[2].get_ydata()
    np.testing.assert_allclose(model_db, 20 * np.log10(np.abs(exact.H[0, 0])))
    assert coh.get_ylabel() == "coherence γ²"
    assert "rad/s" in fig._suptitle.get_text()
    fig.savefig(tmp_path / "b.png")
    assert (tmp_path / "b.png").stat().st_size > 10_000
    fig2 = bode_plot(est, model=exact, ax=fig.axes)  # draw into given axes; a FrequencyResponse model
    assert fig2 is fig
