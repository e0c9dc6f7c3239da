"""Fleets of flight tests: many vehicles and flights identified in one run, and what changed between them.

:func:`fleet` is the one call (the ``minirotor fleet`` verb wraps it): entries from a manifest
(:mod:`minirotor.fleets.manifest`) or plain logs, each identified by the default pipeline
(:func:`~minirotor.fleets.engine.run_entry`), on one process, a process pool or a Dask cluster
(:func:`open_executor`), into one table (:mod:`minirotor.fleets.table`) that a rerun extends instead of
recomputing.
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import Executor
from pathlib import Path
from typing import Any

from .._files import unstaged
from ..errors import ArgumentError
from .engine import DESIGN_FIELDS, ROW_FIELDS, TIMING_FIELDS, map_unordered, process_pool, run_entry, run_fleet
from .manifest import FleetEntry, entries_from_logs, read_manifest
from .table import Change, changes, read_table, to_frame, write_table

__all__ = ["fleet", "open_executor", "load_entries", "FleetEntry", "Change", "changes", "read_manifest",
           "entries_from_logs", "run_entry", "run_fleet", "map_unordered", "read_table", "write_table", "to_frame",
           "ROW_FIELDS", "DESIGN_FIELDS", "TIMING_FIELDS"]


SAVE_INTERVAL = 2.0
"""Seconds between rewrites of the table while entries finish (each rewrite is about 20 ms of the main
process, which shares the cores with the workers).  An interruption (Ctrl-C, an error) writes every
finished row before it ends the run; only a killed process (SIGKILL, power) loses the rows of at most
the last interval."""


LOCAL_CLUSTER_CONFIG = {
    # the nanny's MALLOC_TRIM_THRESHOLD_ slows every identification 1.5x (engine.undo_malloc_trim): the
    # workers start without it, with glibc's dynamic thresholds; one BLAS thread each
    "distributed.nanny.pre-spawn-environ": {"OMP_NUM_THREADS": 1, "MKL_NUM_THREADS": 1, "OPENBLAS_NUM_THREADS": 1},
    # the dashboard's instruments, off or slow: the sampling profiler, the event-loop tick check (20 ms),
    # the system monitor (0.5 s), the nanny's memory poll (0.1 s; its memory limit still applies).  On two
    # cores they took 1.5-2 s of the main process's CPU per 100 entries, beside the workers
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
    # equal entries queued on the scheduler: nothing to steal
    "distributed.scheduler.work-stealing": False,
}
"""The Dask settings of ``open_executor``'s local cluster (a running cluster keeps its own)."""


def _dask() -> Any:
    try:
        import distributed
    except ImportError:
        return None
    return distributed


@contextlib.contextmanager
def open_executor(workers: int | None = None, scheduler: str | None = None,
                  progress: Callable[[str], None] | None = None) -> Iterator[Executor | None]:
    """Where a fleet runs: ``None`` (this process), a local cluster of ``workers``, or a running scheduler.

    * ``scheduler="tcp://host:8786"``: a running Dask scheduler (``dask scheduler`` on one machine,
      ``dask worker tcp://host:8786 --nthreads 1`` on each worker machine); needs ``dask.distributed``.
    * ``workers=N``: a Dask ``LocalCluster`` of N single-threaded worker processes on the loopback
      interface, without a dashboard; without Dask installed, a process pool of N processes (said on
      ``progress``).
    """
    say = progress or (lambda _m: None)
    if workers is not None and scheduler is not None:
        raise ArgumentError("--workers and --scheduler both given; expected one: --workers N starts a local "
                            "cluster, --scheduler ADDRESS uses a running one")
    if scheduler is not None:
        distributed = _dask()
        if distributed is None:
            raise ArgumentError(f"--scheduler {scheduler!r} needs dask.distributed: pip install \"minirotor[fleet]\"")
        try:
            client = distributed.Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise ArgumentError(f"--scheduler {scheduler!r}: no Dask scheduler answered ({exc})") from None
        try:
            say(f"running on the Dask scheduler {scheduler} ({len(client.scheduler_info()['workers'])} workers)")
            yield client.get_executor(pure=False)
        finally:
            client.close()
        return
    if workers is None:
        yield None
        return
    if not 1 <= workers <= 256:
        raise ArgumentError(f"--workers {workers}: expected 1 to 256 worker processes")
    distributed = _dask()
    if distributed is None:
        say(f"dask.distributed is not installed: running on a process pool of {workers} "
            "(pip install \"minirotor[fleet]\" for Dask)")
        pool = process_pool(workers)
        try:
            yield pool
        finally:
            pool.shutdown(cancel_futures=True)
        return
    import dask

    with dask.config.set(LOCAL_CLUSTER_CONFIG):
        # no dashboard; the scheduler's own HTTP endpoint on a free loopback port, not 8787 (which may be taken)
        cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                           host="127.0.0.1", dashboard_address=None, silence_logs=50,
                                           scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"})
    client = distributed.Client(cluster)
    say(f"running on a local Dask cluster of {workers} worker processes, one thread each")
    try:
        yield client.get_executor(pure=False)
    finally:
        client.close()
        cluster.close()


def load_entries(manifest: str | Path | None = None, logs: Sequence[str | Path] = (), *, start: str | None = None,
                 mapping: str | None = None, options: Mapping[str, Any] | None = None) -> list[FleetEntry]:
    """The entries of a manifest, or one per plain log file (never both); ``options``: entry defaults
    below a manifest's own (:func:`~minirotor.fleets.manifest.read_manifest`)."""
    if manifest is not None and logs:
        raise ArgumentError("give a manifest or log files, not both")
    if manifest is not None:
        if mapping is not None:
            raise ArgumentError("--mapping applies to plain log files; a manifest names its mapping per entry")
        return read_manifest(manifest, start=start, options=options)
    if not logs:
        raise ArgumentError("no manifest and no log file: expected MANIFEST.toml|.csv or LOGS...")
    return entries_from_logs(logs, start=start or "", mapping=mapping, options=options)


def fleet(manifest: str | Path | None = None, logs: Sequence[str | Path] = (), *, start: str | None = None,
          mapping: str | None = None, output: str | Path | None = None, workers: int | None = None,
          scheduler: str | None = None, executor: Executor | None = None, force: bool = False,
          design: str | None = None, mixer_gain: float | None = None, design_spec: str | Path | None = None,
          progress: Callable[[str], None] | None = None) -> Any:
    """Identify every entry of a fleet and return the table as a pandas DataFrame.

    Parameters
    ----------
    manifest : path, optional
        A TOML or CSV manifest (:mod:`minirotor.fleets.manifest`); or give ``logs``.
    logs : sequence of paths
        Plain log files, one entry each (``start`` required).
    start, mapping : str, optional
        The default start model (preset name or TOML file) and, for plain logs, the CSV column mapping.
    output : path, optional
        The table (``.parquet`` or ``.csv``).  When it exists and is a fleet table, entries whose inputs
        and options are unchanged keep their row and only the others run (``force`` recomputes all);
        it is rewritten as entries finish (at most every :data:`SAVE_INTERVAL` s) and when the run is
        interrupted, so Ctrl-C keeps every finished row.
    workers, scheduler, executor :
        Where to run (:func:`open_executor`), or an executor of your own.
    design, mixer_gain, design_spec : optional
        Also design each entry's rate and attitude gains (``"ardupilot-heli"`` or ``"px4"``; the mixer
        gain is then required, never guessed): the defaults of entries that name none
        (:func:`~minirotor.fleets.engine.design_row` gives the columns).
    progress : callable(str), optional
        A line per finished entry.

    Returns
    -------
    pandas.DataFrame
        One row per entry, in manifest order (:data:`~minirotor.fleets.engine.ROW_FIELDS`, then
        ``value.``, ``bound.``, ``determined.`` per parameter).
    """
    options = {"design": design, "mixer_gain": mixer_gain,
               "design_spec": None if design_spec is None else str(Path(design_spec).resolve())}
    entries = [e.with_checksums() for e in load_entries(manifest, logs, start=start, mapping=mapping, options=options)]
    previous = {}
    if output is not None and Path(output).exists() and not force:
        previous = {str(r["key"]): r for r in read_table(output)}

    current = {(e.vehicle, e.flight) for e in entries}
    kept = [r for r in previous.values() if (r["vehicle"], r["flight"]) not in current]

    def save(rows: list[dict[str, Any]]) -> None:  # entries no longer in the manifest keep their rows, at the end
        if output is not None:
            with unstaged():
                write_table(output, [*rows, *kept])

    known: list[list[dict[str, Any]]] = []
    last = [-math.inf]

    def finished(rows: list[dict[str, Any]]) -> None:  # at most every SAVE_INTERVAL s while entries finish
        known[:] = [rows]
        if time.monotonic() - last[0] >= SAVE_INTERVAL:
            save(rows)
            last[0] = time.monotonic()

    try:
        if executor is not None:
            rows = run_fleet(entries, executor=executor, previous=previous, force=force, progress=progress,
                             on_row=finished)
        else:
            with open_executor(workers, scheduler, progress) as ex:
                rows = run_fleet(entries, executor=ex, previous=previous, force=force, progress=progress,
                                 on_row=finished)
    except BaseException:  # Ctrl-C, a lost scheduler: every finished row goes to disk first
        if known:
            save(known[0])
        raise
    save(rows)
    return to_frame([*rows, *kept])
