"""ParameterSet: immutability, free vector, ties, bounds and errors."""

import math

import numpy as np
import pytest

from minirotor.errors import ParameterError
from minirotor.model import Parameter, ParameterSet, dimension


def pset():
    return ParameterSet([
        Parameter("Lb", 166.0, "1/s^2", lower=0.0),
        Parameter("Ma", 82.6, "1/s^2"),
        Parameter("tau_f", 0.046, "s"),
        Parameter("tau_f_lon", 0.05, "s", tie="tau_f"),
        Parameter("g", 9.81, "m/s^2", free=False),
    ])


def test_free_vector_skips_fixed_and_tied():
    ps = pset()
    assert ps.free_names == ("Lb", "Ma", "tau_f")
    assert np.array_equal(ps.vector(), [166.0, 82.6, 0.046])
    assert ps.value("tau_f_lon") == 0.046  # tie resolved
    lo, hi = ps.bounds()
    assert lo[0] == 0.0 and math.isinf(hi[0])


def test_with_vector_returns_new_set_and_keeps_ties():
    ps = pset()
    new = ps.with_vector(np.array([150.0, 80.0, 0.05]), source="identified")
    assert new.value("Lb") == 150.0 and ps.value("Lb") == 166.0
    assert new.value("tau_f_lon") == 0.05
    assert new["Lb"].source == "identified"
    with pytest.raises(ParameterError, match=r"expected \(3,\)"):
        ps.with_vector(np.ones(4))


def test_fix_free_tie_bound():
    ps = pset().fix("Ma").free("tau_f_lon").tie("Ma", to="Lb").bound("Lb", lower=100, upper=200)
    assert ps.free_names == ("Lb", "tau_f", "tau_f_lon")
    assert ps.value("Ma") == 166.0
    assert ps["Lb"].upper == 200


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: ParameterSet([Parameter("Lb", 1.0), Parameter("Lb", 2.0)]), "given twice"),
        (lambda: ParameterSet([Parameter("a", 1.0, tie="b")]), "not in the set"),
        (lambda: Parameter("Lb", -1.0, lower=0.0), "outside its bounds"),
        (lambda: Parameter("Lb", float("nan")), "non-finite"),
        (lambda: Parameter("Lb", 1.0, unit="furlong"), "not one of"),
        (lambda: pset()["Xu"], "unknown parameter 'Xu'"),
        (lambda: pset().with_values(tau_f_lon=1.0), "is tied"),
    ],
)
def test_bad_parameters_are_named(build, message):
    with pytest.raises(ParameterError, match=message):
        build()


def test_dimensions_of_units():
    assert dimension("1/s^2") == (0, -2)
    assert dimension("m/s^2") == (1, -2)
    assert dimension("rad/(m*s)") == (-1, -1)
    assert dimension("s") == (0, 1)
