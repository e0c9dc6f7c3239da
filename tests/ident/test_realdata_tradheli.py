"""Real data: ArduPilot TradHeli roll-mixer chirp (``../shared/data/real/tradheli_x8_roll_mixer_chirp.csv``).

No header; columns time [s], roll mixer input [fraction, ±0.09], roll rate [deg/s] (raw gyro);
10,649 rows at 100 Hz with timestamp jitter up to 1 % (so it is read with linear resampling).  The
data README states coherence ≥ 0.8 from about 2 to 50 rad/s.
"""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.errors import WindowWarning
from minirotor.flight.io import Column, ColumnMapping, read_csv
from minirotor.ident.frespid import estimate_frequency_responses
from minirotor.plotting.bode import bode_plot

pytestmark = pytest.mark.realdata

MAPPING = ColumnMapping({"time": Column(0, "s"), "lat": Column(1, "1"), "p": Column(2, "deg/s")},
                        header=False, resample="linear")


@pytest.fixture
def chirp(real_data):
    path = real_data / "tradheli_x8_roll_mixer_chirp.csv"
    if not path.exists():
        pytest.skip(f"{path} not found")
    return read_csv(path, mapping=MAPPING)


def test_roll_rate_response_and_coherence_without_tuning(chirp, tmp_path):
    assert len(chirp) == 10649 and chirp.fs == pytest.approx(100.0, rel=1e-3)
    assert chirp.metadata["resampled"]["max_step_deviation"] < 0.011
    # default band 0.3-40 rad/s: the 106 s record cannot reach 0.3 rad/s with 5 windows; it says so
    with pytest.warns(WindowWarning, match="only the longest window"):
        fr = estimate_frequency_responses(chirp, ["lat"], ["p"])
    H, g2 = fr.pair("p", "lat")
    w = fr.omega
    assert fr.provenance["windows"][0] == pytest.approx(20 * 2 * np.pi / 40, rel=1e-2)  # §2: 20 cycles
    assert fr.provenance["windows"][-1] == pytest.approx(10649 * 0.01 / 5, rel=1e-2)  # T_total/5
    mid = (w >= 2.0) & (w <= 40.0)
    assert np.mean(g2[mid] >= 0.8) > 0.95  # README: γ² ≥ 0.8 from about 2 to 50 rad/s
    # roll-rate gain of a ±0.09 mixer input: about 20-31 dB (rad/s per unit) across 3-20 rad/s
    gain_db = 20 * np.log10(np.abs(H))
    band = (w >= 3.0) & (w <= 20.0)
    assert gain_db[band].min() > 15.0 and gain_db[band].max() < 35.0
    # random error (C_ε = 0.694, n_d = 5-50 windows) below 10 % wherever γ² is high
    assert np.all(fr.random_error[0, 0][mid] < 0.1)
    fig = bode_plot(fr, "p", "lat", units=("rad/s", "1"), title="TradHeli X8: roll rate / roll mixer")
    fig.savefig(tmp_path / "tradheli_p_lat.png", dpi=110)
    assert (tmp_path / "tradheli_p_lat.png").stat().st_size > 20_000
