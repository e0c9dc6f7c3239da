"""A simulated ArduCopter SystemID flight written as a DataFlash log (test support).

Two tests, mixer roll (SID_AXIS 10) then mixer pitch (11), at 400 Hz, on the seed's rotor-body coupled
roll and pitch dynamics (Mettler et al., Fig. 4 hover model, lateral/longitudinal subsets):

    p' = Lb b,   tau_f b' = -b - tau_f p + Blat lat        (and q' = Ma a, tau_f a' = -a - tau_f q + Blon lon)

with R-50 values (docs/vehicle-data.md: Lb 166, Ma 82.6 1/s^2, tau_f 0.046 s, Blat 0.14, Blon 0.07 rad).
A proportional rate loop closes around the plant, so ROut = chirp - Kp p is the plant input, as in
ArduCopter's mixer-axis tests.  The chirp is ArduPilot's (minirotor.flight.systemid.ardupilot_chirp).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.signal

from minirotor.flight.systemid import ardupilot_chirp

from .dfwriter import DataFlashWriter

FS = 400.0
DT = 1.0 / FS
DELAY = 1.0  # SYSTEM_ID_DELAY in mode_systemid.cpp
LB, MA, TAU_F, BLAT, BLON = 166.0, 82.6, 0.046, 0.14, 0.07
KP = 0.02  # rate-loop gain [fraction per rad/s]
GYRO_NOISE = np.deg2rad(0.2)  # rad/s, 1 sigma
RATE_OFFSET = 150e-6  # RATE is logged 150 us after SIDD in each loop (different time stamps)
SETTINGS = dict(magnitude=0.1, f_start_hz=0.3, f_stop_hz=12.0, t_record=40.0, t_fade_in=3.0, t_fade_out=1.0)


def plant(gain_l: float, coupling: float) -> scipy.signal.StateSpace:
    """Rate response to the mixer input: states (rate, flap angle)."""
    a = np.array([[0.0, gain_l], [-1.0, -1.0 / TAU_F]])
    b = np.array([[0.0], [coupling / TAU_F]])
    return scipy.signal.StateSpace(a, b, np.array([[1.0, 0.0]]), np.zeros((1, 1)))


def plant_response(gain_l: float, coupling: float, omega: np.ndarray) -> np.ndarray:
    """Rate/input frequency response of the simulated plant: :func:`plant` held by a zero-order hold.

    The continuous response is Lb B/tau_f / (s^2 + s/tau_f + Lb); the simulation holds each input for
    one step, which adds about half a step of delay (1.25 ms, 4 deg at 9 Hz), so the exact response of
    what was simulated is the discrete one at z = exp(j omega dt).
    """
    sys = plant(gain_l, coupling)
    num, den = scipy.signal.ss2tf(
        *scipy.signal.cont2discrete((sys.A, sys.B, sys.C, sys.D), DT, method="zoh")[:4]
    )
    _, h = scipy.signal.freqz(num[0], den, worN=omega * DT)
    return h


@dataclass
class Truth:
    segments: list[dict] = field(default_factory=list)


def _simulate(sys: scipy.signal.StateSpace, chirp: np.ndarray, rng: np.random.Generator):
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


def write_sysid_log(path: Path, rng: np.random.Generator, *, gap_between: float = 5.0) -> Truth:
    """Write the two-test log and return what was simulated."""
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
    for axis, (gain, coupling) in ((10, (LB, BLAT)), (11, (MA, BLON))):
        t_const = 2.0 / SETTINGS["f_start_hz"]
        total = DELAY + SETTINGS["t_fade_in"] + t_const + SETTINGS["t_record"] + SETTINGS["t_fade_out"]
        wave_time = DT * np.arange(1, int(np.ceil(total / DT)) + 1)
        chirp, omega = ardupilot_chirp(wave_time - DELAY, t_const_freq=t_const, **SETTINGS)
        chirp = chirp.astype(np.float32).astype(float)
        u, y = _simulate(plant(gain, coupling), chirp, rng)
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
    w.write(path)
    return truth
