"""Flying qualities from the model's own matrices (issue 18 item 1), the instability named (item 2),
and one rate sensitivity in table and plot (issue 21).

Seed Tables 3 and 7 are closed forms of the Fig. 4 symbols (Eqs. 13-16).  ``flying_qualities`` now
reads them from A and B (the axis cut to its rate, rotor and bar states, rotor and bar
residualised), so every structure gets what its own equations have; the closed forms stay as the
cross-check on Fig. 4.  Tolerances: rel 1e-12 where two computations of the same algebra meet (the
residualisation is two 2x2 solves), the seed's printed digits where the seed is the reference.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from minirotor.cli import main
from minirotor.errors import ParameterError
from minirotor.model import LinearModel, ModelStructure, Preset, load_preset
from minirotor.model.parameters import Parameter, ParameterSet
from minirotor.qualities import (
    DEFAULT_OMEGA,
    axis_qualities,
    compare_qualities,
    flying_qualities,
    frequency_metrics,
    model_phase,
    quasi_steady_model,
    residualize,
)
from minirotor.qualities.bandwidth import bandwidth, unwrapped_phase

REL = 1e-12  # the same algebra computed twice: rounding only


def _closed_form(values: dict[str, float], axis: str, *, bar: bool):
    spring, gain, cyclic, bar_cyclic = {"roll": ("Lb", "Bd", "Blat", "Dlat"),
                                        "pitch": ("Ma", "Ac", "Alon", "Clon")}[axis]
    if not bar:
        return axis_qualities(values[spring], values["tau_f"], values[cyclic], axis=axis)
    return axis_qualities(values[spring], values["tau_f"], values[cyclic], bar_gain=values[gain],
                          tau_s=values["tau_s"], bar_cyclic=values[bar_cyclic], axis=axis)


@pytest.mark.parametrize("name", ["r50-hover", "xcell-hover"])
def test_fig4_presets_from_matrices_equal_the_seed_closed_forms(name):
    # the 13-state Fig. 4 model, couplings and all, gives Eqs. 13-16 exactly: the seed's cut drops
    # the off-axis terms (A_b, B_a, L_u, L_v, ...), which is what the axis subsystem does
    preset = load_preset(name)
    fq = flying_qualities(preset)
    values = preset.parameters.values()
    for axis in ("roll", "pitch"):
        for bar in (True, False):
            got, want = fq.axis(axis, stabilizer=bar), _closed_form(values, axis, bar=bar)
            for metric in ("damping", "control_sensitivity", "rate_sensitivity", "time_constant"):
                assert got.metric(metric) == pytest.approx(want.metric(metric), rel=REL), (axis, bar, metric)
            assert not got.absent
    assert fq.tau_ratio == pytest.approx(values["tau_s"] / values["tau_f"], rel=REL)  # from -1/A[x,x]


def test_table7_printed_digits_from_the_matrices():
    # seed Table 7, roll: R-50 and X-Cell with and without the bar, as printed (2-3 figures)
    r50, xcell = flying_qualities(load_preset("r50-hover")), flying_qualities(load_preset("xcell-hover"))
    printed = {"damping": (-48, -98, -7.6, -17), "control_sensitivity": (27.5, 175, 11.5, 134),
               "rate_sensitivity": (0.58, 1.8, 1.5, 8.1), "time_constant": (0.021, 0.010, 0.13, 0.06)}
    for metric, (a, b, a_bare, b_bare) in printed.items():
        for fq, bar, seed in ((r50, True, a), (xcell, True, b), (r50, False, a_bare), (xcell, False, b_bare)):
            value = fq.axis("roll", stabilizer=bar).metric(metric)
            digits = len(str(abs(seed)).replace(".", "").lstrip("0"))
            # 11.6 from Table 1 against 11.5 printed: the seed rounds L_b B_lat = 11.62 down (one unit)
            tol = 0.1 if (metric, bar, seed) == ("control_sensitivity", False, 11.5) else 0.0
            assert float(f"{value:.{digits}g}") == pytest.approx(seed, abs=tol + 1e-12), (metric, bar, value)


def _r50_roll_cut() -> Preset:
    r50 = load_preset("r50-hover")  # seed Fig. 4 cut by keep_states to the lateral axis
    structure = r50.structure.reduced(states=["v", "p", "phi", "b", "d"], inputs=["lat"])
    used = set(structure.parameter_names)
    return Preset("r50-roll-cut", "R-50 roll cut", structure,
                  ParameterSet([q for k, q in r50.parameters.items() if k in used]), r50.physical)


def test_roll_only_keep_states_cut_equals_python_control_residualisation():
    # independent computation: python-control's modred(..., method="matchdc") residualises b and d of
    # the (p, b, d) subsystem of the cut's own A and B; the result is the first-order Eq. 12
    control = pytest.importorskip("control")
    preset = _r50_roll_cut()
    model = preset.model()
    idx = [model.states.index(s) for s in ("p", "b", "d")]
    sub = control.ss(model.A[np.ix_(idx, idx)], model.B[idx][:, [0]], [[1.0, 0.0, 0.0]], [[0.0]])
    red = control.modred(sub, [1, 2], method="matchdc")
    fq = flying_qualities(preset)
    assert fq.axes == ("roll",) and "no q state" in fq.missing["pitch"]
    assert fq.roll.damping == pytest.approx(red.A[0, 0], rel=REL)
    assert fq.roll.control_sensitivity == pytest.approx(red.B[0, 0], rel=REL)
    assert fq.roll.rate_sensitivity == pytest.approx(control.dcgain(red), rel=REL)
    assert fq.roll.time_constant == pytest.approx(-1.0 / red.poles()[0].real, rel=REL)
    bare = control.modred(control.ss(model.A[np.ix_(idx[:2], idx[:2])], model.B[idx[:2]][:, [0]],
                                     [[1.0, 0.0]], [[0.0]]), [1], method="matchdc")
    assert fq.roll_bare.damping == pytest.approx(bare.A[0, 0], rel=REL)
    assert fq.roll_bare.rate_sensitivity == pytest.approx(control.dcgain(bare), rel=REL)
    # and the seed's Table 7 roll column (R-50 with the bar: -47.7 1/s, 27.5 rad/s^2, 0.577 rad/s)
    assert f"{fq.roll.damping:.3g} {fq.roll.control_sensitivity:.3g} {fq.roll.rate_sensitivity:.3g}" == (
        "-47.7 27.5 0.577")


def _user_model(entries, values, states=("p", "b"), delays=None) -> Preset:
    structure = ModelStructure(states, ("lat",), entries, tuple(states), delays or {}, "user")
    return Preset("user", "a user structure", structure,
                  ParameterSet([Parameter(k, v) for k, v in values.items()]), {})


def test_user_structure_with_rate_damping_and_bar_gets_what_its_equations_give():
    # p' = Lp p + Lb b; tau_f b' = -b - tau_f p + Bd d + Blat lat; tau_s d' = -d - tau_s p + Dlat lat.
    # Residualising b and d by hand: (L_p)_e = Lp - Lb (tau_f + Bd tau_s), (L_d)_e = Lb (Blat + Bd Dlat)
    v = dict(Lp=-2.5, Lb=150.0, tau_f=0.05, Bd=0.8, tau_s=0.3, Blat=0.1, Dlat=0.12)
    preset = _user_model(["F[p,p] = Lp", "F[p,b] = Lb", "M[b,b] = tau_f", "F[b,b] = -1", "F[b,p] = -tau_f",
                          "F[b,d] = Bd", "G[b,lat] = Blat", "M[d,d] = tau_s", "F[d,d] = -1", "F[d,p] = -tau_s",
                          "G[d,lat] = Dlat"], v, states=("p", "b", "d"))
    fq = flying_qualities(preset)
    damping = v["Lp"] - v["Lb"] * (v["tau_f"] + v["Bd"] * v["tau_s"])
    control = v["Lb"] * (v["Blat"] + v["Bd"] * v["Dlat"])
    assert fq.roll.damping == pytest.approx(damping, rel=REL)
    assert fq.roll.control_sensitivity == pytest.approx(control, rel=REL)
    assert fq.roll.rate_sensitivity == pytest.approx(-control / damping, rel=REL)
    assert fq.roll_bare.damping == pytest.approx(v["Lp"] - v["Lb"] * v["tau_f"], rel=REL)
    # the closed form of names would have dropped Lp: -Lb (tau_f + Bd tau_s)
    assert fq.roll.damping != pytest.approx(_closed_form(v, "roll", bar=True).damping, rel=1e-3)
    assert fq.tau_ratio == pytest.approx(0.3 / 0.05, rel=REL)


TRADHELI = ["F[p,p] = Lp", "F[p,b] = Lb", "M[b,b] = tau_f", "F[b,b] = -1", "G[b,lat] = Blat"]


def test_flybarless_unstable_roll_names_the_mode_and_keeps_what_makes_sense():
    # examples/tradheli_x8_roll.toml's structure at the identified values (L_p = +1.74 1/s): the seed's
    # formula -L_b tau_f gave -14.3 1/s; the model's equations give (L_p)_e = L_p, unstable
    v = dict(Lp=1.7427, Lb=367.0, tau_f=0.0389, Blat=0.4)
    preset = _user_model(TRADHELI, v)
    model = preset.model()
    fq = flying_qualities(preset)
    lam = residualize(model, ["b"]).A[0, 0]
    assert fq.roll_bare.damping == pytest.approx(v["Lp"], rel=REL) == pytest.approx(lam, rel=REL)
    assert fq.roll_bare.damping == pytest.approx(max(np.linalg.eigvals(model.A).real), rel=1e-9)  # the mode
    assert fq.roll_bare.control_sensitivity == pytest.approx(v["Lb"] * v["Blat"], rel=REL)
    assert fq.roll_bare.rate_sensitivity is None and fq.roll_bare.time_constant is None
    reason = fq.roll_bare.absent["rate_sensitivity"]
    assert "unstable" in reason and "+1.74 1/s" in reason and f"{math.log(2) / v['Lp']:.3g} s" in reason
    assert fq.roll is None and "no stabilizer-bar state (d)" in fq.absent["roll"]
    assert any("unstable mode" in n and "+1.74" in n for n in fq.notes)
    d = fq.to_dict()
    assert d["roll"] is None and d["roll_bare"]["rate_sensitivity"] is None
    assert "unstable" in d["roll_bare"]["absent"]["time_constant"]
    assert math.isnan(d["tau_ratio"]) and "no axis has both a rotor and a bar state" in d["absent"]["tau_ratio"]
    assert "physical data k_beta, T, h" in d["absent"]["stiffness_ratio"]
    with pytest.raises(ParameterError, match="Roll with bar qualities .* absent"):
        fq.axis("roll")


def test_qualities_verb_names_the_instability_instead_of_failing(tmp_path, capsys):
    path = tmp_path / "x8.toml"
    structure = ModelStructure(("p", "b"), ("lat",), TRADHELI, ("p",), {"lat": "tau_lat"}, "roll")
    params = ParameterSet([Parameter(k, x) for k, x in dict(Lp=1.7427, Lb=367.0, tau_f=0.0389, Blat=0.4,
                                                            tau_lat=0.0).items()])
    path.write_text(Preset("x8", "TradHeli-like roll", structure, params, {}).to_toml(), encoding="utf-8")
    assert main(["qualities", str(path)]) == 0
    out = capsys.readouterr().out
    assert "unstable mode of the model: λ = +1.74 1/s (time to double 0.398 s" in out
    assert "the quasi-steady roll mode is unstable" in out and "no bandwidth" in out
    assert main(["qualities", str(path), "--json"]) == 0
    v = json.loads(capsys.readouterr().out)["vehicles"][0]
    assert v["qualities"]["roll_bare"]["damping"] == pytest.approx(1.7427, rel=REL)
    assert v["qualities"]["roll_bare"]["rate_sensitivity"] is None and v["qualities"]["roll"] is None
    ads = v["frequency"][0]["ads33"]
    assert ads["omega_bw"] is None and ads["limited_by"] == "none" and any("unstable" in n for n in ads["notes"])


def test_model_phase_is_the_low_frequency_branch_for_the_presets_and_the_factor_sum_when_unstable():
    # R-50 and X-Cell: the branch fixed at high frequency is the one the bandwidth code always used,
    # so their bandwidths do not move
    for name in ("r50-hover", "xcell-hover"):
        m = load_preset(name).model()
        for pair in (("p", "lat"), ("q", "lon")):
            H, phase = model_phase(m, *pair, DEFAULT_OMEGA)
            assert np.array_equal(phase, unwrapped_phase(H, branch_start=0.0))
    # K/((s - a)(tau s + 1)) e^(-T s): the continuous factor phase -180 + atan(w/a) - atan(tau w) - w T
    a, tau, T = 1.5, 0.04, 0.02
    m = LinearModel(np.array([[a, 1.0 / tau], [0.0, -1.0 / tau]]), np.array([[0.0], [2.0]]), np.array([[1.0, 0.0]]),
                    np.zeros((1, 1)), ("p", "b"), ("lat",), ("p",), (T,))
    w = DEFAULT_OMEGA
    _, phase = model_phase(m, "p", "lat", w)
    expected = -math.pi + np.arctan(w / a) - np.arctan(tau * w) - w * T
    assert np.max(np.abs(phase - expected)) < 1e-9


def test_unstable_response_bandwidth_where_its_phase_defines_one():
    # rate K (s + z) / ((s - a)(tau s + 1)): the lead zero lifts the attitude phase above -135 deg
    # although the unstable pole starts it at -270; omega_BW,phase is the analytic crossing
    a, z, tau = 0.1, 1.0, 0.05
    m = LinearModel(np.array([[a, 1.0], [0.0, -1.0 / tau]]), np.array([[1.0], [z - 1.0 / tau]]),
                    np.array([[1.0, 0.0]]), np.zeros((1, 1)), ("p", "b"), ("lat",), ("p",))
    w = DEFAULT_OMEGA
    H = m.frequency_response(w)[0, 0]
    s = 1j * w
    assert np.allclose(H, tau * (s + z) / ((s - a) * (tau * s + 1)), rtol=1e-10)  # the realisation is the TF
    metrics = frequency_metrics(m, "p", "lat")
    att = lambda x: -1.5 * math.pi + math.atan(x / a) + math.atan(x / z) - math.atan(tau * x)  # noqa: E731
    peak = brentq(lambda x: 1 / a / (1 + (x / a) ** 2) + 1 / z / (1 + (x / z) ** 2) - tau / (1 + (tau * x) ** 2),
                  1.0, 100.0)  # the phase maximum; the -135 deg crossing downward lies above it
    want = brentq(lambda x: att(x) + 0.75 * math.pi, peak, 1e3)
    assert metrics.ads33.omega_bw_phase == pytest.approx(want, rel=1e-4)  # 600 points a decade, linear in log w
    notes = " ".join((*metrics.notes, *metrics.ads33.notes))
    assert "unstable mode" in notes and "+0.1 1/s" in notes and "the attitude phase starts at -26" in notes
    # the arrays alone, without the model's branch or its unstable modes, still refuse (negative sense?)
    with pytest.raises(ValueError, match="outside \\(-180, 0\\] deg.*unstable"):
        bandwidth(w, H)


def test_compare_with_a_flybarless_vehicle_marks_the_with_bar_ratio_absent():
    v = dict(Lp=-3.0, Lb=367.0, tau_f=0.0389, Blat=0.4)
    fb = flying_qualities(_user_model(TRADHELI, v))
    cmp = compare_qualities(flying_qualities(load_preset("r50-hover")), fb, scale_factor=2.0)
    row = cmp.row("damping")
    assert row.model is None and row.ratio is None
    assert row.model_bare == pytest.approx(v["Lp"], rel=REL)  # rotor without -tau_f p: no flap damping
    text = cmp.summary()
    assert "absent" in text and "no stabilizer-bar state" in text


def test_quasi_steady_model_from_the_matrices_matches_the_qualities():
    for preset in (load_preset("r50-hover"), _r50_roll_cut(), _user_model(TRADHELI, dict(Lp=-3.0, Lb=367.0,
                                                                                         tau_f=0.0389, Blat=0.4))):
        fq = flying_qualities(preset)
        q = quasi_steady_model(preset)
        for i, axis in enumerate(fq.axes):
            cols = fq.axis(axis) if getattr(fq, axis) is not None else fq.axis(axis, stabilizer=False)
            assert q.A[i, i] == pytest.approx(cols.damping, rel=REL)
            assert q.dc_gain()[i, i] == pytest.approx(cols.rate_sensitivity, rel=REL)


def test_rate_sensitivity_is_one_value_in_table_and_plot():
    # issue 21: the table printed 0.577 (Table 3, Eq. 15: the steady state) and the plot "rate
    # sensitivity 0.52" (|p/lat| at 1 rad/s).  The seed defines it as p/lat at s = 0 (Eq. 15); the plot
    # now draws that value as its rate sensitivity and labels the 1 rad/s marker |H|
    from minirotor.plotting.qualities import rate_responses_plot

    preset = load_preset("r50-hover")
    fq = flying_qualities(preset)
    fig = rate_responses_plot(preset.model())
    mag = fig.axes[0]
    labels = [line.get_label() for line in mag.get_lines()]
    texts = [t.get_text() for t in mag.texts]
    assert f"rate sensitivity {fq.roll.rate_sensitivity:.3g} rad/s (Table 3, Eq. 15: steady state)" in labels
    assert f"{fq.roll.rate_sensitivity:.3g}" == "0.577"
    assert texts == ["|H| 0.519 rad/s at 1 rad/s"]  # the 1 rad/s marker is not called rate sensitivity
    assert not any("rate sensitivity" in t for t in texts)
    assert frequency_metrics(preset.model(), "p", "lat").gain_at_1rad_s == pytest.approx(0.5187, rel=1e-3)


def test_model_phase_without_an_integer_slope_falls_back_to_the_lowest_frequency_branch():
    # p/lat = 1e-7 + 1/(s + 1): a zero near 1e7 rad/s, where the high-frequency anchor is read (1e4 x
    # the grid's top); no branch can be fixed there, so the metrics use the lowest frequency's and say so
    from minirotor.errors import QualitiesError

    m = LinearModel(np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]]), np.array([[1e-7]]),
                    ("p",), ("lat",), ("p",))
    with pytest.raises(QualitiesError, match="not an integer"):
        model_phase(m, "p", "lat", DEFAULT_OMEGA)
    metrics = frequency_metrics(m, "p", "lat")
    assert any("phase branch fixed at the lowest frequency" in n for n in metrics.notes)
    H = m.frequency_response(DEFAULT_OMEGA)[0, 0]
    assert metrics.ads33 == bandwidth(DEFAULT_OMEGA, H)


def test_scale_verb_reads_the_qualities_from_the_presets_structure(tmp_path, capsys):
    # a flybarless roll model scaled by Mach N = 2: its (L_p)_e is L_p (x2, a 1/s), not -L_b tau_f of
    # Fig. 4's names; the "with bar" rows are absent and say why
    path = tmp_path / "fb.toml"
    structure = ModelStructure(("p", "b"), ("lat",), TRADHELI, ("p",), {}, "roll")
    params = ParameterSet([Parameter("Lp", -3.0, "1/s"), Parameter("Lb", 367.0, "1/s^2"),
                           Parameter("tau_f", 0.0389, "s"), Parameter("Blat", 0.4, "rad")])
    path.write_text(Preset("fb", "flybarless roll", structure, params, {}).to_toml(), encoding="utf-8")
    assert main(["scale", "r50", "--preset", str(path), "--factor", "2", "--law", "mach", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["model"]["flying_qualities"]
    damping = next(r for r in rows if r["metric"] == "damping" and not r["stabilizer"])
    assert damping["prototype"] == pytest.approx(-3.0, rel=REL) and damping["scaled"] == pytest.approx(-6.0, rel=REL)
    with_bar = [r for r in rows if r["stabilizer"]]
    assert all(r["prototype"] is None and "no stabilizer-bar state" in r["absent"] for r in with_bar)


def test_unstable_flapping_block_has_no_quasi_steady_reduction():
    # tau_f < 0 (a fit gone wrong): b does not settle, so there is no Eq. 9 steady state to insert;
    # the axis is named missing with the reason rather than given numbers
    v = dict(Lp=-3.0, Lb=367.0, tau_f=-0.04, Blat=0.4)
    with pytest.raises(ParameterError, match=r"roll: the flapping states b are not stable by themselves "
                                             r"\(eigenvalue \+25\+0j 1/s"):
        flying_qualities(_user_model(TRADHELI, v))
