"""Transfer-function expressions: a small safe parser, exact derivatives, and the rational form.

A transfer function is written as text in the Laplace variable ``s`` with named parameters, e.g.
``"K*exp(-tau*s)*(s+z)/((s+p)*(s^2+2*zeta*w*s+w^2))"`` (CIFER's NAVFIT forms, docs/method.md §5.1).
The grammar is small and nothing is evaluated as Python (no ``eval``)::

    expr    := term (("+" | "-") term)*
    term    := unary (("*" | "/") unary)*
    unary   := ("+" | "-") unary | power
    power   := primary ("^" INTEGER)?             (also "**"; a non-negative whole exponent)
    primary := NUMBER | "s" | NAME | "(" expr ")" | "exp" "(" expr ")"

``NAME`` is a parameter (letters, digits, ``_``; not ``s`` or ``exp``).  ``exp`` takes an argument
linear in ``s`` without a constant, ``exp(-tau*s)``: a pure delay.  :class:`Expression` evaluates T(jω)
and ∂T/∂θ exactly (forward-mode differentiation over the tree), gives the rational form
N(s)/D(s)·e^(−τs) at given values (:meth:`Expression.rational`), and infers each parameter's
dimension in powers of 1/s from the homogeneity of sums (:meth:`Expression.dimensions`), which the
fit uses to choose start values.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._typing import ComplexArray, FloatArray
from ..errors import ArgumentError

__all__ = ["Expression", "parse_expression", "order_expression"]

_TOKEN = re.compile(r"\s*(?:(\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)"  # a number
                    r"|([A-Za-z_][A-Za-z_0-9]*)"  # a name
                    r"|(\*\*|[-+*/^()]))")  # an operator
MAX_LENGTH = 2000
"""Longest expression accepted [characters] (a transfer function of any practical order fits)."""
MAX_EXPONENT = 20
"""Largest whole exponent of ``^``."""


@dataclass(frozen=True, slots=True)
class _Node:
    kind: str  # "num", "s", "par", "add", "sub", "mul", "div", "neg", "pow", "exp"
    args: tuple[_Node, ...] = ()
    value: float = 0.0
    name: str = ""


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.tokens: list[tuple[str, str, int]] = []
        pos = 0
        while pos < len(text):
            if text[pos:].strip() == "":
                break
            m = _TOKEN.match(text, pos)
            if m is None:
                at = pos + len(text[pos:]) - len(text[pos:].lstrip())
                raise ArgumentError(f"transfer function {text!r}: unexpected character {text[at]!r} at position {at}; "
                                    "expected numbers, s, parameter names, exp(...), + - * / ^ and parentheses")
            kind = "num" if m.group(1) else "name" if m.group(2) else "op"
            self.tokens.append((kind, m.group(m.lastindex or 0), m.start(m.lastindex or 0)))
            pos = m.end()
        self.k = 0

    def peek(self) -> tuple[str, str, int] | None:
        return self.tokens[self.k] if self.k < len(self.tokens) else None

    def fail(self, expected: str) -> ArgumentError:
        tok = self.peek()
        where = f"{tok[1]!r} at position {tok[2]}" if tok else "the end"
        return ArgumentError(f"transfer function {self.text!r}: expected {expected}, found {where}")

    def take(self, op: str) -> bool:
        tok = self.peek()
        if tok is not None and tok[0] == "op" and tok[1] == op:
            self.k += 1
            return True
        return False

    def expr(self) -> _Node:
        node = self.term()
        while True:
            if self.take("+"):
                node = _Node("add", (node, self.term()))
            elif self.take("-"):
                node = _Node("sub", (node, self.term()))
            else:
                return node

    def term(self) -> _Node:
        node = self.unary()
        while True:
            if self.take("*"):
                node = _Node("mul", (node, self.unary()))
            elif self.take("/"):
                node = _Node("div", (node, self.unary()))
            else:
                return node

    def unary(self) -> _Node:
        if self.take("-"):
            return _Node("neg", (self.unary(),))
        if self.take("+"):
            return self.unary()
        return self.power()

    def power(self) -> _Node:
        base = self.primary()
        if self.take("^") or self.take("**"):
            tok = self.peek()
            if tok is None or tok[0] != "num" or not re.fullmatch(r"\d+", tok[1]):
                raise self.fail("a whole, non-negative exponent after ^")
            self.k += 1
            n = int(tok[1])
            if n > MAX_EXPONENT:
                raise ArgumentError(f"transfer function {self.text!r}: exponent {n} > {MAX_EXPONENT}")
            return _Node("pow", (base,), value=float(n))
        return base

    def primary(self) -> _Node:
        tok = self.peek()
        if tok is None:
            raise self.fail("a number, s, a parameter or '('")
        kind, text, _ = tok
        if kind == "num":
            self.k += 1
            return _Node("num", value=float(text))
        if kind == "name":
            self.k += 1
            if text == "s":
                return _Node("s")
            if text == "exp":
                if not self.take("("):
                    raise self.fail("'(' after exp")
                arg = self.expr()
                if not self.take(")"):
                    raise self.fail("')' closing exp(")
                return _Node("exp", (arg,))
            return _Node("par", name=text)
        if self.take("("):
            node = self.expr()
            if not self.take(")"):
                raise self.fail("')'")
            return node
        raise self.fail("a number, s, a parameter or '('")


def _names(node: _Node, out: dict[str, None]) -> None:
    if node.kind == "par":
        out.setdefault(node.name, None)
    for a in node.args:
        _names(a, out)


def _contains_s(node: _Node) -> bool:
    return node.kind == "s" or any(_contains_s(a) for a in node.args)


Poly = np.ndarray  # coefficients, highest power first (numpy.polymul convention)


class Expression:
    """A parsed transfer function T(s; θ) (module docstring for the grammar).

    Attributes
    ----------
    text : str
        The expression as given.
    parameters : tuple[str, ...]
        Parameter names in order of first appearance.
    delays : tuple[str, ...]
        Parameters that appear in an ``exp(...)`` (time delays [s]).
    """

    def __init__(self, text: str) -> None:
        if not isinstance(text, str) or not text.strip():
            raise ArgumentError(f"a transfer function must be a non-empty string, got {text!r}")
        if len(text) > MAX_LENGTH:
            raise ArgumentError(f"transfer function of {len(text)} characters; at most {MAX_LENGTH}")
        parser = _Parser(text)
        root = parser.expr()
        if parser.peek() is not None:
            raise parser.fail("an operator or the end")
        self.text = text
        self._root = root
        names: dict[str, None] = {}
        _names(root, names)
        self.parameters = tuple(names)
        delays: dict[str, None] = {}
        self._check_exp(root, delays)
        self.delays = tuple(delays)
        if not _contains_s(root):
            raise ArgumentError(f"transfer function {text!r} does not contain s; expected a function of s")

    def _check_exp(self, node: _Node, delays: dict[str, None]) -> None:
        if node.kind == "exp":
            arg = node.args[0]
            if _contains_exp(arg):
                raise ArgumentError(f"transfer function {self.text!r}: exp(...) inside exp(...) is not a delay")
            probe = {n: 1.0 + 0.37 * k for k, n in enumerate(self.parameters)}
            num, den, _ = _rational(arg, probe)
            if den.size != 1 or num.size != 2 or num[-1] != 0.0:
                raise ArgumentError(f"transfer function {self.text!r}: exp(...) must hold an argument linear in s "
                                    "without a constant, a delay such as exp(-tau*s)")
            inner: dict[str, None] = {}
            _names(arg, inner)
            delays.update(inner)
        for a in node.args:
            self._check_exp(a, delays)

    def __repr__(self) -> str:
        return f"Expression({self.text!r})"

    # ------------------------------------------------------------------------------ evaluation
    def evaluate(self, s: Any, values: Mapping[str, float],
                 wrt: Sequence[str] = ()) -> tuple[ComplexArray, ComplexArray]:
        """T(s) (n,) and ∂T/∂θ (n, len(wrt)) at ``values`` (every parameter), exact.

        Raises
        ------
        ArgumentError
            A parameter without a value.
        """
        missing = [n for n in self.parameters if n not in values]
        if missing:
            raise ArgumentError(f"transfer function {self.text!r}: no value for {missing}")
        s = np.asarray(s, dtype=complex)
        index = {n: k for k, n in enumerate(wrt)}
        v, d = _forward(self._root, s, values, index, len(wrt))
        return np.broadcast_to(v, s.shape).copy(), np.broadcast_to(d, (len(wrt),) + s.shape).T.copy()

    def rational(self, values: Mapping[str, float]) -> tuple[FloatArray, FloatArray, float]:
        """(numerator, denominator, delay [s]) of T at ``values``: T = N(s)/D(s)·e^(−delay·s).

        Coefficients highest power first, D monic.  Raises :class:`ArgumentError` when the delays of
        the terms of a sum differ (the function is then not one rational function times one delay).
        """
        num, den, delay = _rational(self._root, values)
        lead = den[0]
        return num / lead, den / lead, delay

    def dimensions(self) -> dict[str, float | None]:
        """Each parameter's dimension in powers of 1/s (s: 1, a time: −1), from the homogeneity of
        every sum and of exp's argument; None where the expression does not determine it (a gain)."""
        rows: list[dict[str, float]] = []
        consts: list[float] = []
        _dims(self._root, rows, consts)
        names = self.parameters
        if not rows or not names:
            return {n: None for n in names}
        A = np.array([[r.get(n, 0.0) for n in names] for r in rows])
        b = np.array(consts)
        x, *_ = np.linalg.lstsq(A, b, rcond=None)
        # a parameter is determined when it is orthogonal to the null space of A
        _, sv, vt = np.linalg.svd(A)
        rank = int(np.sum(sv > 1e-9 * max(sv.max(), 1.0)))
        null = vt[rank:]
        out: dict[str, float | None] = {}
        for k, n in enumerate(names):
            determined = null.shape[0] == 0 or np.all(np.abs(null[:, k]) < 1e-9)
            out[n] = float(np.round(x[k], 9)) if determined else None
        return out


def _contains_exp(node: _Node) -> bool:
    return node.kind == "exp" or any(_contains_exp(a) for a in node.args)


def _forward(node: _Node, s: ComplexArray, values: Mapping[str, float], index: Mapping[str, int],
             n: int) -> tuple[ComplexArray, ComplexArray]:
    """Value and gradient (n_θ, ...) of a node (forward-mode differentiation)."""
    k = node.kind
    zero = np.zeros((n, 1), dtype=complex)
    if k == "num":
        return np.asarray(node.value, dtype=complex), zero
    if k == "s":
        return s, zero
    if k == "par":
        d = np.zeros((n, 1), dtype=complex)
        if node.name in index:
            d[index[node.name]] = 1.0
        return np.asarray(float(values[node.name]), dtype=complex), d
    if k == "neg":
        v, d = _forward(node.args[0], s, values, index, n)
        return -v, -d
    if k == "pow":
        v, d = _forward(node.args[0], s, values, index, n)
        p = int(node.value)
        if p == 0:
            return np.ones_like(v), zero
        return v**p, p * v ** (p - 1) * d
    if k == "exp":
        v, d = _forward(node.args[0], s, values, index, n)
        e = np.exp(v)
        return e, e * d
    (va, da), (vb, db) = (_forward(a, s, values, index, n) for a in node.args)
    if k == "add":
        return va + vb, da + db
    if k == "sub":
        return va - vb, da - db
    if k == "mul":
        return va * vb, da * vb + va * db
    # div
    return va / vb, (da * vb - va * db) / vb**2


def _padd(a: Poly, b: Poly) -> Poly:
    return np.polyadd(a, b)


def _rational(node: _Node, values: Mapping[str, float]) -> tuple[Poly, Poly, float]:
    """(N, D, delay) of a node: N/D·e^(−delay s); exp nodes give (1, 1, delay)."""
    k = node.kind
    if k == "num":
        return np.array([node.value]), np.array([1.0]), 0.0
    if k == "par":
        return np.array([float(values[node.name])]), np.array([1.0]), 0.0
    if k == "s":
        return np.array([1.0, 0.0]), np.array([1.0]), 0.0
    if k == "neg":
        n, d, t = _rational(node.args[0], values)
        return -n, d, t
    if k == "pow":
        n, d, t = _rational(node.args[0], values)
        p = int(node.value)
        num, den = np.array([1.0]), np.array([1.0])
        for _ in range(p):
            num, den = np.polymul(num, n), np.polymul(den, d)
        return num, den, p * t
    if k == "exp":
        n, d, _ = _rational(node.args[0], values)
        coeff = float(n[-2] / d[-1]) if n.size >= 2 else 0.0  # the argument is c·s (checked at parsing)
        return np.array([1.0]), np.array([1.0]), -coeff
    (na, da, ta), (nb, db, tb) = (_rational(a, values) for a in node.args)
    if k in ("add", "sub"):
        if not math.isclose(ta, tb, rel_tol=1e-12, abs_tol=1e-15):
            raise ArgumentError(f"a sum of terms with different delays ({ta:g} s and {tb:g} s) is not one "
                                "rational function times one delay")
        nb2 = nb if k == "add" else -nb
        return _padd(np.polymul(na, db), np.polymul(nb2, da)), np.polymul(da, db), ta
    if k == "mul":
        return np.polymul(na, nb), np.polymul(da, db), ta + tb
    return np.polymul(na, db), np.polymul(da, nb), ta - tb


def _dims(node: _Node, rows: list[dict[str, float]], consts: list[float]) -> dict[str, float] | None:
    """The dimension of a node as a linear form {parameter: coefficient, "": constant}; appends the
    homogeneity equations of sums and exp's argument to ``rows``/``consts``.  None: a pure number
    (dimensionless, and free to take any dimension in a sum only if it is 0)."""
    k = node.kind
    if k == "num":
        return {"": 0.0}
    if k == "s":
        return {"": 1.0}
    if k == "par":
        return {node.name: 1.0, "": 0.0}
    if k == "neg":
        return _dims(node.args[0], rows, consts)
    if k == "pow":
        f = _dims(node.args[0], rows, consts) or {"": 0.0}
        return {n: c * node.value for n, c in f.items()}
    if k == "exp":
        f = _dims(node.args[0], rows, consts) or {"": 0.0}
        _equate(f, {"": 0.0}, rows, consts)
        return {"": 0.0}
    fa = _dims(node.args[0], rows, consts) or {"": 0.0}
    fb = _dims(node.args[1], rows, consts) or {"": 0.0}
    if k in ("add", "sub"):
        if not (_is_pure_number(node.args[0]) and _is_pure_number(node.args[1])):
            if _is_pure_number(node.args[0]):
                _equate(fb, {"": 0.0}, rows, consts)
                return fb
            if _is_pure_number(node.args[1]):
                _equate(fa, {"": 0.0}, rows, consts)
                return fa
            _equate(fa, fb, rows, consts)
        return fa
    sign = 1.0 if k == "mul" else -1.0
    out = dict(fa)
    for n, c in fb.items():
        out[n] = out.get(n, 0.0) + sign * c
    return out


def _is_pure_number(node: _Node) -> bool:
    return node.kind == "num" or (node.kind in ("neg", "pow") and _is_pure_number(node.args[0]))


def _equate(fa: Mapping[str, float], fb: Mapping[str, float], rows: list[dict[str, float]],
            consts: list[float]) -> None:
    row = {n: fa.get(n, 0.0) - fb.get(n, 0.0) for n in set(fa) | set(fb) if n}
    if any(abs(c) > 0 for c in row.values()):
        rows.append(row)
        consts.append(fb.get("", 0.0) - fa.get("", 0.0))


def parse_expression(text: str) -> Expression:
    """Parse a transfer function (:class:`Expression`); :class:`ArgumentError` naming what is wrong."""
    return Expression(text)


def order_expression(numerator: int, denominator: int, *, delay: bool = True) -> str:
    """The expression of a transfer function of orders ``numerator``/``denominator`` (NAVFIT's form)::

        (b_m s^m + … + b_1 s + b_0) / (s^n + a_{n−1} s^{n−1} + … + a_0) · exp(−tau s)

    Parameters ``b0…bm``, ``a0…a(n−1)`` and ``tau`` (without ``delay``, no ``tau``).
    """
    if not (isinstance(numerator, int) and isinstance(denominator, int)) or numerator < 0 or denominator < 1:
        raise ArgumentError(f"orders {numerator!r}/{denominator!r}: expected whole numbers N >= 0 and M >= 1")
    if numerator > denominator:
        raise ArgumentError(f"orders {numerator}/{denominator}: the numerator order exceeds the denominator's; "
                            "a physical response rolls off, expected N <= M")
    if denominator > 10:
        raise ArgumentError(f"denominator order {denominator} > 10: a polynomial fit of that order is ill-conditioned")

    def term(c: str, p: int) -> str:
        return c if p == 0 else f"{c}*s" if p == 1 else f"{c}*s^{p}"

    num = "+".join(term(f"b{k}", k) for k in range(numerator, -1, -1))
    den = "+".join([f"s^{denominator}" if denominator > 1 else "s"] +
                   [term(f"a{k}", k) for k in range(denominator - 1, -1, -1)])
    text = f"({num})/({den})"
    return f"{text}*exp(-tau*s)" if delay else text
