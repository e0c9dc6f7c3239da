"""The transfer-function expression parser (``ident.tfexpr``): exact values and derivatives, the rational
form, dimensions, and refusals of anything that is not the small grammar (no eval)."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.errors import ArgumentError
from minirotor.ident.tfexpr import Expression, order_expression

FORM = "K*exp(-tau*s)*(s+z)/((s+p)*(s^2+2*zeta*w*s+w^2))"
VALUES = {"K": 2.0, "tau": 0.05, "z": 3.0, "p": 1.0, "zeta": 0.3, "w": 6.0}


def test_value_and_exact_derivatives_against_the_closed_form_and_central_differences():
    e = Expression(FORM)
    assert e.parameters == ("K", "tau", "z", "p", "zeta", "w") and e.delays == ("tau",)
    s = 1j * np.array([0.5, 2.0, 6.0, 30.0])
    t, d = e.evaluate(s, VALUES, e.parameters)
    v = VALUES
    den = (s + v["p"]) * (s**2 + 2 * v["zeta"] * v["w"] * s + v["w"] ** 2)
    closed = v["K"] * np.exp(-v["tau"] * s) * (s + v["z"]) / den
    np.testing.assert_allclose(t, closed, rtol=1e-14)
    for k, name in enumerate(e.parameters):
        h = 1e-6 * max(abs(v[name]), 1.0)
        up = e.evaluate(s, {**v, name: v[name] + h})[0]
        down = e.evaluate(s, {**v, name: v[name] - h})[0]
        np.testing.assert_allclose(d[:, k], (up - down) / (2 * h), rtol=1e-7, atol=1e-12)  # O(h²) ≈ 1e-12


def test_rational_form_and_dimensions():
    e = Expression(FORM)
    num, den, delay = e.rational(VALUES)
    np.testing.assert_allclose(num, [2.0, 6.0])
    np.testing.assert_allclose(den, np.polymul([1.0, 1.0], [1.0, 3.6, 36.0]))  # (s+1)(s²+2·0.3·6 s+36)
    assert delay == 0.05
    # frequencies 1/s, the delay a time, ζ dimensionless, the gain undetermined (any unit)
    assert e.dimensions() == {"K": None, "tau": -1.0, "z": 1.0, "p": 1.0, "zeta": 0.0, "w": 1.0}
    assert Expression("Lb*exp(-tau*s)/((s-Lp)*(tau_f*s+1))").dimensions()["tau_f"] == -1.0
    with pytest.raises(ArgumentError, match="different delays"):
        Expression("exp(-a*s)/(s+1) + exp(-b*s)/(s+2)").rational({"a": 0.1, "b": 0.2})


def test_order_expression_is_navfits_form():
    assert order_expression(1, 3) == "(b1*s+b0)/(s^3+a2*s^2+a1*s+a0)*exp(-tau*s)"
    assert order_expression(0, 1, delay=False) == "(b0)/(s+a0)"
    e = Expression(order_expression(2, 2))
    num, den, _ = e.rational({"b2": 1.0, "b1": 2.0, "b0": 3.0, "a1": 4.0, "a0": 5.0, "tau": 0.0})
    np.testing.assert_allclose(num, [1, 2, 3]) and np.testing.assert_allclose(den, [1, 4, 5])
    for bad in ((3, 2), (0, 0), (-1, 2), (1, 11)):
        with pytest.raises(ArgumentError):
            order_expression(*bad)


@pytest.mark.parametrize("text, message", [
    ("__import__('os').system('true')", "unexpected character"),
    ("K*(s+", "found the end"),
    ("K*s^-1", "whole, non-negative exponent"),
    ("K*s^2.5", "whole, non-negative exponent"),
    ("K*s^99", "exponent 99 > 20"),
    ("exp(s+1)*K/s", "linear in s without a constant"),
    ("K*exp(exp(-t*s))/s", "inside exp"),
    ("K; s", "unexpected character ';'"),
    ("K*x y", "expected an operator or the end, found 'y'"),
    ("3+4", "does not contain s"),
    ("", "non-empty string"),
    ("s" + "+s" * 1500, "at most 2000"),
])
def test_anything_outside_the_grammar_is_refused_by_name(text, message):
    with pytest.raises(ArgumentError, match=message.replace("(", r"\(").replace("+", r"\+")):
        Expression(text)


def test_a_value_is_needed_for_every_parameter():
    with pytest.raises(ArgumentError, match=r"no value for \['p'\]"):
        Expression("K/(s+p)").evaluate(np.array([1j]), {"K": 1.0})
