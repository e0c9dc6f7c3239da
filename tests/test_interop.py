"""Interop with pandas and python-control: FlightRecord <-> DataFrame, LinearModel <- StateSpace,
FrequencyResponse CSV -> pandas (the read_csv call documented in docs/guide.md)."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.errors import ModelError, RecordError
from minirotor.flight.record import FlightRecord
from minirotor.model import LinearModel, load_preset

pd = pytest.importorskip("pandas", reason="pandas is optional: the DataFrame conversions need it")


def test_record_round_trips_through_a_dataframe():
    rec = FlightRecord(np.arange(50) / 10.0, {"p": np.sin(np.arange(50.0)), "rpm": np.arange(50.0)},
                       {"rpm": "rad/s"}, {"source": "x"}, "r1")
    frame = rec.to_dataframe()
    assert list(frame.columns) == ["time", "p", "rpm"] and frame.attrs["units"]["p"] == "rad/s"
    back = FlightRecord.from_dataframe(frame)
    assert back.name == "r1" and back.metadata == {"source": "x"} and dict(back.units) == dict(rec.units)
    np.testing.assert_array_equal(back["p"], rec["p"])  # exact: float64 in and out
    np.testing.assert_array_equal(back.time, rec.time)


def test_from_dataframe_converts_units_and_a_microsecond_timestamp():
    """What a pyulog user holds: ``timestamp`` in µs and rates in deg/s."""
    frame = pd.DataFrame({"timestamp": 1_000_000 + 10_000 * np.arange(20), "p": np.full(20, 90.0)})
    rec = FlightRecord.from_dataframe(frame, time="timestamp", time_unit="us", units={"p": "deg/s"})
    assert rec.time[0] == pytest.approx(1.0) and rec.dt == pytest.approx(0.01)
    assert rec["p"] == pytest.approx(np.full(20, np.pi / 2), rel=1e-15)  # 90 deg/s = π/2 rad/s


def test_from_dataframe_index_as_time():
    index = pd.timedelta_range(start="0s", periods=10, freq="50ms")
    rec = FlightRecord.from_dataframe(pd.DataFrame({"q": np.zeros(10)}, index=index), time=None)
    assert rec.time[-1] == pytest.approx(0.45) and rec.fs == pytest.approx(20.0)


def test_from_dataframe_refuses_what_it_cannot_read():
    frame = pd.DataFrame({"time": np.arange(5.0), "mode": ["a"] * 5, "p": np.zeros(5)})
    with pytest.raises(RecordError, match=r"\['mode'\] are not numeric"):
        FlightRecord.from_dataframe(frame)
    with pytest.raises(RecordError, match="no time column 't'"):
        FlightRecord.from_dataframe(frame, time="t")
    with pytest.raises(RecordError, match="'volts' has no unit"):
        FlightRecord.from_dataframe(pd.DataFrame({"time": np.arange(5.0), "volts": np.zeros(5)}))


def test_linear_model_from_control_keeps_names_and_matrices():
    control = pytest.importorskip("control")
    model = load_preset("r50-hover").model()
    back = LinearModel.from_control(model.to_control())
    assert (back.states, back.inputs, back.outputs) == (model.states, model.inputs, model.outputs)
    np.testing.assert_array_equal(back.A, model.A)
    w = np.geomspace(0.5, 20.0, 7)
    np.testing.assert_allclose(back.frequency_response(w), model.frequency_response(w), rtol=1e-12)
    # an external system with python-control's default labels, renamed for the flying-qualities tools
    ss = control.ss([[-5.0]], [[10.0]], [[1.0]], [[0.0]])
    roll = LinearModel.from_control(ss, states=["p"], inputs=["lat"], outputs=["p"], name="ext")
    assert roll.inputs == ("lat",) and roll.name == "ext"
    assert abs(roll.frequency_response(np.array([5.0]))[0, 0, 0]) == pytest.approx(10 / np.hypot(5, 5))
    with pytest.raises(ModelError, match="discrete-time"):
        LinearModel.from_control(control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], 0.01))
    with pytest.raises(ModelError, match="2 inputs names"):
        LinearModel.from_control(ss, inputs=["a", "b"])


def test_frequency_response_csv_reads_into_pandas(tmp_path):
    """The CSV starts with ``#`` provenance lines: ``pandas.read_csv(path, comment='#')`` reads it."""
    from minirotor.ident.response import FrequencyResponse

    model = load_preset("r50-hover").model()
    fr = FrequencyResponse.from_model(model, np.geomspace(1.0, 10.0, 5), outputs=("p",), inputs=("lat",))
    path = fr.to_csv(tmp_path / "fr.csv")
    frame = pd.read_csv(path, comment="#")
    assert list(frame.columns[:9]) == ["output", "input", "omega", "H_real", "H_imag", "coherence",
                                       "random_error", "magnitude_db", "phase_deg"]
    np.testing.assert_allclose(frame["omega"], fr.omega, rtol=1e-15)  # written with repr: exact
    np.testing.assert_allclose(frame["H_real"] + 1j * frame["H_imag"], fr.H[0, 0], rtol=1e-15)
