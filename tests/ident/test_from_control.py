"""python-control interop of issue 20/21: ``FrequencyResponse.from_control`` (FRD) and
``LinearModel.from_control`` for transfer functions (it raised AttributeError)."""

from __future__ import annotations

import numpy as np
import pytest

control = pytest.importorskip("control")

from minirotor.errors import EstimationError  # noqa: E402
from minirotor.ident.response import FrequencyResponse  # noqa: E402
from minirotor.model import LinearModel  # noqa: E402


def test_linear_model_from_a_transfer_function_is_the_same_system_with_named_signals():
    tf = control.tf([2.0, 6.0], [1.0, 4.6, 39.6, 36.0], inputs=["lat"], outputs=["p"])
    model = LinearModel.from_control(tf)
    assert model.inputs == ("lat",) and model.outputs == ("p",) and model.states == ("x0", "x1", "x2")
    w = np.array([0.3, 3.0, 30.0])
    np.testing.assert_allclose(model.frequency_response(w)[0, 0], [complex(tf(1j * x)) for x in w], rtol=1e-12)
    named = LinearModel.from_control(tf, states=["a", "b", "c"], inputs=["lon"], outputs=["q"])
    assert named.states == ("a", "b", "c") and named.inputs == ("lon",)
    mimo_tf = control.tf([[[1.0], [2.0, 1.0]]], [[[1.0, 1.0], [1.0, 3.0, 9.0]]])  # 1 output, 2 inputs
    mimo = LinearModel.from_control(mimo_tf)  # python-control alone needs Slycot for this
    assert len(mimo.inputs) == 2 and len(mimo.outputs) == 1 and len(mimo.states) == 3
    for j in range(2):
        expected = [complex(mimo_tf(1j * x)[0, j]) for x in w]
        np.testing.assert_allclose(mimo.frequency_response(w)[0, j], expected, rtol=1e-12)


def test_frequency_response_from_an_frd_round_trips_and_says_it_has_no_coherence():
    fr0 = FrequencyResponse.from_model(
        LinearModel.from_control(control.tf([5.0], [1.0, 2.0, 25.0], inputs=["lat"], outputs=["p"])),
        np.geomspace(0.5, 50.0, 30))
    back = FrequencyResponse.from_control(fr0.to_control())
    np.testing.assert_array_equal(back.H, fr0.H)
    np.testing.assert_array_equal(back.omega, fr0.omega)
    assert back.outputs == ("p",) and back.inputs == ("lat",) and back.method == "control-frd"
    assert np.all(back.coherence == 1.0) and np.all(back.random_error == 0.0)
    measured = FrequencyResponse.from_control(fr0.to_control(), coherence=0.8, random_error=0.05)
    assert np.all(measured.coherence == 0.8) and measured.method == "control-frd-with-coherence"
    with pytest.raises(EstimationError, match="expected a python-control FrequencyResponseData"):
        FrequencyResponse.from_control(object())
