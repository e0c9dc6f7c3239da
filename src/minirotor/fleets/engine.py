"""Run a fleet: every entry through the default pipeline, serially, on a process pool or on Dask.

:func:`run_entry` is the unit of work: it reads the entry's own files (nothing but the small
:class:`~minirotor.fleets.manifest.FleetEntry` travels to a worker), runs
:func:`minirotor.ident.pipeline.identify` with one BLAS thread, and returns one row, a plain ``dict`` of
JSON-ready scalars.  It never raises for a bad log: the error goes into the row (``status = "failed"``),
so one corrupt file fails its own row only.

:func:`run_fleet` sends the entries to an executor (anything with ``submit`` returning
``concurrent.futures.Future``-like objects: a ``ProcessPoolExecutor``, or a ``dask.distributed.Client``
through ``client.get_executor()``), collects the rows as they finish and puts them back in manifest
order.  Each entry's result depends only on the entry (every fit is seeded), so a run on any executor,
any number of workers and any machine gives the same rows as a serial run, bit for bit; only
``elapsed_s`` and ``worker`` differ.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import json
import math
import multiprocessing
import os
import time
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from .._version import __version__
from ..errors import ArgumentError, MinirotorError
from ..flight.readers import log_format, read_flight_records
from ..ident.frespid import no_record_threads
from ..ident.pipeline import PipelineOptions, identify
from ..model import Preset, load_preset
from ..model.parameters import fix_and_free
from .manifest import FleetEntry

__all__ = ["run_entry", "run_fleet", "map_unordered", "process_pool", "undo_malloc_trim", "design_row",
           "ROW_FIELDS", "DESIGN_FIELDS", "MARGINS", "TIMING_FIELDS"]

ROW_FIELDS = ("key", "vehicle", "flight", "status", "error", "trustworthy", "headline", "reasons", "cautions",
              "not_determined", "j_ave", "n_pairs", "n_free", "delay_model", "files", "checksums", "options",
              "version", "elapsed_s", "worker")
"""The fixed columns of a row, in table order; the parameters follow as ``value.NAME``, ``bound.NAME``
(the calibrated ±1σ Cramér–Rao bound, absolute, in the parameter's unit) and ``determined.NAME``;
an entry with a design adds :data:`DESIGN_FIELDS`, ``gain.PARAM`` per firmware parameter and
``margin.AXIS.METRIC`` / ``robust.AXIS.METRIC`` per designed axis (:func:`design_row`)."""
DESIGN_FIELDS = ("design", "design_status", "design_error", "design_violations")
"""The design's target, ``feasible`` / ``infeasible`` / ``failed``, the error of a failed design and the
constraints not met (name → shortfall, JSON)."""
MARGINS = {"gain_db": "gain_margin_db", "phase_deg": "phase_margin_deg", "disk": "disk_margin",
           "delay_periods": "delay_margin_periods", "sensitivity_peak_db": "sensitivity_peak_db"}
"""Short column names of the margins (``margin.roll.phase_deg``) and the robust metric of each."""
TIMING_FIELDS = ("elapsed_s", "worker")
"""Columns that describe where and how fast an entry ran, not its result (left out of comparisons)."""

Progress = Callable[[str], None]


def _records(entry: FleetEntry) -> list[Any]:
    records: list[Any] = []
    for path in entry.files:
        is_log = log_format(path) in ("ulog", "dataflash")
        records.extend(read_flight_records(path) if is_log else read_flight_records(path, mapping=entry.mapping))
    if entry.window is not None:
        t0 = -math.inf if entry.window[0] is None else entry.window[0]
        t1 = math.inf if entry.window[1] is None else entry.window[1]
        records = [r.segment(t0, t1) for r in records if int(((r.time >= t0) & (r.time < t1)).sum()) >= 2]
        if not records:
            raise ArgumentError(f"window {entry.window} holds fewer than 2 samples of every record")
    return records


def _start(spec: str) -> Any:
    if spec.endswith(".toml") or Path(spec).is_file():
        return Preset.from_file(spec)
    return load_preset(spec)


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _result_row(entry: FleetEntry, result: Any) -> dict[str, Any]:
    fit = result.fit
    acc = fit.accuracy
    free = set(acc.names)
    not_determined = tuple(result.not_determined)
    row: dict[str, Any] = {
        "status": "ok",
        "error": None,
        "trustworthy": bool(result.trustworthy),
        "headline": result.headline(),
        "reasons": json.dumps(list(result.reasons)),
        "cautions": json.dumps(list(result.cautions)),
        "not_determined": json.dumps(dict(result.not_determined_reasons)),
        "j_ave": float(fit.average_cost),
        "n_pairs": int(fit.data.n_pairs),
        "n_free": len(acc.names),
        "delay_model": "servo lag" if result.lag is not None and result.lag.adopted else "delay",
    }
    bounds = np.asarray(acc.calibrated_cramer_rao, dtype=float)
    for name in fit.parameters.names:
        row[f"value.{name}"] = float(fit.parameters.value(name))
        if name in free:
            bound = bounds[acc.index(name)]
            row[f"bound.{name}"] = _finite(bound)
            row[f"determined.{name}"] = bool(math.isfinite(bound) and name not in not_determined)
        else:
            row[f"bound.{name}"] = None
            row[f"determined.{name}"] = None
    return row


def design_row(entry: FleetEntry, result: Any) -> dict[str, Any]:
    """The ``design`` verb on an entry's identified model: gains, margins and robust worst case, as columns.

    The plant is the identified model with its delays; the uncertainty its calibrated Cramér–Rao
    covariance (:meth:`~minirotor.control.ParameterCovariance.from_accuracy`); every axis the model has
    (roll, pitch, yaw: input and rate) is designed.  An untrustworthy identification is not designed
    (``design_status = "failed"``, the reason in ``design_error``): gains from a model the verdict
    rejects would look like gains one can load.  A design error fails the design columns only, never the
    identification's row.  Margins are those of the loop broken at each actuator with every loop closed.
    """
    from ..control import ParameterCovariance, design_controller
    from ..control.plant import AXES
    from ..control.spec import DesignSpec

    row: dict[str, Any] = {"design": entry.design, "design_status": "failed", "design_error": None,
                           "design_violations": json.dumps({})}
    if not result.trustworthy:
        row["design_error"] = "not designed: the identification is NOT TRUSTWORTHY (see reasons)"
        return row
    model = result.fit.model
    axes = [a.name for a in AXES if a.input in model.inputs and (a.rate in model.outputs or a.rate in model.states)]
    try:
        if not axes:
            raise ArgumentError(f"the model has none of the inputs lat, lon, ped with their rates; inputs "
                                f"{model.inputs}")
        if entry.design is None or entry.mixer_gain is None:
            raise ArgumentError(f"{entry.label}: a design needs design = TARGET and mixer_gain = K")
        spec = DesignSpec.from_toml(entry.design_spec) if entry.design_spec else DesignSpec()
        fit = result.fit
        uncertainty = (fit.structure, fit.parameters, ParameterCovariance.from_accuracy(fit.accuracy))
        d = design_controller(model, target=entry.design, mixer_gain=entry.mixer_gain, axes=axes, spec=spec,
                              uncertainty=uncertainty)
    except (MinirotorError, ValueError, OSError, np.linalg.LinAlgError) as exc:  # the design's columns only
        row["design_error"] = f"{type(exc).__name__}: {exc}"
        return row
    bad = {**d.nominal_violations, **d.robust_violations}
    row.update(design_status="feasible" if d.feasible else "infeasible", design_violations=json.dumps(bad))
    if d.feasible:  # an infeasible design has no gains to load: its margins say what binds
        row.update({f"gain.{k}": float(v) for k, v in d.parameters().items()})
    for axis in axes:
        m = d.coupled.evaluation.axes[axis].coupled
        nominal = {"gain_db": abs(m.gain_margin_db), "phase_deg": math.degrees(m.phase_margin),
                   "disk": m.disk_margin, "delay_periods": m.delay_margin * d.controller.loop_rate_hz,
                   "sensitivity_peak_db": m.sensitivity_peak_db}
        row.update({f"margin.{axis}.{k}": _finite(v) for k, v in nominal.items()})
        row[f"margin.{axis}.crossover_hz"] = _finite(m.crossover / (2 * math.pi))
        worst = d.robust.worst.get(axis, {}) if d.robust is not None else {}
        row.update({f"robust.{axis}.{k}": _finite(worst[metric]) for k, metric in MARGINS.items() if metric in worst})
    return row


def run_entry(entry: FleetEntry) -> dict[str, Any]:
    """Identify one entry with the default pipeline; one row, never an exception for bad input.

    A :class:`~minirotor.errors.MinirotorError` or an ``OSError`` (a missing, corrupt or unreadable log,
    a bad start model) gives a row with ``status = "failed"`` and the error's message: the same inputs
    fail the same way, so a rerun keeps that row while the inputs are unchanged.  Anything else (a bug in
    minirotor, a worker that died) gives ``status = "error"``, retried by a rerun.  The run goes on
    either way.
    """
    t0 = time.perf_counter()
    row: dict[str, Any] = {"key": entry.key, "vehicle": entry.vehicle, "flight": entry.flight,
                           "files": json.dumps(list(entry.files)), "checksums": json.dumps(dict(entry.checksums)),
                           "options": json.dumps(entry.options(), sort_keys=True), "version": __version__}
    try:
        with threadpool_limits(limits=1, user_api="blas"), warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the result keeps every warning it raised (result.warnings)
            preset = _start(entry.start)
            start = fix_and_free(preset.parameters, entry.fix, entry.free, option="fix")
            options = PipelineOptions(free_delays=not entry.fixed_delays,
                                      pinned=tuple(i.partition("=")[0] for i in entry.fix))
            if entry.band_all is not None:
                options = replace(options, band=entry.band_all)
            result = identify(_records(entry), preset.structure, start, options=options)
            row.update(_result_row(entry, result))
            if entry.design is not None:
                row.update(design_row(entry, result))
    except (MinirotorError, OSError, ValueError) as exc:
        row.update(status="failed", error=f"{type(exc).__name__}: {exc}")
    except Exception as exc:  # a bug: still only this row
        row.update(status="error", error=f"internal error: {type(exc).__name__}: {exc}")
    row["elapsed_s"] = time.perf_counter() - t0
    row["worker"] = f"{os.uname().nodename}:{os.getpid()}"
    return row


_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # glibc's mallopt parameters (malloc.h)


def undo_malloc_trim() -> bool:
    """Give this process glibc's usual allocation behaviour back when ``MALLOC_TRIM_THRESHOLD_`` is set.

    A Dask nanny starts its workers with ``MALLOC_TRIM_THRESHOLD_=65536`` (the default of its
    ``distributed.nanny.pre-spawn-environ``) so that they hand freed memory back to the system.  Any such
    setting also switches off glibc's dynamic mmap threshold, so every NumPy array above 128 KiB is
    mapped and unmapped anew and its pages zeroed again: an identification then takes 1.5-1.7x as long
    (measured: 0.75-0.80 s instead of 0.47 s per entry of benchmarks/bench_fleet.py, in a Dask worker or
    in a plain process with that variable set).  This restores fixed thresholds near what the dynamic
    rule reaches (trim above 64 MiB, mmap above 32 MiB, glibc's upper limit for the dynamic
    threshold), which bounds a worker's retained free memory at 64 MiB.  Without the variable (a serial
    run, a process pool, ``open_executor``'s local cluster) nothing is changed.  Linux with glibc only;
    elsewhere a no-op.  Returns whether the thresholds were set.
    """
    if "MALLOC_TRIM_THRESHOLD_" not in os.environ:
        return False
    name = ctypes.util.find_library("c")
    if name is None:
        return False
    try:
        mallopt = ctypes.CDLL(name).mallopt
    except (OSError, AttributeError):
        return False
    return bool(mallopt(_M_TRIM_THRESHOLD, 64 << 20)) and bool(mallopt(_M_MMAP_THRESHOLD, 32 << 20))


def _on_worker(fn: Callable[[Any], Any], item: Any) -> Any:
    """``fn(item)`` on a worker (what an executor is sent): after :func:`undo_malloc_trim`, and without
    the frequency responses' record threads (the workers already keep the cores busy; a process pool
    runs its tasks in the worker's main thread, where they would start)."""
    undo_malloc_trim()
    with no_record_threads():
        return fn(item)


def _eta(done: int, total: int, started: float) -> str:
    if not done:
        return "?"
    left = (time.perf_counter() - started) / done * (total - done)
    return f"{left:.0f} s" if left < 120 else f"{left / 60:.1f} min"


def run_fleet(entries: Sequence[FleetEntry], *, executor: Executor | None = None,
              previous: Mapping[str, Mapping[str, Any]] | None = None, force: bool = False,
              progress: Progress | None = None,
              on_row: Callable[[list[dict[str, Any]]], None] | None = None) -> list[dict[str, Any]]:
    """Rows of every entry, in the order of ``entries``.

    Parameters
    ----------
    entries : sequence of FleetEntry
        With their checksums (:meth:`FleetEntry.with_checksums`); entries without are checksummed here.
    executor : concurrent.futures.Executor-like, optional
        Where the entries run (default: in this process, one after the other).
    previous : mapping key -> row, optional
        Rows of an earlier run: an entry whose key (inputs' checksums and options) is there with
        ``status`` ``"ok"`` or ``"failed"`` (bad input: it would fail again) is kept as it was, not run
        again (unless ``force``); one with ``"error"`` (a bug or a lost worker) runs again.
    progress : callable(str), optional
        One line per finished entry: done/total, failures, ETA.
    on_row : callable(rows), optional
        Called with the rows known so far (manifest order, unfinished entries left out) after each
        finished entry: the command line writes its table there, so an interruption keeps every row.
    """
    entries = [e if e.checksums else e.with_checksums() for e in entries]
    old = dict(previous or {})
    rows: list[dict[str, Any] | None] = [None] * len(entries)
    todo = []
    for k, e in enumerate(entries):
        kept = old.get(e.key)
        if kept is not None and kept.get("status") in ("ok", "failed") and not force:
            rows[k] = dict(kept)
        else:
            todo.append(k)
    say = progress or (lambda _m: None)
    skipped = len(entries) - len(todo)
    if skipped:
        say(f"{skipped} of {len(entries)} entries unchanged since the last run: kept")
    started = time.perf_counter()
    failures = 0

    def finished(k: int, row: dict[str, Any], n: int) -> None:
        nonlocal failures
        rows[k] = row
        failures += row["status"] != "ok"
        say(f"[{n}/{len(todo)}] {entries[k].label}: {row['status']}"
            + (f" ({row['error']})" if row["status"] != "ok" else f", J_ave {row['j_ave']:.4g}")
            + f"; {failures} failed; ETA {_eta(n, len(todo), started)}")
        if on_row is not None:
            on_row([r for r in rows if r is not None])

    def lost(k: int, exc: BaseException) -> dict[str, Any]:  # the worker itself died (killed, out of memory)
        e = entries[k]
        return {"key": e.key, "vehicle": e.vehicle, "flight": e.flight, "status": "error",
                "error": f"worker failed: {type(exc).__name__}: {exc}", "files": json.dumps(list(e.files)),
                "checksums": json.dumps(dict(e.checksums)), "options": json.dumps(e.options(), sort_keys=True),
                "version": __version__}

    for n, (j, row) in enumerate(map_unordered(run_entry, [entries[k] for k in todo], executor=executor,
                                               on_error=lambda j, exc: lost(todo[j], exc)), 1):
        finished(todo[j], row, n)
    return [r for r in rows if r is not None]


def map_unordered(fn: Callable[[Any], Any], items: Sequence[Any], *, executor: Executor | None = None,
                  on_error: Callable[[int, BaseException], Any] | None = None) -> Iterator[tuple[int, Any]]:
    """``(index, fn(item))`` for every item, as each finishes: the engine of fleets and validation studies.

    In this process one after the other without ``executor``; else submitted all at once and yielded
    in completion order (sort by index for the input order).  ``fn`` and the items must pickle for a
    process pool or Dask (module-level functions, small items: each worker reads its own data).  An
    exception raised by ``fn`` itself, or by a worker that died, goes to ``on_error(index, exc)``,
    whose return value stands in for the result; without ``on_error`` it is raised.  Leaving the
    iteration early (an exception, Ctrl-C) cancels every item not yet started.
    """
    if executor is None:
        for k, item in enumerate(items):
            try:
                result = fn(item)
            except Exception as exc:
                if on_error is None:
                    raise
                result = on_error(k, exc)
            yield k, result
        return
    futures: dict[Future[Any], int] = {executor.submit(_on_worker, fn, item): k for k, item in enumerate(items)}
    try:
        for fut in as_completed(futures):
            k = futures[fut]
            try:
                result = fut.result()
            except Exception as exc:
                if on_error is None:
                    raise
                result = on_error(k, exc)
            yield k, result
    finally:
        for fut in futures:
            fut.cancel()


def process_pool(workers: int) -> Executor:
    """A pool of ``workers`` processes (spawned, so no BLAS thread pool is inherited half-initialised)."""
    if not 1 <= workers <= 256:
        raise ArgumentError(f"--workers {workers}: expected 1 to 256 worker processes")
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_one_thread)


def _one_thread() -> None:
    os.environ["OPENBLAS_NUM_THREADS"] = "1"
    os.environ["OMP_NUM_THREADS"] = "1"
    os.environ["MKL_NUM_THREADS"] = "1"

