"""Laboratory tests for the physical data of Eqs. 4 and 6–8 (the seed's list under "Experimental
Validation of Key Derivatives"): fuselage inertias from pendulum periods, rotor-head stiffness from a
force–deflection test, stabilizer-bar gearing from deflection measurements, flapping inertia from a
pendulum test.

All pendulum formulas hold for small amplitudes (a few degrees), where the period does not depend on
the amplitude; measure the period over many cycles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._typing import FloatArray
from ..errors import QualitiesError
from ..units import G0

__all__ = [
    "SlopeFit",
    "bifilar_pendulum_inertia",
    "compound_pendulum_inertia",
    "fit_slope",
    "mixer_gain",
    "rotor_stiffness",
    "torsion_stiffness",
    "torsional_pendulum_inertia",
]


def _positive(**values: float) -> None:
    for label, value in values.items():
        if not math.isfinite(value) or value <= 0.0:
            raise QualitiesError(f"{label}={value!r} must be a positive finite number")


def torsion_stiffness(reference_inertia: float, reference_period: float, *,
                      empty_period: float = 0.0) -> float:
    """Torsional stiffness of a pendulum from a body of known inertia [N·m/rad].

    κ = 4π² I_ref / (T_ref² − T_0²)

    where T_ref is the period with the reference body on the platform and T_0 the period of the empty
    platform (0 when the platform's inertia is negligible).

    Parameters
    ----------
    reference_inertia : float
        Inertia of the calibration body about the torsion axis [kg·m²].
    reference_period : float
        Period with the calibration body [s].
    empty_period : float
        Period of the empty platform [s].

    References
    ----------
    Torsion pendulum, θ̈ = −(κ/I) θ, period T = 2π √(I/κ); the seed's item 1 and its Ref. 27.
    """
    _positive(reference_inertia=reference_inertia, reference_period=reference_period)
    if not 0.0 <= empty_period < reference_period:
        raise QualitiesError(
            f"empty_period={empty_period!r} s must lie in [0, reference_period={reference_period!r})"
        )
    return 4.0 * math.pi**2 * reference_inertia / (reference_period**2 - empty_period**2)


def torsional_pendulum_inertia(period: float, stiffness: float, *, empty_period: float = 0.0) -> float:
    """Moment of inertia about the torsion axis from a torsional pendulum period [kg·m²].

    I = κ (T² − T_0²) / (4π²)

    Parameters
    ----------
    period : float
        Oscillation period with the vehicle on the platform [s].
    stiffness : float
        Torsional stiffness κ of the wire or rod [N·m/rad] (see :func:`torsion_stiffness`).
    empty_period : float
        Period of the empty platform [s]; its inertia κ T_0²/(4π²) is removed.

    Notes
    -----
    The axis measured is the torsion axis through the vehicle's centre of gravity; orient the vehicle
    on the platform for I_xx, I_yy, I_zz in turn (seed item 1).

    Examples
    --------
    >>> round(torsional_pendulum_inertia(2.0, 4 * math.pi**2), 6)  # T = 2π√(I/κ) with I = 4 kg·m²
    4.0
    """
    _positive(period=period, stiffness=stiffness)
    if not 0.0 <= empty_period < period:
        raise QualitiesError(f"empty_period={empty_period!r} s must lie in [0, period={period!r})")
    return stiffness * (period**2 - empty_period**2) / (4.0 * math.pi**2)


def bifilar_pendulum_inertia(period: float, mass: float, wire_separation: float, wire_length: float, *,
                             g: float = G0) -> float:
    """Moment of inertia about the vertical axis from a bifilar pendulum period [kg·m²].

    I = m g D² T² / (16 π² L)

    Parameters
    ----------
    period : float
        Period of the yawing oscillation [s].
    mass : float
        Suspended mass (vehicle plus any cradle) [kg].
    wire_separation : float
        Distance D between the two parallel wires [m], centre of gravity midway between them.
    wire_length : float
        Length L of the wires [m].
    g : float
        Gravitational acceleration [m/s²].

    References
    ----------
    Simple bifilar model, e.g. Jardin & Mueller, "Optimized measurements of UAV mass moment of inertia
    with a bifilar pendulum", J. Aircraft 46(3), 2009: small angles, parallel inextensible wires,
    aerodynamic damping neglected.  Subtract the cradle's own inertia, measured alone.

    Examples
    --------
    >>> round(bifilar_pendulum_inertia(2.0, 1.0, 0.5, 1.0, g=9.81), 5)
    0.06212
    """
    _positive(period=period, mass=mass, wire_separation=wire_separation, wire_length=wire_length, g=g)
    return mass * g * wire_separation**2 * period**2 / (16.0 * math.pi**2 * wire_length)


def compound_pendulum_inertia(period: float, mass: float, pivot_distance: float, *, g: float = G0) -> float:
    """Moment of inertia about the pivot of a body swinging as a compound pendulum [kg·m²].

    I_pivot = m g l T² / (4π²)

    Used for the main-blade and stabilizer-bar flapping inertia I_β (seed item 4): swing the blade
    about its flapping hinge (the teetering rotor about its teeter axis) and time the period.

    Parameters
    ----------
    period : float
        Small-amplitude period [s].
    mass : float
        Mass of the swinging body [kg].
    pivot_distance : float
        Distance l from the pivot to the body's centre of gravity [m].
    g : float
        Gravitational acceleration [m/s²].

    References
    ----------
    Physical pendulum, I θ̈ = −m g l θ, so T = 2π √(I/(m g l)).

    Examples
    --------
    A thin uniform rod of length 1 m pivoted at an end has I = m/3 and T = 2π √(2/(3 g)):

    >>> T = 2 * math.pi * math.sqrt(2.0 / (3.0 * 9.81))
    >>> round(compound_pendulum_inertia(T, 3.0, 0.5, g=9.81), 6)
    1.0
    """
    _positive(period=period, mass=mass, pivot_distance=pivot_distance, g=g)
    return mass * g * pivot_distance * period**2 / (4.0 * math.pi**2)


@dataclass(frozen=True, slots=True)
class SlopeFit:
    """Least-squares straight line y = slope x + intercept through test points.

    Attributes
    ----------
    slope : float
        Fitted slope [unit of y per unit of x].
    intercept : float
        Fitted intercept [unit of y] (preload, zero offset of the gauge).
    standard_error : float
        Standard error of the slope [same unit as slope].
    n_points : int
        Number of test points.
    """

    slope: float
    intercept: float
    standard_error: float
    n_points: int


def fit_slope(x: FloatArray, y: FloatArray) -> SlopeFit:
    """Fit a straight line to test data by least squares (``scipy.stats.linregress``).

    Parameters
    ----------
    x, y : arrays (n,)
        Independent and dependent measurements, n ≥ 3 so the slope has a standard error.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.ndim != 1 or x.shape != y.shape or x.size < 3:
        raise QualitiesError(f"x and y must be 1-D of equal length >= 3; got shapes {x.shape} and {y.shape}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise QualitiesError("test data contain non-finite values")
    if np.ptp(x) == 0.0:
        raise QualitiesError(f"x does not vary (all {x[0]!r}): no slope can be fitted")
    import scipy.stats  # 0.7 s to import: not at the import of minirotor.qualities (minirotor design)

    fit = scipy.stats.linregress(x, y)
    return SlopeFit(float(fit.slope), float(fit.intercept), float(fit.stderr), int(x.size))


def rotor_stiffness(force: FloatArray, deflection: FloatArray, *, arm: float) -> SlopeFit:
    """Effective rotor-head spring constant k_β from a force–deflection test (seed item 2) [N·m/rad].

    A force F applied at distance ``arm`` from the rotor head (on the blade or a rod clamped in the
    head) deflects the head by β; the moment F·arm against β is a straight line of slope k_β
    (the torsional spring of Fig. 7).  The intercept absorbs a preload or gauge offset.

    Parameters
    ----------
    force : array (n,)
        Applied forces [N], perpendicular to the blade.
    deflection : array (n,)
        Flapping deflection of the head [rad].
    arm : float
        Distance from the head's centre to the point of load [m].

    Returns
    -------
    SlopeFit
        ``slope`` is k_β [N·m/rad].
    """
    _positive(arm=arm)
    return fit_slope(np.asarray(deflection, dtype=float), np.asarray(force, dtype=float) * arm)


def mixer_gain(bar_flapping: FloatArray, pitch_from_bar: FloatArray, stick: FloatArray,
               pitch_from_stick: FloatArray) -> float:
    """Stabilizer-bar mixer gain K_c (or K_d) from blade-pitch deflection measurements (seed item 3).

    K_c = (∂θ/∂c) / (∂θ/∂δ)   [full deflection/rad]

    the ratio of the main-blade cyclic pitch θ produced by one radian of stabilizer-bar flapping c to
    that produced by a full-deflection stick input δ (seed: "the ratio of main rotor blade cyclic input
    contributions from the swashplate and stabilizer bar"), so that A_c = A_lon K_c (Eq. 4).

    Parameters
    ----------
    bar_flapping : array (n,)
        Stabilizer-bar flapping angles set in the test [rad], stick centred.
    pitch_from_bar : array (n,)
        Main-blade pitch measured at each [rad].
    stick : array (m,)
        Stick positions [fraction of full deflection], bar held level.
    pitch_from_stick : array (m,)
        Main-blade pitch measured at each [rad].
    """
    per_bar = fit_slope(bar_flapping, pitch_from_bar).slope
    per_stick = fit_slope(stick, pitch_from_stick).slope
    if per_stick == 0.0:
        raise QualitiesError("the blade pitch does not change with the stick: no gearing ratio")
    return per_bar / per_stick
