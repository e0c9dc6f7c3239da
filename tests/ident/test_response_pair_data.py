"""FrequencyResponse.pair_data / random_error_of: one pair's H, coherence and random error together."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from minirotor.errors import EstimationError
from minirotor.ident import ResponsePair
from minirotor.ident.response import FrequencyResponse


@pytest.fixture
def fr(rng):
    omega = np.geomspace(0.5, 30, 25)
    H = rng.standard_normal((2, 3, 25)) + 1j * rng.standard_normal((2, 3, 25))
    g2 = rng.uniform(0.1, 1, (2, 3, 25))
    eps = 0.694 * np.sqrt(1 - g2) / (np.sqrt(g2) * np.sqrt(2 * 10))  # conventions.md: C_eps, n_d = 10
    return FrequencyResponse(omega, H, g2, eps, ("p", "q"), ("lat", "lon", "col"), "composite-conditioned")


def test_pair_data_holds_the_arrays_of_its_pair(fr):
    d = fr.pair_data("q", "col")  # output 1, input 2: not symmetric, so a transposed index would show
    assert isinstance(d, ResponsePair) and (d.output, d.input) == ("q", "col")
    np.testing.assert_array_equal(d.H, fr.H[1, 2])
    np.testing.assert_array_equal(d.coherence, fr.coherence[1, 2])
    np.testing.assert_array_equal(d.random_error, fr.random_error[1, 2])
    np.testing.assert_array_equal(d.omega, fr.omega)
    H, g2 = fr.pair("q", "col")  # pair still returns exactly two arrays, the same ones
    np.testing.assert_array_equal(H, d.H)
    np.testing.assert_array_equal(g2, d.coherence)
    np.testing.assert_array_equal(fr.random_error_of("q", "col"), d.random_error)
    # eps_r = C_eps sqrt(1 - g2) / (|g| sqrt(2 n_d)) falls as coherence rises
    k = np.argsort(d.coherence)
    assert np.all(np.diff(d.random_error[k]) < 0)


def test_pair_data_is_frozen_and_read_only(fr):
    d = fr.pair_data("p", "lat")
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.H = None  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        d.random_error[0] = 0.0


def test_unknown_signals_are_named(fr):
    with pytest.raises(EstimationError, match="output 'r' is not in the response"):
        fr.pair_data("r", "lat")
    with pytest.raises(EstimationError, match="input 'ped' is not in the response"):
        fr.random_error_of("p", "ped")
