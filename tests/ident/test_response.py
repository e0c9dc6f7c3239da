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
