"""Presets: provenance, round trip through TOML, input convention, bad files."""

import numpy as np
import pytest

from minirotor.errors import ModelError, ParameterError
from minirotor.model import Preset, list_presets, load_preset

TABLE1_R50 = {"tau_f": 0.046, "tau_s": 0.34, "Lb": 166, "Ma": 82.6, "Ab": -0.189, "Ba": 0.368, "Ac": 0.644,
              "Bd": 0.71, "Alat": 0.015, "Alon": 0.05, "Blat": 0.07, "Blon": -0.007, "Clon": 0.13, "Dlat": 0.135}
TABLE1_XCELL = {"tau_f": 0.052, "tau_s": 0.22, "Lb": 320, "Ma": 204, "Ab": 0, "Ba": 0, "Ac": 1.15, "Bd": 1.15,
                "Alat": 0, "Alon": 0.53, "Blat": 0.42, "Blon": 0, "Clon": 0.11, "Dlat": 0.11}


def test_builtin_presets_listed():
    assert {"r50-hover", "xcell-hover"} <= set(list_presets())


@pytest.mark.parametrize(("name", "table"), [("r50-hover", TABLE1_R50), ("xcell-hover", TABLE1_XCELL)])
def test_angular_parameters_are_seed_table1(name, table):
    ps = load_preset(name).parameters
    for k, v in table.items():
        assert ps.value(k) == v, k
        assert ps[k].source == "seed Table 1"
    for k in ps:
        assert ps[k].source, f"{name}: {k} has no source"


def test_xcell_fills_gaps_by_labelled_mach_scaling():
    x, r = load_preset("xcell-hover").parameters, load_preset("r50-hover").parameters
    assert x["Zw"].source.startswith("derived") and x.value("Zw") == pytest.approx(2 * r.value("Zw"))
    assert x.value("Lu") == pytest.approx(4 * r.value("Lu"))  # rad/(m s): N^2
    assert x.value("Zr") == pytest.approx(r.value("Zr"))  # m/s: unchanged
    assert x.value("Xa") == -9.81  # −g at every scale


def test_r50_collective_reproduces_fig10_heave_acceleration():
    """Seed Fig. 10 / Eq. 28: a_z ≈ 11 m/s² at 1 rad/s for full collective (printed to 2 figures).

    The unhalved Z_col gives 12.0 m/s² (11.9 from Z_col alone, the rotor couplings add the rest), within the
    10 % that reading a value off a plotted curve allows; the halved value would give 6.0 and fail.
    """
    m = load_preset("r50-hover").model()
    az = abs(m.frequency_response(np.array([1.0]), ["az"], ["col"])[0, 0, 0])
    assert az == pytest.approx(11.0, rel=0.1)


def test_preset_toml_round_trip(tmp_path):
    p = load_preset("r50-hover")
    path = p.write(tmp_path / "copy.toml")
    q = Preset.from_file(path)
    assert q.parameters == p.parameters
    assert q.structure == p.structure
    assert q.physical == p.physical
    assert np.array_equal(q.model().A, p.model().A)


def test_unknown_parameter_in_model_file_is_named(tmp_path):
    text = load_preset("r50-hover").to_toml().replace("[physical]", 'Lq = { value = 1.0, unit = "1/s" }\n\n[physical]')
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ParameterError, match=r"unknown parameters \['Lq'\]"):
        Preset.from_file(path)


def test_roll_only_structure_from_a_small_file(tmp_path):
    path = tmp_path / "roll.toml"
    path.write_text("""
[preset]
name = "roll-only"
[structure]
states = ["p", "phi", "b", "d"]
inputs = ["lat"]
entries = ["F[p,b] = Lb", "F[phi,p] = 1", "M[b,b] = tau_f", "F[b,p] = -tau_f", "F[b,b] = -1",
           "F[b,d] = Bd", "G[b,lat] = Blat", "M[d,d] = tau_s", "F[d,p] = -tau_s", "F[d,d] = -1", "G[d,lat] = Dlat"]
delays = { lat = "tau_lat" }
[parameters]
Lb = 166.0
tau_f = { value = 0.046, unit = "s" }
Bd = 0.71
Blat = { value = 0.07, unit = "rad" }
tau_s = { value = 0.34, unit = "s" }
Dlat = { value = 0.135, unit = "rad" }
tau_lat = { value = 0.02, unit = "s" }
""".replace("Lb = 166.0", 'Lb = { value = 166.0, unit = "1/s^2" }').replace("Bd = 0.71", 'Bd = { value = 0.71 }'))
    m = Preset.from_file(path).model()
    assert m.states == ("p", "phi", "b", "d") and m.delays == (0.02,)
    # quasi-steady rate sensitivity (Eq. 15) is the low-frequency gain of p/δlat
    gain = abs(m.frequency_response(np.array([1e-4]), ["p"], ["lat"])[0, 0, 0])
    assert gain == pytest.approx((0.07 + 0.71 * 0.135) / (0.046 + 0.71 * 0.34), rel=1e-6)


def test_unknown_preset_name_lists_builtins():
    with pytest.raises(ModelError, match="built-in presets"):
        load_preset("r51-hover")


def test_parameters_from_another_preset_with_an_edited_structure(tmp_path):
    """Remove one entry of the R-50 without copying its 45 parameters (README's 'without writing code')."""
    path = tmp_path / "r50-no-lv.toml"
    path.write_text("""
[preset]
name = "r50-no-lv"
parameters_from = "r50-hover"
[structure]
base = "hover"
remove = ["F[p,v]"]
[parameters]
Lb = { value = 150.0 }
tau_lat = { value = 0.02, free = true }
""")
    p = Preset.from_file(path)
    r50 = load_preset("r50-hover")
    assert "Lv" not in p.parameters and "Lv" in p.notes
    assert p.parameters["Lb"].value == 150.0 and p.parameters["Lb"].unit == "1/s^2"  # partial override
    assert p.parameters["Lb"].source == r50.parameters["Lb"].source
    assert p.parameters["tau_lat"].is_free and p.model().delays[0] == 0.02
    assert p.physical == r50.physical
    # the written file is self-contained
    q = Preset.from_file(p.write(tmp_path / "copy.toml"))
    assert q.parameters == p.parameters


def test_unknown_key_in_preset_header_is_named(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[preset]\nname = "x"\nparameter_from = "r50-hover"\n')
    with pytest.raises(ModelError, match=r"unknown keys \['parameter_from'\] in \[preset\]"):
        Preset.from_file(path)
