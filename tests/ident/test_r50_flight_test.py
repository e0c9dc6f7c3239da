"""End to end: the simulated R-50 flight test gives back the preset's exact responses (issue 5)."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.flight.simulate import simulate_flight_test
from minirotor.ident.frespid import estimate_frequency_responses
from minirotor.ident.response import FrequencyResponse
from minirotor.model import load_preset

INPUTS = ("lat", "lon", "ped", "col")
OUTPUTS = ("u", "v", "w", "p", "q", "r", "phi", "theta", "ax", "ay", "az")


@pytest.fixture(scope="module")
def r50_responses():
    model = load_preset("r50-hover").model()
    records = simulate_flight_test(model, seed=11)  # 3 sweeps per axis, 30 dB SNR, pilot in the loop
    fr = estimate_frequency_responses(records, INPUTS, OUTPUTS, band=(0.3, 40.0))
    return fr, FrequencyResponse.from_model(model, fr.omega, outputs=OUTPUTS, inputs=INPUTS)


@pytest.mark.slow
@pytest.mark.parametrize("output, input", [("p", "lat"), ("q", "lon"), ("r", "ped"), ("az", "col")])
def test_composite_conditioned_on_axis_responses_match_the_preset(r50_responses, output, input):
    """Within 1 dB and 5° wherever γ² ≥ 0.6 between 1 and 20 rad/s (issue 5 acceptance)."""
    fr, exact = r50_responses
    H, g2 = fr.pair(output, input)
    He, _ = exact.pair(output, input)
    band = (fr.omega >= 1.0) & (fr.omega <= 20.0)
    good = band & (g2 >= 0.6)
    assert good.sum() >= 0.9 * band.sum()  # the sweeps excite the whole band
    ratio = H[good] / He[good]
    assert np.max(np.abs(20 * np.log10(np.abs(ratio)))) < 1.0
    assert np.max(np.abs(np.degrees(np.angle(ratio)))) < 5.0


@pytest.mark.slow
def test_conditioning_removes_the_pilot_induced_bias(r50_responses):
    """The pilot's cross-feedback correlates the inputs: ordinary SISO p/δlat is off by > 1 dB in
    places (2.2 dB measured), the conditioned one stays within 0.5 dB (0.25 measured); the
    conditioned off-axis q/δlat and p/δlon are within 1 dB where their partial γ² ≥ 0.6."""
    fr, exact = r50_responses
    records = simulate_flight_test(load_preset("r50-hover").model(), seed=11, axes=("lat", "lon"))
    siso = estimate_frequency_responses(records, INPUTS[:2], ("p", "q"), band=(0.3, 40.0), conditioning="siso")
    miso = estimate_frequency_responses(records, INPUTS[:2], ("p", "q"), band=(0.3, 40.0))
    band = (fr.omega >= 1.0) & (fr.omega <= 15.0)
    He, _ = exact.pair("p", "lat")
    for resp, limit in ((siso, None), (miso, 0.5)):
        H, g2 = resp.pair("p", "lat")
        err = np.abs(20 * np.log10(np.abs(H / He)))[band & (g2 >= 0.6)]
        if limit is None:
            assert err.max() > 1.0
        else:
            assert err.max() < limit
    for output, input in (("q", "lat"), ("p", "lon")):
        H, g2 = fr.pair(output, input)
        He, _ = exact.pair(output, input)
        good = band & (g2 >= 0.6)
        assert good.sum() > 0.8 * band.sum()
        assert np.max(np.abs(20 * np.log10(np.abs(H[good] / He[good])))) < 1.0
    assert fr.provenance["counts"] == {"siso": 12 * 5 * (44 + 6), "miso": 5 * 44, "composite": 44}
