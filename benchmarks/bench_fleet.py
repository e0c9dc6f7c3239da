"""``minirotor fleet`` on N simulated identifications, serially and with ``--workers 2``, as a user runs it.

The fleet: N entries of the R-50's roll axis (examples/r50_roll.toml; two lateral sweeps each, own noise
seed, 20 ms lat delay; the same entry shape as tests/fleet), or with ``--model hover`` the full 13-state
R-50 (one 120 s sweep per axis).  Timed, each in a fresh interpreter (``subprocess``), in the
environment as it is:

* **serial**: ``minirotor fleet fleet.toml -o serial.parquet``;
* **2 workers**: ``minirotor fleet fleet.toml -o dask.parquet --workers 2`` (a Dask LocalCluster, or
  a process pool without Dask);
* **fixed cost**: the 2-worker command again on the finished table (every entry skipped: interpreter,
  imports, checksums, cluster start and close, the table).

Printed: wall times, the speed-up, the work per entry (the table's ``elapsed_s``), the scheduling
overhead per entry = (2·(wall₂ − fixed cost) − Σ elapsed) / N, as a share of an entry's time, the
peak resident memory of the largest process of each run (``ru_maxrss`` of the children: one worker or
the serial process) and whether the two tables agree bit for bit (but for elapsed_s and worker).
Goals (issue 22): overhead ≤ 5 % of an entry, speed-up ≥ 1.8× on 2 cores.  Note that the serial run is
not confined to one core: its frequency responses run their records' segment passes on both
(minirotor.ident.frespid), which a worker's entries do not (the other worker has the other core).

The serial and the 2-worker runs alternate ``--repeat`` times (default 3) and the medians are compared:
this VM's speed drifts by up to 20 % between identical runs minutes apart.

Run: ``python benchmarks/bench_fleet.py [--n 100] [--model roll|hover] [--repeat 3]``
(needs ``pip install ".[fleet]"``).
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
sys.path.insert(0, str(SRC))

from minirotor.fleets import TIMING_FIELDS, read_table  # noqa: E402
from minirotor.flight.io import write_csv  # noqa: E402
from minirotor.flight.simulate import SWEEP_PLANS, SweepPlan, simulate_flight_test, simulate_manoeuvre  # noqa: E402
from minirotor.model import LinearModel, load_preset  # noqa: E402

ROLL = Path(__file__).resolve().parents[1] / "examples" / "r50_roll.toml"


def make_fleet(folder: Path, n: int, model_kind: str) -> Path:
    start = str(ROLL) if model_kind == "roll" else "r50-hover"
    preset = load_preset(start)
    delays = {"tau_lat": 0.02} if model_kind == "roll" else {f"tau_{a}": 0.02 for a in ("lat", "lon", "ped", "col")}
    model = LinearModel.from_parameters(preset.structure, preset.parameters.with_values(**delays))
    lines = ["[defaults]", f'start = "{start}"', ""]
    for k in range(n):
        if model_kind == "roll":
            records = simulate_flight_test(model, axes=("lat",), sweeps_per_axis=2, seed=100 + k)
        else:
            records = tuple(simulate_manoeuvre(model, a, "sweep", seed=100 + 4 * k + j,
                                               plan=SweepPlan(0.3, SWEEP_PLANS[a].omega_max, SWEEP_PLANS[a].amplitude,
                                                              (120.0,)))
                            for j, a in enumerate(("lat", "lon", "ped", "col")))
        files = []
        for j, rec in enumerate(records):
            path = folder / f"v{k % 10}" / f"f{k}_{j}.csv"
            path.parent.mkdir(exist_ok=True)
            write_csv(rec, path)
            files.append(str(path))
        lines += ["[[entry]]", f'vehicle = "v{k % 10}"', f'flight = "f{k:03d}"',
                  "files = [" + ", ".join(f'"{f}"' for f in files) + "]", ""]
    manifest = folder / "fleet.toml"
    manifest.write_text("\n".join(lines))
    return manifest


def timed(cmd: list[str]) -> tuple[float, float]:
    """Wall time [s] and peak RSS [MB] of the largest child process of ``cmd``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return wall, max(peak, before) / 1024


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--model", choices=("roll", "hover"), default="roll")
    ap.add_argument("--repeat", type=int, default=3,
                    help="serial and 2-worker runs alternated this many times (medians; this VM's speed drifts)")
    args = ap.parse_args()
    exe = [sys.executable, "-m", "minirotor", "fleet"]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        t0 = time.perf_counter()
        manifest = make_fleet(folder, args.n, args.model)
        print(f"made {args.n} simulated flight tests ({args.model}) in {time.perf_counter() - t0:.1f} s", flush=True)
        serial_walls, dask_walls, peaks, works, starts = [], [], [], [], []
        same = True
        for k in range(args.repeat):
            sw, smb = timed([*exe, str(manifest), "-o", str(folder / f"serial{k}.parquet"), "--quiet"])
            dw, dmb = timed([*exe, str(manifest), "-o", str(folder / f"dask{k}.parquet"), "--workers", "2", "--quiet"])
            # the same command again: every entry skipped, so what is left is its fixed cost (interpreter,
            # imports, checksums, cluster start and close, the table)
            start, _ = timed([*exe, str(manifest), "-o", str(folder / f"dask{k}.parquet"), "--workers", "2", "--quiet"])
            serial, dask = read_table(folder / f"serial{k}.parquet"), read_table(folder / f"dask{k}.parquet")
            work = sum(r["elapsed_s"] for r in dask)
            same &= [{c: v for c, v in r.items() if c not in TIMING_FIELDS} for r in serial] == \
                [{c: v for c, v in r.items() if c not in TIMING_FIELDS} for r in dask]
            serial_walls.append(sw)
            dask_walls.append(dw)
            peaks.append(max(smb, dmb))
            works.append(work)
            starts.append(start)
            print(f"run {k + 1}: serial {sw:6.1f} s, 2 workers {dw:6.1f} s ({sw / dw:.2f}x), work per entry "
                  f"{work / args.n:.3f} s, fixed cost {start:.1f} s", flush=True)
    med = statistics.median
    serial_wall, dask_wall, work, start = med(serial_walls), med(dask_walls), med(works), med(starts)
    per_entry = work / args.n
    overhead = (2 * (dask_wall - start) - work) / args.n
    print(f"serial:    {serial_wall:7.1f} s wall (median of {args.repeat}), peak {max(peaks):.0f} MB")
    print(f"2 workers: {dask_wall:7.1f} s wall (median of {args.repeat}); speed-up {serial_wall / dask_wall:.2f}x "
          f"(goal >= 1.8x; per run {', '.join(f'{a / b:.2f}' for a, b in zip(serial_walls, dask_walls, strict=True))})")
    print(f"fixed cost (the rerun, every entry skipped): {start:.1f} s; work per entry {per_entry:.3f} s; "
          f"scheduling overhead per entry {overhead * 1000:.0f} ms = {100 * overhead / per_entry:.1f} % of an entry "
          "(goal <= 5 %)")
    print(f"tables identical but for {', '.join(TIMING_FIELDS)}: {same}; OPENBLAS_NUM_THREADS="
          f"{os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
