"""Flying-qualities computations: minirotor against python-control on the 13-state R-50.

* Residualisation of the flapping states a, b, c, d: ``minirotor.qualities.residualize`` against
  ``control.modred(..., method="matchdc")`` (the same singular perturbation; results agree exactly).
* ADS-33 bandwidth and phase delay of p/δ_lat on 3000 frequencies: ``frequency_metrics`` (response,
  unwrapping, crossings) against python-control's ``frequency_response`` alone (the response evaluation
  that any bandwidth calculation needs first).

Prints best-of-N times and ratios. Run: ``python benchmarks/bench_qualities.py``.
"""

from __future__ import annotations

import timeit
import warnings

import control
import numpy as np

from minirotor.model import load_preset
from minirotor.qualities import DEFAULT_OMEGA, frequency_metrics, residualize


def best(fn, number: int, repeat: int = 7) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def main() -> None:
    model = load_preset("r50-hover").model()
    sys = control.ss(model.A, model.B, model.C, model.D)
    elim = [model.states.index(s) for s in "abcd"]
    warnings.simplefilter("ignore", UserWarning)  # modred warns that the hover model is unstable
    ref = control.modred(sys, elim, method="matchdc")
    ours = residualize(model)
    err = max(np.abs(a - b).max() for a, b in ((ours.A, ref.A), (ours.B, ref.B), (ours.C, ref.C)))
    print(f"residualisation agreement with control.modred(matchdc): max |difference| {err:.1e}")
    t_ours = best(lambda: residualize(model), number=200)
    t_ctrl = best(lambda: control.modred(sys, elim, method="matchdc"), number=20)
    print(f"residualise a,b,c,d: minirotor {1e3 * t_ours:7.3f} ms   python-control {1e3 * t_ctrl:7.3f} ms"
          f"   ratio {t_ctrl / t_ours:5.1f}x")
    siso = control.ss(model.A, model.B[:, [0]], model.C[[2]], model.D[[2]][:, [0]])
    t_ours = best(lambda: frequency_metrics(model, "p", "lat"), number=20)
    t_ctrl = best(lambda: control.frequency_response(siso, DEFAULT_OMEGA), number=5)
    print(f"p/lat bandwidth, 3000 frequencies: minirotor (all metrics) {1e3 * t_ours:7.3f} ms   "
          f"python-control (response only) {1e3 * t_ctrl:7.3f} ms   ratio {t_ctrl / t_ours:5.1f}x")


if __name__ == "__main__":
    main()
