"""Actuators as part of the model (issue 19 item 1): states, entries, responses, TOML, ties, errors.

Every check is against a textbook identity: a first-order actuator multiplies each response of its
input by 1/(jωτ + 1) exactly, a second-order one by ω²/(ω² − w² + 2jζωw); the plant is unchanged.
"""

import math

import numpy as np
import pytest

from minirotor.errors import ModelError
from minirotor.model import LinearModel, ModelStructure, load_preset
from minirotor.model.actuators import Actuator, actuator_parameters, add_actuator_parameters
from minirotor.model.presets import Preset
from minirotor.model.structure import Entry

W = np.array([0.5, 2.0, 10.0, 30.0, 60.0])  # rad/s
PAIRS = [("p", "lat"), ("q", "lon"), ("r", "ped"), ("az", "col"), ("ay", "lat"), ("ax", "lon")]


@pytest.fixture(scope="module")
def preset():
    return load_preset("r50-hover")


def _ratio(model, plant, out, inp):
    h = model.frequency_response(W, outputs=[out], inputs=[inp])[0, 0]
    h0 = plant.frequency_response(W, outputs=[out], inputs=[inp])[0, 0]
    return h / h0


def test_first_order_actuator_is_the_lag_on_every_pair(preset):
    acts = {u: Actuator(tau=f"tau_act_{u}") for u in preset.structure.inputs}
    s = preset.structure.with_actuators(acts)
    assert s.states[-4:] == ("act_lat", "act_lon", "act_ped", "act_col")
    assert s.outputs == preset.structure.outputs  # the actuator states are not measured
    ps = add_actuator_parameters(preset.parameters, actuator_parameters(s.actuators, tau=0.025))
    model, plant = LinearModel.from_parameters(s, ps), preset.model()
    lag = 1.0 / (1j * W * 0.025 + 1.0)
    for out, inp in PAIRS:  # exact: the plant is the same, only its input passes the lag (1e-9: round-off)
        np.testing.assert_allclose(_ratio(model, plant, out, inp), lag, rtol=1e-9, err_msg=f"{out}/{inp}")
    # the G column of an actuated input moved to F: B has only the actuator's own row
    j = s.inputs.index("lat")
    assert np.flatnonzero(model.B[:, j]).tolist() == [s.states.index("act_lat")]
    assert model.B[s.states.index("act_lat"), j] == pytest.approx(1 / 0.025, rel=1e-12)


def test_second_order_actuator_is_the_second_order_filter(preset):
    s = preset.structure.with_actuators({"lat": Actuator(omega="omega_act", zeta="zeta_act")})
    assert s.states[-2:] == ("act_lat", "act_lat_rate")
    ps = preset.parameters.add(*actuator_parameters(s.actuators, omega=55.0, zeta=0.6))
    model, plant = LinearModel.from_parameters(s, ps), preset.model()
    expected = 55.0**2 / (55.0**2 - W**2 + 2j * 0.6 * 55.0 * W)
    np.testing.assert_allclose(_ratio(model, plant, "p", "lat"), expected, rtol=1e-9)
    np.testing.assert_allclose(_ratio(model, plant, "q", "lon"), 1.0, rtol=1e-9)  # lon has no actuator
    lam = np.linalg.eigvals(model.A)  # the actuator's poles −ζω ± jω√(1−ζ²) are the model's
    pole = -0.6 * 55.0 + 1j * 55.0 * math.sqrt(1 - 0.36)
    assert np.min(np.abs(lam - pole)) < 1e-9 * 55.0


def test_product_entries_and_their_sensitivities(preset):
    e = Entry.parse("F[act_lat_rate,act_lat] = -2*zeta_act*omega_act")
    assert (e.coefficient, e.parameter, e.factor) == (-2.0, "zeta_act", "omega_act")
    assert str(e) == "F[act_lat_rate,act_lat] = -2*zeta_act*omega_act"
    s = preset.structure.with_actuators({"lat": Actuator(omega="omega_act", zeta="zeta_act")})
    assert not s.is_linear and preset.structure.is_linear
    values = preset.parameters.add(*actuator_parameters(s.actuators, omega=40.0, zeta=0.7)).values()
    with pytest.raises(ModelError, match="depends on the values"):
        s.sensitivity("omega_act")
    for name in ("omega_act", "zeta_act"):  # against a central difference (exact for a quadratic)
        sens = s.sensitivity(name, values)
        h = 1e-3
        up = s.matrices({**values, name: values[name] + h})
        down = s.matrices({**values, name: values[name] - h})
        for m in ("M", "F", "G"):
            np.testing.assert_allclose(getattr(sens, m), (getattr(up, m) - getattr(down, m)) / (2 * h),
                                       atol=1e-9, err_msg=f"{m} {name}")
    r = s.states.index("act_lat_rate")
    assert s.sensitivity("omega_act", values).F[r, s.states.index("act_lat")] == pytest.approx(-2 * 40.0)


def test_toml_round_trip_and_ties(preset, tmp_path):
    text = """
[preset]
name = "r50-servos"
parameters_from = "r50-hover"

[structure]
base = "hover"
actuators = { lat = { tau = "tau_act_lat" }, lon = { tau = "tau_act_lon" }, col = { omega = "w_col", zeta = "z_col" } }

[parameters]
tau_act_lat = { value = 0.021, unit = "s", free = false, source = "bench: 21 ms" }
tau_act_lon = { value = 0.021, unit = "s", tie = "tau_act_lat" }
w_col = { value = 62.0, unit = "1/s", free = false, source = "bench" }
z_col = { value = 0.55, unit = "1", free = false, source = "bench" }
"""
    path = tmp_path / "servos.toml"
    path.write_text(text)
    p = Preset.from_file(path)
    assert set(p.structure.actuators) == {"lat", "lon", "col"}
    assert {"act_lat", "act_lon", "act_col", "act_col_rate"} <= set(p.structure.states)
    assert p.parameters.value("tau_act_lon") == 0.021
    again = ModelStructure.from_dict(p.structure.to_dict())
    assert again == p.structure  # to_dict writes the plant and the actuators; from_dict rebuilds both
    out = tmp_path / "out.toml"
    p.write(out)
    q = Preset.from_file(out)
    assert q.structure == p.structure and q.parameters == p.parameters
    plant = p.structure.without_actuators()
    assert plant == preset.structure


def test_removing_a_lag_parameter_removes_its_actuator(preset):
    s = preset.structure.with_actuators({"lat": Actuator(tau="tau_act"), "lon": Actuator(tau="tau_act")})
    assert s.parameter_names.count("tau_act") == 1  # one name: a tie by construction
    assert s.without_parameter("tau_act") == preset.structure  # τ = 0: no lag, the plant itself
    s2 = preset.structure.with_actuators({"lat": Actuator(omega="w", zeta="z")})
    with pytest.raises(ModelError, match="second-order actuator"):
        s2.without_parameter("z")


def test_kept_inputs_keep_their_actuators(preset):
    s = preset.structure.with_actuators({"lat": Actuator(tau="tau_act"), "ped": Actuator(tau="tau_p")})
    roll = s.reduced(states=["v", "p", "phi", "b", "d"], inputs=["lat"])
    assert roll.states == ("v", "p", "phi", "b", "d", "act_lat") and set(roll.actuators) == {"lat"}


@pytest.mark.parametrize("spec, message", [
    ({"tau": "t", "omega": "w"}, "expected a first order"),
    ({"omega": "w"}, "expected a first order"),
    ({"tau": "1x"}, "expected a parameter name"),
    ({"lag": "t"}, "unknown keys"),
    ("tau_act", "expected a table"),
])
def test_bad_actuators_are_named(preset, spec, message):
    with pytest.raises(ModelError, match=message):
        preset.structure.with_actuators({"lat": spec})


def test_actuator_on_an_unknown_input_or_twice(preset):
    with pytest.raises(ModelError, match="not an input"):
        preset.structure.with_actuators({"yaw": Actuator(tau="t")})
    s = preset.structure.with_actuators({"lat": Actuator(tau="t")})
    with pytest.raises(ModelError, match="already have actuators"):
        s.with_actuators({"lat": Actuator(tau="t2")})
    with pytest.raises(ModelError, match="needs tau"):
        actuator_parameters(s.actuators)


def test_a_preset_given_the_structure_with_the_kept_lag_writes_its_actuators(preset, tmp_path):
    # what `minirotor identify -o` writes when the pipeline kept a servo lag: the start's table plus actuators
    acts = {u: Actuator(tau=f"tau_act_{u}") for u in preset.structure.inputs}
    s = preset.structure.with_actuators(acts)
    ps = add_actuator_parameters(preset.parameters, actuator_parameters(s.actuators, tau=0.02, free=True))
    out = preset.with_parameters(ps, name="identified", structure=s)
    assert out.structure_table["base"] == "hover" and set(out.structure_table["actuators"]) == set(acts)
    path = tmp_path / "identified.toml"
    out.write(path)
    back = Preset.from_file(path)
    assert back.structure == s and back.parameters["tau_act_ped"].tie == "tau_act_lat"
    assert preset.with_parameters(preset.parameters).structure_table == preset.structure_table  # unchanged
