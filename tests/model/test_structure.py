"""ModelStructure: the Fig. 4 hover structure checked entry by entry, parsing, edits, sensitivities."""

import numpy as np
import pytest

from minirotor.errors import ModelError
from minirotor.model import Entry, ModelStructure, hover_structure

# Seed Fig. 4, transcribed row by row from the figure (independently of minirotor.model.hover).
# Columns: u v p q phi theta a b w r rfb c d | lat lon ped col;  M is diagonal.
STATES = ["u", "v", "p", "q", "phi", "theta", "a", "b", "w", "r", "rfb", "c", "d"]
FIG4_F = {
    "u": "Xu 0 0 0 0 -g Xa 0 0 0 0 0 0",
    "v": "0 Yv 0 0 g 0 0 Yb 0 0 0 0 0",
    "p": "Lu Lv 0 0 0 0 0 Lb Lw 0 0 0 0",
    "q": "Mu Mv 0 0 0 0 Ma 0 Mw 0 0 0 0",
    "phi": "0 0 1 0 0 0 0 0 0 0 0 0 0",
    "theta": "0 0 0 1 0 0 0 0 0 0 0 0 0",
    "a": "0 0 0 -tau_f 0 0 -1 Ab 0 0 0 Ac 0",
    "b": "0 0 -tau_f 0 0 0 Ba -1 0 0 0 0 Bd",
    "w": "0 0 0 0 0 0 Za Zb Zw Zr 0 0 0",
    "r": "0 Nv Np 0 0 0 0 0 Nw Nr Nrfb 0 0",
    "rfb": "0 0 0 0 0 0 0 0 0 Kr Krfb 0 0",
    "c": "0 0 0 -tau_s 0 0 0 0 0 0 0 -1 0",
    "d": "0 0 -tau_s 0 0 0 0 0 0 0 0 0 -1",
}
FIG4_G = {
    "u": "0 0 0 0", "v": "0 0 Yped 0", "p": "0 0 0 0", "q": "0 0 0 Mcol", "phi": "0 0 0 0",
    "theta": "0 0 0 0", "a": "Alat Alon 0 0", "b": "Blat Blon 0 0", "w": "0 0 0 Zcol",
    "r": "0 0 Nped Ncol", "rfb": "0 0 0 0", "c": "0 Clon 0 0", "d": "Dlat 0 0 0",
}
FIG4_M_DIAG = ["1", "1", "1", "1", "1", "1", "tau_f", "tau_f", "1", "1", "1", "tau_s", "tau_s"]


def _symbolic(structure, matrix, rows, cols):
    """Render the entries of one matrix as the figure's strings ('0' where empty)."""
    grid = {(r, c): "0" for r in rows for c in cols}
    for e in structure.entries:
        if e.matrix == matrix:
            assert grid[(e.row, e.col)] == "0", f"two entries at {matrix}[{e.row},{e.col}]"
            grid[(e.row, e.col)] = str(e).split(" = ")[1]
    return grid


def test_hover_structure_matches_fig4_entry_by_entry():
    s = hover_structure()
    assert s.states == tuple(STATES)
    assert s.inputs == ("lat", "lon", "ped", "col")
    f = _symbolic(s, "F", STATES, STATES)
    g = _symbolic(s, "G", STATES, s.inputs)
    for row in STATES:
        assert [f[(row, c)] for c in STATES] == FIG4_F[row].split(), f"F row {row}"
        assert [g[(row, c)] for c in s.inputs] == FIG4_G[row].split(), f"G row {row}"
    m = _symbolic(s, "M", STATES, STATES)
    for i, row in enumerate(STATES):
        expected = FIG4_M_DIAG[i]
        assert m[(row, row)] == ("0" if expected == "1" else expected)  # identity unless an entry replaces it
        assert all(m[(row, c)] == "0" for c in STATES if c != row)


def test_hover_matrices_evaluate_fig4_numbers():
    s = hover_structure()
    values = {p: 0.0 for p in s.parameter_names} | {"tau_f": 0.05, "tau_s": 0.3, "g": 9.81, "Lb": 166.0}
    mats = s.matrices(values)
    i = STATES.index
    assert np.allclose(np.diag(mats.M), [1, 1, 1, 1, 1, 1, 0.05, 0.05, 1, 1, 1, 0.3, 0.3])
    assert mats.F[i("a"), i("q")] == -0.05 and mats.F[i("c"), i("q")] == -0.3
    assert mats.F[i("u"), i("theta")] == -9.81 and mats.F[i("v"), i("phi")] == 9.81
    assert mats.F[i("p"), i("b")] == 166.0 and mats.F[i("a"), i("a")] == -1.0
    # specific force outputs: ax = u̇ + gθ, ay = v̇ − gφ, az = ẇ
    o = s.outputs.index
    assert mats.H0[o("ax"), i("theta")] == 9.81 and mats.H1[o("ax"), i("u")] == 1.0
    assert mats.H0[o("ay"), i("phi")] == -9.81 and mats.H1[o("az"), i("w")] == 1.0
    assert mats.H0[o("p"), i("p")] == 1.0  # states measure themselves


def test_sensitivity_is_the_exact_derivative_of_the_matrices(rng):
    s = hover_structure()
    values = {p: float(v) for p, v in zip(s.parameter_names, rng.normal(size=len(s.parameter_names)), strict=True)}
    for name in ("tau_f", "Lb", "g", "Blat"):
        d = s.sensitivity(name)
        bumped = dict(values)
        bumped[name] += 1.0
        for m in ("M", "F", "G", "H0", "H1"):
            diff = getattr(s.matrices(bumped), m) - getattr(s.matrices(values), m)
            assert np.allclose(diff, getattr(d, m), atol=1e-12), (name, m)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("F[a,q] = -tau_f", Entry("F", "a", "q", -1.0, "tau_f")),
        ("F[phi,p] = 1", Entry("F", "phi", "p", 1.0, None)),
        ("G[b, lat]=Blat", Entry("G", "b", "lat", 1.0, "Blat")),
        ("F[u,v] = 0.5*Xv", Entry("F", "u", "v", 0.5, "Xv")),
        ("H0[ax,theta] = -2.5e-1", Entry("H0", "ax", "theta", -0.25, None)),
    ],
)
def test_entry_parse_round_trip(text, expected):
    e = Entry.parse(text)
    assert e == expected
    assert Entry.parse(str(e)) == e


@pytest.mark.parametrize("text", ["F[a,q] -tau_f", "X[a,q] = 1", "F[a,q] = tau f", "F[a,q] = *Lb"])
def test_bad_entry_text_is_rejected_with_the_text(text):
    with pytest.raises(ModelError, match="cannot parse"):
        Entry.parse(text)


def test_unknown_names_in_entries_are_named():
    with pytest.raises(ModelError, match="row 'x'"):
        ModelStructure(("p",), ("lat",), ["F[x,p] = Lp"])
    with pytest.raises(ModelError, match="column 'ped'"):
        ModelStructure(("p",), ("lat",), ["G[p,ped] = Lped"])
    with pytest.raises(ModelError, match="output 'ay'"):
        ModelStructure(("p",), ("lat",), ["F[p,p] = Lp"], outputs=("p", "ay"))


def test_edits_remove_add_and_reduce_without_code():
    s = hover_structure()
    s2 = s.with_entries(remove=["F[p,w]"], add=["F[u,v] = Xv"])
    assert "Lw" not in s2.parameter_names and "Xv" in s2.parameter_names
    with pytest.raises(ModelError, match="no entry at F\\[p,r\\]"):
        s.with_entries(remove=["F[p,r]"])
    roll = s.reduced(states=["v", "p", "phi", "b", "d"], inputs=["lat"])
    assert roll.states == ("v", "p", "phi", "b", "d")
    assert set(roll.parameter_names) == {"Yv", "g", "Yb", "Lv", "Lb", "tau_f", "Bd", "Blat", "tau_s", "Dlat", "tau_lat"}
    assert roll.outputs == ("v", "p", "phi", "b", "d", "ay")
    assert "Lw" not in s.without_parameter("Lw").parameter_names
