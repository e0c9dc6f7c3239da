"""The text summary of a design: gains, margins per axis, the coupled check, the robust worst case."""

from __future__ import annotations

import math

from .._table import Table

__all__ = ["summary_table"]


def _f(x: float, fmt: str = ".3g") -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, fmt)


def summary_table(d) -> str:  # d: ControllerDesign
    """Gains, the loop-at-a-time margins of each axis, the coupled check and the robust worst case as text."""
    c = d.controller
    verdict = "meets every constraint" if d.feasible else "DOES NOT meet its constraints"
    out = [f"[[Control design: {c.target}, loop {c.loop_rate_hz:g} Hz: {verdict}]]"]
    names = sorted({k for a in d.axes for k in c.gains[a].to_dict()})
    rows = [[k, *(_f(c.gains[a].to_dict()[k], ".4g") for a in d.axes)] for k in names]
    out.append(Table.of(["gain", *d.axes], rows, align="right").render())
    if c.target == "ardupilot-heli":
        out.append(f"ATC_INPUT_TC = {c.input_tc:.3g} s")
    rows = []
    for a, ev in d.coupled.evaluation.axes.items():
        m = ev.coupled
        rows.append([a, _f(m.gain_margin_db), _f(math.degrees(m.phase_margin)), _f(m.crossover), _f(m.disk_margin),
                     _f(m.delay_margin / d.plant.dt), _f(m.sensitivity_peak_db), _f(ev.drb),
                     _f(20 * math.log10(ev.drp)) if math.isfinite(ev.drp) else "-",
                     _f(ev.rate.crossover)])
    out.append(Table.of(["axis", "GM [dB]", "PM [deg]", "crossover [rad/s]", "disk", "delay [periods]",
                         "|S| peak [dB]", "DRB [rad/s]", "DRP [dB]", "rate-loop crossover [rad/s]"], rows,
                        align="right", title="loop broken at each actuator, every loop closed").render())
    cc = d.coupled
    out.append(f"coupled closed loop: {'stable' if cc.stable else 'UNSTABLE'} (largest |z| = "
               f"{cc.evaluation.spectral_radius:.6f}); simultaneous disk margin {cc.simultaneous_disk_margin:.3g} "
               f"at {cc.simultaneous_disk_frequency:.3g} rad/s")
    for k, v in cc.cross_coupling.items():
        out.append(f"  {k}: {v:.3g}")
    if d.robust is not None:
        r = d.robust
        rows = [[a, _f(r.worst[a]["gain_margin_db"]), _f(r.percentile5[a]["gain_margin_db"]),
                 _f(r.worst[a]["phase_margin_deg"]), _f(r.percentile5[a]["phase_margin_deg"]),
                 _f(r.worst[a]["disk_margin"]), _f(r.percentile5[a]["disk_margin"])] for a in r.worst]
        out.append(Table.of(["axis", "GM worst", "GM 5 %", "PM worst", "PM 5 %", "disk worst", "disk 5 %"], rows,
                            align="right", title=f"robust: {r.draws} draws (seed {r.seed}), {r.unstable} unstable"
                            ).render())
    for k, v in {**d.nominal_violations, **d.robust_violations}.items():
        out.append(f"binds: {k} short by {v:.3g}")
    out += [f"note: {n}" for n in d.notes]
    return "\n".join(out)
