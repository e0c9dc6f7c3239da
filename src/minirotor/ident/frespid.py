"""The frequency-response pipeline: FRESPID → MISOSA → COMPOSITE (docs/method.md §0–4).

``estimate_frequency_responses(records, inputs, outputs)`` detrends each record, forms the spectral
matrix of every channel for each window length in one segmentation pass per window
(:func:`~minirotor.ident.spectra.spectral_matrix`), conditions every output on all inputs per window
(:func:`~minirotor.ident.conditioning.condition`) — with ``conditioning="miso"`` also on the leakage
regressors of the inputs (derivative-taper transforms, :mod:`~minirotor.ident.spectra`; order per window
by :func:`choose_leakage_order`), which remove the bias of tapered sweep segments near lightly damped
and slow modes — and merges the windows (:func:`~minirotor.ident.composite.composite_admitted`), each
joining smoothly over 2–3 cycles.  Every point carries a bias flag
(:func:`~minirotor.ident.composite.bias_flags`, ``FrequencyResponse.biased``).

Bookkeeping (docs/method.md §0, Tischler & Remple §13.5): for n_c controls, n_o outputs, n_w windows
and n_a records (one per axis) the database holds n_a·n_w·(n_c n_o + n_c(n_c-1)/2) SISO responses
(each record's own spectra: control→output and control→control), n_w·n_c n_o conditioned (MISO)
responses over the pooled records, and n_c n_o composites: 840/180/36 for 4 records, 4 controls,
9 outputs and 5 windows.  :attr:`SpectralDatabase.counts` reports them.
"""

from __future__ import annotations

import os
import threading
import warnings
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._threads import single_threaded
from ..errors import EstimationError, RecordError, WindowWarning
from ..flight.record import UNIFORM_RTOL, FlightRecord
from .composite import ADMISSION_RATIO, WEIGHT_POWER, admission, bias_flags, composite_admitted
from .conditioning import ConditionedSpectra, condition
from .response import FrequencyResponse
from .spectra import (
    LEAKAGE_MAX_ORDER,
    FourierBasis,
    SpectralMatrix,
    coherence_of,
    log_omega,
    random_error,
    spectral_matrix,
)
from .windows import MIN_INDEPENDENT_WINDOWS, OVERLAP, check_windows, choose_windows, lowest_frequency

__all__ = ["SpectralDatabase", "spectral_database", "estimate_frequency_responses", "DEFAULT_BAND", "N_OMEGA"]

DEFAULT_BAND = (0.3, 40.0)
"""Default band [rad/s]: about 0.05–6 Hz, the handling-qualities range of docs/method.md §1 widened."""
N_OMEGA = 200
"""Default number of log-spaced frequencies."""

Conditioning = Literal["miso", "siso"]


@dataclass(frozen=True, slots=True)
class SpectralDatabase:
    """Per-window spectra and conditioned spectra of one flight test: everything COMPOSITE needs."""

    spectra: tuple[SpectralMatrix, ...]
    conditioned: tuple[ConditionedSpectra, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    records: tuple[str, ...]
    overlap: float

    @property
    def omega(self) -> np.ndarray:
        """Frequencies [rad/s]."""
        return self.spectra[0].omega

    @property
    def windows(self) -> tuple[float, ...]:
        """Window lengths [s]."""
        return tuple(s.window for s in self.spectra)

    @property
    def counts(self) -> dict[str, int]:
        """Responses in the database: ``siso``, ``miso``, ``composite`` (docs/method.md §0, test 10)."""
        n_c, n_o, n_w, n_a = len(self.inputs), len(self.outputs), len(self.spectra), len(self.records)
        return {"siso": n_a * n_w * (n_c * n_o + n_c * (n_c - 1) // 2), "miso": n_w * n_c * n_o,
                "composite": n_c * n_o}

    def siso(self, k: int, record: int | None = None) -> FrequencyResponse:
        """Ordinary (unconditioned) H1 responses of window ``k``, pooled or of one record."""
        s = self.spectra[k]
        G = s.G if record is None else s.record_G[record]
        ii, oo = s.index(self.inputs), s.index(self.outputs)
        with np.errstate(divide="ignore", invalid="ignore"):  # an input idle in this record gives NaN
            g2 = coherence_of(G)[np.ix_(oo, ii)]
            gxx = np.real(np.einsum("iik->ik", G))[ii]
            H = G[np.ix_(ii, oo)].transpose(1, 0, 2) / gxx[None, :, :]
        n_d = s.n_independent if record is None else s.record_independent[record]
        err = random_error(g2, n_d, s.c_epsilon)
        return FrequencyResponse(s.omega, H, np.clip(g2, 0, 1), err, self.outputs, self.inputs, "window-siso",
                                 {"window": s.window, "record": record})

    def miso(self, k: int) -> FrequencyResponse:
        """Conditioned responses of window ``k`` with partial coherence and conditioned random error."""
        s, c = self.spectra[k], self.conditioned[k]
        err = random_error(c.coherence, s.n_independent, s.c_epsilon, c.n_conditioning)
        return FrequencyResponse(s.omega, c.H, c.coherence, err, self.outputs, self.inputs, "window-conditioned",
                                 {"window": s.window})


def choose_leakage_order(n_independent: float, n_inputs: int, max_order: int = LEAKAGE_MAX_ORDER) -> int:
    """Highest leakage order k ≤ ``max_order`` that leaves ``n_d - q ≥ 5`` degrees of freedom.

    q = n_inputs - 1 + k·n_inputs conditioning regressors (:mod:`minirotor.ident.spectra`); 5 is the
    guideline minimum of independent windows (:data:`~minirotor.ident.windows.MIN_INDEPENDENT_WINDOWS`).

    Examples
    --------
    >>> choose_leakage_order(25.0, 4), choose_leakage_order(15.0, 4), choose_leakage_order(8.0, 4)
    (2, 1, 0)
    """
    for k in range(max_order, 0, -1):
        if n_independent - (n_inputs - 1 + k * n_inputs) >= MIN_INDEPENDENT_WINDOWS:
            return k
    return 0


def _prepare(records: FlightRecord | Sequence[FlightRecord], channels: Sequence[str],
             inputs: Sequence[str]) -> tuple[list[np.ndarray], float, list[str]]:
    recs = [records] if isinstance(records, FlightRecord) else list(records)
    if not recs:
        raise EstimationError("no flight records given")
    dt = recs[0].dt
    for r in recs[1:]:
        if abs(r.dt - dt) > UNIFORM_RTOL * dt:
            raise RecordError(f"record {r.name!r} has dt={r.dt!r} s; the first has {dt!r} s: resample first")
    data = [r.select(channels).detrend("linear").matrix(channels) for r in recs]
    joined = np.concatenate(data, axis=1)
    for i, name in enumerate(inputs):
        raw = np.concatenate([r[name] for r in recs])
        if np.sqrt(np.mean(joined[i] ** 2)) <= 1e-12 * max(1.0, float(np.max(np.abs(raw)))):
            raise EstimationError(
                f"input {name!r} has no excitation: after detrending it is constant in every record "
                f"({', '.join(r.name or '(unnamed)' for r in recs)})"
            )
    return data, dt, [r.name for r in recs]


@single_threaded
def spectral_database(
    records: FlightRecord | Sequence[FlightRecord],
    inputs: Sequence[str],
    outputs: Sequence[str],
    *,
    windows: Sequence[float] | None = None,
    band: tuple[float, float] = DEFAULT_BAND,
    omega: np.ndarray | None = None,
    n_omega: int = N_OMEGA,
    overlap: float = OVERLAP,
    leakage_order: int | None = None,
    progress: Callable[[str], None] | None = None,
) -> SpectralDatabase:
    """Spectra of every window and their multi-input conditioning (FRESPID + MISOSA).

    Parameters are those of :func:`estimate_frequency_responses`.
    """
    inputs, outputs = tuple(inputs), tuple(outputs)
    if not inputs or not outputs:
        raise EstimationError(f"need at least one input and one output, got {inputs=} {outputs=}")
    both = set(inputs) & set(outputs)
    if both or len(set(inputs)) < len(inputs) or len(set(outputs)) < len(outputs):
        raise EstimationError(f"inputs {inputs} and outputs {outputs} must be distinct names")
    omega = log_omega(band[0], band[1], n_omega) if omega is None else np.asarray(omega, dtype=float)
    channels = inputs + outputs
    data, dt, names = _prepare(records, channels, inputs)
    durations = [d.shape[1] * dt for d in data]
    windows = choose_windows(durations, float(omega[-1])) if windows is None else tuple(float(w) for w in windows)
    check_windows(windows, durations, dt=dt)
    nyquist = np.pi / dt
    if omega[-1] >= nyquist:
        raise EstimationError(
            f"band top {omega[-1]:.4g} rad/s is at or above the Nyquist frequency {nyquist:.4g} rad/s"
        )
    total = sum(durations)
    if leakage_order is not None and not 0 <= leakage_order <= LEAKAGE_MAX_ORDER:
        raise EstimationError(f"{leakage_order=}; expected None (automatic) or 0..{LEAKAGE_MAX_ORDER}")
    orders = [choose_leakage_order(total / (round(w / dt) * dt), len(inputs)) if leakage_order is None
              else leakage_order for w in sorted(windows)]
    spectra, conditioned = [], []
    basis = FourierBasis.of(max(round(w / dt) for w in windows), dt, omega)  # shared by every window
    with _record_threads(len(data)) as executor:
        for n, (w, k) in enumerate(zip(sorted(windows), orders, strict=True), 1):
            if progress is not None:  # a line per window: 1-3 s each for 12 records on a busy machine
                progress(f"window {n}/{len(windows)} ({w:.3g} s): spectra of {len(data)} records, "
                         f"{len(channels)} channels")
            spectra.append(spectral_matrix(data, dt, w, omega, channels=channels, overlap=overlap, leakage=inputs,
                                           leakage_order=k, basis=basis, executor=executor))
            conditioned.append(condition(spectra[-1], inputs, outputs))
    return SpectralDatabase(tuple(spectra), tuple(conditioned), inputs, outputs, tuple(names), overlap)


_RECORD_THREADS = [True]


@contextmanager
def no_record_threads() -> Iterator[None]:
    """No record threads inside: for a process that already runs estimates side by side (a fleet's
    process-pool worker runs its entries in its main thread; minirotor.fleets.engine)."""
    before = _RECORD_THREADS[0]
    _RECORD_THREADS[0] = False
    try:
        yield
    finally:
        _RECORD_THREADS[0] = before


@contextmanager
def _record_threads(n_records: int) -> Iterator[Executor | None]:
    """Threads for the records' segment passes: one per core, at most one per record (none for one).

    Each record's sums are computed whole in one thread (its BLAS products at one thread, the limit of
    :func:`~minirotor._threads.one_blas_thread` set by the caller), so the spectra are the same numbers
    however many threads run and whatever else runs on the machine; on an idle 2-core machine the
    spectra of four 120 s sweeps take half the time (issue 18: ``minirotor frequency`` ≤ 1.5 s).  Only
    from the main thread: a caller that already runs estimates side by side (a fleet's workers, an
    executor) has the cores busy, and more threads would only wait for them; nor inside
    :func:`no_record_threads`.
    """
    workers = min(n_records, os.cpu_count() or 1)
    if workers < 2 or threading.current_thread() is not threading.main_thread() or not _RECORD_THREADS[0]:
        yield None
        return
    with ThreadPoolExecutor(max_workers=workers, thread_name_prefix="minirotor-spectra") as executor:
        yield executor


@single_threaded
def estimate_frequency_responses(
    records: FlightRecord | Sequence[FlightRecord],
    inputs: Sequence[str],
    outputs: Sequence[str],
    *,
    windows: Sequence[float] | None = None,
    band: tuple[float, float] = DEFAULT_BAND,
    omega: np.ndarray | None = None,
    n_omega: int = N_OMEGA,
    overlap: float = OVERLAP,
    conditioning: Conditioning = "miso",
    progress: Callable[[str], None] | None = None,
) -> FrequencyResponse:
    """Composite, conditioned frequency responses of ``outputs`` to ``inputs`` from flight records.

    Parameters
    ----------
    records : FlightRecord or Sequence[FlightRecord]
        The manoeuvres (e.g. 2–3 sweeps per axis, all axes), each on a uniform time base with the same
        sample interval.  Each is detrended (linear); segments never straddle two records.
    inputs, outputs : Sequence[str]
        Signal names of the controls and of the responses.
    windows : Sequence[float], optional
        Window lengths [s]; by default five chosen by the guidelines of docs/method.md §2
        (:func:`~minirotor.ident.windows.choose_windows`).
    band : tuple[float, float]
        Frequency band [rad/s] of the log-spaced grid (ignored when ``omega`` is given).
    omega : numpy.ndarray, optional
        Explicit frequency grid [rad/s].
    n_omega : int
        Number of log-spaced frequencies.
    overlap : float
        Segment overlap (0.8, the CIFER default).
    conditioning : {"miso", "siso"}
        ``"miso"`` conditions each output on all inputs (H = G_xx⁻¹G_xy, partial coherence);
        ``"siso"`` uses ordinary single-input spectra (biased when the inputs are correlated).
    progress : callable, optional
        Called with a line per window and one for the composite (the command line prints them on
        stderr, so that a long estimate is never silent for more than a window's work).

    Returns
    -------
    FrequencyResponse
        Composite H, (partial) coherence γ² and random error, method ``"composite-conditioned"`` or
        ``"composite-siso"``, provenance with windows, segments, C_ε and the bookkeeping counts.

    Raises
    ------
    EstimationError
        Window longer than a record, an input without excitation, singular inputs, bad band.
    RecordError
        A missing signal, or records of different sample intervals.

    Warns
    -----
    WindowWarning
        Where the band reaches below the lowest usable frequency (2 cycles) of the longest window,
        or a window fits fewer than 5 times in the data.
    PoorConditioningWarning
        When an input is too correlated with the others to separate.
    """
    if conditioning not in ("miso", "siso"):
        raise EstimationError(f"conditioning={conditioning!r}; expected 'miso' or 'siso'")
    db = spectral_database(records, inputs, outputs, windows=windows, band=band, omega=omega, n_omega=n_omega,
                           overlap=overlap, leakage_order=None if conditioning == "miso" else 0, progress=progress)
    if progress is not None:
        progress(f"composite of {len(db.windows)} windows, {len(db.outputs) * len(db.inputs)} pairs")
    w = db.omega
    lows = np.array([lowest_frequency(s.window) for s in db.spectra])
    admit = admission(w, lows)
    uncovered = ~np.any(admit > 0, axis=0)
    if np.any(uncovered):
        warnings.warn(
            f"below {lows.min():.3g} rad/s (2 cycles of the longest window, {db.windows[-1]:.3g} s) only the "
            f"longest window is used, with low-frequency bias: {int(uncovered.sum())} of {w.size} points",
            WindowWarning,
            stacklevel=2,
        )
        admit[-1] = np.where(uncovered, 1.0, admit[-1])
    if conditioning == "miso":
        q = np.array([c.n_conditioning for c in db.conditioned])
        gxx = np.stack([c.Gxx for c in db.conditioned])
        gyy = np.stack([c.Gyy for c in db.conditioned])
        gxy = np.stack([c.Gxy for c in db.conditioned])
        g2 = np.stack([c.coherence for c in db.conditioned])
    else:
        q = np.zeros(len(db.spectra), dtype=int)
        parts = []
        for s in db.spectra:
            ii, oo = s.index(db.inputs), s.index(db.outputs)
            auto = np.real(np.einsum("iik->ik", s.G))
            parts.append((np.broadcast_to(auto[ii][None], (len(oo), len(ii), w.size)),
                          np.broadcast_to(auto[oo][:, None], (len(oo), len(ii), w.size)),
                          s.G[np.ix_(ii, oo)].transpose(1, 0, 2)))
        gxx, gyy, gxy = (np.stack(p) for p in zip(*parts, strict=True))
        g2 = np.clip(np.abs(gxy) ** 2 / (gxx * gyy), 0.0, 1.0)
    c_eps = np.array([s.c_epsilon for s in db.spectra])
    n_dof = np.array([s.n_independent - q[k] for k, s in enumerate(db.spectra)])
    err = np.stack([random_error(g2[k], db.spectra[k].n_independent, c_eps[k], int(q[k]))
                    for k in range(len(db.spectra))])
    comp = composite_admitted(gxx, gyy, gxy, g2, err, admit[:, None, None, :], c_epsilon=c_eps, n_dof=n_dof)
    with np.errstate(divide="ignore", invalid="ignore"):
        h_windows = gxy / gxx
        correction = np.stack([np.abs(np.log(c.H / c.H_lower)) if conditioning == "miso" and c.H_lower is not None
                               else np.full(c.H.shape, np.nan) for c in db.conditioned])
    flags = bias_flags(h_windows, err, comp, correction, uncovered)
    provenance = {
        "records": list(db.records),
        "windows": list(db.windows),
        "overlap": overlap,
        "taper": "hann",
        "c_epsilon": c_eps.tolist(),
        "segments": [list(s.n_segments) for s in db.spectra],
        "independent_windows": [s.n_independent for s in db.spectra],
        "conditioning": conditioning,
        "composite": f"cifer-spectral on spectra normalised by each window's Gxx (W=(eps/eps_min)^-{WEIGHT_POWER:g}, "
                     f"Gxy normalised by |Gxy|, windows admitted over {ADMISSION_RATIO:g}x their lowest frequency)",
        "leakage_orders": [s.leakage_order for s in db.spectra],
        "composite_iterations": comp.iterations,
        "counts": db.counts,
    }
    method = "composite-conditioned" if conditioning == "miso" else "composite-siso"
    return FrequencyResponse(w, comp.H, comp.coherence, comp.random_error, db.outputs, db.inputs, method, provenance,
                             biased=flags)
