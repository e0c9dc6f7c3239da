"""The designed loop on the real TradHeli X8 roll-mixer chirp beside the identified model (issue 20 item 6)."""

from __future__ import annotations

from pathlib import Path

import pytest

from minirotor.control import design_controller
from minirotor.control.autotune import autotune_limits
from minirotor.control.flight import flight_margins
from minirotor.flight import read_record
from minirotor.ident.frespid import estimate_frequency_responses
from minirotor.model import Preset

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
# the roll model identified from this chirp by the command in examples/tradheli_x8_roll.toml (measured:
# Lp +1.74 1/s, Lb 366.9 1/s^2, tau_f 0.0389 s, Blat fixed 0.4, tau_lat 0 s; J_ave 45.2)
IDENTIFIED = {"Lp": 1.7426948435217275, "Lb": 366.87954919328945, "tau_f": 0.03885770207684183, "tau_lat": 0.0}

pytestmark = pytest.mark.slow


def test_x8_design_from_model_and_margins_from_data_side_by_side(real_data):
    preset = Preset.from_file(EXAMPLES / "tradheli_x8_roll.toml")
    model = preset.with_parameters(preset.parameters.with_values(**IDENTIFIED)).model()
    d = design_controller(model, target="ardupilot-heli", mixer_gain=1.0, axes=("roll",))
    assert d.feasible, d.nominal_violations
    assert any("FF = 1/|G_qs|" in n for n in d.notes)  # 0.0137 < 0.05: set to the range's end, said so
    rec = read_record(real_data / "tradheli_x8_roll_mixer_chirp.csv",
                      mapping=EXAMPLES / "tradheli_x8_roll_mapping.toml")
    fr = estimate_frequency_responses([rec], ["lat"], ["p"], band=(1.0, 60.0))
    f = flight_margins(d.controller, d.plant, fr, "roll")
    assert f.band[0] == pytest.approx(1.0, rel=0.05) and f.band[1] > 50.0
    assert f.data is not None
    # the crossover lies in the coherent band: measured and modelled agree within 10 %
    assert f.band[0] < f.model.crossover < f.band[1]
    assert f.data.crossover == pytest.approx(f.model.crossover, rel=0.10)
    # the upper gain margin's phase crossing sits above the band: stated as extrapolated
    upper = max(f.model.phase_crossings)
    assert upper > f.band[1]
    assert any(f"phase crossing at {upper:.3g} rad/s" in s and "extrapolated from the model" in s
               for s in f.statements)
    # AutoTune's max-P point, seen through the 20 Hz gyro filter as AutoTune reads the gyro (SIDD.Gx is
    # logged before it): measured inside the band at 29.4 rad/s, the model's 27.9 rad/s within 10 %, and
    # the model's value is the one the AutoTune parity line reports (same view, to 0.1 %)
    assert f.band[0] < f.omega_161_data < f.band[1]
    assert f.omega_161_model == pytest.approx(f.omega_161_data, rel=0.10)
    assert autotune_limits(d.plant, d.controller, "roll").omega_161 == pytest.approx(f.omega_161_model, rel=1e-3)
    assert any("through the 20 Hz gyro filter" in s and "max-P point is measured" in s for s in f.statements)
