"""A simulated ArduCopter SystemID flight written as an ArduPilot DataFlash log.

Two tests, mixer roll (``SID_AXIS`` 10) then mixer pitch (11), at 400 Hz, on the rotor–body coupled
roll and pitch dynamics of the seed's Fig. 4 hover model (lateral and longitudinal subsets):

    p' = Lb b,   tau_f b' = -b - tau_f p + Blat lat        (and q' = Ma a, tau_f a' = -a - tau_f q + Alon lon)

A proportional rate loop closes around the plant, so ``RATE.ROut = chirp - Kp p`` is the plant input,
as in ArduCopter's mixer-axis tests, and the chirp is ArduPilot's
(:func:`minirotor.flight.systemid.ardupilot_chirp`).  The log holds ``PARM``, ``SIDS`` (the test
settings), ``SIDD`` (waveform, rates in deg/s, accelerations) and ``RATE`` (the rate-loop outputs), with
ArduPilot's ``FMTU`` units, so every reader of real SystemID logs reads it the same way
(docs/guide.md, "ArduPilot DataFlash and SystemID").  ``minirotor simulate MODEL --format bin`` writes
it with the model's L_b, M_a, τ_f, B_lat and A_lon; the defaults are R-50-like values (L_b 166,
M_a 82.6 1/s², τ_f 0.046 s, docs/vehicles.md §1.1) with the larger 1999 cyclic gains 0.14 and 0.07
(§1.2), so the rate response is well above the gyro noise.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import scipy.signal

from .dfwrite import DataFlashWriter
from .systemid import ardupilot_chirp

__all__ = ["write_sysid_log", "plant", "plant_response", "Truth", "FS", "DELAY", "SETTINGS", "LB", "MA",
           "TAU_F", "BLAT", "BLON"]

FS = 400.0
DT = 1.0 / FS
DELAY = 1.0  # SYSTEM_ID_DELAY in mode_systemid.cpp
LB, MA, TAU_F, BLAT, BLON = 166.0, 82.6, 0.046, 0.14, 0.07
"""Default plant: L_b, M_a [1/s²], τ_f [s], roll and pitch input gains [rad per full deflection]."""
KP = 0.02  # rate-loop gain [fraction per rad/s]
GYRO_NOISE = np.deg2rad(0.2)  # rad/s, 1 sigma
RATE_OFFSET = 150e-6  # RATE is logged 150 us after SIDD in each loop (different time stamps)
SETTINGS = dict(magnitude=0.1, f_start_hz=0.3, f_stop_hz=12.0, t_record=40.0, t_fade_in=3.0, t_fade_out=1.0)


def plant(gain_l: float, coupling: float, tau_f: float = TAU_F) -> scipy.signal.StateSpace:
    """Rate response to the mixer input: states (rate, flap angle)."""
    a = np.array([[0.0, gain_l], [-1.0, -1.0 / tau_f]])
    b = np.array([[0.0], [coupling / tau_f]])
    return scipy.signal.StateSpace(a, b, np.array([[1.0, 0.0]]), np.zeros((1, 1)))


def plant_response(gain_l: float, coupling: float, omega: np.ndarray, tau_f: float = TAU_F) -> np.ndarray:
    """Rate/input frequency response of the simulated plant: :func:`plant` held by a zero-order hold.

    The continuous response is Lb B/tau_f / (s^2 + s/tau_f + Lb); the simulation holds each input for
    one step, which adds about half a step of delay (1.25 ms, 4 deg at 9 Hz), so the exact response of
    what was simulated is the discrete one at z = exp(j omega dt).
    """
    sys = plant(gain_l, coupling, tau_f)
    num, den = scipy.signal.ss2tf(
        *scipy.signal.cont2discrete((sys.A, sys.B, sys.C, sys.D), DT, method="zoh")[:4]
    )
    _, h = scipy.signal.freqz(num[0], den, worN=omega * DT)
    return h


@dataclass
class Truth:
    """What was simulated: per test its axis, time, chirp, plant input ``u``, rate ``y`` and plant."""

    segments: list[dict[str, Any]] = field(default_factory=list)


def _simulate(sys: scipy.signal.StateSpace, chirp: np.ndarray,
              rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    ad, bd, *_ = scipy.signal.cont2discrete((sys.A, sys.B, sys.C, sys.D), DT, method="zoh")
    x = np.zeros(2)
    n = chirp.size
    u = np.empty(n)
    y = np.empty(n)
    noise = GYRO_NOISE * rng.standard_normal(n)
    for k in range(n):
        # the loop feeds back the noise-free rate, so the H1 estimate has no closed-loop noise bias: these
        # tests check the log reader, not the estimator's handling of feedback
        y[k] = x[0] + noise[k]
        u[k] = chirp[k] - KP * x[0]
        x = ad @ x + bd[:, 0] * u[k]
    return u, y


def write_sysid_log(path: str | Path, rng: np.random.Generator | int = 0, *, gap_between: float = 5.0,
                    lb: float = LB, ma: float = MA, tau_f: float = TAU_F, roll_gain: float = BLAT,
                    pitch_gain: float = BLON) -> Truth:
    """Write the two-test log to ``path`` and return what was simulated.

    ``rng`` is a generator or a seed of the gyro noise; ``lb``, ``ma``, ``tau_f`` and the input gains
    ``roll_gain`` (B_lat), ``pitch_gain`` (A_lon) set the plant.
    """
    rng = np.random.default_rng(rng) if not isinstance(rng, np.random.Generator) else rng
    for label, value in (("lb", lb), ("ma", ma), ("tau_f", tau_f)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{label}={value!r}; expected a positive finite value")
    w = DataFlashWriter()
    w.define("PARM", 64, "QNf", "TimeUS,Name,Value", "s--", "F--")
    w.define("SIDS", 65, "QBfffffff", "TimeUS,Ax,Mag,FSt,FSp,TFin,TC,TR,TFout", "s--ssssss", "F--------")
    w.define("SIDD", 66, "Qfffffffff", "TimeUS,Time,Targ,F,Gx,Gy,Gz,Ax,Ay,Az", "ss-zkkkooo", "F---------")
    w.define(
        "RATE", 67, "Qfffffffff", "TimeUS,RDes,R,ROut,PDes,P,POut,YDes,Y,YOut", "skk-kk-kk-", "F?????????"
    )
    w.msg("PARM", 1000, b"SID_AXIS", 10.0)
    truth = Truth()
    t_boot = 10.0
    for axis, (gain, coupling) in ((10, (lb, roll_gain)), (11, (ma, pitch_gain))):
        t_const = 2.0 / SETTINGS["f_start_hz"]
        total = DELAY + SETTINGS["t_fade_in"] + t_const + SETTINGS["t_record"] + SETTINGS["t_fade_out"]
        wave_time = DT * np.arange(1, int(np.ceil(total / DT)) + 1)
        chirp, omega = ardupilot_chirp(wave_time - DELAY, t_const_freq=t_const, **SETTINGS)
        chirp = chirp.astype(np.float32).astype(float)
        u, y = _simulate(plant(gain, coupling, tau_f), chirp, rng)
        t_us = np.round((t_boot + wave_time) * 1e6).astype(np.uint64)
        w.msg(
            "SIDS",
            int(t_us[0]) - 2500,
            axis,
            SETTINGS["magnitude"],
            SETTINGS["f_start_hz"],
            SETTINGS["f_stop_hz"],
            SETTINGS["t_fade_in"],
            t_const,
            SETTINGS["t_record"],
            SETTINGS["t_fade_out"],
        )
        ydeg = np.rad2deg(y)
        for k in range(wave_time.size):
            g = (ydeg[k], 0.0) if axis == 10 else (0.0, ydeg[k])
            w.msg(
                "SIDD",
                int(t_us[k]),
                wave_time[k],
                chirp[k],
                omega[k] / (2 * np.pi),
                g[0],
                g[1],
                0.0,
                0.0,
                0.0,
                -9.8,
            )
            outs = (u[k], 0.0) if axis == 10 else (0.0, u[k])
            w.msg(
                "RATE",
                int(t_us[k]) + int(RATE_OFFSET * 1e6),
                0.0,
                g[0],
                outs[0],
                0.0,
                g[1],
                outs[1],
                0.0,
                0.0,
                0.0,
            )
        active = np.flatnonzero(chirp != 0)
        truth.segments.append(
            dict(
                axis=axis,
                time=t_us * 1e-6,
                chirp=chirp,
                u=u,
                y=y,
                t_const=t_const,
                start=t_us[active[0]] * 1e-6,
                stop=t_us[active[-1]] * 1e-6,
                gain=gain,
                coupling=coupling,
            )
        )
        t_boot = t_boot + wave_time[-1] + gap_between
    w.write(Path(path))
    return truth
