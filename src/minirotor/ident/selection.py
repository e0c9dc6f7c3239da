"""Pair and band selection: which frequency responses DERIVID fits, and over which band (docs/method.md).

CIFER practice, as rules a reader can check:

1. **Independent outputs only.** An output that is the integral or derivative of another fitted
   output carries the same information twice and is left out: φ when p is there (φ = p/s), θ with q,
   ψ with r, and w when a_z is there (a_z = s·w about hover).  Rates, velocities and accelerometers
   remain.
2. **A contiguous coherent band.** Each pair is fitted over the widest (in octaves) contiguous run
   of points with γ² ≥ :data:`~minirotor.ident.cost.COHERENCE_MIN` that are not flagged as biased
   (``FrequencyResponse.biased``) and lie at or above the lowest trusted frequency.
3. **At least an octave.** A run shorter than :data:`MIN_OCTAVES` is not an identification band: the
   pair is excluded, with the reason.

Every excluded pair keeps its reason, so the command line can print and ``--json`` them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .cost import COHERENCE_MIN
from .windows import lowest_frequency

if TYPE_CHECKING:
    from .response import FrequencyResponse

__all__ = [
    "MIN_OCTAVES", "REDUNDANT_OUTPUTS", "TRUSTED_CYCLES", "PairSelection", "coherent_band", "select_pairs",
    "trusted_omega_min", "excited_outputs",
]

MIN_OCTAVES = 1.0
"""Shortest fitted band [octaves]: a pair whose coherent run is shorter is not fitted."""

TRUSTED_CYCLES = 5.0
"""Periods of the longest spectral window below which no point is trusted.

A point is trusted from :data:`TRUSTED_CYCLES` periods of the
longest spectral window upwards: ω_min = 2π·:data:`TRUSTED_CYCLES`/T_win,max.  FRESPID already
refuses frequencies with fewer than 2 periods in a window (:data:`~minirotor.ident.windows.MIN_CYCLES`),
but between 2 and ~5 periods of the longest window the coherent estimates still carry the leakage of
the pilot's low-frequency corrections.  Measured against the exact responses (a point is biased when
off by more than 1.5 dB or 10° at γ² ≥ 0.6): on the simulated R-50 flight test (3 sweeps of
90–110 s per axis, windows up to 48 s) the biased points reach 4.7 periods (ax/lon at 0.61 rad/s),
on the X-Cell's 4.8 (v/lon), on one 120 s sweep per axis of the R-50 (windows up to 63 s) 4.6
(v/lon) except u/lat, biased up to 7.4 periods (0.74 rad/s).  Five periods bound all of them but
that one; the flags of ``FrequencyResponse.biased`` (when the estimate carries them) remove such
further points.  The demo's former constant 0.6 rad/s was this rule for its windows
(2π·5/48 = 0.65 rad/s), tuned by eye.  Measured with the composite before its leakage correction
(docs/conventions.md); the rule stays as a floor under the bias flags.
"""

REDUNDANT_OUTPUTS: Mapping[str, str] = {"phi": "p", "theta": "q", "psi": "r", "w": "az"}
"""Output -> the output that carries the same information (φ = p/s, θ = q/s, ψ = r/s, a_z = s·w)."""


@dataclass(frozen=True, slots=True)
class PairSelection:
    """The fitted pairs with their bands [rad/s], and every excluded pair with its reason."""

    bands: dict[tuple[str, str], tuple[float, float]] = field(default_factory=dict)
    excluded: dict[tuple[str, str], str] = field(default_factory=dict)

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        """The fitted (output, input) pairs, in selection order."""
        return tuple(self.bands)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form: ``{"fitted": {"p/lat": [lo, hi], ...}, "excluded": {"phi/lat": reason}}``."""
        return {
            "fitted": {f"{o}/{i}": [lo, hi] for (o, i), (lo, hi) in self.bands.items()},
            "excluded": {f"{o}/{i}": why for (o, i), why in self.excluded.items()},
        }


def coherent_band(
    fr: FrequencyResponse,
    output: str,
    input: str,
    *,
    coherence_min: float = COHERENCE_MIN,
    omega_min: float = 0.0,
    min_octaves: float = MIN_OCTAVES,
) -> tuple[tuple[float, float] | None, str]:
    """The widest contiguous run of trusted coherent points of one pair, and why not when there is none.

    A point is trusted when γ² ≥ ``coherence_min``, it is not flagged in ``fr.biased`` (when the
    response carries flags) and ω ≥ ``omega_min``.  Returns ``(band, "")`` or ``(None, reason)``.
    """
    omega = np.asarray(fr.omega, dtype=float)
    _, g2 = fr.pair(output, input)
    g2 = np.asarray(g2, dtype=float)
    ok = (g2 >= coherence_min) & (omega >= omega_min)
    flags = getattr(fr, "biased", None)
    if flags is not None:
        o, i = fr.outputs.index(output), fr.inputs.index(input)
        ok &= ~np.asarray(flags, dtype=bool)[o, i]
    idx = np.flatnonzero(ok)
    if idx.size < 2:
        best = float(np.max(g2)) if g2.size else float("nan")
        return None, (f"fewer than two trusted points with γ² ≥ {coherence_min:g} above {omega_min:g} rad/s "
                      f"(best γ² {best:.2g})")
    runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
    run = max(runs, key=lambda r: omega[r[-1]] / omega[r[0]])
    lo, hi = float(omega[run[0]]), float(omega[run[-1]])
    octaves = float(np.log2(hi / lo))
    if octaves < min_octaves:
        return None, (f"widest coherent run {lo:.3g}-{hi:.3g} rad/s spans {octaves:.2f} octave, "
                      f"less than {min_octaves:g}")
    return (lo, hi), ""


def select_pairs(
    responses: FrequencyResponse | Sequence[FrequencyResponse],
    *,
    outputs: Sequence[str] | None = None,
    inputs: Sequence[str] | None = None,
    coherence_min: float = COHERENCE_MIN,
    omega_min: float = 0.0,
    min_octaves: float = MIN_OCTAVES,
    redundant: Mapping[str, str] = REDUNDANT_OUTPUTS,
) -> PairSelection:
    """Choose the pairs DERIVID fits and their bands, by the rules of this module's docstring.

    Parameters
    ----------
    responses : FrequencyResponse or sequence of them
    outputs, inputs : sequence of str, optional
        The model's outputs and inputs (default: every output and input of the responses).
    coherence_min : float
        Coherence threshold γ² (default 0.6).
    omega_min : float
        Lowest trusted frequency [rad/s] (default 0: every point the estimate kept).
    min_octaves : float
        Shortest band (default 1 octave).
    redundant : mapping output -> output
        Outputs left out when the output they duplicate is among the candidates.
    """
    if not isinstance(responses, Sequence):
        responses = [responses]
    candidates: list[tuple[str, str, FrequencyResponse]] = []
    for fr in responses:
        for i in fr.inputs:
            if inputs is not None and i not in inputs:
                continue
            for o in fr.outputs:
                if outputs is not None and o not in outputs:
                    continue
                candidates.append((o, i, fr))
    present = {o for o, _, _ in candidates}
    bands: dict[tuple[str, str], tuple[float, float]] = {}
    excluded: dict[tuple[str, str], str] = {}
    for o, i, fr in candidates:
        twin = redundant.get(o)
        if twin is not None and twin in present:
            excluded[(o, i)] = f"{o} carries the information of {twin} (not independent)"
            continue
        band, why = coherent_band(fr, o, i, coherence_min=coherence_min, omega_min=omega_min,
                                  min_octaves=min_octaves)
        if band is None:
            excluded[(o, i)] = why
        else:
            bands[(o, i)] = band
    return PairSelection(bands, excluded)


def trusted_omega_min(response: FrequencyResponse) -> tuple[float, str]:
    """The lowest trusted frequency [rad/s] of an estimate and the rule that gave it.

    ``2π·TRUSTED_CYCLES / T_win,max`` from the windows in ``response.provenance``; a response
    without windows (e.g. read from a CSV file) trusts every point it holds, and says so.
    """
    windows = (response.provenance or {}).get("windows") if hasattr(response, "provenance") else None
    if not windows:
        return 0.0, "no window lengths in the response's provenance: every point is trusted"
    longest = float(max(windows))
    w = lowest_frequency(longest, TRUSTED_CYCLES)
    return w, f"{TRUSTED_CYCLES:g} periods of the longest window ({longest:.3g} s): {w:.3g} rad/s"


def excited_outputs(responses: Sequence[FrequencyResponse], axis: str, *, omega_min: float = 0.0,
                    coherence_min: float = COHERENCE_MIN, min_octaves: float = MIN_OCTAVES) -> tuple[str, ...]:
    """Outputs that a manoeuvre on ``axis`` excites: those with a coherent band to ``axis`` in the data.

    The others move only through the pilot's small corrections on the other axes; their TIC in
    VERIFY measures the fitted nuisance shifts more than the model.
    """
    out: list[str] = []
    for fr in responses:
        if axis not in fr.inputs:
            continue
        for o in fr.outputs:
            band, _ = coherent_band(fr, o, axis, coherence_min=coherence_min, omega_min=omega_min,
                                    min_octaves=min_octaves)
            if band is not None and o not in out:
                out.append(o)
    return tuple(out)
