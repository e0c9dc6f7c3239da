"""FlightRecord validation: the time base, finiteness, units."""

import numpy as np
import pytest

from minirotor.errors import RecordError
from minirotor.flight import FlightRecord, concatenate


def make(n=101, dt=0.01, **signals):
    t = np.arange(n) * dt
    sig = signals or {"lat": np.sin(t), "p": np.cos(t)}
    return FlightRecord(t, sig, name="test")


def test_record_properties_follow_time_base():
    rec = make()
    assert rec.dt == pytest.approx(0.01)
    assert rec.fs == pytest.approx(100.0)
    assert rec.duration == pytest.approx(1.01)
    assert rec.units["p"] == "rad/s" and rec.units["lat"] == "1"
    with pytest.raises(ValueError):
        rec["p"][0] = 1.0  # read-only


@pytest.mark.parametrize(
    ("time", "message"),
    [
        (np.array([0.0, 0.01, 0.01, 0.03]), "duplicated"),
        (np.array([0.0, 0.02, 0.01, 0.03]), "decreasing"),
        (np.array([0.0, 0.01, 0.02, 0.05]), "not uniformly sampled"),
        (np.array([0.0, np.nan, 0.02, 0.03]), "not finite"),
    ],
)
def test_bad_time_base_is_named(time, message):
    with pytest.raises(RecordError, match=message):
        FlightRecord(time, {"p": np.zeros(4)})


def test_nan_signal_names_signal_and_time():
    p = np.zeros(10)
    p[7] = np.inf
    with pytest.raises(RecordError, match=r"'p' is not finite at sample 7 \(t=0.07"):
        FlightRecord(np.arange(10) * 0.01, {"p": p})


def test_units_must_be_si_and_present():
    t = np.arange(5) * 0.1
    with pytest.raises(RecordError, match="has no unit"):
        FlightRecord(t, {"rpm_main": np.ones(5)})
    with pytest.raises(RecordError, match="not SI"):
        FlightRecord(t, {"x": np.ones(5)}, {"x": "deg"})
    with pytest.raises(RecordError, match="must be in 'rad/s'"):
        FlightRecord(t, {"p": np.ones(5)}, {"p": "m/s"})


def test_detrend_removes_line_exactly():
    t = np.arange(200) * 0.01
    rec = FlightRecord(t, {"u": 3.0 + 2.0 * t})
    assert np.max(np.abs(rec.detrend()["u"])) < 1e-12


def test_concatenate_is_continuous():
    a, b = make(n=50), make(n=30)
    c = concatenate([a, b])
    assert len(c) == 80
    assert np.allclose(np.diff(c.time), 0.01)
    assert np.array_equal(c["lat"][50:], b["lat"])
