"""Frequency-domain handling-qualities metrics: gain at 1 rad/s, phase bandwidth, ADS-33 bandwidth.

Everything here works on a frequency response given as arrays, ``omega`` [rad/s] and complex ``H``
(from a model or measured), so the same code serves the identified model and the flight data of the
seed's Figs. 5–6:

* |p/δ_lat| at 1 rad/s for a full-deflection input (the marker of Figs. 5–6; the rate sensitivity of
  Tables 3 and 7 is the quasi-steady steady state, :mod:`.angular`);
* phase bandwidth: the first frequency at which the phase falls through −135° (Figs. 5–6);
* ADS-33E-PRF bandwidth of the attitude response (rate/s): ω_180, the phase-limited ω_BW,phase
  (−135°, 45° phase margin), the gain-limited ω_BW,gain (the first frequency below ω_180 at which the
  gain falls to 6 dB above the gain at ω_180, conservative when a resonance re-crosses it), their
  minimum for rate-response types (ω_BW,phase alone for attitude-command/attitude-hold), and the
  phase delay τ_p = −(φ(2ω_180) + 180°) / (2ω_180) (``docs/method.md`` §7).

Measured phase is not monotone.  Every crossing is therefore the *first* crossing in frequency order,
located by linear interpolation against log ω (a monotone-phase table lookup such as
``interp1(phase, omega, -180)`` is wrong on flight data).  Phases are unwrapped along frequency with
the branch fixed by the lowest frequency, where the attitude phase must lie in (−180°, 0°]; a response of
negative sense (a rate that opposes the stick, phase near ±180° at low frequency) is an error: negate it.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._typing import ComplexArray, FloatArray
from ..errors import LowCoherenceWarning, QualitiesError
from ..ident.cost import COHERENCE_MIN
from ..ident.response import FrequencyResponse
from ..model import LinearModel
from .crossings import _at, _check, crossing, unwrapped_phase
from .phase import model_phase, modes_in_response
from .reduced import describe_mode

__all__ = [
    "Bandwidth",
    "COHERENCE_GUIDELINE",
    "DEFAULT_OMEGA",
    "FrequencyMetrics",
    "GAIN_MARGIN_DB",
    "PHASE_MARGIN",
    "GAIN_OMEGA",
    "bandwidth",
    "crossing",
    "frequency_metrics",
    "phase_bandwidth",
    "phase_delay",
    "gain_at",
    "unwrapped_phase",
]

ResponseKind = Literal["rate", "attitude"]
ResponseType = Literal["rate", "acah"]

GAIN_MARGIN_DB = 6.0
"""Gain margin defining ω_BW,gain [dB] (ADS-33E-PRF; ``docs/method.md`` §7)."""
PHASE_MARGIN = math.pi / 4.0
"""Phase margin defining ω_BW,phase [rad] (45°: the attitude phase −135°)."""
GAIN_OMEGA = 1.0
"""Frequency at which the seed reads the rate responses of Figs. 5–6 [rad/s].  That gain is not the
rate sensitivity of Tables 3 and 7, the steady-state rate of the quasi-steady model (Eq. 15,
:class:`~minirotor.qualities.AxisQualities`): p/δ_lat at s = 0, 0.577 rad/s for the R-50 against
|p/δ_lat(j·1)| = 0.519 rad/s of the full model."""


def gain_at(omega: FloatArray, H: ComplexArray, *, at: float = GAIN_OMEGA) -> float:
    """Response magnitude at ``at`` rad/s for a full-deflection input (seed Figs. 5–6, Fig. 10).

    Not the rate sensitivity of Tables 3 and 7 (Eq. 15, a steady state): see :data:`GAIN_OMEGA`.

    The magnitude is interpolated as log |H| against log ω between the bracketing frequencies.

    Parameters
    ----------
    omega : array (n,)
        Increasing frequencies [rad/s], spanning ``at``.
    H : complex array (n,)
        Rate response, e.g. p/δ_lat [rad/s per full deflection].
    at : float
        Frequency [rad/s]; 1 rad/s as in the seed.

    Returns
    -------
    float
        |H(j·at)| [rad/s per full deflection].
    """
    omega, H = _check(omega, H)
    if not omega[0] <= at <= omega[-1]:
        raise QualitiesError(f"at={at!r} rad/s lies outside the response's range [{omega[0]!r}, {omega[-1]!r}]")
    return math.exp(_at(omega, np.log(np.abs(H)), at))


def phase_bandwidth(omega: FloatArray, H: ComplexArray, *, phase: float = -3.0 * math.pi / 4.0,
                    branch_start: float = 0.0) -> float:
    """First frequency at which the phase of ``H`` falls through ``phase`` [rad/s].

    With the defaults this is the −135° phase bandwidth the seed marks on the *rate* responses of
    Figs. 5–6 (the ADS-33 phase bandwidth is the same level on the attitude response, see
    :func:`bandwidth`).

    Parameters
    ----------
    omega : array (n,)
        Increasing frequencies [rad/s].
    H : complex array (n,)
        Frequency response.
    phase : float
        Phase level [rad]; −3π/4 (−135°) by default.
    branch_start : float
        Branch centre of the lowest-frequency phase [rad] (0 for a rate response).

    Returns
    -------
    float
        The frequency [rad/s], or NaN when the phase stays above ``phase`` over the data.
    """
    omega, H = _check(omega, H)
    return crossing(omega, unwrapped_phase(H, branch_start=branch_start), phase)


def phase_delay(omega: FloatArray, phase: FloatArray, omega_180: float) -> tuple[float, float]:
    """ADS-33 phase delay from the attitude phase, two-point formula (``docs/method.md`` §7).

    τ_p = Δφ_2ω180 / (2 ω_180),  Δφ_2ω180 = −(φ(2 ω_180) + π)   [φ in rad]

    Parameters
    ----------
    omega : array (n,)
        Increasing frequencies [rad/s].
    phase : array (n,)
        Unwrapped attitude phase [rad].
    omega_180 : float
        Frequency of −180° phase [rad/s].

    Returns
    -------
    (tau_p, delta_phase)
        Phase delay [s] and Δφ_2ω180 [rad]; both NaN when 2 ω_180 lies beyond the data.
    """
    target = 2.0 * omega_180
    phi = _at(np.asarray(omega, dtype=float), np.asarray(phase, dtype=float), target)
    delta = -(phi + math.pi)
    return delta / target, delta


@dataclass(frozen=True, slots=True)
class Bandwidth:
    """ADS-33E-PRF bandwidth and phase delay of an attitude response (``docs/method.md`` §7).

    Attributes
    ----------
    omega_180 : float
        Frequency of −180° attitude phase [rad/s]; NaN when not reached.
    omega_bw_phase : float
        Frequency of −135° attitude phase (45° phase margin) [rad/s].
    omega_bw_gain : float
        First frequency (in increasing order, below ω_180) at which the gain falls to 6 dB above the
        gain at ω_180 [rad/s]; NaN without ω_180.  When a resonance lifts the gain back above that
        level before ω_180 the first crossing is kept (conservative) and ``notes`` gives the last.
    omega_bw : float
        The bandwidth: min(ω_BW,gain, ω_BW,phase) for rate response types, ω_BW,phase for ACAH [rad/s].
    limited_by : {"phase", "gain", "none"}
        Which of the two sets ``omega_bw``; "none" when there is no bandwidth (an unstable response
        whose phase never falls through −135°, ``notes``).
    phase_delay : float
        τ_p [s]; NaN when 2 ω_180 lies beyond the data.
    delta_phase_2w180 : float
        Δφ_2ω180 = −(φ(2ω_180) + 180°) [rad].
    response_type : {"rate", "acah"}
        Rate-response or attitude-command/attitude-hold type.
    notes : tuple of str
        Why a value is NaN, and the ACAH flag (ω_BW,gain < ω_BW,phase).
    """

    omega_180: float
    omega_bw_phase: float
    omega_bw_gain: float
    omega_bw: float
    limited_by: Literal["phase", "gain", "none"]
    phase_delay: float
    delta_phase_2w180: float
    response_type: ResponseType
    notes: tuple[str, ...]

    def to_dict(self) -> dict[str, object]:
        """Plain mapping of every field, for JSON output."""
        return {f: getattr(self, f) for f in self.__slots__}


def bandwidth(omega: FloatArray, H: ComplexArray, *, response: ResponseKind = "rate",
              response_type: ResponseType = "rate", phase: FloatArray | None = None,
              unstable: tuple[str, ...] = ()) -> Bandwidth:
    """ADS-33E-PRF bandwidth and phase delay from a rate or attitude frequency response.

    Parameters
    ----------
    omega : array (n,)
        Increasing frequencies [rad/s]; to reach the phase delay they must extend to 2 ω_180.
    H : complex array (n,)
        The response, measured or from a model.
    response : {"rate", "attitude"}
        What ``H`` is: a rate response (p/δ, divided by jω here to give the attitude) or already
        the attitude response (φ/δ).
    response_type : {"rate", "acah"}
        Selection rule: min(gain, phase) bandwidth for rate response types, phase bandwidth for
        attitude-command/attitude-hold.
    phase : array (n,), optional
        The phase of ``H`` [rad] on its branch (a model's, from
        :func:`~minirotor.qualities.phase.model_phase`); default ``H`` unwrapped from its lowest
        frequency.
    unstable : tuple of str
        The unstable modes the response carries, one description each.  With any, a phase that
        starts outside (−180°, 0°] or never reaches −135° is not an error: the values the response
        defines are returned, NaN for the others, and the notes say why.

    Returns
    -------
    Bandwidth

    Raises
    ------
    QualitiesError
        For a response without ``unstable`` modes: when the attitude phase never falls through
        −135° over the data (no bandwidth), or starts past −180° (a response of negative sense, or
        data that begin above ω_180).

    Examples
    --------
    The golden case of ``docs/method.md`` §7, θ/δ = e^(−0.05 s) / (s (0.1 s + 1)):

    >>> w = np.geomspace(0.1, 100.0, 2000)
    >>> s = 1j * w
    >>> bw = bandwidth(w, np.exp(-0.05 * s) / (s * (0.1 * s + 1)), response="attitude")
    >>> round(bw.omega_180, 2), round(bw.omega_bw, 2), round(bw.phase_delay, 3)
    (13.07, 5.56, 0.036)
    """
    omega, H = _check(omega, H)
    if response == "rate":
        H = H / (1j * omega)  # attitude = rate / s
    elif response != "attitude":
        raise QualitiesError(f"response {response!r} is not 'rate' or 'attitude'")
    if response_type not in ("rate", "acah"):
        raise QualitiesError(f"response_type {response_type!r} is not 'rate' or 'acah'")
    if phase is None:
        phase = unwrapped_phase(H, branch_start=-math.pi / 2.0)
    else:
        phase = np.asarray(phase, dtype=float) - (math.pi / 2.0 if response == "rate" else 0.0)
        if phase.shape != omega.shape:
            raise QualitiesError(f"phase has shape {phase.shape}; expected {omega.shape}")
    gain_db = 20.0 * np.log10(np.abs(H))
    notes: list[str] = []
    carried = "; ".join(unstable)

    if not -math.pi < phase[0] <= 0.0:  # positive sense: -90 deg +- 90 at low frequency
        if not unstable:
            raise QualitiesError(
                f"the attitude phase at the lowest frequency, {omega[0]:.4g} rad/s, is "
                f"{math.degrees(phase[0]):.1f} deg, outside (-180, 0] deg: either the response has negative "
                "sense (the output opposes the input; negate H), the data start above omega_180, or the "
                "vehicle is unstable (a model's qualities name its unstable modes)"
            )
        notes.append(f"the attitude phase starts at {math.degrees(phase[0]):.1f} deg at {omega[0]:.4g} rad/s, "
                     f"outside (-180, 0] deg, because the response carries an unstable mode ({carried}); "
                     "the crossings are read on its phase, branch fixed at high frequency")
    w_phase = crossing(omega, phase, -math.pi + PHASE_MARGIN)
    if math.isnan(w_phase):
        span = (f"over omega = [{omega[0]:.4g}, {omega[-1]:.4g}] rad/s (from {math.degrees(phase[0]):.1f} to "
                f"{math.degrees(phase[-1]):.1f} deg, at most {math.degrees(phase.max()):.1f} deg)")
        if not unstable:
            raise QualitiesError(f"the attitude phase never falls through -135 deg {span}: no bandwidth; "
                                 "extend the frequency range")
        notes.append(f"no bandwidth: the attitude phase never falls through -135 deg {span}, "
                     f"the unstable mode's lag ({carried})")
    w180 = crossing(omega, phase, -math.pi)
    if math.isnan(w180):
        if phase.max() <= -math.pi:
            notes.append("the attitude phase stays below -180 deg, so it never falls through it: no "
                         "omega_180, gain bandwidth or phase delay")
        else:
            notes.append(f"phase does not reach -180 deg below {omega[-1]:.4g} rad/s: no omega_180, "
                         "gain bandwidth or phase delay; bandwidth is phase-limited")
        w_gain = tau = delta = math.nan
    else:
        level = _at(omega, gain_db, w180) + GAIN_MARGIN_DB
        below = omega < w180  # the search ends at omega_180, where the gain is level - 6 dB
        searched = (np.append(omega[below], w180), np.append(gain_db[below], level - GAIN_MARGIN_DB))
        w_gain = crossing(*searched, level)
        # scanning down from omega_180 finds the last crossing below it; a resonance makes them differ
        last = crossing(searched[0][::-1], searched[1][::-1], level, direction="up")
        if not math.isnan(w_gain) and not math.isclose(last, w_gain, rel_tol=1e-9):
            notes.append(f"the gain returns above the 6 dB level below omega_180 (a resonance): "
                         f"omega_BW,gain is the first crossing, {w_gain:.4g} rad/s; the last is {last:.4g} rad/s")
        tau, delta = phase_delay(omega, phase, w180)
        if math.isnan(tau):
            notes.append(f"2*omega_180 = {2 * w180:.4g} rad/s lies beyond the data "
                         f"(up to {omega[-1]:.4g} rad/s): no phase delay")
    limited: Literal["phase", "gain", "none"]
    if math.isnan(w_phase):  # an unstable response without a -135 deg crossing (noted above)
        w_bw, limited = math.nan, "none"
    elif response_type == "rate" and not math.isnan(w_gain) and w_gain < w_phase:
        w_bw, limited = w_gain, "gain"
    else:
        w_bw, limited = w_phase, "phase"
        if response_type == "acah" and not math.isnan(w_gain) and w_gain < w_phase:
            notes.append(f"ACAH response with omega_BW,gain = {w_gain:.4g} < omega_BW,phase = "
                         f"{w_phase:.4g} rad/s (ADS-33: flag, the gain bandwidth is not used)")
    return Bandwidth(
        omega_180=w180, omega_bw_phase=w_phase, omega_bw_gain=w_gain, omega_bw=w_bw,
        limited_by=limited, phase_delay=tau, delta_phase_2w180=delta, response_type=response_type,
        notes=tuple(notes),
    )


DEFAULT_OMEGA = np.geomspace(0.01, 1000.0, 3000)
"""Frequency grid for model responses [rad/s]: 5 decades, 600 points a decade (interpolation error in
the crossings below 1e-5 relative)."""
DEFAULT_OMEGA.setflags(write=False)


COHERENCE_GUIDELINE = COHERENCE_MIN
"""Coherence γ² below which a measured point is unreliable: the one guideline value, defined as
:data:`minirotor.ident.cost.COHERENCE_MIN` (0.6, docs/conventions.md)."""


@dataclass(frozen=True, slots=True)
class FrequencyMetrics:
    """Frequency-domain handling-qualities metrics of one rate response (seed Figs. 5–6, ADS-33).

    Attributes
    ----------
    output, input : str
        The response, e.g. ``"p"`` per ``"lat"``.
    gain_at_1rad_s : float
        |H| at 1 rad/s [rad/s per full deflection] (the marker of Figs. 5–6; not the rate sensitivity
        of Tables 3 and 7, :data:`GAIN_OMEGA`); NaN when 1 rad/s lies outside the data.
    phase_bandwidth : float
        First −135° crossing of the rate response's phase [rad/s] (Figs. 5–6); NaN if not reached.
    ads33 : Bandwidth
        Bandwidth and phase delay of the attitude response (rate/s).
    notes : tuple of str
        Values not available, and metrics read where the coherence is below the guideline.
    """

    output: str
    input: str
    gain_at_1rad_s: float
    phase_bandwidth: float
    ads33: Bandwidth
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, object]:
        """Plain mapping of every value, for JSON output."""
        return {"output": self.output, "input": self.input, "gain_at_1rad_s": self.gain_at_1rad_s,
                "phase_bandwidth": self.phase_bandwidth, "ads33": self.ads33.to_dict(),
                "notes": list(self.notes)}


RateResponse = LinearModel | FrequencyResponse | tuple[FloatArray, ComplexArray] | tuple[
    FloatArray, ComplexArray, FloatArray]
"""What :func:`frequency_metrics` reads: a model, a measured response, or ``(omega, H[, coherence])``."""


def frequency_metrics(source: RateResponse, output: str, input: str, *, omega: FloatArray | None = None,
                      response_type: ResponseType = "rate") -> FrequencyMetrics:
    """Gain at 1 rad/s, −135° phase bandwidth and ADS-33 bandwidth of a rate response.

    A model's phase is on its high-frequency branch (:func:`~minirotor.qualities.phase.model_phase`),
    and the unstable modes the response carries are named in the notes; the bandwidths an unstable
    response does not define are NaN with the reason instead of an error.

    Parameters
    ----------
    source : LinearModel or FrequencyResponse or tuple
        A model (evaluated on ``omega``, by default :data:`DEFAULT_OMEGA`); a measured
        ``FrequencyResponse`` (its ``output``/``input`` pair, with its coherence); or the arrays of one
        rate response, ``(omega, H)`` or ``(omega, H, coherence)``.
    output, input : str
        The rate and the control, e.g. ``"p"``, ``"lat"``.
    omega : array, optional
        Frequencies for a model [rad/s].
    response_type : {"rate", "acah"}
        ADS-33 bandwidth selection rule.

    Returns
    -------
    FrequencyMetrics

    Warns
    -----
    LowCoherenceWarning
        When a metric is read at a frequency where the coherence γ² is below 0.6.
    """
    coherence = None
    phase: FloatArray | None = None
    unstable: tuple[str, ...] = ()
    branch_note = ""
    if isinstance(source, LinearModel):
        w = DEFAULT_OMEGA if omega is None else np.asarray(omega, dtype=float)
        unstable = tuple(describe_mode(m) for m in modes_in_response(source, output, input))
        try:
            H, phase = model_phase(source, output, input, w)
        except QualitiesError as exc:  # no high-frequency branch: the lowest frequency's, as for data
            H = source.frequency_response(w, [output], [input])[0, 0]
            branch_note = f"phase branch fixed at the lowest frequency: {exc}"
    elif isinstance(source, tuple) and len(source) in (2, 3):
        w, H = source[0], source[1]
        coherence = None if len(source) == 2 else np.asarray(source[2], dtype=float)
    else:
        if not isinstance(source, FrequencyResponse):
            raise TypeError(f"source of type {type(source).__name__} is not a LinearModel, "
                            "FrequencyResponse or (omega, H[, coherence]) tuple")
        w = source.omega
        H, coherence = source.pair(output, input)
    w, H = _check(w, H)
    notes: list[str] = [branch_note] if branch_note else []
    if w[0] <= GAIN_OMEGA <= w[-1]:
        gain = gain_at(w, H)
    else:
        gain = math.nan
        notes.append(f"1 rad/s lies outside the data [{w[0]:.4g}, {w[-1]:.4g}] rad/s: no gain at 1 rad/s")
    rate_bw = phase_bandwidth(w, H) if phase is None else crossing(w, phase, -3.0 * math.pi / 4.0)
    metrics = FrequencyMetrics(output, input, gain, rate_bw,
                               bandwidth(w, H, response="rate", response_type=response_type, phase=phase,
                                         unstable=unstable))
    # each unstable mode named once: here, unless the bandwidth notes already name it
    notes[:0] = [f"the response carries an unstable mode: {u}" for u in unstable
                 if not any(u in n for n in metrics.ads33.notes)]
    if coherence is not None:
        notes += _coherence_notes(w, np.asarray(coherence, dtype=float), metrics)
    return dataclasses.replace(metrics, notes=tuple(notes))


def _coherence_notes(omega: FloatArray, coherence: FloatArray, m: FrequencyMetrics) -> list[str]:
    """Warn (and note) for each metric read where γ² < COHERENCE_GUIDELINE."""
    if coherence.shape != omega.shape:
        raise QualitiesError(f"coherence has shape {coherence.shape}; expected {omega.shape}")
    where = {
        "gain at 1 rad/s": GAIN_OMEGA,
        "-135 deg phase bandwidth": m.phase_bandwidth,
        "omega_BW": m.ads33.omega_bw,
        "omega_180": m.ads33.omega_180,
        "2 omega_180 (phase delay)": 2.0 * m.ads33.omega_180,
    }
    notes = []
    for label, freq in where.items():
        gamma2 = _at(omega, coherence, freq) if math.isfinite(freq) else math.nan
        if gamma2 < COHERENCE_GUIDELINE:
            note = (f"{m.output}/{m.input}: {label} read at {freq:.4g} rad/s where the coherence is "
                    f"{gamma2:.2f} < {COHERENCE_GUIDELINE}")
            warnings.warn(note, LowCoherenceWarning, stacklevel=3)
            notes.append(note)
    return notes
