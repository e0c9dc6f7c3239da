"""One continuous, anchored phase (issue 18 item 3; ``ident.response.anchored_phase``, docs/conventions.md).

The rule: unwrapped along each coherent run (γ² ≥ 0.6), anchored at the most coherent point, further
runs joined across a gap by the gap's own phase where it is continuous (steps ≤ 30°) or else by the
smallest jump; incoherent points within 180° of the coherent data.  Tested on constructed gaps of
noise (seeded), on every pair of the demo's simulated flight test against the true model's phase, and
on the real TradHeli chirp, where `frequency`, the fit plot of `identify --report` and the CSV must
draw the same branch.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from minirotor.ident.response import align_phase, anchored_phase

BRANCH_TOLERANCE_DEG = 90.0
"""|data − truth| allowed at a coherent point: the composite's phase error at γ² ≥ 0.6 is a few degrees
(tests/ident/test_r50_flight_test.py: < 5° on axis), a wrong branch is 360° off; 90° separates the two."""


def _second_order(omega, wn=6.0, zeta=0.3, tau=0.05):
    s = 1j * omega
    return wn**2 * np.exp(-tau * s) / (s**2 + 2 * zeta * wn * s + wn**2)


@pytest.mark.parametrize("seed", range(40))
def test_a_gap_of_noise_never_shifts_the_next_coherent_run(seed):
    """Phase 0 … −330° (second order with 50 ms delay, 0.3-40 rad/s); a gap of uniformly random phase
    (γ² 0.05) over 9.5-11 rad/s, narrow enough that the truth moves by < 180° across it.  np.unwrap
    through the gap is off by a turn for many seeds (counted below); the anchored phase never is."""
    rng = np.random.default_rng(seed)
    omega = np.geomspace(0.3, 40.0, 200)
    H = _second_order(omega)
    true = np.unwrap(np.angle(H))
    gap = (omega > 9.5) & (omega < 11.0)
    H = np.where(gap, np.abs(H) * np.exp(1j * rng.uniform(-np.pi, np.pi, omega.size)), H)
    g2 = np.where(gap, 0.05, 0.95)
    ph = anchored_phase(H, g2, omega=omega)
    k = int(np.argmax(g2))
    true = true + 2 * np.pi * np.round((ph[k] - true[k]) / (2 * np.pi))
    np.testing.assert_allclose(ph[~gap], true[~gap], atol=1e-9)
    # noise never wanders by turns: within a half turn of the line through the placed points, which are
    # the coherent runs and the noisy points that happen to join them by steps within 30° (measured: at
    # most 0.53 turn from the line through the coherent runs alone)
    line = np.interp(np.log(omega), np.log(omega[~gap]), ph[~gap])
    assert np.all(np.abs(ph - line)[gap] < 2 * np.pi)


def test_np_unwrap_through_the_same_gaps_is_often_a_turn_off():
    """The cross-check that the gaps above are hard: plain unwrapping is a turn off for most seeds."""
    omega = np.geomspace(0.3, 40.0, 200)
    gap = (omega > 9.5) & (omega < 11.0)
    off = 0
    for seed in range(40):
        rng = np.random.default_rng(seed)
        H0 = _second_order(omega)
        H = np.where(gap, np.abs(H0) * np.exp(1j * rng.uniform(-np.pi, np.pi, omega.size)), H0)
        d = np.unwrap(np.angle(H)) - np.unwrap(np.angle(H0))
        off += bool(np.abs(d[-1]) > np.pi)
    assert off >= 10  # measured 18 of 40


def test_a_smooth_gap_is_followed_through_a_change_of_more_than_a_half_turn():
    """A gap of low coherence but clean phase (low input power, little noise) across which the truth
    falls by 290°: the smallest jump would be a turn off, the gap's own phase is followed."""
    omega = np.geomspace(0.3, 40.0, 200)
    H = _second_order(omega, wn=6.0, zeta=0.15, tau=0.0) * np.exp(-0.1j * omega)
    true = np.unwrap(np.angle(H))
    gap = (omega > 4.0) & (omega < 14.0)
    assert np.ptp(true[gap]) > np.radians(200)  # the gap spans more than a half turn
    g2 = np.where(gap, 0.2, 0.95)
    ph = anchored_phase(H, g2, omega=omega)
    k = int(np.argmax(g2))
    np.testing.assert_allclose(ph, true + 2 * np.pi * np.round((ph[k] - true[k]) / (2 * np.pi)), atol=1e-9)


def _joined(ph):
    """Points joined to a neighbour by a step within 30° (anchored_phase rule 4 continues those)."""
    small = np.abs(np.diff(ph)) <= np.radians(30.0) + 1e-12
    return np.concatenate([[False], small]) | np.concatenate([small, [False]])


def test_no_coherent_point_at_all_keeps_within_a_half_turn_of_the_best():
    rng = np.random.default_rng(3)
    H = np.exp(1j * rng.uniform(-np.pi, np.pi, 50))
    g2 = rng.uniform(0.0, 0.3, 50)
    ph = anchored_phase(H, g2)
    k = int(np.argmax(g2))
    assert -np.pi < ph[k] <= np.pi
    assert np.all((np.abs(ph - ph[k]) <= np.pi + 1e-12) | _joined(ph))
    assert (~_joined(ph)).sum() >= 25  # most uniform noise steps exceed 30°: those points are the ones bounded
    np.testing.assert_allclose(np.exp(1j * ph), H, atol=1e-12)  # only turns added


def test_align_phase_puts_a_model_on_the_data_branch_at_the_anchor():
    omega = np.geomspace(0.3, 40.0, 200)
    H = _second_order(omega)
    g2 = np.full(200, 0.7)
    g2[150] = 0.99
    data = anchored_phase(H, g2, omega=omega) + 4 * np.pi  # a data phase two turns up
    fine = np.geomspace(0.3, 40.0, 1000)
    model = align_phase(_second_order(fine), fine, data, omega, g2)
    assert np.interp(np.log(omega[150]), np.log(fine), model) == pytest.approx(data[150], abs=1e-3)


def _assert_on_the_true_branch(fr, truth_model):
    """Every coherent point within BRANCH_TOLERANCE_DEG of the true model's phase on the data's anchor,
    and no step between consecutive coherent points (across gaps too) differs from the truth's by a turn."""
    ph = fr.phase()
    fine = np.geomspace(fr.omega[0], fr.omega[-1], 4000)
    T = truth_model.frequency_response(fine, outputs=list(fr.outputs), inputs=list(fr.inputs))
    checked = 0
    for j, o in enumerate(fr.outputs):
        for i, u in enumerate(fr.inputs):
            g2 = fr.coherence[j, i]
            good = g2 >= 0.6
            if not good.any():
                continue
            model = np.interp(np.log(fr.omega), np.log(fine), align_phase(T[j, i], fine, ph[j, i], fr.omega, g2))
            err = np.degrees(ph[j, i] - model)[good]
            assert np.abs(err).max() < BRANCH_TOLERANCE_DEG, f"{o}/{u}: {np.abs(err).max():.0f}° off the truth"
            step = np.diff(np.degrees(ph[j, i][good])) - np.diff(np.degrees(model[good]))
            assert np.all(np.abs(step) < 180.0), f"{o}/{u}: a turn between coherent points"
            checked += 1
    return checked


@pytest.mark.slow
def test_every_pair_of_the_demo_flight_test_is_on_the_true_branch():
    """The demo's flight test (ident.demo.run_demo: r50-hover, seed 1, 3 sweeps per axis), all 44 pairs
    of `minirotor frequency`'s defaults; before this rule 14 pairs jumped by 360° (ay/lon at 3.6 rad/s
    between coherent points, w/lon, r/lon, ...)."""
    from minirotor.flight.simulate import simulate_flight_test
    from minirotor.ident.frespid import estimate_frequency_responses
    from minirotor.model import load_preset

    model = load_preset("r50-hover").model()
    records = simulate_flight_test(model, seed=1)
    inputs = ["lat", "lon", "ped", "col"]
    outputs = ["u", "v", "w", "p", "q", "r", "phi", "theta", "ax", "ay", "az"]
    fr = estimate_frequency_responses(records, inputs, outputs, band=(0.3, 40.0))
    assert _assert_on_the_true_branch(fr, model) == 28  # the pairs with coherent data (of 44)


@pytest.mark.realdata
def test_real_chirp_frequency_csv_and_identify_report_draw_one_branch(real_data, tmp_path):
    """The TradHeli roll chirp: `frequency --plot` drew −189…−106° and `identify --report` +171…+254°.
    Now the CSV's phase_deg, the Bode plot, and the fit plot's data, model and fitted points lie on one
    branch (the data and fitted points within 10° of the CSV's phase: the fit estimates its own responses over
    1-60 rad/s, 4° from the default ones; the model within 60°: its misfit on
    this record reaches 21°, J_ave 45; a wrong branch is 360° off), and no step between coherent points
    exceeds 180°."""
    from minirotor.flight.io import Column, ColumnMapping, read_csv
    from minirotor.ident.frespid import estimate_frequency_responses
    from minirotor.ident.pipeline import PipelineOptions, identify
    from minirotor.model.presets import Preset
    from minirotor.plotting.fit import fit_bode_plot

    mapping = ColumnMapping({"time": Column(0, "s"), "lat": Column(1, "1"), "p": Column(2, "deg/s")},
                            header=False, resample="linear")  # as tests/ident/test_realdata_tradheli.py
    path = real_data / "tradheli_x8_roll_mixer_chirp.csv"
    if not path.exists():
        pytest.skip(f"{path} not found")
    chirp = read_csv(path, mapping=mapping)
    with pytest.warns(Warning):
        fr = estimate_frequency_responses(chirp, ["lat"], ["p"])
    fr.to_csv(tmp_path / "fr.csv")
    import csv

    lines = [line for line in (tmp_path / "fr.csv").read_text().splitlines() if not line.startswith("#")]
    csv_phase = np.array([float(row["phase_deg"]) for row in csv.DictReader(lines)])
    ph = np.degrees(fr.phase()[0, 0])
    np.testing.assert_allclose(csv_phase, ph, atol=1e-3)  # the CSV writes 6 significant figures
    good = fr.coherence[0, 0] >= 0.6
    assert np.all(np.abs(np.diff(ph[good])) < 180.0)
    band = good & (fr.omega >= 3.8)
    assert ph[band].min() > -200.0 and ph[band].max() < -100.0  # the branch of `frequency`: −150…−106°
    preset = Preset.from_file(Path(__file__).parents[2] / "examples" / "tradheli_x8_roll.toml")
    result = identify([chirp], preset.structure, preset.parameters,
                      options=PipelineOptions(band=(1.0, 60.0), bands={("p", "lat"): (3.0, 50.0)}))
    fig = fit_bode_plot(result.fit, output="p", input="lat")
    phase_ax = fig.axes[1]
    pair = result.fit.data.pair("p", "lat")
    ref = np.interp(np.log(pair.omega), np.log(fr.omega), ph)
    drawn = phase_ax.get_lines()
    assert len(drawn) == 4  # data (faint and solid), model, fitted points
    for k, line in enumerate(drawn):  # over the fitted band: data, data, model, points
        x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
        inside = np.isfinite(y) & (x >= pair.omega[0]) & (x <= pair.omega[-1])
        expected = np.interp(np.log(x[inside]), np.log(pair.omega), ref)
        assert inside.sum() >= 10 and np.abs(y[inside] - expected).max() < (60.0 if k == 2 else 10.0)
