"""FitResult: summary layout, preset-format export, python-control export, HTML report, plots."""

from __future__ import annotations

import json

import numpy as np
import pytest
from ident_synthetic import longitudinal_structure, noisy, responses_of

from minirotor.ident.fit import fit_parameters
from minirotor.ident.reduction import reduce_structure
from minirotor.model import Preset

OMEGA = np.geomspace(0.3, 30, 200)


@pytest.fixture
def fit(rng):
    structure, truth = longitudinal_structure(redundant=True)
    fr = noisy(responses_of(structure, truth, omega=OMEGA), rng)
    return reduce_structure(fit_parameters(structure, fr, truth.with_values(Xq=0.05), warn=False))


def test_summary_has_fixed_sections_and_numbers(fit):
    text = fit.summary()
    for heading in ("[[Fit Statistics]]", "[[Costs per pair]]", "[[Parameters]]", "[[Correlations",
                    "[[Structure reduction]]", "[[Guidelines]]"):
        assert heading in text
    assert f"J_ave               = {fit.average_cost:.4g}" in text
    acc = fit.accuracy
    i = acc.index("Mlon")
    row = next(line for line in text.splitlines() if line.strip().startswith("Mlon"))
    assert f"{fit.parameters.value('Mlon'):.5g}" in row and f"{acc.cramer_rao_percent[i]:.3g}" in row
    assert "(fixed)" in next(line for line in text.splitlines() if line.strip().startswith("Xq"))
    md = fit.summary(format="markdown")
    assert "| name | value |" in md
    assert "<table>" in fit.report()._repr_html_()


def test_export_to_preset_toml_round_trips(fit, tmp_path):
    path = fit.to_toml(tmp_path / "model.toml", name="long3-identified")
    back = Preset.from_file(path)
    assert back.name == "long3-identified"
    for name in fit.parameters.names:
        assert back.parameters.value(name) == pytest.approx(fit.parameters.value(name), rel=1e-15)
    assert "CR" in back.parameters["Mlon"].note and not back.parameters["Xq"].free
    np.testing.assert_allclose(back.model().A, fit.model.A, rtol=1e-14)


def test_export_to_python_control(fit):
    import control

    sys = fit.to_control()
    w = np.array([0.5, 2.0, 8.0])
    h = control.frequency_response(sys, w)
    ours = fit.model.frequency_response(w)
    np.testing.assert_allclose(np.asarray(h.complex).reshape(ours.shape), ours, rtol=1e-10)


def test_as_dict_is_json_ready(fit):
    from minirotor.cli._output import to_jsonable

    d = json.loads(json.dumps(to_jsonable(fit.to_dict())))
    assert d["j_ave"] == pytest.approx(fit.average_cost)
    assert set(d["parameters"]) == set(fit.accuracy.names)
    assert d["reduction"][0].startswith("fix Xq = 0")


def test_html_report_is_self_contained(fit, tmp_path):
    from minirotor.report.html import write_identification_report

    path = write_identification_report(tmp_path / "rep", fit, title="long3")
    text = path.read_text()
    assert text.count("data:image/png;base64,") == fit.data.n_pairs + 1  # Bode per pair + CR/I chart
    assert 'src="http' not in text and "<link" not in text
    assert "Structure reduction" in text


def test_identification_report_has_a_markdown_twin_with_the_same_figures(fit, tmp_path):
    from minirotor.report.html import write_identification_report

    path = write_identification_report(tmp_path / "rep", fit, title="long3", extra="<p>extra</p>")
    md = (tmp_path / "rep" / "report.md").read_text()
    pngs = sorted((tmp_path / "rep" / "figures").glob("*.png"))
    assert len(pngs) == fit.data.n_pairs + 1  # the Bode per pair and the CR/I chart, each written once
    assert all(f"](figures/{p.name})" in md for p in pngs)
    assert "Structure reduction" in md and md.startswith("# long3\n")
    html = path.read_text()
    assert '<div class="grid figs">' in html and "<p>extra</p>" in html


def test_plots_return_figures(fit):
    from matplotlib.figure import Figure

    from minirotor.plotting.fit import accuracy_plot, fit_bode_plot

    assert isinstance(fit_bode_plot(fit, output="q", input="lon"), Figure)
    assert isinstance(accuracy_plot(fit), Figure)
    assert isinstance(fit.plot(), Figure)


def test_verification_plot_returns_figure():
    from matplotlib.figure import Figure

    from minirotor.flight.record import FlightRecord
    from minirotor.ident.verify import verify
    from minirotor.model import LinearModel
    from minirotor.model.manoeuvres import doublet
    from minirotor.plotting.fit import verification_plot

    structure, truth = longitudinal_structure()
    model = LinearModel.from_parameters(structure, truth)
    t = np.arange(0.0, 5.0, 0.01)
    lon = doublet(t, amplitude=0.05, start=1.0, pulse_width=0.5)
    y = model.simulate(t, lon[None, :]).outputs
    res = verify(model, FlightRecord(t, {"lon": lon, "q": y[1], "theta": y[2]}, name="doublet"))
    fig = verification_plot(res)
    assert isinstance(fig, Figure) and len(fig.axes) == 3  # the input trace, then q and theta
    assert fig.axes[0].get_ylabel() == "input [fraction]"
    assert isinstance(res.plot(), Figure)
