"""TransferFunctionFit: the result of :func:`~minirotor.ident.tffit.fit_transfer_function`.

The names below are a contract (issue 20: the control design takes a fit as its plant):
``values``, ``free``, ``accuracy``, ``cost``, ``trustworthy``, ``reasons``, ``delay`` [s],
``numerator``/``denominator`` (the rational part, highest power first, denominator monic),
``to_control(pade_order=0)``, ``to_model()`` and ``frequency_response(omega)``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._table import Table, check_format
from .._typing import ComplexArray, FloatArray
from ..errors import ArgumentError
from ..model import LinearModel
from .accuracy import Accuracy
from .cost import FitPair
from .response import FrequencyResponse
from .results import J_AVE_EXCELLENT, J_AVE_MAX, J_PAIR_MAX
from .tfexpr import Expression

__all__ = ["TransferFunctionFit"]


def _fmt(v: float) -> str:
    return "not determined" if not np.isfinite(v) else f"{v:.4g}"


@dataclass(frozen=True)
class TransferFunctionFit:
    """A transfer function fitted to one measured pair with the CIFER cost.

    Attributes
    ----------
    expression : Expression
        The fitted form (``expression.text``).
    values : Mapping[str, float]
        Every parameter's value (fitted and fixed) [SI: 1/s, s, ...; gains in output unit per input unit].
    free : tuple[str, ...]
        The fitted parameters, in the order of ``accuracy``.
    accuracy : Accuracy
        Cramér–Rao bounds, insensitivities, correlations over ``free`` (Gauss–Newton; calibrated too).
    data : FitPair
        The points the cost saw (ω, dB, deg, γ², band).
    cost : float
        J of the pair (= J_ave: one pair).
    converged : bool
        ``least_squares`` met its tolerances within its evaluation limit.
    message : str
    n_evaluations, n_starts : int
        Cost evaluations over every start; starts tried.
    at_bounds : tuple[str, ...]
        Free parameters that stopped at a bound.
    bounds : Mapping[str, (float, float)]
    response : FrequencyResponse
        The measured pair itself (for plots).
    """

    expression: Expression
    values: Mapping[str, float]
    free: tuple[str, ...]
    accuracy: Accuracy
    data: FitPair
    cost: float
    converged: bool
    message: str
    n_evaluations: int
    n_starts: int
    at_bounds: tuple[str, ...]
    bounds: Mapping[str, tuple[float, float]]
    response: FrequencyResponse

    @property
    def pair(self) -> str:
        """``"output/input"``."""
        return self.data.label

    @property
    def average_cost(self) -> float:
        """J_ave = J (one pair)."""
        return self.cost

    # ---------------------------------------------------------------------------- the plant
    def _parts(self) -> tuple[FloatArray, FloatArray, float]:
        return self.expression.rational(self.values)

    @property
    def delay(self) -> float:
        """The pure delay τ [s] of T = N(s)/D(s)·e^(−τs) (0 without an ``exp``)."""
        return float(self._parts()[2])

    @property
    def numerator(self) -> FloatArray:
        """N(s) coefficients, highest power first."""
        return self._parts()[0]

    @property
    def denominator(self) -> FloatArray:
        """D(s) coefficients, highest power first, monic."""
        return self._parts()[1]

    def frequency_response(self, omega: FloatArray) -> ComplexArray:
        """T(jω) (n,) with the exact delay, at ``omega`` [rad/s]."""
        omega = np.asarray(omega, dtype=float)
        return self.expression.evaluate(1j * omega, self.values)[0]  # exact delay included

    def to_control(self, pade_order: int = 0) -> Any:
        """python-control ``TransferFunction`` N(s)/D(s) named ``output/input``.

        The delay is kept apart by default (``pade_order=0``): read it from :attr:`delay` [s] and
        apply it exactly (e.g. as whole loop periods in discrete time).  ``pade_order=N > 0``
        multiplies in python-control's Padé approximant of that order instead.
        """
        import control

        if not isinstance(pade_order, int) or not 0 <= pade_order <= 10:
            raise ArgumentError(f"pade_order={pade_order!r}: expected a whole number in 0..10")
        num, den, tau = self._parts()
        out, inp = self.data.output, self.data.input
        name = f"{out}_{inp}_fit"
        tf = control.tf(np.trim_zeros(num, "f") if np.any(num) else [0.0], den, inputs=[inp], outputs=[out],
                        name=name)
        if pade_order and tau > 0:
            pn, pd = control.pade(tau, pade_order)
            tf = control.tf(np.polymul(tf.num[0][0], pn), np.polymul(tf.den[0][0], pd), inputs=[inp], outputs=[out],
                            name=f"{name}_pade{pade_order}")
        return tf

    def to_model(self) -> Any:
        """The fit as a :class:`~minirotor.model.LinearModel` (states ``x0``…, the pair's input and
        output names) with the delay kept exactly as its input delay."""
        return LinearModel.from_control(self.to_control(), delays=(self.delay,), name=f"fit {self.pair}")

    def poles(self) -> ComplexArray:
        """Roots of D(s) [rad/s]."""
        return np.asarray(np.roots(self.denominator), dtype=complex)

    def zeros(self) -> ComplexArray:
        """Roots of N(s) [rad/s]."""
        num = np.trim_zeros(self.numerator, "f")
        return np.asarray(np.roots(num) if num.size > 1 else [], dtype=complex)

    # ------------------------------------------------------------------------------ verdict
    @property
    def reasons(self) -> tuple[str, ...]:
        """Why the fit is not trustworthy (empty when it is): the pipeline's rules."""
        out = []
        if not self.converged:
            out.append(f"the optimiser did not converge ({self.message}; {self.n_evaluations} evaluations)")
        if self.cost > J_AVE_MAX:
            out.append(f"J = {self.cost:.4g} > {J_AVE_MAX:g} (J_ave guideline; a pair's limit is {J_PAIR_MAX:g})")
        acc = self.accuracy
        undetermined = [n for n, c in zip(acc.names, acc.cramer_rao, strict=True) if not np.isfinite(c)]
        if undetermined:
            out.append(f"no finite Cramér–Rao bound for {', '.join(undetermined)}: the data do not determine "
                       "them (fewer parameters, or a wider band)")
        if self.at_bounds:
            out.append(f"{', '.join(self.at_bounds)} stopped at a bound ("
                       + ", ".join(f"{n} = {self.values[n]:.4g} in [{self.bounds[n][0]:g}, {self.bounds[n][1]:g}]"
                                   for n in self.at_bounds)
                       + "): the data want it beyond; fix it there (--fix NAME=VALUE) or drop it from the form")
        return tuple(out)

    @property
    def trustworthy(self) -> bool:
        """No :attr:`reasons`."""
        return not self.reasons

    def guideline_failures(self) -> list[str]:
        """CR ≤ 20 %, I ≤ 10 % per determined parameter (docs/method.md §5.4) and J ≤ 50 (excellent); a
        parameter at a bound or without a finite bound is in :attr:`reasons` instead."""
        out = [] if self.cost <= J_AVE_EXCELLENT else [f"J = {self.cost:.4g} > {J_AVE_EXCELLENT:g} (excellent)"]
        acc = self.accuracy
        skip = set(self.at_bounds) | {n for n, c in zip(acc.names, acc.cramer_rao, strict=True) if not np.isfinite(c)}
        return out + [f for f in acc.failures() if f.split(":")[0] not in skip]

    def headline(self) -> str:
        """One line: the verdict, J, the pair and the form."""
        word = "trustworthy" if self.trustworthy else "NOT TRUSTWORTHY"
        return f"{word}: J = {self.cost:.4g} on {self.pair} over {self.data.band[0]:.3g}-{self.data.band[1]:.3g} rad/s"

    # ------------------------------------------------------------------------------ output
    def _rows(self) -> list[tuple[str, ...]]:
        acc = self.accuracy
        rows: list[tuple[str, ...]] = []
        for name in self.expression.parameters:
            v = self.values[name]
            if name in self.free:
                k = acc.index(name)
                determined = np.isfinite(acc.cramer_rao[k]) and name not in self.at_bounds
                cr = _fmt(acc.cramer_rao_percent[k]) if determined else "not determined"
                crc = _fmt(acc.calibrated_cramer_rao_percent[k]) if determined else "not determined"
                ins = _fmt(acc.insensitivity_percent[k]) if determined else "not determined"
                rows.append((name, f"{v:.5g}", cr, crc, ins, "at a bound" if name in self.at_bounds else "free"))
            else:
                rows.append((name, f"{v:.5g}", "", "", "", "fixed"))
        return rows

    def summary(self, format: str = "text") -> str:
        """The verdict, cost, parameters with CR/I [%], the rational form and its poles and zeros."""
        check_format(format, ("text", "markdown"))
        notes = [f"form: {self.expression.text}",
                 f"N(s) = {np.array2string(self.numerator, precision=5)}; D(s) = "
                 f"{np.array2string(self.denominator, precision=5)}; delay {1000 * self.delay:.4g} ms",
                 f"poles [rad/s]: {', '.join(f'{p.real:.4g}' if p.imag == 0 else f'{p:.4g}' for p in self.poles())}",
                 f"{self.n_starts} starts, {self.n_evaluations} evaluations; J_ave guideline <= 50 excellent, <= 100"]
        notes += [f"verdict: {r}" for r in self.reasons] + [f"guideline: {g}" for g in self.guideline_failures()]
        table = Table(("parameter", "value", "CR %", "CR cal %", "I %", ""), tuple(self._rows()),
                      title=f"{self.headline()}", notes=tuple(notes))
        return table.render(format)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: verdict, J, band, parameters (null where not determined), N, D, delay, poles."""
        acc = self.accuracy
        params: dict[str, Any] = {}
        for name in self.expression.parameters:
            entry: dict[str, Any] = {"value": float(self.values[name]), "free": name in self.free}
            if name in self.free:
                k = acc.index(name)
                ok = bool(np.isfinite(acc.cramer_rao[k])) and name not in self.at_bounds

                def num(x: float, ok: bool = ok) -> float | None:
                    return float(x) if ok and math.isfinite(x) else None
                entry.update(cramer_rao=num(acc.cramer_rao[k]), cramer_rao_percent=num(acc.cramer_rao_percent[k]),
                             calibrated_cramer_rao=num(acc.calibrated_cramer_rao[k]),
                             insensitivity_percent=num(acc.insensitivity_percent[k]), at_bound=name in self.at_bounds)
            params[name] = entry
        poles = self.poles()
        return {"pair": self.pair, "form": self.expression.text, "trustworthy": self.trustworthy,
                "untrustworthy_because": list(self.reasons), "guideline_failures": self.guideline_failures(),
                "j": self.cost, "j_ave": self.cost, "band_rad_s": list(self.data.band), "n_points": self.data.n_points,
                "converged": self.converged, "n_evaluations": self.n_evaluations, "n_starts": self.n_starts,
                "parameters": params, "numerator": self.numerator.tolist(), "denominator": self.denominator.tolist(),
                "delay_s": self.delay, "poles_rad_s": [[float(p.real), float(p.imag)] for p in poles]}

    def plot(self, ax: Any = None) -> Any:
        """Bode plot of the data with the fit and its points (:func:`minirotor.plotting.bode.tf_fit_plot`)."""
        from ..plotting.bode import tf_fit_plot

        return tf_fit_plot(self, ax=ax)
