"""FrequencyResponse: validation, selection, CSV round trip, python-control export."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.errors import EstimationError
from minirotor.ident.response import FrequencyResponse
from minirotor.model import load_preset


def _response(rng):
    omega = np.geomspace(0.5, 30, 25)
    H = rng.standard_normal((2, 3, 25)) + 1j * rng.standard_normal((2, 3, 25))
    g2 = rng.uniform(0, 1, (2, 3, 25))
    return FrequencyResponse(omega, H, g2, 0.1 * (1 - g2), ("p", "q"), ("lat", "lon", "col"), "composite-conditioned",
                             {"windows": [3.0, 10.0], "counts": {"siso": 1}})


def test_csv_round_trip_is_exact(rng, tmp_path):
    fr = _response(rng)
    back = FrequencyResponse.from_csv(fr.to_csv(tmp_path / "fr.csv"))
    np.testing.assert_array_equal(back.omega, fr.omega)
    np.testing.assert_array_equal(back.H, fr.H)
    np.testing.assert_array_equal(back.coherence, fr.coherence)
    np.testing.assert_array_equal(back.random_error, fr.random_error)
    assert (back.outputs, back.inputs, back.method) == (fr.outputs, fr.inputs, fr.method)
    assert back.provenance["windows"] == [3.0, 10.0]


def test_pair_select_and_errors(rng):
    fr = _response(rng)
    H, g2 = fr.pair("q", "lon")
    np.testing.assert_array_equal(H, fr.H[1, 1])
    sub = fr.select(["q"], ["col", "lat"])
    np.testing.assert_array_equal(sub.H[0, 0], fr.H[1, 2])
    assert sub.H.shape == (1, 2, 25)
    with pytest.raises(EstimationError, match="output 'r' is not in the response"):
        fr.pair("r", "lat")
    with pytest.raises(EstimationError, match="expected"):
        FrequencyResponse(fr.omega, fr.H[:, :2], fr.coherence, fr.random_error, fr.outputs, fr.inputs)
    with pytest.raises(EstimationError, match=r"\[0, 1\]"):
        FrequencyResponse(fr.omega, fr.H, fr.coherence + 1, fr.random_error, fr.outputs, fr.inputs)
    assert not fr.H.flags.writeable


def test_from_model_and_to_control_agree_with_the_model():
    model = load_preset("r50-hover").model()
    omega = np.geomspace(0.5, 40, 30)
    fr = FrequencyResponse.from_model(model, omega, outputs=["p", "q"], inputs=["lat", "lon"])
    np.testing.assert_array_equal(fr.coherence, 1.0)
    frd = fr.to_control()
    np.testing.assert_allclose(frd.frdata, model.frequency_response(omega, ["p", "q"], ["lat", "lon"]), rtol=1e-12)
    np.testing.assert_allclose(frd.omega, omega)
    assert list(frd.input_labels) == ["lat", "lon"] and list(frd.output_labels) == ["p", "q"]
    # python-control evaluates the response itself at the stored points
    np.testing.assert_allclose(frd.eval(omega[3])[0, 0], fr.H[0, 0, 3], rtol=1e-12)


def test_biased_flags_default_false_and_travel_through_select_pair_data_and_csv(rng, tmp_path):
    fr = _response(rng)
    assert fr.biased.shape == fr.H.shape and not fr.biased.any() and not fr.biased.flags.writeable
    flags = rng.uniform(size=fr.H.shape) < 0.3
    fr = FrequencyResponse(fr.omega, fr.H, fr.coherence, fr.random_error, fr.outputs, fr.inputs, fr.method,
                           fr.provenance, biased=flags)
    np.testing.assert_array_equal(fr.select(["q"], ["col", "lat"]).biased[0], flags[1][[2, 0]])
    np.testing.assert_array_equal(fr.pair_data("q", "col").biased, flags[1, 2])
    path = fr.to_csv(tmp_path / "fr.csv")
    assert path.read_text().splitlines()[3].endswith(",biased")
    back = FrequencyResponse.from_csv(path)
    np.testing.assert_array_equal(back.biased, flags)
    with pytest.raises(EstimationError, match="biased must be a bool array"):
        FrequencyResponse(fr.omega, fr.H, fr.coherence, fr.random_error, fr.outputs, fr.inputs, biased=flags[:1])


def test_csv_without_the_biased_column_reads_with_no_flags_and_each_pair_omega_is_checked(rng, tmp_path):
    fr = _response(rng)
    lines = fr.to_csv(tmp_path / "fr.csv").read_text().splitlines()
    old = [",".join(line.split(",")[:-1]) if not line.startswith("#") else line for line in lines]
    (tmp_path / "old.csv").write_text("\n".join(old) + "\n")
    back = FrequencyResponse.from_csv(tmp_path / "old.csv")
    assert not back.biased.any()
    np.testing.assert_array_equal(back.H, fr.H)
    # the second pair's omega differs from the first's: named, not silently replaced
    rows = old[3:]
    cells = rows[1 + 25].split(",")  # first row of pair p/lon
    cells[2] = repr(float(cells[2]) * 1.01)
    rows[1 + 25] = ",".join(cells)
    (tmp_path / "bad.csv").write_text("\n".join(old[:3] + rows) + "\n")
    with pytest.raises(EstimationError, match="p/lon has its own omega grid"):
        FrequencyResponse.from_csv(tmp_path / "bad.csv")


def test_phase_is_anchored_at_the_most_coherent_point_of_each_run():
    """A response with true phase -120° ... -250°: coherent (γ² 0.9) from point 5 on, noisy before. The
    coherent run is unwrapped outwards from its most coherent point, whose value is wrapped in
    (-180°, 180°]; the noisy start cannot shift it by 360°, whatever np.unwrap from point 0 would do."""
    omega = np.geomspace(1, 10, 30)
    true = np.radians(np.linspace(-120.0, -250.0, 30))
    noisy = true.copy()
    noisy[:5] = np.radians([170.0, -10.0, 100.0, -170.0, 60.0])  # incoherent points
    g2 = np.full(30, 0.9)
    g2[:5] = 0.1
    g2[8] = 0.99  # the anchor: true phase -156° there
    H = np.exp(1j * noisy)[None, None]
    fr = FrequencyResponse(omega, H, g2[None, None], np.zeros((1, 1, 30)), ("p",), ("lat",))
    ph = np.degrees(fr.phase()[0, 0])
    np.testing.assert_allclose(ph[5:], np.degrees(true[5:]), atol=1e-9)
    assert -180 < ph[8] <= 180
    # the noisy points are a run of their own: continuous, anchored at their best (here the first) point
    assert ph[0] == pytest.approx(170.0) and np.all(np.abs(np.diff(ph[:5])) <= 180 + 1e-9)
    unwrapped_from_start = np.degrees(np.unwrap(np.angle(H[0, 0])))
    assert not np.allclose(unwrapped_from_start[5:], np.degrees(true[5:]))  # what the old phase did
