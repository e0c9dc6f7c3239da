"""An independent flight-test simulator: flight tests that minirotor's own simulator did not make.

Written for the identification audit of issue 13 and kept so that it can be rerun.  Only the plant
matrices (A, B, C, D of :class:`minirotor.LinearModel`) come from minirotor; everything a flight test
adds is this module's own, and different from ``minirotor.flight.simulate``:

* zero-order hold at 100 Hz (``scipy.signal.cont2discrete``, ``method="zoh"``);
* a transport delay of 2-4 samples on every input (drawn per vehicle and input) between the recorded
  stick/mixer command and the plant (a ZOH adds half a sample: the equivalent delay is (n + ½)·T);
* its own PD pilot (attitude and rate, a velocity outer loop, heading and height hold) seen through a
  0.1 s first-order perception lag and a 0.15 s reaction delay;
* its own sweeps: 120 s, 2 dwell cycles at 0.3 rad/s, then an exponential sweep to 40 rad/s, with
  low-pass random pilot noise on the three off-axis controls;
* 2 % (of each record's rms) white noise on every recorded output;
* optionally a first-order servo lag on every input (``--servo TAU``: the exact ZOH discretisation of
  τẋ = −x + u after the transport delay), gusts, more output noise (``--noise 0.05``), and a faster rotor
  (``--fast-rotor``: L_b and M_a ×2.5, τ_f and τ_s ÷1.58 on every vehicle, issue 19).

One record per axis, written as plain CSV (one header line: time lat lon ped col u v w p q r phi theta
ax ay az, SI), read back by ``minirotor.flight.io.read_csv`` as a user's files would be.

Usage: ``python validation/independent_sim.py OUTDIR [SEED=2026] [N_RANDOM=3] [--noise 0.02]
[--servo TAU] [--gust SIGMA] [--wmax 40] [--fast-rotor]`` writes OUTDIR/<vehicle>/sweep_{lat,lon,ped,col}.csv and
truth.json; ``validation/independent_flight_tests.py`` flies and identifies a set of them.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import scipy.signal

import minirotor as mr

FS = 100.0
DT = 1.0 / FS
INPUTS = ("lat", "lon", "ped", "col")
OUTPUTS = ("u", "v", "w", "p", "q", "r", "phi", "theta", "ax", "ay", "az")
ANGULAR = ("Lb", "Ma", "tau_f", "tau_s", "Ab", "Ba", "Ac", "Bd", "Alat", "Alon", "Blat", "Blon", "Clon", "Dlat")
PILOT_DELAY = 15          # samples (0.15 s)
PILOT_LAG = 0.10          # s
LEAD, TAIL = 4.0, 4.0     # quiet trim before/after the sweep [s]
SWEEP_T = 120.0
W_MIN, W_MAX = 0.3, 40.0
AMP = {"lat": 0.05, "lon": 0.05, "ped": 0.08, "col": 0.07}
PILOT_NOISE_RMS = 0.008   # off-axis stick noise (fraction of full deflection)
NOISE_FRAC = 0.02         # output noise, fraction of the record's rms
SERVO_TAU = 0.0           # optional first-order servo lag after the delay [s] (0: none; not in minirotor's model)
GUST_SIGMA = 0.0          # optional gusts u_g v_g w_g [m/s rms], first-order 1 rad/s spectra (0: none)
FAST_ROTOR = False        # L_b, M_a x FAST_STIFFNESS and tau_f, tau_s / FAST_LAG on every vehicle
FAST_STIFFNESS, FAST_LAG = 2.5, 1.58

# perceived signals: u v w p q r phi theta psi h  (psi, h integrated by the pilot from r and w)
PERC = ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "h")


def pilot_gain_matrix() -> np.ndarray:
    """K (4 x 10): command = excitation - K @ perceived.  Own PD gains (not minirotor's LQR)."""
    K = np.zeros((4, len(PERC)))
    i = {n: k for k, n in enumerate(PERC)}
    kphi, kp, kv = 0.5, 0.02, 0.15      # lat: d = -kphi*(phi - phi_c) - kp*p, phi_c = -kv*v
    K[0, i["phi"]] = kphi
    K[0, i["p"]] = kp
    K[0, i["v"]] = kphi * kv
    kth, kq, ku = 0.7, 0.03, 0.15       # lon: theta_c = +ku*u
    K[1, i["theta"]] = kth
    K[1, i["q"]] = kq
    K[1, i["u"]] = -kth * ku
    K[2, i["r"]] = 0.04                  # ped: rate + heading
    K[2, i["psi"]] = 0.06
    K[3, i["w"]] = -0.05                 # col: +col climbs (Zcol < 0); w down positive
    K[3, i["h"]] = -0.05
    return K


class Loop:
    """Augmented linear discrete closed loop: plant + integrators + lag + delay buffers."""

    def __init__(self, model, delays):
        A, B, C, D = model.A, model.B, model.C, model.D
        self.Ad, self.Bd, *_ = scipy.signal.cont2discrete((A, B, C, D), DT, method="zoh")
        self.C, self.D = C, D
        self.states = list(model.states)
        self.outs = list(model.outputs)
        self.nx = A.shape[0]
        self.delays = list(delays)
        self.dmax = max(self.delays)
        self.K = pilot_gain_matrix()
        self.np_ = len(PERC)
        # perceived from states
        P = np.zeros((self.np_, self.nx + 2))
        for k, n in enumerate(PERC[:8]):
            P[k, self.states.index(n)] = 1.0
        P[8, self.nx] = 1.0
        P[9, self.nx + 1] = 1.0
        self.P = P
        self.alpha = math.exp(-DT / PILOT_LAG)
        # layout of z: x | psi h | lag state (10) | S buffer (PILOT_DELAY x 10) | Cbuf (dmax x 4)
        self.ix = slice(0, self.nx)
        self.ii = slice(self.nx, self.nx + 2)
        o = self.nx + 2
        self.il = slice(o, o + self.np_)
        o += self.np_
        self.iS = o
        o += PILOT_DELAY * self.np_
        self.iC = o
        o += self.dmax * 4
        self.iv = o                      # servo states (4), used only when SERVO_TAU > 0
        o += 4
        self.nz = o
        self.beta = math.exp(-DT / SERVO_TAU) if SERVO_TAU > 0 else 0.0
        uvw = [self.states.index(n) for n in ("u", "v", "w")]
        Ag = -A[:, uvw]                  # forces depend on the air-relative velocity
        self.Bg = scipy.signal.cont2discrete((A, Ag, C, np.zeros((C.shape[0], 3))), DT, method="zoh")[1]
        self.Dg = np.zeros((C.shape[0], 3))
        for o_ in ("ax", "ay", "az"):
            r = self.outs.index(o_)
            self.Dg[r] = -C[r, uvw]

    def step(self, z, e, g=None):
        """One sample: returns z_next, recorded command c_k, plant input u_k."""
        x = z[self.ix]
        integ = z[self.ii]
        lag = z[self.il]
        S = z[self.iS:self.iC].reshape(PILOT_DELAY, self.np_)
        Cb = z[self.iC:self.iv].reshape(self.dmax, 4)
        s = self.P @ np.concatenate([x, integ])
        c = e - self.K @ S[-1]
        ud = np.array([Cb[d - 1, i] for i, d in enumerate(self.delays)])
        zn = np.empty_like(z)
        if SERVO_TAU > 0:
            u = z[self.iv:]
            zn[self.iv:] = self.beta * u + (1 - self.beta) * ud
        else:
            u = ud
            zn[self.iv:] = 0.0
        zn[self.ix] = self.Ad @ x + self.Bd @ u
        if g is not None:
            zn[self.ix] += self.Bg @ g
        zn[self.ii] = integ + DT * np.array([x[self.states.index("r")], x[self.states.index("w")]])
        zn[self.il] = self.alpha * lag + (1 - self.alpha) * s
        Sn = np.vstack([lag[None, :], S[:-1]])
        zn[self.iS:self.iC] = Sn.ravel()
        Cn = np.vstack([c[None, :], Cb[:-1]])
        zn[self.iC:self.iv] = Cn.ravel()
        return zn, c, u

    def radius(self):
        M = np.zeros((self.nz, self.nz))
        for j in range(self.nz):
            ej = np.zeros(self.nz)
            ej[j] = 1.0
            M[:, j] = self.step(ej, np.zeros(4))[0]
        return float(np.max(np.abs(np.linalg.eigvals(M))))


def sweep_signal(t: np.ndarray, amp: float) -> np.ndarray:
    """2 dwell cycles at W_MIN, then exponential sweep (C1 = 4) to W_MAX; 0.5 s fades at the ends."""
    t_dwell = 2 * 2 * math.pi / W_MIN
    ts = SWEEP_T - t_dwell
    c1 = 4.0
    c2 = 1.0 / (math.exp(c1) - 1.0)
    tt = t - LEAD
    w = np.where(tt < t_dwell, W_MIN,
                 W_MIN + c2 * (np.exp(c1 * np.clip(tt - t_dwell, 0, ts) / ts) - 1.0) * (W_MAX - W_MIN))
    ph = np.cumsum(w) * DT
    ph -= np.interp(0.0, tt, ph)
    sig = amp * np.sin(ph)
    fade = np.clip(tt / 0.5, 0, 1) * np.clip((SWEEP_T - tt) / 0.5, 0, 1)
    sig *= fade
    sig[(tt < 0) | (tt > SWEEP_T)] = 0.0
    return sig


def pilot_noise(n: int, rng: np.random.Generator) -> np.ndarray:
    """Band-limited random stick motion: white noise through a 2nd-order 4 rad/s low pass."""
    b, a = scipy.signal.butter(2, 4.0 / (math.pi * FS))
    x = scipy.signal.lfilter(b, a, rng.standard_normal(n))
    return PILOT_NOISE_RMS * x / np.std(x)


def fly(model, delays, axis: str, rng: np.random.Generator):
    loop = Loop(model, delays)
    n = int(round((LEAD + SWEEP_T + TAIL) * FS))
    t = np.arange(n) * DT
    ext = np.zeros((4, n))
    for i, a in enumerate(INPUTS):
        ext[i] = sweep_signal(t, AMP[a]) if a == axis else pilot_noise(n, rng)
    gust = np.zeros((3, n))
    if GUST_SIGMA > 0:
        b, a = scipy.signal.butter(1, 1.0 / (math.pi * FS))
        for j in range(3):
            gj = scipy.signal.lfilter(b, a, rng.standard_normal(n))
            gust[j] = GUST_SIGMA * gj / np.std(gj)
    z = np.zeros(loop.nz)
    cmds = np.zeros((n, 4))
    ys = np.zeros((n, len(loop.outs)))
    for k in range(n):
        x = z[loop.ix].copy()
        z, c, u = loop.step(z, ext[:, k], gust[:, k])
        cmds[k] = c
        ys[k] = loop.C @ x + loop.D @ u + loop.Dg @ gust[:, k]
    rec = {"time": t}
    for i, a in enumerate(INPUTS):
        rec[a] = cmds[:, i]
    for o in OUTPUTS:
        y = ys[:, loop.outs.index(o)]
        sd = NOISE_FRAC * np.std(y)
        rec[o] = y + sd * rng.standard_normal(n)
    peak = {o: float(np.max(np.abs(ys[:, loop.outs.index(o)]))) for o in ("u", "v", "w", "phi", "theta", "p", "q", "r")}
    return rec, peak


def write_csv(rec: dict, path: Path) -> None:
    cols = ["time", *INPUTS, *OUTPUTS]
    data = np.column_stack([rec[c] for c in cols])
    np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.9g")


def _faster(params, factors):
    """The vehicle with the faster rotor of ``FAST_ROTOR`` (its factors updated), or as it is."""
    if not FAST_ROTOR:
        return params, factors
    change = {"Lb": FAST_STIFFNESS, "Ma": FAST_STIFFNESS, "tau_f": 1 / FAST_LAG, "tau_s": 1 / FAST_LAG}
    vals = {n: params.value(n) * k for n, k in change.items()}
    return params.with_values(source="faster rotor", **vals), {n: factors[n] * change.get(n, 1.0) for n in factors}


def vehicles(seed: int = 2026, n_random: int = 3):
    preset = mr.load_preset("r50-hover")
    rng = np.random.default_rng(seed)
    out = [("v0_r50", *_faster(preset.parameters.with_values(), {n: 1.0 for n in ANGULAR}), [2, 3, 4, 3])]
    k = 1
    tries = 0
    while len(out) < 1 + n_random and tries < 200:
        tries += 1
        f = {n: float(math.exp(rng.uniform(math.log(0.5), math.log(2.0)))) for n in ANGULAR}
        d = [int(x) for x in rng.integers(2, 5, size=4)]
        vals = {n: preset.parameters.value(n) * f[n] for n in ANGULAR}
        params, f = _faster(preset.parameters.with_values(source="audit_foreign random vehicle", **vals), f)
        model = mr.LinearModel.from_parameters(preset.structure, params)
        r = Loop(model, d).radius()
        if r < 0.9995:
            out.append((f"v{k}_rand", params, f, d))
            k += 1
        else:
            pass  # redrawn: the pilot cannot hold this vehicle (closed-loop radius ≥ 0.9995)
    return preset, out


def main(outdir: str, seed: int = 2026, n_random: int = 3, quiet: bool = False) -> None:
    root = Path(outdir)
    preset, vs = vehicles(seed, n_random)
    for name, params, factors, delays in vs:
        model = mr.LinearModel.from_parameters(preset.structure, params)
        loop = Loop(model, delays)
        radius = loop.radius()
        vdir = root / name
        vdir.mkdir(parents=True, exist_ok=True)
        rng = np.random.default_rng([7, seed, int(name[1:].split("_")[0])])
        peaks = {}
        for axis in INPUTS:
            rec, peak = fly(model, delays, axis, rng)
            write_csv(rec, vdir / f"sweep_{axis}.csv")
            peaks[axis] = peak
        truth = {n: params.value(n) for n in params.names}
        truth.update({f"tau_{a}": d * DT for a, d in zip(INPUTS, delays, strict=True)})
        info = {"truth": truth, "factors": factors, "delay_samples": delays,
                "delay_equivalent_zoh_s": {f"tau_{a}": (d + 0.5) * DT for a, d in zip(INPUTS, delays, strict=True)},
                "closed_loop_radius": radius, "options": {"noise": NOISE_FRAC, "servo_tau": SERVO_TAU,
                "gust_sigma": GUST_SIGMA, "w_max": W_MAX,
                "fast_rotor": FAST_ROTOR}, "peaks": peaks,
                "eigenvalues_open_loop": [str(complex(l)) for l in np.linalg.eigvals(model.A)]}
        (vdir / "truth.json").write_text(json.dumps(info, indent=1))
        if quiet:
            continue
        print(name, "radius", round(radius, 5), "delays", delays,
              {a: {k: round(v, 3) for k, v in p.items()} for a, p in peaks.items()})


if __name__ == "__main__":
    import argparse
    ap = argparse.ArgumentParser()
    ap.add_argument("outdir", nargs="?", default="flights")
    ap.add_argument("seed", nargs="?", type=int, default=2026)
    ap.add_argument("n_random", nargs="?", type=int, default=3)
    ap.add_argument("--noise", type=float, default=NOISE_FRAC, help="output noise, fraction of rms")
    ap.add_argument("--servo", type=float, default=0.0, help="first-order servo lag [s]")
    ap.add_argument("--gust", type=float, default=0.0, help="gust rms [m/s]")
    ap.add_argument("--wmax", type=float, default=W_MAX, help="top sweep frequency [rad/s]")
    ap.add_argument("--fast-rotor", action="store_true", help="L_b, M_a x2.5; tau_f, tau_s /1.58")
    ns = ap.parse_args()
    NOISE_FRAC, SERVO_TAU, GUST_SIGMA, W_MAX, FAST_ROTOR = ns.noise, ns.servo, ns.gust, ns.wmax, ns.fast_rotor
    main(ns.outdir, ns.seed, ns.n_random)
