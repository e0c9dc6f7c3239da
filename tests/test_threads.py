"""The same printed figures whatever the BLAS thread count (issue 18 item 4).

The whole guide (``tests/test_guide.py``: every python and console block, each checked against the
output the guide prints) runs in a fresh interpreter under each setting of ``OPENBLAS_NUM_THREADS`` a
user may have: unset (OpenBLAS takes every core), 1, 2 and 4.  Every block's output must be the same,
character for character, in all four (elapsed times masked: they are the only numbers that may
differ).  Before every public entry point ran with one BLAS thread (``minirotor._threads``), the
guide's roll-only fit of the real TradHeli chirp printed ``Lb 29.9, Blat 5.36`` with one thread and
``Lb 29.8, Blat 5.37`` with two (1454 against 1445 evaluations).

Also unit tests of :mod:`minirotor._threads`: the limit holds inside, nests, and is restored by the
last of several threads that leave.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import threading
from pathlib import Path

import pytest
from threadpoolctl import threadpool_info

from minirotor._threads import active, one_blas_thread, single_threaded

ROOT = Path(__file__).resolve().parents[1]
SETTINGS = (None, "1", "2", "4")
"""OPENBLAS_NUM_THREADS of each run (None: unset)."""

_DRIVER = """
import json, sys, tempfile
from pathlib import Path
sys.path.insert(0, {tests!r})
from conftest import real_data_dir
from test_guide import run_guide
outputs = {{}}
with tempfile.TemporaryDirectory() as tmp:
    skipped = run_guide(Path(tmp), real=real_data_dir(), outputs=outputs)
Path({target!r}).write_text(json.dumps({{"outputs": outputs, "skipped": skipped}}), encoding="utf-8")
"""

_ELAPSED = re.compile(r"\b\d+(\.\d+)?\s*(s|ms)\b(?=[^\n]*\b(wall|time|elapsed|took)\b)|"
                      r"\b(time|elapsed|took)\s*=?\s*\d+(\.\d+)?\s*(s|ms)\b")
"""A wall-clock figure: ``time 2.91 s``, ``took 0.8 s``, ``1.2 s wall`` (not a time constant)."""


def _masked(text: str) -> str:
    """``text`` with its wall-clock figures masked: inline ones (:data:`_ELAPSED`) and the cells of a
    table column headed ``time [s]`` (the verdict's Fits table: each fit's own seconds)."""
    out, end = [], None
    for line in text.splitlines(keepends=True):
        if "time [s]" in line:
            end = line.index("time [s]") + len("time [s]")  # numbers are right-aligned under the header
        elif end is not None and not line.strip():
            end = None
        elif end is not None and not set(line.strip()) <= {"-", " "}:
            start = line.rfind(" ", 0, end - 1) + 1
            line = line[:start] + "<elapsed>" + line[end:]
        out.append(line)
    return re.sub(r" +<elapsed>", " <elapsed>", _ELAPSED.sub("<elapsed>", "".join(out)))  # widths vary too


def _environment(setting: str | None) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    if setting is not None:
        env["OPENBLAS_NUM_THREADS"] = setting
    return env


@pytest.mark.slow
def test_the_guide_prints_the_same_figures_with_any_blas_thread_count(tmp_path):
    runs = {}
    pending = list(SETTINGS)
    while pending:  # two at a time: the machine has two cores
        batch, pending = pending[:2], pending[2:]
        procs = []
        for setting in batch:
            target = tmp_path / f"guide-{setting or 'unset'}.json"
            code = _DRIVER.format(tests=str(ROOT / "tests"), target=str(target))
            procs.append((setting, target, subprocess.Popen([sys.executable, "-c", code], env=_environment(setting),
                                                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                                            text=True)))
        for setting, target, proc in procs:
            out, err = proc.communicate(timeout=900)
            label = f"OPENBLAS_NUM_THREADS={setting or 'unset'}"
            assert proc.returncode == 0, f"the guide failed with {label}:\n{err[-4000:]}"
            runs[label] = json.loads(target.read_text(encoding="utf-8"))
    reference_label, reference = next(iter(runs.items()))
    assert len(reference["outputs"]) >= 30  # every python and console block ran and printed
    for label, run in runs.items():
        assert run["skipped"] == reference["skipped"]
        assert run["outputs"].keys() == reference["outputs"].keys()
        for where, text in reference["outputs"].items():
            assert _masked(run["outputs"][where]) == _masked(text), (
                f"{where} prints differently with {label} than with {reference_label}:\n"
                f"--- {reference_label}\n{text}\n--- {label}\n{run['outputs'][where]}")
    if reference["skipped"]:
        pytest.skip(f"compared without the real flight logs; skipped {len(reference['skipped'])} blocks")


def _blas_threads() -> set[int]:
    return {i["num_threads"] for i in threadpool_info() if i["user_api"] in ("blas", "openmp")}


def test_one_thread_inside_and_the_previous_limit_after():
    before = _blas_threads()
    with one_blas_thread():
        assert active()
        assert _blas_threads() == {1}
        with one_blas_thread():  # nested: a no-op, and leaving it keeps the outer limit
            assert _blas_threads() == {1}
        assert _blas_threads() == {1}
    assert not active()
    assert _blas_threads() == before


def test_a_worker_leaving_its_block_keeps_the_callers_limit():
    # robust_fit holds the limit while executor threads run their fits, each inside its own block:
    # threadpool_limits alone would restore every BLAS thread when the first worker's fit ends, and
    # the other fits (and the caller's bounds after them) would run on with the default
    before = _blas_threads()
    seen: list[set[int]] = []

    def fit():
        with one_blas_thread():
            seen.append(_blas_threads())

    with one_blas_thread():
        for _ in range(2):
            worker = threading.Thread(target=fit)
            worker.start()
            worker.join(10)
            seen.append(_blas_threads())  # after a worker's block ended
    assert seen == [{1}] * 4
    assert _blas_threads() == before


_OVERLAP = """
import threading
from threadpoolctl import threadpool_info
from minirotor._threads import one_blas_thread
def blas(): return sorted({i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"})
first_in, second_in, first_out, seen = threading.Event(), threading.Event(), threading.Event(), []
def first():  # a short fit
    with one_blas_thread():
        first_in.set()
        second_in.wait(10)
    first_out.set()
def second():  # a long fit that began while the short one ran
    first_in.wait(10)
    with one_blas_thread():
        second_in.set()
        first_out.wait(10)
        seen.append(blas())
a, b = threading.Thread(target=first), threading.Thread(target=second)
b.start(); a.start(); a.join(); b.join()
print(seen, blas())
"""


def test_overlapping_workers_keep_one_thread_until_the_last_leaves():
    # two fits in executor threads, the first ending while the second runs: threadpool_limits alone
    # restores the default when the first exits, and the second ran on with every BLAS thread.  In a
    # fresh interpreter with two BLAS threads (OpenBLAS takes limits from worker threads only before
    # the main thread has set one, see minirotor._threads)
    env = _environment("2")
    out = subprocess.run([sys.executable, "-c", _OVERLAP], env=env, capture_output=True, text=True, check=True)
    # (what the process is left with is not asserted: OpenBLAS honours the restore from a worker
    # thread only sometimes, measured 3 of 6 runs; threadpool_limits alone prints [[2]] here)
    assert out.stdout.split()[0] == "[[1]]", out.stdout + out.stderr


def test_public_entry_points_run_with_one_thread():
    from minirotor.ident.fit import fit_cost_data, fit_parameters
    from minirotor.ident.frespid import estimate_frequency_responses, spectral_database
    from minirotor.ident.pipeline import identify
    from minirotor.ident.strategy import robust_fit
    from minirotor.ident.verify import verify

    for f in (identify, estimate_frequency_responses, spectral_database, robust_fit, verify, fit_cost_data,
              fit_parameters):
        assert hasattr(f, "__wrapped__"), f"{f.__name__} does not run inside one_blas_thread"
    calls = []
    probe = single_threaded(lambda: calls.append(_blas_threads()))
    probe()
    assert calls == [{1}]


_LATE_SCIPY = """
import json, sys
from threadpoolctl import threadpool_info
from minirotor._threads import one_blas_thread
def blas(): return sorted((i["filepath"], i["num_threads"]) for i in threadpool_info() if i["user_api"] == "blas")
assert "scipy.linalg" not in sys.modules
with one_blas_thread():
    import scipy.linalg  # scipy's extension modules load inside the block
    inside = blas()
print(json.dumps({"inside": inside, "after": blas()}))
"""


def test_scipy_imported_inside_a_block_runs_with_one_thread():
    # _threads loads scipy's BLAS library at the first block instead of importing scipy.linalg (0.3 s
    # of `minirotor frequency`, which does not use it): scipy.linalg, imported later, must link to
    # that library (not a second copy with every thread) -- in a fresh interpreter, two BLAS threads
    out = subprocess.run([sys.executable, "-c", _LATE_SCIPY], env=_environment("2"), capture_output=True, text=True,
                         check=True)
    seen = json.loads(out.stdout)
    assert len(seen["inside"]) >= 2, seen  # numpy's and scipy's
    assert {n for _, n in seen["inside"]} == {1}, seen  # every BLAS library at one thread
    assert [f for f, _ in seen["after"]] == [f for f, _ in seen["inside"]], seen  # no second copy appeared
