"""The user commands on a busy machine: each one idle and with a CPU hog beside it, side by side.

Issue 18 item 5: ``frequency``, ``identify`` and the demo must hold their README times with another
process busy on the second core.  A *hog* is a plain Python busy loop in its own process
(``while True: pass``), one per ``--hogs`` (default 1), pinned to the last core with ``--pin`` (so it
competes with whatever the scheduler puts there) or left to the scheduler.  Each command runs as a
user runs it: a fresh interpreter (``python -m minirotor ...``), with the environment as it is but
``OPENBLAS_NUM_THREADS`` unset (OpenBLAS then takes every core, the default a user has) and
``PYTHONDONTWRITEBYTECODE`` unset (a sandbox setting: an installed package has its bytecode, an
editable one writes it at its first run; with it set every run compiled minirotor's modules again,
0.2 s of ``frequency``), after one untimed run that writes that bytecode; wall time of the whole
command, best of ``--repeat``.

The commands (their flight tests are written first, into a temporary folder):

* ``frequency``: four 120 s sweeps at 100 Hz (``bench_identify.py``'s R-50 flight test), every pair;
* ``identify``: the same four sweeps, ``--start r50-hover`` (the ``bench_identify`` command);
* ``demo``: ``minirotor demo --no-report``.

``--before SRC`` also runs every command from another checkout's ``src`` (e.g. the main branch
before a change) and prints its times beside: ``python benchmarks/bench_hog.py --before
/path/to/old/src``.  The machine's other load is not controlled: run it when nothing else runs, or
read the numbers as loaded-machine numbers (say so).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
sys.path.insert(0, str(SRC))
sys.path.insert(0, str(Path(__file__).resolve().parent))

HOG = "while True:\n    pass\n"


def start_hogs(n: int, pin: bool) -> list[subprocess.Popen]:
    hogs = []
    for _ in range(n):
        p = subprocess.Popen([sys.executable, "-c", HOG])
        if pin and hasattr(os, "sched_setaffinity"):
            os.sched_setaffinity(p.pid, {max(os.sched_getaffinity(0))})
        hogs.append(p)
    time.sleep(0.5)  # let them spin up
    return hogs


def stop_hogs(hogs: list[subprocess.Popen]) -> None:
    for p in hogs:
        p.kill()
        p.wait()


def commands(folder: Path) -> dict[str, list[str]]:
    sweeps = sorted(str(p) for p in folder.glob("sweep_*.csv"))
    return {
        "frequency": ["frequency", *sweeps, "-o", str(folder / "responses.csv"), "--force", "--quiet"],
        "identify": ["identify", *sweeps, "--start", "r50-hover", "-o", str(folder / "model.toml"), "--force",
                     "--quiet"],
        "demo": ["demo", "--no-report", "--quiet"],
    }


_WARM: set[tuple[str, Path]] = set()


def run(argv: list[str], src: Path, folder: Path, repeat: int) -> float:
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "PYTHONDONTWRITEBYTECODE")}
    env["PYTHONPATH"] = str(src)
    best = float("inf")
    if (argv[0], src) not in _WARM:  # the first run of a command from a tree writes its bytecode: untimed
        subprocess.run([sys.executable, "-m", "minirotor", *argv], env=env, cwd=folder, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        _WARM.add((argv[0], src))
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "minirotor", *argv], env=env, cwd=folder, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--commands", nargs="+", default=["frequency", "identify", "demo"],
                        choices=["frequency", "identify", "demo"])
    parser.add_argument("--before", type=Path, help="another checkout's src, timed beside this one")
    parser.add_argument("--hogs", type=int, default=1, help="busy-loop processes beside the command (default 1)")
    parser.add_argument("--pin", action="store_true", help="pin the hogs to the last core")
    parser.add_argument("--repeat", type=int, default=2, help="best of this many runs (default 2)")
    args = parser.parse_args()

    from bench_identify import flight_test

    trees = [("this tree", SRC)] + ([("before", args.before)] if args.before else [])
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        flight_test(folder)
        cmds = commands(folder)
        times: dict[tuple[str, str, str], float] = {}
        for loaded in (False, True):
            hogs = start_hogs(args.hogs, args.pin) if loaded else []
            try:
                for name in args.commands:
                    for label, src in trees:
                        times[(name, label, "hog" if loaded else "idle")] = run(cmds[name], src, folder, args.repeat)
            finally:
                stop_hogs(hogs)
    hog = f"{args.hogs} hog{'s' * (args.hogs != 1)}{' pinned' if args.pin else ''}"
    print(f"wall time of the command (best of {args.repeat}), OPENBLAS_NUM_THREADS unset, {os.cpu_count()} cores; "
          f"'hog': {hog} beside it")
    header = "".join(f"  {label + ' ' + state:>20}" for label, _ in trees for state in ("idle", "hog"))
    print(f"{'command':<10}{header}")
    for name in args.commands:
        cells = "".join(f"  {times[(name, label, state)]:>18.2f} s" for label, _ in trees for state in ("idle", "hog"))
        print(f"{name:<10}{cells}")


if __name__ == "__main__":
    main()
