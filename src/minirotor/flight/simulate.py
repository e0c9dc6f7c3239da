"""Simulated flight tests: the records a user would collect, from a LinearModel.

For each axis, 2–3 frequency sweeps (dwell then exponential sweep, Tischler & Remple ch. 5; band and
amplitude per axis) are flown while a simulated pilot holds all axes near trim with feedback, so the
inputs are correlated as in real flight (docs/method.md §1, §3).  The pilot sees the true motion
(u v w p q r φ θ) after a reaction delay; the commands reach the rotor after an actuator delay; the
recorded inputs are the actuator positions (bare-airframe identification, docs/method.md §1); sensor
noise at a given signal-to-noise ratio is added to the recorded outputs; Dryden turbulence is
optional.  Doublets and 3-2-1-1s are flown the same way for verification.  Everything is
reproducible from ``seed``.

The pilot is a linear-quadratic regulator on the perceived states, seen through a 0.2 s first-order
lag and a 0.2 s reaction delay, detuned to a loop time constant of about two seconds, as a real pilot
holds a hover (:func:`closed_loop_radius` checks that the loop is stable before flying).  The R-50
hover model is unstable at low frequency (eigenvalues +0.31 ± 0.09j, the coupled u–v mode), so an
open-loop sweep would diverge.

Integration is exact for inputs that vary linearly between samples (first-order hold, matrix
exponential), so the recorded 100 Hz samples relate to the outputs with no half-sample ZOH lag.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.linalg
import scipy.signal

from .._typing import FloatArray
from ..errors import ModelError
from ..model import manoeuvres
from ..model.linear import LinearModel
from .record import CANONICAL_UNITS, INPUT_NAMES, FlightRecord
from .resample import check_array_size

__all__ = [
    "Turbulence",
    "SweepPlan",
    "SWEEP_PLANS",
    "PERCEIVED_STATES",
    "pilot_gains",
    "closed_loop_radius",
    "simulate_manoeuvre",
    "simulate_flight_test",
]

Manoeuvre = Literal["sweep", "doublet", "3211"]
MANOEUVRES: tuple[str, ...] = ("sweep", "doublet", "3211")

PERCEIVED_STATES: tuple[str, ...] = ("u", "v", "w", "p", "q", "r", "phi", "theta")
"""States the simulated pilot perceives and feeds back."""
RECORDED_OUTPUTS: tuple[str, ...] = ("u", "v", "w", "p", "q", "r", "phi", "theta", "ax", "ay", "az")
"""Canonical outputs written to the record (when the model has them)."""
PILOT_WEIGHTS = {"u": 1.0, "v": 1.0, "w": 0.01, "r": 0.1, "phi": 4.0, "theta": 4.0, "p": 0.1, "q": 0.1}
"""LQR state weights of the pilot (per rad, rad/s, m/s); control weight :data:`PILOT_EFFORT`."""
PILOT_EFFORT = 300.0
"""LQR control weight: large enough that the pilot's loop stays slow (time constant ≈ 2 s)."""
PILOT_LAG = 0.2
"""First-order perception lag of the pilot [s]: the pilot does not respond to the lightly damped
rotor–body modes near 15–25 rad/s (without it the X-Cell's would be destabilised by the delay)."""


@dataclass(frozen=True, slots=True)
class SweepPlan:
    """Sweep settings of one axis: band [rad/s], amplitude [fraction], duration [s] of each sweep."""

    omega_min: float
    omega_max: float
    amplitude: float
    durations: tuple[float, ...] = (90.0, 100.0, 110.0)


SWEEP_PLANS: dict[str, SweepPlan] = {
    "lat": SweepPlan(0.4, 35.0, 0.06),  # roll/flapping mode near 12 rad/s: sweep to 3× it
    "lon": SweepPlan(0.4, 30.0, 0.06),  # pitch/flapping mode near 8 rad/s
    "ped": SweepPlan(0.5, 30.0, 0.10),  # yaw-damper mode near 10 rad/s; the damper needs more pedal
    "col": SweepPlan(0.4, 25.0, 0.06),  # first-order heave (0.6 1/s): az flat above a few rad/s
}
"""Per-axis sweep plans: 2 dwell cycles at ω_min, exponential sweep to ω_max, ≥ 90 s, 3 sweeps
(docs/method.md §1: test from ½ ω_BW to 2 ω_180 and beyond the main rotor-body modes)."""


TURBULENCE_SIGMA_MAX = 20.0
"""Largest rms gust velocity [m/s] accepted (``1e308`` overflowed the Dryden filter into a LinAlgError)."""


@dataclass(frozen=True, slots=True)
class Turbulence:
    """Dryden turbulence (MIL-F-8785C forms) of gust velocities u_g, v_g, w_g [m/s].

    ``H_u(s) = σ √(2L/(πV)) / (1 + (L/V)s)``; ``H_v = H_w = σ √(L/(πV)) (1 + √3 (L/V)s)/(1 + (L/V)s)²``.
    In hover the frozen-turbulence convection speed V is the wind over the rotor (default 2 m/s).
    """

    sigma: float = 0.5
    """RMS gust velocity [m/s]."""
    length: float = 10.0
    """Scale length L [m] (low altitude)."""
    airspeed: float = 2.0
    """Convection speed V [m/s]."""

    def __post_init__(self) -> None:
        for what, value, low in (("sigma", self.sigma, "non-negative"), ("length", self.length, "positive"),
                                 ("airspeed", self.airspeed, "positive")):
            if not (math.isfinite(value) and (value >= 0 if low == "non-negative" else value > 0)):
                raise ModelError(f"turbulence {what}={value!r}; expected a {low} finite number")
        if self.sigma > TURBULENCE_SIGMA_MAX:
            raise ModelError(f"turbulence sigma={self.sigma:g} m/s (--turbulence); expected at most "
                             f"{TURBULENCE_SIGMA_MAX:g} m/s rms, beyond any hover flight test (and the linear model)")

    def sample(self, n: int, dt: float, rng: np.random.Generator) -> FloatArray:
        """Gust velocities (3, n) [m/s] from white noise through the Dryden filters."""
        tau = self.length / self.airspeed
        # white noise of one-sided PSD 1 per rad/s (two-sided π per Hz), so that the output PSD is
        # Φ(ω) = |H(jω)|² with ∫_0^∞ Φ dω = σ² (MIL-F-8785C normalisation)
        white = rng.standard_normal((3, n)) * math.sqrt(math.pi / dt)
        k_u = self.sigma * math.sqrt(2 * self.length / (math.pi * self.airspeed))
        k_v = self.sigma * math.sqrt(self.length / (math.pi * self.airspeed))
        filters = [([k_u], [tau, 1.0]), ([k_v * math.sqrt(3) * tau, k_v], [tau**2, 2 * tau, 1.0])]
        out = np.empty((3, n))
        for i, (num, den) in enumerate((filters[0], filters[1], filters[1])):
            # the filter discretised with the noise held over each step (ZOH), run as an IIR filter
            bz, az, _ = scipy.signal.cont2discrete((num, den), dt, method="zoh")
            out[i] = scipy.signal.lfilter(np.ravel(bz), az, white[i])
        return out


def pilot_gains(model: LinearModel, *, effort: float = PILOT_EFFORT) -> FloatArray:
    """Feedback gains K (n_inputs, n_states) of the simulated pilot, zero on unperceived states.

    An LQR design on the full state with the weights :data:`PILOT_WEIGHTS`, whose columns for states
    the pilot cannot see (flapping, stabilizer bar, yaw damper) are then set to zero.
    """
    states = list(model.states)
    q = np.zeros((len(states), len(states)))
    for name, weight in PILOT_WEIGHTS.items():
        if name in states:
            q[states.index(name), states.index(name)] = weight
    r = effort * np.eye(len(model.inputs))
    p = scipy.linalg.solve_continuous_are(model.A, model.B, q, r)
    gains = np.linalg.solve(r, model.B.T @ p)
    seen = np.array([s in PERCEIVED_STATES for s in states])
    gains[:, ~seen] = 0.0
    return gains


def closed_loop_radius(
    model: LinearModel, gains: FloatArray, dt: float, delay_samples: int, lag: float = PILOT_LAG
) -> float:
    """Spectral radius of the sampled pilot–airframe loop (< 1: the pilot holds trim).

    ZOH-sampled airframe, the pilot's first-order perception lag ``x_f[k+1] = α x_f[k] + (1-α) x[k]``
    (α = e^{-dt/lag}) and the feedback ``u[k] = -K x_f[k - d]`` through a shift register of d input
    vectors: the loop that :func:`simulate_manoeuvre` flies (which holds inputs first-order).
    """
    nx, nu = model.B.shape
    big = np.zeros((nx + nu, nx + nu))
    big[:nx, :nx] = model.A * dt
    big[:nx, nx:] = model.B * dt
    e = scipy.linalg.expm(big)
    alpha = math.exp(-dt / lag) if lag > 0 else 0.0
    d = max(1, delay_samples)
    n = 2 * nx + nu * d
    loop = np.zeros((n, n))
    loop[:nx, :nx] = e[:nx, :nx]
    loop[:nx, 2 * nx + nu * (d - 1):] = e[:nx, nx:]  # the oldest command drives the airframe
    loop[nx:2 * nx, :nx] = (1 - alpha) * np.eye(nx)  # perception lag
    loop[nx:2 * nx, nx:2 * nx] = alpha * np.eye(nx)
    loop[2 * nx:2 * nx + nu, nx:2 * nx] = -gains  # the newest command
    for i in range(1, d):
        loop[2 * nx + nu * i:2 * nx + nu * (i + 1), 2 * nx + nu * (i - 1):2 * nx + nu * i] = np.eye(nu)
    return float(np.max(np.abs(np.linalg.eigvals(loop))))


def _foh(a: FloatArray, b: FloatArray, dt: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Φ, Γ0, Γ1 with x_{k+1} = Φ x_k + Γ0 u_k + Γ1 (u_{k+1} - u_k) for linearly varying u."""
    nx, nu = b.shape
    big = np.zeros((nx + 2 * nu, nx + 2 * nu))
    big[:nx, :nx] = a * dt
    big[:nx, nx:nx + nu] = b * dt
    big[nx:nx + nu, nx + nu:] = np.eye(nu)
    e = scipy.linalg.expm(big)
    return e[:nx, :nx], e[:nx, nx:nx + nu], e[:nx, nx + nu:]


MAX_DELAY_S = 10.0
"""Longest pilot, actuator or model delay simulated [s]; a longer one is a typo (it would need a huge buffer)."""


def _samples(delay: float, dt: float, what: str) -> int:
    if not math.isfinite(delay):
        raise ModelError(f"{what}={delay!r} s must be a finite, non-negative multiple of the sample interval {dt} s")
    if delay > MAX_DELAY_S:
        raise ModelError(f"{what}={delay!r} s is longer than {MAX_DELAY_S:g} s; expected a delay of a loop "
                         "(milliseconds to a second)")
    k = round(delay / dt)
    if delay < 0 or abs(k * dt - delay) > 1e-6 * max(dt, delay):
        raise ModelError(f"{what}={delay!r} s must be a non-negative multiple of the sample interval {dt} s")
    return k


def _excitation(axis: str, manoeuvre: Manoeuvre, time: FloatArray, index: int, lead: float,
                plan: SweepPlan, length: float) -> FloatArray:
    if manoeuvre == "sweep":
        return manoeuvres.frequency_sweep(time, amplitude=plan.amplitude, omega_min=plan.omega_min,
                                          omega_max=plan.omega_max, duration=length, start=lead)
    width = 1.0 if axis in ("lat", "lon") else 1.5
    if manoeuvre == "doublet":
        return manoeuvres.doublet(time, amplitude=plan.amplitude, start=lead, pulse_width=width)
    if manoeuvre == "3211":
        return manoeuvres.multistep_3211(time, amplitude=plan.amplitude, start=lead, unit_width=width / 2)
    raise ModelError(f"manoeuvre={manoeuvre!r}; expected 'sweep', 'doublet' or '3211'")


def simulate_manoeuvre(
    model: LinearModel,
    axis: str,
    manoeuvre: Manoeuvre = "sweep",
    *,
    index: int = 0,
    seed: int = 0,
    fs: float = 100.0,
    duration: float | None = None,
    plan: SweepPlan | None = None,
    pilot_delay: float = 0.2,
    actuator_delay: float = 0.02,
    snr_db: float = 30.0,
    turbulence: Turbulence | None = None,
    lead: float = 3.0,
) -> FlightRecord:
    """Fly one manoeuvre on ``axis`` with the simulated pilot holding trim on all axes.

    Parameters
    ----------
    model : LinearModel
        The airframe (inputs ``lat lon ped col``; states incl. u v w p q r phi theta).
    axis : str
        Excited input, one of the model's inputs.
    manoeuvre : {"sweep", "doublet", "3211"}
        Frequency sweep (verification inputs otherwise).
    index : int
        Which sweep of the axis plan (0, 1, 2: durations 90, 100, 110 s by default).
    seed : int
        Seed of the sensor noise and turbulence; the same seed gives the same record.
    fs : float
        Sample rate [Hz].
    duration : float, optional
        Length of the excitation [s] (default: the plan's, or 10 s for doublets and 3-2-1-1s).
    plan : SweepPlan, optional
        Band and amplitude (default :data:`SWEEP_PLANS`).
    pilot_delay, actuator_delay : float
        Pilot reaction and actuator delays [s], multiples of 1/fs.
    snr_db : float
        Output signal-to-noise ratio [dB]: noise rms = signal rms × 10^(-snr/20) per output.
        ``inf`` gives noise-free outputs.
    turbulence : Turbulence, optional
        Dryden gusts (off by default: they correlate the pilot's inputs with the disturbance).
    lead : float
        Quiet time before and after the excitation [s].

    Returns
    -------
    FlightRecord
        Inputs (actuator positions) and the canonical outputs the model has, in SI; metadata holds
        every setting.
    """
    if axis not in model.inputs:
        raise ModelError(f"axis {axis!r} is not an input of the model; inputs are {model.inputs}")
    if manoeuvre not in MANOEUVRES:
        raise ModelError(f"manoeuvre={manoeuvre!r}; expected one of {MANOEUVRES}")
    for what, value in (("fs", fs), ("duration", duration)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise ModelError(f"{what}={value!r}; expected a positive finite number ({'Hz' if what == 'fs' else 's'})")
    if not math.isfinite(lead) or lead < 0:
        raise ModelError(f"lead={lead!r} s; expected a non-negative finite number")
    if math.isnan(snr_db) or snr_db == -math.inf:
        raise ModelError(f"snr_db={snr_db!r}; expected a number of dB (inf for noise-free outputs)")
    dt = 1.0 / fs
    plan = plan or SWEEP_PLANS.get(axis) or SWEEP_PLANS["lat"]
    if duration is None:
        duration = plan.durations[index % len(plan.durations)] if manoeuvre == "sweep" else 10.0
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ModelError(f"seed={seed!r}; expected a non-negative integer (--seed)")
    n = round((duration + 2 * lead) * fs)

    # the state, input and output histories: about 4 arrays of (states + inputs + outputs) x n samples
    check_array_size((4 * (len(model.states) + len(model.inputs) + len(model.outputs)), n),
                     f"a simulated record of {n} samples ({duration:.6g} s at fs={fs:.6g} Hz)",
                     f"duration={duration:.6g} s (--duration) and fs={fs:.6g} Hz (--fs)")
    time = np.arange(n, dtype=float) * dt
    rng = np.random.default_rng([seed, index, list(model.inputs).index(axis), MANOEUVRES.index(manoeuvre)])
    ext = np.zeros((len(model.inputs), n))
    ext[model.inputs.index(axis)] = _excitation(axis, manoeuvre, time, index, lead, plan, duration)

    d_p = _samples(pilot_delay, dt, "pilot_delay")
    d_a = _samples(actuator_delay, dt, "actuator_delay")
    d_m = [_samples(t, dt, f"model delay of {u!r}") for u, t in zip(model.inputs, model.delays, strict=True)]
    if d_p + d_a < 1:
        raise ModelError("pilot_delay + actuator_delay must be at least one sample (causal feedback loop)")
    gains = pilot_gains(model)
    radius = closed_loop_radius(model, gains, dt, d_p + d_a + max(d_m, default=0))
    if radius >= 1.0:
        raise ModelError(
            f"the simulated pilot cannot hold model {model.name or '(unnamed)'} near trim with a loop delay of "
            f"{pilot_delay + actuator_delay:g} s (closed-loop spectral radius {radius:.4f} ≥ 1); "
            "shorten the delays"
        )
    a, b, c, d = model.A, model.B, model.C, model.D
    nx, nu = b.shape
    states = list(model.states)
    gust_cols = [states.index(s) for s in ("u", "v", "w") if s in states]
    if turbulence is not None and gust_cols:
        gust = turbulence.sample(n, dt, rng)[: len(gust_cols)]
        e = -a[:, gust_cols]  # forces depend on the velocity relative to the air, u - u_g
        h1 = model.matrices.H1 if model.matrices is not None else np.zeros((c.shape[0], nx))
        d_gust = h1 @ e if h1.shape == (c.shape[0], nx) else np.zeros((c.shape[0], len(gust_cols)))
    else:
        gust = np.zeros((0, n))
        e = np.zeros((nx, 0))
        d_gust = np.zeros((c.shape[0], 0))
    phi, g0, g1 = _foh(a, np.hstack([b, e]), dt)

    x = np.zeros((n, nx))
    cmd = np.zeros((nu, n))  # pilot command
    act = np.zeros((nu, n))  # actuator position (recorded input)
    plant = np.zeros((nu + gust.shape[0], n))  # what the rotor sees, incl. the model's own delays
    plant[nu:] = gust
    xk = np.zeros(nx)
    xf = np.zeros((n, nx))  # what the pilot perceives: x through the first-order lag
    alpha = math.exp(-dt / PILOT_LAG)
    for k in range(n):
        x[k] = xk
        if k + 1 < n:
            xf[k + 1] = alpha * xf[k] + (1 - alpha) * xk
        # commands for the sample the actuator will reach next: they need x up to k + 1 - d_p - d_a
        j = k + 1 - d_a
        if 0 <= j < n:
            fb = xf[j - d_p] if j - d_p >= 0 else np.zeros(nx)
            cmd[:, j] = ext[:, j] - gains @ fb
        if k + 1 < n:
            act[:, k + 1] = cmd[:, k + 1 - d_a] if k + 1 - d_a >= 0 else 0.0
            for i in range(nu):
                src = k + 1 - d_m[i]
                plant[i, k + 1] = act[i, src] if src >= 0 else 0.0
            xk = phi @ xk + g0 @ plant[:, k] + g1 @ (plant[:, k + 1] - plant[:, k])
    y = c @ x.T + d @ plant[:nu] + d_gust @ gust
    outputs = [o for o in RECORDED_OUTPUTS if o in model.outputs]
    signals: dict[str, np.ndarray] = {u: act[i] for i, u in enumerate(model.inputs)}
    noise_rms = {}
    for o in outputs:
        clean = y[model.outputs.index(o)]
        rms = float(np.sqrt(np.mean(np.square(clean - clean.mean()))))
        sd = 0.0 if math.isinf(snr_db) else rms * 10 ** (-snr_db / 20)
        noise_rms[o] = sd
        signals[o] = clean + sd * rng.standard_normal(n)
    units = {k: CANONICAL_UNITS.get(k, "1") for k in signals}
    meta = {
        "source": "minirotor.flight.simulate", "model": model.name, "axis": axis, "manoeuvre": manoeuvre,
        "index": index, "seed": seed, "fs": fs, "duration": duration, "lead": lead,
        "band": [plan.omega_min, plan.omega_max] if manoeuvre == "sweep" else None,
        "amplitude": plan.amplitude, "pilot_delay": pilot_delay, "actuator_delay": actuator_delay,
        "snr_db": snr_db, "noise_rms": noise_rms, "inputs_recorded_at": "actuator",
        "turbulence": None if turbulence is None else
        {"sigma": turbulence.sigma, "length": turbulence.length, "airspeed": turbulence.airspeed},
    }
    name = f"{manoeuvre}_{axis}_{index + 1}"
    return FlightRecord(time, signals, units, meta, name)


def simulate_flight_test(
    model: LinearModel,
    *,
    axes: Sequence[str] = INPUT_NAMES,
    sweeps_per_axis: int = 3,
    verification: bool = False,
    seed: int = 0,
    fs: float = 100.0,
    snr_db: float = 30.0,
    turbulence: Turbulence | None = None,
    actuator_delay: float = 0.02,
    progress: Callable[[str], None] | None = None,
) -> tuple[FlightRecord, ...]:
    """A whole flight test: ``sweeps_per_axis`` sweeps on each axis, plus (optionally) a doublet and
    a 3-2-1-1 per axis for verification (docs/method.md §1).

    Returns the sweeps first (axis by axis), then the verification records.  ``progress`` (optional)
    gets one line per record flown.
    """
    if not 1 <= sweeps_per_axis <= 3:
        raise ModelError(f"{sweeps_per_axis=}; expected 1-3 (2-3 recommended, docs/method.md §1)")
    verification_manoeuvres: tuple[Manoeuvre, ...] = ("doublet", "3211")
    plan: list[tuple[str, Manoeuvre, int]] = [(ax, "sweep", i) for ax in axes for i in range(sweeps_per_axis)]
    if verification:
        plan += [(ax, m, 0) for ax in axes for m in verification_manoeuvres]
    records = []
    for k, (ax, manoeuvre, index) in enumerate(plan, 1):
        records.append(simulate_manoeuvre(model, ax, manoeuvre, index=index, seed=seed, fs=fs, snr_db=snr_db,
                                          turbulence=turbulence, actuator_delay=actuator_delay))
        if progress is not None:
            progress(f"[{k}/{len(plan)}] flew {records[-1].name} ({records[-1].duration:.0f} s)")
    return tuple(records)
