"""One BLAS thread for every job whose result is printed: the same answer on every machine, and speed
that does not depend on the machine being idle.

Why (measured on the shared 2-core machine, 2026-12-22, OpenBLAS 0.3.31 pthreads):

* **the answer**: the guide's roll-only fit of the real TradHeli chirp lies on a ridge (no finite
  Cramér–Rao bound); it took 1454 evaluations to L_b = 29.871 with one BLAS thread and 1445 to
  29.846 with two, because a multi-threaded matrix product splits its sums differently, and the
  fit limited its threads only inside ``least_squares`` (the spectra, the starts and the bounds
  around it ran with the default);
* **the speed**: the kernels multiply small matrices (13 × 13 systems, spectra of 15 channels):
  a second thread only synchronises, and on a busy core it waits for its time slice.  ``minirotor
  frequency`` on four 120 s sweeps took 7.6 s with two threads against 2.5 s with one; ``identify``
  21 s against 4.1 s (issue 18).

:func:`one_blas_thread` limits every BLAS (and OpenMP) thread pool of the process to one thread for
the duration of a block (numpy's and scipy's OpenBLAS are two libraries: the first block loads
scipy's, so that both are there when the limit is set, and later ``import scipy.linalg`` uses that
very library; without importing ``scipy.linalg``, 0.3 s of a 1.5 s ``minirotor frequency``, which
does not use it) and restores the previous limits
when the last nested block exits, so that threads of an executor entering and leaving their own fits
do not restore the default while another still runs.  Enter it in the thread that hands work to an
executor (as :func:`~minirotor.ident.strategy.robust_fit` does): OpenBLAS 0.3.31 ignores a new limit
set from a worker thread once the main thread has set and restored one (measured).
:func:`single_threaded` applies it to a whole function: every public entry point whose result is
printed (``identify``, ``estimate_frequency_responses``, ``robust_fit``, ``verify``, the simulations,
``LinearModel.simulate`` and ``frequency_response``, and each verb of the command line) runs inside it.
"""

from __future__ import annotations

import ctypes
import functools
import importlib.util
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

import numpy  # noqa: F401 - numpy's own BLAS, there when the first block sets the limit
from threadpoolctl import ThreadpoolController

__all__ = ["one_blas_thread", "single_threaded", "active"]

F = TypeVar("F", bound=Callable[..., Any])

_lock = threading.Lock()
_depth = 0
_limits: Any = None  # the limiter of the outermost block (it restores on exit)
_controller: ThreadpoolController | None = None  # the thread pools of the process, found once (3 ms a scan)


@contextmanager
def one_blas_thread() -> Iterator[None]:
    """Limit the BLAS and OpenMP thread pools to one thread inside the block; nested blocks are free.

    The limit is process-wide (it is the libraries' own setting); the previous limits come back when
    the outermost block exits, whichever thread exits last.
    """
    global _depth, _limits, _controller
    with _lock:
        if _depth == 0:
            if _controller is None:
                _load_scipy_blas()
                _controller = ThreadpoolController()
            _limits = _controller.limit(limits=1)
        _depth += 1
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0:
                limits, _limits = _limits, None
                limits.restore_original_limits()


def _load_scipy_blas() -> None:
    """Load scipy's OpenBLAS library (the one its wheels ship) unless scipy.linalg has loaded it.

    The dynamic loader keeps one copy of a library: scipy's extension modules, imported later, link
    to this one, so the limit set now holds for them.  Any other layout (a conda scipy on a system
    BLAS, a library that does not load) imports ``scipy.linalg`` instead.
    """
    if "scipy.linalg" in sys.modules:
        return
    spec = importlib.util.find_spec("scipy")
    for folder in (spec.submodule_search_locations or []) if spec is not None else []:
        root = Path(folder)
        for library in sorted([*root.parent.glob("scipy.libs/libscipy_openblas*"),
                               *root.glob(".dylibs/libscipy_openblas*")]):
            try:
                ctypes.CDLL(str(library))
                return
            except OSError:
                continue
    import scipy.linalg  # noqa: F401 - loads scipy's own BLAS, so that the limit reaches it too


def active() -> bool:
    """True inside a :func:`one_blas_thread` block (of any thread)."""
    return _depth > 0


def single_threaded(function: F) -> F:
    """Run ``function`` inside :func:`one_blas_thread` (docstring and signature kept)."""
    @functools.wraps(function)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        with one_blas_thread():
            return function(*args, **kwargs)

    return wrapper  # type: ignore[return-value]
