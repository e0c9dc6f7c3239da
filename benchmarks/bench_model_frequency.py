"""Model frequency response: minirotor against python-control on the 13-state R-50.

500 log-spaced frequencies, all 4 inputs × 16 outputs (13 states + 3 specific forces), and the issue's
4 × 11 subset. Prints the best-of-N times and the ratio. Run: ``python benchmarks/bench_model_frequency.py``.
"""

from __future__ import annotations

import dataclasses
import os
import timeit

# Both sides single-threaded: on a shared 2-core machine BLAS threads make small-matrix timings swing.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import control  # noqa: E402
import numpy as np  # noqa: E402

from minirotor.model import load_preset  # noqa: E402

OUTPUTS_11 = ["u", "v", "w", "p", "q", "r", "phi", "theta", "ax", "ay", "az"]


def best(fn, number: int, repeat: int = 7) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def main() -> None:
    model = load_preset("r50-hover").model()
    omega = np.logspace(-1, 2, 500)
    sub = model.select(outputs=OUTPUTS_11)
    sys_full, sys_sub = model.to_control(), sub.to_control()
    ours = model.frequency_response(omega)
    ref = control.frequency_response(sys_full, omega)
    diff = np.abs(ours - ref.magnitude * np.exp(1j * ref.phase)).max(axis=-1)
    scale = np.abs(ref.magnitude).max(axis=-1)
    keep = scale > 1e-9 * scale.max()  # structurally zero pairs hold only rounding noise
    err = np.max(diff[keep] / scale[keep])
    print(f"agreement: max difference per pair relative to the pair's peak |H|: {err:.2e}")
    for label, m, s in (("4 inputs x 11 outputs", sub, sys_sub), ("4 inputs x 16 outputs", model, sys_full)):
        # a fresh copy each call, so the eigen-decomposition of A is timed too (no cache reuse)
        t_ours = best(lambda m=m: dataclasses.replace(m).frequency_response(omega), number=50)
        t_ctrl = best(lambda s=s: control.frequency_response(s, omega), number=5)
        print(f"{label}, 500 frequencies: minirotor {1e3 * t_ours:7.3f} ms   python-control {1e3 * t_ctrl:7.3f} ms"
              f"   ratio {t_ctrl / t_ours:6.1f}x")


if __name__ == "__main__":
    main()
