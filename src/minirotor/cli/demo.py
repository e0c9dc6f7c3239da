"""``minirotor demo``: the whole identification pipeline on the simulated R-50 flight test.

Simulated flight test (3 sweeps per axis, pilot in the loop, 30 dB SNR) → composite, conditioned
frequency responses → DERIVID fit, from a start with every free parameter perturbed ±30 %, of every
pair with coherent data, each over its own γ² ≥ 0.6 band (:func:`fit_pairs`) → structure reduction
(each removal logged with its F-statistic) → VERIFY on doublets and 3-2-1-1s, on the outputs each
manoeuvre excites (:func:`excited_outputs`) → flying qualities of the identified model, which carries
the preset's physical data → self-contained HTML report.  Prints the identified parameters beside the
true ones and checks the seed's Table 1 angular parameters.

Measured (seed 1): 19 pairs, J_ave 0.89; the reduction tries Nv, Mu, Nr and rejects each (F = 500–1100,
limit 4); all 33 free parameters within 1.1 Cramér–Rao bounds of the truth; TIC ≤ 0.06 on every
excited output.
"""

from __future__ import annotations

import argparse
from typing import Any

from ..errors import ArgumentError

HELP = "run the whole identification pipeline on the simulated R-50 flight test and write a report"

INPUTS = ("lat", "lon", "ped", "col")
OUTPUTS = ("u", "v", "w", "p", "q", "r", "phi", "theta", "ax", "ay", "az")
FIT_OUTPUTS = ("u", "v", "p", "q", "r", "ax", "ay", "az")
"""Outputs a pair may use, as a CIFER user picks them: rates, velocities and accelerometers.  φ and θ
are left out (φ = p/s, θ = q/s: the same information weighted twice), and w too (az = s·w)."""
BAND_MIN = 0.6
"""Lowest fitted frequency [rad/s]: below it the longest windows carry a visible bias (±2 dB at 0.3)."""
MIN_OCTAVES = 1.0
"""A pair is fitted, and its output counts as excited by its input, when its longest run of coherent
points (γ² ≥ 0.6) above :data:`BAND_MIN` spans at least this many octaves."""
TABLE1 = ("tau_f", "tau_s", "Lb", "Ma", "Ab", "Ba", "Ac", "Bd", "Alat", "Alon", "Blat", "Blon", "Clon", "Dlat")
"""The angular parameters of the seed's Table 1 (R-50 column)."""
TABLE1_TOLERANCE = 0.10
"""Done-when criterion: each Table 1 parameter within 10 % of the truth ..."""
TABLE1_CR_MULTIPLE = 3.0
"""... and within 3 Cramér–Rao bounds."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``demo``."""
    parser.add_argument("--seed", type=int, default=1, help="seed of the flight test and of the start (default 1)")
    parser.add_argument("--spread", type=float, default=0.3,
                        help="relative perturbation of the start values (default 0.3 = ±30 %%)")
    parser.add_argument("--reduce", action=argparse.BooleanOptionalAction, default=True,
                        help="run the structure-reduction loop (default on)")
    parser.add_argument("--max-rise", type=float, default=None, metavar="DJ",
                        help="largest accepted rise of J_ave per removed parameter (default "
                             "minirotor.ident.reduction.J_AVE_RISE_MAX)")
    parser.add_argument("--max-f", type=float, default=None, metavar="F",
                        help="largest accepted partial F-statistic of a removal (default "
                             "minirotor.ident.reduction.F_REMOVE_MAX = 4; 0 or less switches the test off)")
    parser.add_argument("--report", metavar="DIR", default=None,
                        help="directory of the HTML report (default ./minirotor-demo)")
    parser.add_argument("--no-report", action="store_true", help="do not write the report")


def coherent_band(fr: Any, output: str, input: str) -> tuple[float, float] | None:
    """The longest run of coherent frequencies (γ² ≥ 0.6) of one pair above :data:`BAND_MIN` [rad/s].

    ``None`` when the run spans less than :data:`MIN_OCTAVES` octaves: the flight test does not excite
    ``output`` through ``input`` (e.g. u, v, p, q on the pedal: they move only through the pilot's
    cyclic corrections, which the conditioning attributes to the cyclic inputs).
    """
    import numpy as np

    from ..ident.cost import COHERENCE_MIN

    omega = np.asarray(fr.omega)
    _, g2 = fr.pair(output, input)
    idx = np.flatnonzero((np.asarray(g2) >= COHERENCE_MIN) & (omega >= BAND_MIN))
    if idx.size < 2:
        return None
    runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
    run = max(runs, key=lambda r: omega[r[-1]] / omega[r[0]])
    lo, hi = float(omega[run[0]]), float(omega[run[-1]])
    return (lo, hi) if np.log2(hi / lo) >= MIN_OCTAVES else None


def fit_pairs(fr: Any) -> dict[tuple[str, str], tuple[float, float]]:
    """The fitted pairs and their bands: every (output in :data:`FIT_OUTPUTS`, input) pair with a
    coherent band (:func:`coherent_band`), each over its own band."""
    bands = {}
    for inp in INPUTS:
        for out in FIT_OUTPUTS:
            band = coherent_band(fr, out, inp)
            if band is not None:
                bands[(out, inp)] = band
    return bands


def excited_outputs(fr: Any, axis: str) -> tuple[str, ...]:
    """Recorded outputs that a manoeuvre on ``axis`` excites: those with a coherent band to ``axis``
    in the identification data (:func:`coherent_band`).

    The others move only through the pilot's small corrections on the other axes (u, v, p, q, φ, θ,
    ax, ay in the pedal doublet: 2–6·10⁻⁴ of their size in the lateral doublet, below the resolution
    of a flight sensor).  Their TIC measures the nuisance input shifts of VERIFY, fitted to the large
    outputs, more than the model: the true model itself scores TIC ≈ 0.9 on them.
    """
    return tuple(o for o in OUTPUTS if coherent_band(fr, o, axis) is not None)


def _comparison_html(rows: list[dict[str, Any]]) -> str:
    import html

    head = "<tr><th>parameter</th><th>true</th><th>identified</th><th>error %</th><th>CR %</th><th>|error|/CR</th></tr>"
    body = "".join(
        f"<tr><td>{html.escape(r['name'])}{' (Table 1)' if r['table1'] else ''}</td><td>{r['true']:.4g}</td>"
        f"<td>{r['identified']:.4g}</td><td>{r['error_percent']:+.2f}</td><td>{r['cramer_rao_percent']:.3g}</td>"
        f"<td>{r['error_in_cr']:.2f}</td></tr>"
        for r in rows
    )
    return ("<h2>Identified against true parameters (simulated R-50)</h2>"
            f"<table><thead>{head}</thead><tbody>{body}</tbody></table>")


def _verification_html(excited: dict[str, tuple[str, ...]], bands: dict[tuple[str, str], tuple[float, float]]) -> str:
    import html

    pairs = "".join(f"<tr><td>{o}/{i}</td><td>{lo:.3g}</td><td>{hi:.3g}</td></tr>"
                    for (o, i), (lo, hi) in bands.items())
    rows = "".join(f"<tr><td>{html.escape(k)}</td><td>{', '.join(v)}</td></tr>" for k, v in excited.items())
    return ("<h2>Fitted pairs and bands</h2><p>Every pair of rates, velocities and accelerometers with a run of "
            f"coherent points (γ² ≥ 0.6) spanning ≥ {MIN_OCTAVES:g} octave above {BAND_MIN:g} rad/s, over that run "
            "[rad/s].</p><table><thead><tr><th>pair</th><th>from</th><th>to</th></tr></thead>"
            f"<tbody>{pairs}</tbody></table>"
            "<h2>Outputs each verification manoeuvre excites</h2><p>Those with coherent data to the manoeuvre's "
            "input in the sweeps; VERIFY (J_rms, TIC) is over these.</p><table><thead><tr><th>manoeuvre</th>"
            f"<th>excited outputs</th></tr></thead><tbody>{rows}</tbody></table>")


def _rise(args: argparse.Namespace) -> dict[str, float | None]:
    out: dict[str, float | None] = {} if args.max_rise is None else {"j_ave_rise_max": args.max_rise}
    if args.max_f is not None:
        out["f_remove_max"] = args.max_f if args.max_f > 0 else None
    return out


def _qualities_html(true_qualities: Any) -> str:
    import html

    if true_qualities is None:
        return ""
    return ("<h2>Flying qualities of the true model (for comparison)</h2>"
            f"<pre>{html.escape(true_qualities.summary())}</pre>")


def run(args: argparse.Namespace) -> int:
    """Run the pipeline, print the comparison, write the report."""
    import math
    import time

    import numpy as np

    from ..flight.simulate import simulate_flight_test
    from ..ident.fit import FitOptions, fit_parameters
    from ..ident.frespid import estimate_frequency_responses
    from ..ident.reduction import reduce_structure
    from ..ident.verify import verify
    from ..model import load_preset
    from ._output import Progress, check_output, print_json, table

    if not (math.isfinite(args.spread) and 0 <= args.spread < 1):
        raise ArgumentError(f"--spread {args.spread!r}: expected a relative perturbation in [0, 1), e.g. 0.3 for ±30 %")
    if args.max_f is not None and math.isnan(args.max_f):
        raise ArgumentError("--max-f nan: expected a partial F-statistic (0 or less switches the test off)")
    if args.max_rise is not None and math.isnan(args.max_rise):
        raise ArgumentError("--max-rise nan: expected a rise of J_ave per removed parameter")
    if not args.reduce and (args.max_rise is not None or args.max_f is not None):
        raise ArgumentError("--max-rise and --max-f set the structure-reduction loop, which --no-reduce switches off")
    if args.no_report and args.report is not None:
        raise ArgumentError(f"--report {args.report!r} and --no-report contradict each other; give one")
    report_dir = args.report or "minirotor-demo"
    if not args.no_report:
        check_output(report_dir, "--report", directory=True)
    progress = Progress(args.quiet or args.json)
    t0 = time.perf_counter()
    preset = load_preset("r50-hover")
    truth_model = preset.model()
    # Kr and Nrfb only act through the product Kr·Nrfb (r_fb is not measured): Kr stays fixed
    truth = preset.parameters.fix("Kr")
    records = simulate_flight_test(truth_model, seed=args.seed, verification=True)
    sweeps = [r for r in records if r.name.startswith("sweep")]
    checks = [r for r in records if not r.name.startswith("sweep")]
    progress(f"simulated flight test: {len(sweeps)} sweeps, {len(checks)} verification manoeuvres "
             f"({sum(r.duration for r in records):.0f} s of flight, {time.perf_counter() - t0:.1f} s)")
    fr = estimate_frequency_responses(sweeps, INPUTS, OUTPUTS, band=(0.3, 40.0))
    progress(f"frequency responses: {len(OUTPUTS)} outputs x {len(INPUTS)} inputs, windows "
             f"{', '.join(f'{w:.3g}' for w in fr.provenance['windows'])} s ({time.perf_counter() - t0:.1f} s)")
    rng = np.random.default_rng(args.seed)
    theta = truth.vector()
    start = truth.with_vector(theta * (1.0 + rng.uniform(-args.spread, args.spread, theta.size)),
                              source="perturbed start (demo)")
    bands = fit_pairs(fr)
    options = FitOptions(pairs=tuple(bands), bands=bands)
    fit = fit_parameters(preset.structure, fr, start, options=options, warn=False)
    progress(f"fit: {len(fit.accuracy.names)} free parameters, {len(bands)} pairs, J_ave = {fit.average_cost:.4g} "
             f"({fit.n_evaluations} evaluations, {time.perf_counter() - t0:.1f} s)")
    if args.reduce:
        fit = reduce_structure(fit, progress=progress, warn=False, **_rise(args))
        progress(f"reduced: {len(fit.accuracy.names)} free parameters, J_ave = {fit.average_cost:.4g}")
    model = fit.model
    # each manoeuvre is verified on the outputs it excites, bias and input shift estimated (CIFER
    # VERIFY); the whole VERIFY of the identified and of the true model shows the others
    excited = {r.name: excited_outputs(fr, r.metadata["axis"]) for r in checks}
    verifications = [verify(model, r, outputs=excited[r.name]) for r in checks]
    others = {}
    for r in checks:
        rest = [o for o in OUTPUTS if o in r.signals and o not in excited[r.name]]
        if rest:
            tic = dict(zip(OUTPUTS, verify(model, r, outputs=OUTPUTS).tic.tolist(), strict=True))
            tic_true = dict(zip(OUTPUTS, verify(truth_model, r, outputs=OUTPUTS).tic.tolist(), strict=True))
            others[r.name] = {o: (tic[o], tic_true[o]) for o in rest}
    worst_tic = max(float(np.max(v.tic)) for v in verifications)
    progress(f"verification: J_rms {', '.join(f'{v.j_rms:.3g}' for v in verifications)}, largest TIC of an "
             f"excited output {worst_tic:.3f} ({time.perf_counter() - t0:.1f} s)")
    # the identified model carries the start preset's physical data (T, h, k_beta, inertias, ...)
    identified = fit.to_preset(name=f"{preset.name}-identified", title=f"{preset.title}, identified",
                               physical=preset.physical)
    qualities = true_qualities = None
    try:
        from ..qualities import flying_qualities
    except ImportError:
        progress("flying qualities: minirotor.qualities is not installed; skipped")
    else:
        qualities = flying_qualities(identified, name="R-50 (identified)")
        true_qualities = flying_qualities(preset, name="R-50 (true)")

    acc = fit.accuracy
    rows = []
    for name in truth.free_names:
        est, true = fit.parameters.value(name), truth.value(name)
        if name in acc.names:
            i = acc.index(name)
            cr, cr_pct = float(acc.cramer_rao[i]), float(acc.cramer_rao_percent[i])
        else:
            cr, cr_pct = math.nan, math.nan
        rows.append({
            "name": name, "true": true, "identified": est, "table1": name in TABLE1,
            "error_percent": 100.0 * (est - true) / abs(true) if true else math.nan,
            "cramer_rao_percent": cr_pct,
            "error_in_cr": abs(est - true) / cr if cr > 0 else math.nan,
            "free": name in acc.names,
        })
    removed = {s.parameter: s for s in fit.reduction if s.accepted}
    for r in rows:
        step = removed.get(r["name"])
        r["removed_because"] = "" if step is None else step.describe()
    free_rows = [r for r in rows if r["free"]]
    worst_cr = max(free_rows, key=lambda r: r["error_in_cr"])
    table1_ok = all(
        r["free"] and abs(r["error_percent"]) <= 100 * TABLE1_TOLERANCE and r["error_in_cr"] <= TABLE1_CR_MULTIPLE
        for r in rows if r["table1"]
    )
    if not args.no_report:
        from ..report.html import write_identification_report

        path = write_identification_report(
            report_dir, fit, verifications=verifications, qualities=qualities,
            title="minirotor demo: identification of the simulated Yamaha R-50 in hover",
            extra=_comparison_html(rows) + _verification_html(excited, bands) + _qualities_html(true_qualities),
        )
        progress(f"report: {path}")
    elapsed = time.perf_counter() - t0
    if args.json:
        print_json({
            "j_ave": fit.average_cost,
            "pair_costs": dict(zip(fit.pair_labels, fit.pair_costs.tolist(), strict=True)),
            "parameters": rows,
            "table1_recovered": table1_ok,
            "reduction": [s.describe() for s in fit.reduction],
            "verification": [v.as_dict() for v in verifications],
            "excited_outputs": {k: list(v) for k, v in excited.items()},
            "unexcited_tic": {k: {o: {"identified": t[0], "true_model": t[1]} for o, t in v.items()}
                              for k, v in others.items()},
            "largest_excited_tic": worst_tic,
            "largest_error_in_cr": {"parameter": worst_cr["name"], "value": worst_cr["error_in_cr"]},
            "fitted_pairs": {f"{o}/{i}": list(b) for (o, i), b in bands.items()},
            "qualities": qualities.as_dict() if qualities is not None else None,
            "qualities_true": true_qualities.as_dict() if true_qualities is not None else None,
            "elapsed_s": elapsed,
        })
        return 0
    print(f"{preset.title}: identification from a simulated flight test (seed {args.seed})\n")
    print(table(
        ("parameter", "true", "identified", "error %", "CR %", "|err|/CR", ""),
        [(r["name"], f"{r['true']:.4g}", f"{r['identified']:.4g}", f"{r['error_percent']:+.2f}",
          f"{r['cramer_rao_percent']:.3g}" if r["free"] else "(removed, see the reduction log)",
          f"{r['error_in_cr']:.2f}" if r["free"] else "", "Table 1" if r["table1"] else "")
         for r in rows],
    ))
    print(f"\nJ_ave = {fit.average_cost:.4g} over {fit.data.n_pairs} pairs (guideline <= 50 excellent, <= 100)")
    print(f"fitted pairs, each over its own coherent band [rad/s] (γ² >= 0.6, >= {MIN_OCTAVES:g} octave above "
          f"{BAND_MIN:g}):")
    costs = dict(zip(fit.pair_labels, fit.pair_costs.tolist(), strict=True))
    labels = [f"{o}/{i} {lo:.2g}-{hi:.3g} (J {costs[f'{o}/{i}']:.2f})" for (o, i), (lo, hi) in bands.items()]
    for k in range(0, len(labels), 5):
        print("  " + ", ".join(labels[k:k + 5]))
    print(f"{len(free_rows)} free parameters: the largest error is {worst_cr['error_in_cr']:.2f} Cramér–Rao bounds "
          f"({worst_cr['name']}); {len(rows) - len(free_rows)} removed by the reduction")
    verdict = "recovered" if table1_ok else "NOT all recovered"
    print(f"Table 1 angular parameters within {100 * TABLE1_TOLERANCE:g} % and {TABLE1_CR_MULTIPLE:g} CR bounds: "
          f"{verdict}")
    for step in fit.reduction:
        print(f"  reduction: {step.describe()}")
    print("\nVerification (doublets and 3-2-1-1s, bias and input shift estimated) on the outputs each")
    print(f"manoeuvre excites: those with coherent data to its input in the sweeps (γ² >= 0.6 over >= "
          f"{MIN_OCTAVES:g} octave")
    print(f"above {BAND_MIN:g} rad/s).  The last column: the largest TIC of the other outputs (VERIFY on all "
          "outputs), of the")
    true_max = max((t[1] for rest in others.values() for t in rest.values()), default=0.0)
    print("identified and of the true model: they move only through the pilot's corrections on the other")
    print(f"axes, and the input shifts fitted to the large outputs swamp them (the true model scores up to "
          f"{true_max:.2f}).")
    lines = []
    for v in verifications:
        rest = others.get(v.name, {})
        worst = max(rest, key=lambda o: rest[o][0]) if rest else ""
        tics = ", ".join(f"{o} {t:.2f}" for o, t in zip(v.outputs, v.tic, strict=True))
        other = f"{worst} {rest[worst][0]:.2f} / {rest[worst][1]:.2f}" if rest else ""
        lines.append((v.name, f"{v.j_rms:.3g}", tics, other))
    print(table(("manoeuvre", "J_rms", "TIC per excited output", "others: max TIC (true)"), lines))
    print(f"largest TIC of an excited output: {worst_tic:.3f} (guideline <= 0.25-0.30)")
    if qualities is not None:
        print()
        print(qualities.summary())
        print()
        print(true_qualities.summary())
    print(f"\ntotal time {elapsed:.1f} s")
    return 0
