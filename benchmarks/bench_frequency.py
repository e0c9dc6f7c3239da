"""Benchmark: the response database of a 4-axis flight test, minirotor against a scipy per-pair loop.

Task (issue 5): 4 inputs × 11 outputs, 4 records × 120 s at 100 Hz, 5 windows (the §2 guideline set
for the 0.3–40 rad/s band), Hann, 80 % overlap.

* minirotor: ``estimate_frequency_responses`` — spectra of all 15 channels from one segmentation
  pass per window on a 200-point log grid, multi-input conditioning of every window, composite.
* peer: a loop over records × windows × (input, output) pairs of ``scipy.signal.csd``, ``welch`` and
  ``coherence`` (same taper, overlap and segments; FFT bins), producing the single-window SISO H1
  responses and coherences pooled over the records — less than minirotor computes (no conditioning,
  no composite).

Both run with one BLAS thread (OPENBLAS_NUM_THREADS=1 unless set; scipy's FFT is single-threaded).
minirotor runs the records' segment passes one per core when called from the main thread, as the
command line does (``frespid._record_threads``), and in the calling thread alone from any other
thread: both are timed, the ratio is against the single-threaded one, so it does not depend on the
machine's other load.  Prints the minirotor times, the ratio, and the peak memory (tracemalloc) at
1×, 2× and 4× the record length.

Run: ``PYTHONPATH=src python benchmarks/bench_frequency.py``
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import time  # noqa: E402
import tracemalloc  # noqa: E402
from concurrent.futures import ThreadPoolExecutor  # noqa: E402

import numpy as np  # noqa: E402
import scipy.signal  # noqa: E402

from minirotor.flight.record import FlightRecord  # noqa: E402
from minirotor.ident.frespid import estimate_frequency_responses, spectral_database  # noqa: E402
from minirotor.ident.windows import hann, segment_step  # noqa: E402

INPUTS = ("lat", "lon", "ped", "col")
OUTPUTS = ("u", "v", "w", "p", "q", "r", "phi", "theta", "ax", "ay", "az")
FS = 100.0


def make_records(seconds: float = 120.0, n_records: int = 4, seed: int = 1) -> list[FlightRecord]:
    """Correlated inputs (one dominant axis per record) and outputs mixing all inputs plus noise."""
    rng = np.random.default_rng(seed)
    n = round(seconds * FS)
    t = np.arange(n) / FS
    b, a = scipy.signal.butter(2, 8.0 / (FS / 2))
    mix = rng.standard_normal((len(OUTPUTS), len(INPUTS)))
    records = []
    for k in range(n_records):
        x = scipy.signal.lfilter(b, a, rng.standard_normal((len(INPUTS), n)), axis=1)
        x[k % 4] *= 5.0
        x[(k + 1) % 4] += 0.3 * x[k % 4]
        y = scipy.signal.lfilter([0.05], [1.0, -0.95], mix @ x, axis=1) + 0.01 * rng.standard_normal((len(OUTPUTS), n))
        sig = dict(zip(INPUTS + OUTPUTS, np.vstack([x, y]), strict=True))
        records.append(FlightRecord(t, sig, name=f"rec{k}"))
    return records


def scipy_loop(records: list[FlightRecord], windows: tuple[float, ...]) -> list[dict[tuple[str, str], tuple]]:
    """Per-pair scipy loop: pooled single-window SISO H1 and coherence on the FFT bins."""
    out = []
    data = [r.detrend("linear") for r in records]
    for window in windows:
        n_window = round(window * FS)
        kw = dict(fs=FS, window=hann(n_window), nperseg=n_window, noverlap=n_window - segment_step(n_window),
                  detrend=False)
        per_pair = {}
        for i in INPUTS:
            for o in OUTPUTS:
                gxy = gxx = gyy = 0.0
                count = 0
                for r in data:
                    segs = (len(r) - n_window) // segment_step(n_window) + 1
                    _, pxy = scipy.signal.csd(r[i], r[o], **kw)
                    _, pxx = scipy.signal.welch(r[i], **kw)
                    _, cxy = scipy.signal.coherence(r[i], r[o], **kw)  # what a per-pair user would call
                    _, pyy = scipy.signal.welch(r[o], **kw)
                    gxy, gxx, gyy, count = gxy + segs * pxy, gxx + segs * pxx, gyy + segs * pyy, count + segs
                per_pair[(o, i)] = (gxy / gxx, np.abs(gxy) ** 2 / (gxx * gyy))
        out.append(per_pair)
    return out


def best_of(fn, repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def peak_memory(seconds: float) -> float:
    records = make_records(seconds)
    tracemalloc.start()
    estimate_frequency_responses(records, INPUTS, OUTPUTS)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak / 2**20


def main() -> None:
    records = make_records()
    fr = estimate_frequency_responses(records, INPUTS, OUTPUTS)
    windows = tuple(fr.provenance["windows"])
    # check: minirotor's pooled single-window SISO response equals scipy's on the FFT bins
    n_window = round(windows[2] * FS)
    bins = 2 * np.pi * np.arange(1, 80) * FS / n_window
    db = spectral_database(records, INPUTS, OUTPUTS, windows=(windows[2],), omega=bins)
    ref = scipy_loop(records, (windows[2],))[0]
    mine = db.siso(0)
    worst = max(float(np.max(np.abs(mine.pair(o, i)[0] / ref[(o, i)][0][1:80] - 1))) for i in INPUTS for o in OUTPUTS)

    t_cores = best_of(lambda: estimate_frequency_responses(records, INPUTS, OUTPUTS))
    with ThreadPoolExecutor(1) as one:  # from another thread than the main one: no record threads
        t_mine = one.submit(best_of, lambda: estimate_frequency_responses(records, INPUTS, OUTPUTS)).result()
    t_peer = best_of(lambda: scipy_loop(records, windows), repeat=1)
    mem = {s: peak_memory(s) for s in (120.0, 240.0, 480.0)}
    print("frequency-response database: 4 inputs x 11 outputs, 4 records x 120 s at 100 Hz, "
          f"windows {', '.join(f'{w:.3g}' for w in windows)} s, 200 log-spaced points")
    print(f"  agreement with scipy.signal.csd/welch on FFT bins: max relative difference {worst:.1e}")
    print(f"  minirotor (spectra + conditioning + composite): {t_mine:8.3f} s one thread, {t_cores:.3f} s with "
          f"the records' passes on {min(len(records), os.cpu_count() or 1)} cores")
    print(f"  scipy per-pair loop (SISO spectra only):        {t_peer:8.3f} s")
    print(f"  ratio scipy / minirotor:                        {t_peer / t_mine:8.1f} x")
    print("  peak memory (tracemalloc) vs record length: " +
          ", ".join(f"{4 * s:.0f} s total: {m:.0f} MB" for s, m in mem.items()) +
          f"  (x{mem[480.0] / mem[120.0]:.2f} for 4x the data)")


if __name__ == "__main__":
    main()
