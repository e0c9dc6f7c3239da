"""``minirotor model NAME|FILE``: a preset's matrices with labels and its modes."""

from __future__ import annotations

import argparse

HELP = "show a model: parameters, M F G A B matrices with labels, and its modes"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", help="built-in preset name (r50-hover, xcell-hover) or a preset TOML file")
    parser.add_argument("--matrices", action="store_true", help="also print M, F, G (A and B are always shown)")


def _matrix_text(name: str, mat, rows, cols) -> str:
    width = max(8, *(len(c) + 1 for c in cols))
    head = f"{name:>6} " + "".join(f"{c:>{width}}" for c in cols)
    lines = [head]
    for r, row in zip(rows, mat, strict=True):
        lines.append(f"{r:>6} " + "".join(f"{v:>{width}.4g}" if v != 0 else f"{'.':>{width}}" for v in row))
    return "\n".join(lines)


INTEGRATOR_NOTE = "integrator: λ = 0, neither decays nor diverges; ζ and T are undefined"


def modes_rows(model):
    """Rows of the modes table: eigenvalue, frequency, damping, time constant, dominant states.

    An integrator (λ = 0) shows "integrator" for ζ and "—" for T (both None in the Mode and in JSON).
    """
    rows = []
    for m in model.modes():
        eig = f"{m.eigenvalue.real:.4g} ± {m.eigenvalue.imag:.4g}j" if m.is_oscillatory else f"{m.eigenvalue.real:.4g}"
        damping, tc = ("integrator", "—") if m.is_integrator else (m.damping, m.time_constant)
        rows.append((eig, m.frequency, damping, tc, " ".join(m.dominant_states[:3])))
    return rows


def run(args: argparse.Namespace) -> int:
    from ._output import print_json, table
    from ._records import load_start

    preset = load_start(args.model)
    model = preset.model()
    mats = model.matrices
    assert mats is not None  # a preset's model is built from its structure, so it keeps M, F, G
    if args.json:
        print_json({
            "name": preset.name, "title": preset.title,
            "states": model.states, "inputs": model.inputs, "outputs": model.outputs,
            "delays_s": dict(zip(model.inputs, model.delays, strict=True)),
            "parameters": {k: {"value": p.value, "unit": p.unit, "free": p.is_free, "source": p.source}
                           for k, p in preset.parameters.items()},
            "M": mats.M, "F": mats.F, "G": mats.G, "A": model.A, "B": model.B, "C": model.C, "D": model.D,
            "modes": [m.to_dict() for m in model.modes()],
        })
        return 0
    print(f"{preset.title or preset.name}  ({len(model.states)} states, {len(model.inputs)} inputs, "
          f"{len(preset.parameters.free_names)} free parameters)\n")
    print(table(["parameter", "value", "unit", "free", "source"],
                [(k, p.value, p.unit, "yes" if p.is_free else "no", p.source) for k, p in preset.parameters.items()]))
    shown = []
    if args.matrices:
        shown = [("M", mats.M, model.states), ("F", mats.F, model.states), ("G", mats.G, model.inputs)]
    shown += [("A", model.A, model.states), ("B", model.B, model.inputs)]
    for name, mat, cols in shown:
        print()
        print(_matrix_text(name, mat, model.states, cols))
    print("\nModes of A (SI; time constant −1/Re λ, negative when unstable)")
    modes = modes_rows(model)
    print(table(["eigenvalue [1/s]", "ω_n [rad/s]", "ζ", "T [s]", "dominant states"], modes))
    if any(row[2] == "integrator" for row in modes):
        print(INTEGRATOR_NOTE)
    return 0
