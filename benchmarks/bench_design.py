"""``minirotor design`` on an identified 13-state model with 256 robust draws, as a user runs it, and the peer.

Setup (not timed): a simulated R-50 flight test identified by ``minirotor.identify`` (the README's
demo chain), written as ``ident.toml`` with its calibrated covariance ``cov.json``.  Timed:

1. ``minirotor design ident.toml --target ardupilot-heli --mixer-gain 5 --covariance cov.json -o DIR``
   through the command line's ``main`` (the design of three axes, the coupled check, 256 draws), and the
   same command from a shell (a new interpreter: its start and imports counted);
2. the robust step alone (``robust_margins``: 256 draws, every loop closed, loop-at-a-time margins);
3. the peer: the same 256 models' roll rate-loop margins by python-control in a loop (``c2d`` with
   zero-order hold times the controller's ``to_control()``, evaluated as an FRD on the same 400
   frequencies, ``stability_margins`` and ``disk_margins``), beside minirotor's ``loop_margins`` on the
   same loops.  python-control's polynomial method is not used: on these 19th-order discrete loops it
   finds dozens of spurious crossings (its own warning of numerical inaccuracy); its FRD method
   interpolates between the grid points, so the two agree to the grid's resolution, not to 1e-6.

Run: ``python benchmarks/bench_design.py [DRAWS]`` (default 256).  Timings on a shared machine vary; the README quotes an
idle run.
"""

from __future__ import annotations

import math
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

import minirotor as mr
from minirotor.cli import main
from minirotor.control import ParameterCovariance, design_controller, robust_margins
from minirotor.control.discrete import biquad_lowpass
from minirotor.control.loops import Block, siso_loop
from minirotor.control.margins import loop_margins
from minirotor.control.plant import sampled_plant
from minirotor.control.robust import _draws


def main_bench() -> None:
    import control

    preset = mr.load_preset("r50-hover")
    records = mr.simulate_flight_test(preset.model(), seed=1)
    fit = mr.identify(records, preset.structure, preset.parameters.fix("Kr")).fit
    cov = ParameterCovariance.from_accuracy(fit.accuracy)
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        fit.to_toml(d / "ident.toml")
        cov.to_json(d / "cov.json")
        t = time.perf_counter()
        import contextlib
        import io

        with contextlib.redirect_stdout(io.StringIO()):  # the summary it prints is not the benchmark's
            code = main(["design", str(d / "ident.toml"), "--target", "ardupilot-heli", "--mixer-gain", "5",
                         "--covariance", str(d / "cov.json"), "-o", str(d / "out"), "--quiet"])
        t_cli = time.perf_counter() - t
        assert code == 0
        # the same from a shell: a new interpreter, its imports included
        import subprocess
        import sys

        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "minirotor", "design", str(d / "ident.toml"), "--target", "ardupilot-heli",
                        "--mixer-gain", "5", "--covariance", str(d / "cov.json"), "-o", str(d / "out2"), "--quiet"],
                       check=True, stdout=subprocess.DEVNULL)
        t_shell = time.perf_counter() - t
    design = design_controller(fit.model, target="ardupilot-heli", mixer_gain=5.0)
    t = time.perf_counter()
    r = robust_margins(fit.structure, fit.parameters, cov, design.controller, mixer_gain=5.0, spec=design.spec)
    t_robust = time.perf_counter() - t
    # the peer: roll rate-loop margins of the same 256 models, python-control against minirotor
    samples, _ = _draws(cov, fit.parameters, DRAWS, 0)
    g = design.controller.gains["roll"]
    dt = design.plant.dt
    ctrl = g.feedback(dt) * biquad_lowpass(design.controller.gyro_filter_hz, dt)
    ctrl_c = ctrl.to_control()
    w = np.geomspace(0.05, 0.999 * math.pi / dt, 400)
    ours_t = peer_t = 0.0
    worst = 0.0
    for row in samples:
        model = mr.LinearModel.from_parameters(fit.structure, fit.parameters.with_values(**dict(zip(cov.names, row))))
        sub = model.select(["p"], ["lat"])
        sub = mr.LinearModel(sub.A, sub.B * 5.0, sub.C, sub.D * 5.0, sub.states, sub.inputs, sub.outputs, (0.0,))
        t = time.perf_counter()
        plant = sampled_plant(sub, 1 / dt, mixer_gain=1.0)
        m = loop_margins(siso_loop(plant, [Block("lat", "p", -ctrl)], "lat"), w)
        ours_t += time.perf_counter() - t
        t = time.perf_counter()
        L = control.c2d(control.ss(sub.A, sub.B, sub.C, sub.D), dt, "zoh") * ctrl_c
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            gm, pm, *_ = control.stability_margins(control.frd(L, w))
            control.disk_margins(L, w)
        peer_t += time.perf_counter() - t
        if math.isfinite(pm) and math.isfinite(m.phase_margin):
            worst = max(worst, abs(math.degrees(m.phase_margin) - pm))
    print(f"minirotor design (CLI, 3 axes, coupled check, 256 draws): {t_cli:.2f} s in process, {t_shell:.2f} s from "
          "a shell (interpreter start and imports included)")
    print(f"  robust step alone (256 draws, every loop closed): {t_robust:.2f} s; worst roll PM "
          f"{r.worst['roll']['phase_margin_deg']:.1f} deg")
    print(f"roll rate-loop margins of {DRAWS} draws: minirotor {ours_t:.2f} s, python-control {peer_t:.2f} s; "
          f"largest phase-margin difference {worst:.2e} deg")


DRAWS = 256

if __name__ == "__main__":
    import sys

    if len(sys.argv) > 1:
        DRAWS = int(sys.argv[1])
    main_bench()
