"""The seed's electronic stabilizer bar (issue 20 item 7): rate feedback on the model without the bar that
flies like the bar-equipped vehicle (seed Table 7: rate sensitivity and time constant, with the bar)."""

from __future__ import annotations

import pytest

import minirotor as mr
from minirotor.control.flybar import electronic_bar


@pytest.mark.parametrize("name", ["r50-hover", "xcell-hover"])
def test_flybarless_feedback_reproduces_the_bar_within_10_percent(name):
    preset = mr.load_preset(name)
    e = electronic_bar(preset)
    v = preset.parameters.values()
    kp, kff = e.gains["roll"]
    assert kp == pytest.approx(v["Bd"] * v["tau_s"] / v["Blat"])  # 0.71 * 0.34 / 0.07 = 3.45
    assert kff == pytest.approx(1 + v["Bd"] * v["Dlat"] / v["Blat"])
    for axis in ("roll", "pitch"):
        t7, fb, bar = e.table7[axis], e.flybarless[axis], e.with_bar[axis]
        # Table 7's time constant (quasi-steady, Eq. 16): reproduced by construction of K_p
        assert fb["quasi_steady_time_constant_s"] == pytest.approx(t7["time_constant_s"], rel=1e-12)
        # on the full model without the bar, fed back: |p/lat| at 1 rad/s and the -135 deg bandwidth
        assert fb["gain_at_1rad_s"] == pytest.approx(bar["gain_at_1rad_s"], rel=0.10)
        assert fb["phase_bandwidth_rad_s"] == pytest.approx(bar["phase_bandwidth_rad_s"], rel=0.10)
    if name == "r50-hover":  # seed Table 7 with the bar: 0.58 rad/s, 0.021 s (roll)
        assert e.table7["roll"]["rate_sensitivity_rad_s"] == pytest.approx(0.58, abs=0.005)
        assert e.table7["roll"]["time_constant_s"] == pytest.approx(0.021, abs=0.0005)
        assert e.flybarless["roll"]["gain_at_1rad_s"] == pytest.approx(0.519, rel=0.02)
