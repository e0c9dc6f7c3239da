"""The demonstration identification: the simulated R-50 flight test through :func:`~minirotor.ident.pipeline.identify`.

:func:`run_demo` flies the project's simulated R-50 flight test (3 sweeps per axis, pilot in the
loop, 30 dB SNR, doublets and 3-2-1-1s), starts from the truth with every free parameter perturbed
by ±``spread``, runs the default pipeline (selection, free delays, DERIVID, reduction, VERIFY on the
outputs each manoeuvre excites) and compares every identified parameter with the truth.  The
``minirotor demo`` verb prints :meth:`DemoResult.summary` and writes the report; nothing of the
identification lives in the command line.

Measured (seed 1): 19 pairs, J_ave 0.614; all 33 free derivatives within 1.03 Cramér–Rao bounds of
the truth (the largest: B_d); the four freed delays (true 0) removed by the reduction; TIC ≤ 0.04 on
every excited output (README).  Before the library's selection and free delays: J_ave 0.888, 1.02
bounds (L_b), TIC ≤ 0.042.
"""

from __future__ import annotations

import html
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import IdentificationError
from ..flight.simulate import simulate_flight_test
from ..model import load_preset
from .accuracy import format_percent
from .pipeline import IdentificationResult, PipelineOptions, identify
from .results import Report, Section
from .verify import verify

if TYPE_CHECKING:
    from ..model import ParameterSet, Preset

__all__ = ["TABLE1", "TABLE1_TOLERANCE", "TABLE1_CR_MULTIPLE", "DemoResult", "run_demo", "compare_to_truth"]

TABLE1 = ("tau_f", "tau_s", "Lb", "Ma", "Ab", "Ba", "Ac", "Bd", "Alat", "Alon", "Blat", "Blon", "Clon", "Dlat")
"""The angular parameters of the seed's Table 1 (R-50 column)."""
TABLE1_TOLERANCE = 0.10
"""Done-when criterion: each Table 1 parameter within 10 % of the truth ..."""
TABLE1_CR_MULTIPLE = 3.0
"""... and within 3 Cramér–Rao bounds."""


def compare_to_truth(result: IdentificationResult, truth: ParameterSet) -> list[dict[str, Any]]:
    """One row per free parameter of ``truth``: true, identified, error %, CR %, |error|/CR, |error| over
    the calibrated bound (:attr:`~minirotor.ident.accuracy.Accuracy.calibrated_cramer_rao`), removal."""
    fit = result.fit
    acc = fit.accuracy
    removed = {s.parameter: s.describe() for s in fit.reduction if s.accepted}
    rows: list[dict[str, Any]] = []
    for name in truth.free_names:
        est, true = fit.parameters.value(name), truth.value(name)
        free = name in acc.names
        cr = float(acc.cramer_rao[acc.index(name)]) if free else math.nan
        cr_cal = float(acc.calibrated_cramer_rao[acc.index(name)]) if free else math.nan
        rows.append({
            "name": name, "true": true, "identified": est, "table1": name in TABLE1,
            "error_percent": 100.0 * (est - true) / abs(true) if true else math.nan,
            "cramer_rao_percent": float(acc.cramer_rao_percent[acc.index(name)]) if free else math.nan,
            "error_in_cr": abs(est - true) / cr if cr > 0 else math.nan,
            "error_in_calibrated_cr": abs(est - true) / cr_cal if cr_cal > 0 else math.nan,
            "free": free, "removed_because": removed.get(name, ""),
        })
    return rows


@dataclass(frozen=True, slots=True)
class DemoResult:
    """The demo's identification, its comparison with the truth, and the true model's VERIFY."""

    preset: Preset
    truth: ParameterSet
    result: IdentificationResult
    rows: list[dict[str, Any]]
    excited: dict[str, tuple[str, ...]]
    others: dict[str, dict[str, tuple[float, float]]] = field(default_factory=dict)
    seed: int = 1

    @property
    def table1_recovered(self) -> bool:
        """Every Table 1 parameter free, within 10 % and 3 CR bounds of the truth."""
        return all(r["free"] and abs(r["error_percent"]) <= 100 * TABLE1_TOLERANCE
                   and r["error_in_cr"] <= TABLE1_CR_MULTIPLE for r in self.rows if r["table1"])

    @property
    def worst(self) -> dict[str, Any]:
        """The free parameter farthest from the truth in CR bounds."""
        return max((r for r in self.rows if r["free"]), key=lambda r: r["error_in_cr"])

    @property
    def largest_excited_tic(self) -> float:
        return max(float(np.max(v.tic)) for v in self.result.verifications)

    def to_dict(self) -> dict[str, object]:
        fit = self.result.fit
        return {
            **{k: v for k, v in self.result.to_dict().items() if k not in ("parameters", "fixed")},
            "pair_costs": dict(zip(fit.pair_labels, fit.pair_costs.tolist(), strict=True)),
            "parameters": self.rows,
            "table1_recovered": self.table1_recovered,
            "excited_outputs": {k: list(v) for k, v in self.excited.items()},
            "unexcited_tic": {k: {o: {"identified": t[0], "true_model": t[1]} for o, t in v.items()}
                              for k, v in self.others.items()},
            "largest_excited_tic": self.largest_excited_tic,
            "largest_error_in_cr": {"parameter": self.worst["name"], "value": self.worst["error_in_cr"]},
            "fitted_pairs": {f"{o}/{i}": list(b) for (o, i), b in self.result.selection.bands.items()},
        }

    def summary(self, format: str = "text") -> str:
        """:meth:`report` as ``"text"`` (default), ``"markdown"`` or ``"html"``, like every ``summary()``."""
        return self.report().render(format)

    def report(self) -> Report:
        """The demo's report: verdict, identified against true, pairs, reduction, verification."""
        res, fit = self.result, self.result.fit
        verdict = Section("Verdict", lines=res.verdict_lines())
        compare = Section(
            f"{self.preset.title}: identified against true (simulated flight test, seed {self.seed})",
            header=("parameter", "true", "identified", "error %", "CR %", "|err|/CR", "|err|/CRcal", ""),
            rows=tuple((str(r["name"]), f"{r['true']:.4g}", f"{r['identified']:.4g}", f"{r['error_percent']:+.2f}",
                        format_percent(r["cramer_rao_percent"]) if r["free"] else "(removed, see the reduction)",
                        f"{r['error_in_cr']:.2f}" if r["free"] else "",
                        f"{r['error_in_calibrated_cr']:.2f}" if r["free"] else "", "Table 1" if r["table1"] else "")
                       for r in self.rows))
        costs = dict(zip(fit.pair_labels, fit.pair_costs.tolist(), strict=True))
        labels = [f"{o}/{i} {lo:.2g}-{hi:.3g} (J {costs[f'{o}/{i}']:.2f})"
                  for (o, i), (lo, hi) in res.selection.bands.items()]
        free = [r for r in self.rows if r["free"]]
        w = self.worst
        found = "recovered" if self.table1_recovered else "NOT all recovered"
        result = Section("Result", lines=(
            f"J_ave = {fit.average_cost:.4g} over {fit.data.n_pairs} pairs (guideline <= 50 excellent, <= 100)",
            f"{len(free)} free parameters: the largest error is {w['error_in_cr']:.2f} Cramér–Rao bounds "
            f"({w['name']}); {len(self.rows) - len(free)} removed by the reduction",
            f"Table 1 angular parameters within {100 * TABLE1_TOLERANCE:g} % and {TABLE1_CR_MULTIPLE:g} CR "
            f"bounds: {found}",
            f"fitted pairs, each over its own coherent band [rad/s] (γ² >= 0.6, >= 1 octave, lowest trusted "
            f"frequency {res.omega_min_rule}):",
            *("  " + ", ".join(labels[k:k + 4]) for k in range(0, len(labels), 4)),
            *(f"reduction: {s.describe()}" for s in fit.reduction),
            *(f"freed delay {n}" for n in res.freed_delays),
        ))
        true_max = max((t[1] for rest in self.others.values() for t in rest.values()), default=0.0)
        lines = []
        for v in res.verifications:
            rest = self.others.get(v.name, {})
            worst = max(rest, key=lambda o: rest[o][0]) if rest else ""
            other = f"{worst} {rest[worst][0]:.2f} / {rest[worst][1]:.2f}" if rest else ""
            lines.append((v.name, f"{v.j_rms:.3g}",
                          ", ".join(f"{o} {t:.2f}" for o, t in zip(v.outputs, v.tic, strict=True)), other))
        check = Section(
            "Verification (doublets, 3-2-1-1s; bias and input shift estimated)",
            lines=("on the outputs each manoeuvre excites (coherent to its input in the sweeps); last column: "
                   "the largest TIC of the other outputs, identified / true model (they move only through the "
                   f"pilot's corrections; the true model scores up to {true_max:.2f} there)",
                   f"largest TIC of an excited output: {self.largest_excited_tic:.3f} (guideline <= 0.25-0.30)"),
            header=("manoeuvre", "J_rms", "TIC per excited output", "others: max TIC (true)"), rows=tuple(lines))
        return Report("minirotor demo", (verdict, compare, result, check))

    def report_html(self) -> str:
        """HTML fragment: the verdict, identified against true parameters, the excited outputs."""
        e = html.escape
        head = ("<tr><th>parameter</th><th>true</th><th>identified</th><th>error %</th><th>CR %</th>"
                "<th>|error|/CR</th><th>|error|/CRcal</th></tr>")
        body = "".join(
            f"<tr><td>{e(str(r['name']))}{' (Table 1)' if r['table1'] else ''}</td><td>{r['true']:.4g}</td>"
            f"<td>{r['identified']:.4g}</td><td>{r['error_percent']:+.2f}</td><td>{format_percent(r['cramer_rao_percent'])}</td>"
            f"<td>{r['error_in_cr']:.2f}</td><td>{r['error_in_calibrated_cr']:.2f}</td></tr>" for r in self.rows)
        rows = "".join(f"<tr><td>{e(k)}</td><td>{', '.join(v)}</td></tr>" for k, v in self.excited.items())
        return (self.result.report_html()
                + "<h2>Identified against true parameters (simulated R-50)</h2>"
                f"<table><thead>{head}</thead><tbody>{body}</tbody></table>"
                "<h2>Outputs each verification manoeuvre excites</h2><p>Those with coherent data to the "
                "manoeuvre's input in the sweeps; VERIFY (J_rms, TIC) is over these.</p><table><thead><tr>"
                f"<th>manoeuvre</th><th>excited outputs</th></tr></thead><tbody>{rows}</tbody></table>")


def run_demo(*, seed: int = 1, spread: float = 0.3, options: PipelineOptions | None = None,
             progress: Callable[[str], None] | None = None) -> DemoResult:
    """Simulate the R-50 flight test, identify it from a ±``spread`` start, compare with the truth."""

    if not (math.isfinite(spread) and 0 <= spread < 1):
        raise IdentificationError(f"spread={spread!r}: expected a relative perturbation in [0, 1), e.g. 0.3")
    say = progress or (lambda _m: None)
    preset = load_preset("r50-hover")
    truth_model = preset.model()
    truth = preset.parameters.fix("Kr")  # only Kr·Nrfb acts (r_fb is not measured): Kr stays fixed
    records = simulate_flight_test(truth_model, seed=seed, verification=True)
    sweeps = [r for r in records if r.name.startswith("sweep")]
    checks = [r for r in records if not r.name.startswith("sweep")]
    say(f"simulated flight test: {len(sweeps)} sweeps, {len(checks)} verification manoeuvres "
        f"({sum(r.duration for r in records):.0f} s of flight)")
    rng = np.random.default_rng(seed)
    theta = truth.vector()
    start = truth.with_vector(theta * (1.0 + rng.uniform(-spread, spread, theta.size)),
                              source="perturbed start (demo)")
    result = identify(sweeps, preset.structure, start, options=options, verification=checks, progress=progress)
    # the outputs a manoeuvre does not excite: VERIFY of the identified and of the true model on them
    excited = {v.name: tuple(v.outputs) for v in result.verifications}
    others: dict[str, dict[str, tuple[float, float]]] = {}
    outs = [o for o in truth_model.outputs if o in checks[0].signals]
    for r in checks:
        rest = [o for o in outs if o not in excited[r.name]]
        if rest:
            tic = dict(zip(outs, verify(result.fit.model, r, outputs=outs).tic.tolist(), strict=True))
            tic_true = dict(zip(outs, verify(truth_model, r, outputs=outs).tic.tolist(), strict=True))
            others[r.name] = {o: (tic[o], tic_true[o]) for o in rest}
    say(f"verification: largest TIC of an excited output "
        f"{max(float(np.max(v.tic)) for v in result.verifications):.3f}")
    return DemoResult(preset, truth, result, compare_to_truth(result, truth), excited, others, seed)
