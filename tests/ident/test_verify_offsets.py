"""VERIFY: an unstable model stops where it diverges, biases and shifts with bounds and named when
implausible, and the TIC guideline judged on the model error (issue 18 items 2 and 6, issue 19 item 5).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import minirotor as mr
from minirotor.errors import UnstableModelWarning
from minirotor.ident.offsets import DIVERGENCE_FACTOR, divergence_index, fit_offsets, model_tic, noise_floor
from minirotor.ident.verify import TIC_MAX, verify
from minirotor.model.structure import ModelStructure

ROOT = Path(__file__).resolve().parents[2]


def _roll(lp: float) -> mr.LinearModel:
    """p' = Lp p + 10 lat (one state)."""
    structure = ModelStructure.from_dict({"states": ["p"], "inputs": ["lat"], "outputs": ["p"],
                                          "entries": ["M[p,p] = 1", "F[p,p] = Lp", "G[p,lat] = Llat"]})
    params = mr.ParameterSet([mr.Parameter("Lp", lp, "1/s"), mr.Parameter("Llat", 10.0, "1/s^2")])
    return mr.LinearModel.from_parameters(structure, params)


def _record(model: mr.LinearModel, seconds: float = 20.0, seed: int = 0, noise: float = 0.0) -> mr.FlightRecord:
    t = np.arange(0.0, seconds, 0.01)
    lat = 0.1 * np.sin(2.0 * t) * (t < 10)
    p = np.asarray(model.simulate(t, lat[None, :]).outputs)[0]
    p = p + noise * np.random.default_rng(seed).standard_normal(t.size)
    return mr.FlightRecord(t, {"lat": lat, "p": p}, name="roll")


def test_an_unstable_model_is_compared_up_to_where_it_diverges():
    measured = _record(_roll(-2.0))  # the vehicle: stable roll, L_p = -2
    with pytest.warns(UnstableModelWarning):
        res = verify(_roll(+1.74), measured)  # the TradHeli example's fit: L_p = +1.74 1/s
    # the unstable model's free response grows as e^(1.74 t) from its forcing: it leaves 10x the
    # measured excursion within seconds, long before the end of the 20 s record
    assert res.diverged_at is not None and 0.5 < res.diverged_at < 10.0
    assert res.time.size == round(res.diverged_at / 0.01)
    assert np.max(np.abs(res.predicted)) < 2 * DIVERGENCE_FACTOR * np.max(np.abs(measured["p"]))
    assert math.isfinite(res.j_rms) and res.j_rms < 1e3  # not 1e65
    assert not res.is_acceptable
    assert "the model diverges" in res.summary() and f"{res.diverged_at:.3g} s of 20 s" in res.summary()
    assert res.to_dict()["diverged_at_s"] == res.diverged_at
    stable = verify(_roll(-2.0), measured)
    assert stable.diverged_at is None and stable.divergence is None and stable.time.size == measured.time.size


def test_divergence_index_reads_the_records_largest_excursion():
    y = np.array([[0.0, 1.0, -1.0, 0.5, 0.0]])  # largest excursion from the mean 1.1
    assert divergence_index(y, np.array([[0.0, 1.0, 5.0, 10.0, 12.0]])) == 4  # 12 > 10 x 1.1 = 11
    assert divergence_index(y, np.array([[0.0, 1.0, 5.0, 10.0, 10.5]])) is None
    assert divergence_index(y, np.array([[0.0, np.inf, 0.0, 0.0, 0.0]])) == 1
    # a second output that hardly moves (0.01) predicted at 0.5: a wrong prediction, no divergence; the
    # scale is the record's most-moved output (in the weights), as for the excitation flags
    y2 = np.vstack([y, 0.01 * y])
    assert divergence_index(y2, np.vstack([np.zeros(5), np.full(5, 0.5)])) is None
    assert divergence_index(y2, np.vstack([np.zeros(5), np.full(5, 0.5)]), np.array([1.0, 1e4])) == 0


@pytest.mark.realdata
def test_the_tradheli_example_stops_where_it_diverges(real_data, tmp_path):
    from minirotor.cli import main

    model = tmp_path / "x8.toml"
    args = [str(real_data / "tradheli_x8_roll_mixer_chirp.csv"), "--mapping",
            str(ROOT / "examples" / "tradheli_x8_roll_mapping.toml")]
    assert main(["identify", *args[:1], "--start", str(ROOT / "examples" / "tradheli_x8_roll.toml"), *args[1:],
                 "--band-all", "1", "60", "--band", "p/lat=3:50", "-o", str(model), "--quiet"]) == 0
    assert mr.load_preset(str(model)).parameters.value("Lp") == pytest.approx(1.74, abs=0.05)
    preset = mr.load_preset(str(model))
    rec = mr.read_record(args[0], mapping=args[2])
    with pytest.warns(UnstableModelWarning):
        res = verify(preset.model(), rec)
    # measured 2026-12-22: diverges at 2.51 s of the 106.5 s chirp; J_rms 10.3 instead of 7.4e+64
    assert res.diverged_at == pytest.approx(2.51, abs=0.3)
    assert res.j_rms < 100 and not res.is_acceptable


def test_bias_and_shift_are_recovered_within_their_bounds():
    model = _roll(-2.0)
    t = np.arange(0.0, 30.0, 0.01)
    rng = np.random.default_rng(3)
    lat = 0.1 * np.sign(np.sin(0.7 * t))  # square wave: the step response is no bias column
    sim = np.asarray(model.simulate(t, lat[None, :]).outputs)
    step = np.asarray(model.simulate(t, np.ones((1, t.size))).outputs)
    true_bias, true_shift, sigma = 0.02, 0.01, 0.01
    y = sim + true_bias + true_shift * step + sigma * rng.standard_normal(sim.shape)
    fit = fit_offsets(y, sim, step[None], outputs=["p"], inputs=["lat"], units=["rad/s"])
    # white noise: κ ≈ 1 and the bounds are the least-squares ones; each estimate within 3 of them
    assert abs(fit.bias[0] - true_bias) < 3 * fit.bias_sd[0]
    assert abs(fit.shift[0] - true_shift) < 3 * fit.shift_sd[0]
    assert 0 < fit.bias_sd[0] < 0.005 and 0 < fit.shift_sd[0] < 0.005  # σ/√N-sized, N = 3000
    assert fit.implausible == ()


def test_a_bias_cancelled_by_a_shift_is_named_not_reported():
    # a step response that settles within 0.05 s is nearly a bias column: a transient model error
    # A e^(-t/0.05) is fitted exactly by b = A, u0 = -A, both beyond what they can be (the S250 log:
    # -96.7 deg/s against +1.68)
    t = np.arange(0.0, 10.0, 0.01)
    step = 1.0 - np.exp(-t / 0.05)
    y = 0.5 * np.sin(t)  # range 1.0 rad/s
    a = 5.0
    sim = y - a * np.exp(-t / 0.05)
    fit = fit_offsets(y[None], sim[None], step[None, None], outputs=["p"], inputs=["lat"], units=["rad/s"])
    assert fit.bias[0] == pytest.approx(a, rel=1e-6) and fit.shift[0] == pytest.approx(-a, rel=1e-6)
    assert len(fit.implausible) == 2
    assert "the bias of p (+286.5 deg/s) exceeds the measured range of p (57.3 deg/s)" in fit.implausible[0]
    assert "trades against the lat shift (correlation -0.998)" in fit.implausible[0]
    assert "the lat reference shift (-5) exceeds full deflection" in fit.implausible[1]


def test_the_noise_floor_and_the_model_error_tic():
    rng = np.random.default_rng(5)
    t = np.arange(0.0, 20.0, 0.01)
    s = np.sin(1.3 * t)
    y = s + rng.standard_normal(t.size)  # an output that moves as much as its noise (rms 0.71 vs 1)
    # unbiased, 3.1 % standard deviation over 200 seeds of 2000 samples (measured): ±10 % is 3.2 of them
    assert noise_floor(y[None])[0] == pytest.approx(1.0, rel=0.10)
    plain = float(np.sqrt(np.mean((y - s) ** 2)) / (np.sqrt(np.mean(y**2)) + np.sqrt(np.mean(s**2))))
    assert plain == pytest.approx(1 / (math.sqrt(1.5) + math.sqrt(0.5)), abs=0.03)  # 0.52: the right model fails
    # the model error alone: the right model passes on 20 of 20 noise realisations (at most 0.16,
    # measured; the noise estimate's 3 % spread leaks in as sqrt(2·0.03)·σ), a model 1.3 rad out of
    # phase (error 0.86 rms) fails on all of them (0.40-0.46); at 1.0 rad (0.68 rms) it is 0.30-0.37,
    # and an error well below the noise cannot be told from the right model at this noise level
    wrong = np.sin(1.3 * t - 1.3)
    for seed in range(20):
        y = s + np.random.default_rng(seed).standard_normal(t.size)
        n = noise_floor(y[None])
        assert model_tic(y[None], s[None], n)[0] < TIC_MAX < model_tic(y[None], wrong[None], n)[0]


@pytest.mark.slow
def test_verify_on_the_independent_simulator(monkeypatch):
    # doublet and 3-2-1-1 flown by validation/independent_sim.py (not minirotor's simulator)
    sys.path.insert(0, str(ROOT / "validation"))
    try:
        import verify_false_alarms as vfa
    finally:
        sys.path.remove(str(ROOT / "validation"))
    import independent_sim as sim

    for name in ("SWEEP_T", "SERVO_TAU", "NOISE_FRAC", "sweep_signal"):
        monkeypatch.setattr(sim, name, getattr(sim, name))  # the script sets them: restored after
    import warnings

    def largest(servo: float, sensor_noise: bool) -> list[tuple[float, float, bool]]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UnstableModelWarning)
            return [(r.largest_excited_tic, r.largest_model_tic, r.is_acceptable)
                    for r in (verify(m, rec) for _, _, rec, m in vfa.flights(servo, sensor_noise=sensor_noise))]

    right, lagged = largest(0.0, False), largest(0.03, False)
    # 2 % noise of each record's rms (the independent set's): the right model passes every doublet and
    # 3-2-1-1 on every axis (max excited TIC 0.02-0.09, measured), a 30 ms servo lag shows 0.09-0.11
    assert all(ok for *_, ok in right)
    assert max(t for t, *_ in right[:3] + right[4:7]) < 0.05  # lat, lon, ped: 0.023-0.024
    assert all(lag[0] > 2.5 * ok[0] for ok, lag in zip(right[:3] + right[4:7], lagged[:3] + lagged[4:7],
                                                          strict=True))  # measured 3.6-4.7x
    # fixed sensor noise (SENSOR_NOISE): az moves by coupling only on the cyclic and pedal manoeuvres,
    # its plain TIC is 0.34-0.38 (issue 19's false alarm); judged on the model error the right model
    # passes everywhere.  The 30 ms lag is then below the noise: documented, not asserted visible
    noisy = largest(0.0, True)
    assert max(t for t, *_ in noisy) > TIC_MAX  # the plain TIC would fail the right model
    assert all(ok for *_, ok in noisy)
