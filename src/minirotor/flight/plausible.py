"""Plausibility of what a record holds against its declared units (docs/bad-inputs.md rows 94-96).

A table's header says SI (``p`` in rad/s, ``phi`` in rad, ``lat`` a fraction of full deflection, ``time``
in s), but a logger's export often holds degrees, percent or milliseconds under the same names.  The
numbers then look like a record and every result is wrong by a factor of 57, 100 or 1000.
:func:`check_plausible` warns with :class:`~minirotor.errors.UnitPlausibilityWarning` when a signal's
magnitude is impossible in its declared unit for a small helicopter about hover, naming the likely unit
and how to declare it; and with :class:`~minirotor.errors.SaturationWarning` when a canonical input sits
at full deflection (|x| >= 1 - :data:`~minirotor.flight.normalise.SATURATION_MARGIN`) for part of the
record, with the fraction of the time, per input.  Nothing is converted or clipped: the warning says
what to give.

The limits are physical, not fitted to data: an attitude beyond 180 degrees is no perturbation about
hover (the linear model, seed Fig. 4), a body rate beyond 20 rad/s (1,146 deg/s, three turns a second)
is beyond any helicopter's, an input beyond 1.5 is beyond full deflection, and a time step of a second or
more is no flight-test log (the seed's identification data are sampled at 50-100 Hz).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable

import numpy as np

from ..errors import SaturationWarning, UnitPlausibilityWarning
from .normalise import SATURATION_MARGIN
from .record import INPUT_NAMES, FlightRecord

__all__ = ["check_plausible", "LIMITS"]

LIMITS: dict[str, tuple[float, str, str]] = {
    "phi": (math.pi, "deg", "rad"), "theta": (math.pi, "deg", "rad"), "psi": (2 * math.pi * 1.01, "deg", "rad"),
    "p": (20.0, "deg/s", "rad/s"), "q": (20.0, "deg/s", "rad/s"), "r": (20.0, "deg/s", "rad/s"),
    **{name: (1.5, "%", "1") for name in INPUT_NAMES},
}
"""Signal -> (largest plausible |value| in its SI unit, the likely unit beyond it, the SI unit)."""

TIME_STEP_MAX = 0.5
"""Largest plausible median time step [s] of a flight-test record (2 Hz)."""


def check_plausible(record: FlightRecord, source: str, remedy: Callable[[str, str], str], *,
                    saturation: bool = True) -> None:
    """Warn about every signal of ``record`` whose magnitude does not fit its unit, and (``saturation``)
    every input at full deflection.

    ``source`` names the file; ``remedy(signal, unit)`` says how to declare ``unit`` for ``signal`` (a
    ``--unit FIELD=UNIT`` for a log, a column mapping for a table).  The log readers that normalise
    inputs warn of saturation themselves (:func:`minirotor.flight.normalise.normalise_inputs`).
    """
    if len(record) > 1:
        step = float(np.median(np.diff(record.time)))
        if step >= TIME_STEP_MAX:
            likely = "us" if step >= 500 else "ms"
            warnings.warn(f"{source}: the median time step is {step:.6g} s ({1 / step:.3g} Hz), no flight-test rate; "
                          f"the time column is likely in {likely}: {remedy('time', likely)}",
                          UnitPlausibilityWarning, stacklevel=3)
    for name, (limit, likely, si) in LIMITS.items():
        if name not in record.signals or record.units.get(name, si) != si:
            continue
        values = np.asarray(record[name], dtype=float)
        peak = float(np.max(np.abs(values))) if values.size else 0.0
        if peak > limit:
            k = int(np.argmax(np.abs(values)))
            if si == "1":
                value, what = f"{values[k]:.6g} (a fraction of full deflection)", "beyond full deflection (1.5)"
            else:
                value, what = f"{values[k]:.6g} {si}", f"beyond {limit:.3g} {si}"
            warnings.warn(f"{source}: signal {name!r} reaches {value} at t={record.time[k]:.6g} s, "
                          f"{what}; it is likely in {likely}: {remedy(name, likely)}",
                          UnitPlausibilityWarning, stacklevel=3)
            continue
        if si == "1" and saturation:
            at_limit = np.abs(values) >= 1.0 - SATURATION_MARGIN
            share = float(at_limit.mean())
            if share > 0:
                first = float(record.time[np.flatnonzero(at_limit)[0]])
                warnings.warn(f"{source}: input {name!r} is at full deflection (|{name}| >= {1 - SATURATION_MARGIN:g}) "
                              f"in {100 * share:.3g} % of the samples (first at t={first:.6g} s); the linear model "
                              "does not hold there: cut those parts out (--window)", SaturationWarning, stacklevel=3)
