"""FrequencyResponse: validation, selection, CSV round trip, python-control export."""

from __future__ import annotations

import numpy as np
import pytest

from minirotor.errors import EstimationError
from minirotor.ident.response import FrequencyResponse
from minirotor.model import load_preset


def _response(rng):
    omega = np.geomspace(0.5, 30, 25)
    H = rng.standard_normal((2, 3, 25)) + 1j * rng.standard_normal((2, 3, 25))
    g2 = rng.uniform(0, 1, (2, 3, 25))
    return FrequencyResponse(omega, H, g2, 0.1 * (1 - g2), ("p", "q"), ("lat", "lon", "col"), "composite-conditioned",
                             {"windows": [3.0, 10.0], "counts": {"siso": 1}})


def test_csv_round_trip_is_exact(rng, tmp_path):
    fr = _response(rng)
    back = FrequencyResponse.from_csv(fr.to_csv(tmp_path / "fr.csv"))
    np.testing.assert_array_equal(back.omega, fr.omega)
    np.testing.assert_array_equal(back.H, fr.H)
    np.testing.assert_array_equal(back.coherence, fr.coherence)
    np.testing.assert_array_equal(back.random_error, fr.random_error)
    assert (back.outputs, back.inputs, back.method) == (fr.outputs, fr.inputs, fr.method)
    assert back.provenance["windows"] == [3.0, 10.0]


def test_pair_select_and_errors(rng):
    fr = _response(rng)
    H, g2 = fr.pair("q", "lon")
    np.testing.assert_array_equal(H, fr.H[1, 1])
    sub = fr.select(["q"], ["col", "lat"])
    np.testing.assert_array_equal(sub.H[0, 0], fr.H[1, 2])
    assert sub.H.shape == (1, 2, 25)
    with pytest.raises(EstimationError, match="output 'r' is not in the response"):
        fr.pair("r", "lat")
    with pytest.raises(EstimationError, match="expected"):
        FrequencyResponse(fr.omega, fr.H[:, :2], fr.coherence, fr.random_error, fr.outputs, fr.inputs)
    with pytest.raises(EstimationError, match=r"\[0, 1\]"):
        FrequencyResponse(fr.omega, fr.H, fr.coherence + 1, fr.random_error, fr.outputs, fr.inputs)
    assert not fr.H.flags.writeable


def test_from_model_and_to_control_agree_with_the_model():
    model = load_preset("r50-hover").model()
    omega = np.geomspace(0.5, 40, 30)
    fr = FrequencyResponse.from_model(model, omega, outputs=["p", "q"], inputs=["lat", "lon"])
    np.testing.assert_array_equal(fr.coherence, 1.0)
    frd = fr.to_control()
    np.testing.assert_allclose(frd.frdata, model.frequency_response(omega, ["p", "q"], ["lat", "lon"]), rtol=1e-12)
    np.testing.assert_allclose(frd.omega, omega)
    assert list(frd.input_labels) == ["lat", "lon"] and list(frd.output_labels) == ["p", "q"]
    # python-control evaluates the response itself at the stored points
    np.testing.assert_allclose(frd.eval(omega[3])[0, 0], fr.H[0, 0, 3], rtol=1e-12)


def test_biased_flags_default_false_and_travel_through_select_pair_data_and_csv(rng, tmp_path):
    fr = _response(rng)
    assert fr.biased.shape == fr.H.shape and not fr.biased.any() and not fr.biased.flags.writeable
    flags = rng.uniform(size=fr.H.shape) < 0.3
    fr = FrequencyResponse(fr.omega, fr.H, fr.coherence, fr.random_error, fr.outputs, fr.inputs, fr.method,
                           fr.provenance, biased=flags)
    np.testing.assert_array_equal(fr.select(["q"], ["col", "lat"]).biased[0], flags[1][[2, 0]])
    np.testing.assert_array_equal(fr.pair_data("q", "col").biased, flags[1, 2])
    path = fr.to_csv(tmp_path / "fr.csv")
    assert path.read_text().splitlines()[5].endswith(",biased")  # after the magic, method, provenance, units lines
    back = FrequencyResponse.from_csv(path)
    np.testing.assert_array_equal(back.biased, flags)
    with pytest.raises(EstimationError, match="biased must be a bool array"):
        FrequencyResponse(fr.omega, fr.H, fr.coherence, fr.random_error, fr.outputs, fr.inputs, biased=flags[:1])


def test_csv_without_the_biased_column_reads_with_no_flags_and_each_pair_omega_is_checked(rng, tmp_path):
    fr = _response(rng)
    lines = fr.to_csv(tmp_path / "fr.csv").read_text().splitlines()
    old = [",".join(line.split(",")[:-1]) if not line.startswith("#") else line for line in lines]
    (tmp_path / "old.csv").write_text("\n".join(old) + "\n")
    back = FrequencyResponse.from_csv(tmp_path / "old.csv")
    assert not back.biased.any()
    np.testing.assert_array_equal(back.H, fr.H)
    # the second pair's omega differs from the first's: named, not silently replaced
    rows = old[5:]
    cells = rows[1 + 25].split(",")  # first row of pair p/lon
    cells[2] = repr(float(cells[2]) * 1.01)
    rows[1 + 25] = ",".join(cells)
    (tmp_path / "bad.csv").write_text("\n".join(old[:5] + rows) + "\n")
    with pytest.raises(EstimationError, match="p/lon has its own omega grid"):
        FrequencyResponse.from_csv(tmp_path / "bad.csv")


def test_phase_is_anchored_at_the_most_coherent_point_of_each_run():
    """A response with true phase -120° ... -250°: coherent (γ² 0.9) from point 5 on, noisy before. The
    coherent run is unwrapped outwards from its most coherent point, whose value is wrapped in
    (-180°, 180°]; the noisy start cannot shift it by 360°, whatever np.unwrap from point 0 would do."""
    omega = np.geomspace(1, 10, 30)
    true = np.radians(np.linspace(-120.0, -250.0, 30))
    noisy = true.copy()
    noisy[:5] = np.radians([170.0, -10.0, 100.0, -170.0, 60.0])  # incoherent points
    g2 = np.full(30, 0.9)
    g2[:5] = 0.1
    g2[8] = 0.99  # the anchor: true phase -156° there
    H = np.exp(1j * noisy)[None, None]
    fr = FrequencyResponse(omega, H, g2[None, None], np.zeros((1, 1, 30)), ("p",), ("lat",))
    ph = np.degrees(fr.phase()[0, 0])
    np.testing.assert_allclose(ph[5:], np.degrees(true[5:]), atol=1e-9)
    assert -180 < ph[8] <= 180
    # the noisy points (steps of up to 180°) take the turn nearest the first coherent value, -120°
    np.testing.assert_allclose(ph[:5], [-190.0, -10.0, -260.0, -170.0, -300.0], atol=1e-9)
    unwrapped_from_start = np.degrees(np.unwrap(np.angle(H[0, 0])))
    assert not np.allclose(unwrapped_from_start[5:], np.degrees(true[5:]))  # what the old phase did

def test_csv_carries_column_and_signal_units_read_back_compatibly(tmp_path):
    """Issue 21: the responses CSV states its units.  A ``# units:`` line (every column) and a
    ``# signal units:`` JSON line above the unchanged header row: readers that skip comment lines (the
    earlier minirotor reader, a spreadsheet) read the same columns; the signal units come back in
    ``provenance["signal_units"]``; a file without them (written before) still reads."""
    omega = np.geomspace(1.0, 10.0, 5)
    H = np.exp(-1j * omega)[None, None] * 3.0
    fr = FrequencyResponse(omega, H, np.full((1, 1, 5), 0.9), np.full((1, 1, 5), 0.05), ("p",), ("lat",))
    path = fr.to_csv(tmp_path / "fr.csv", units={"p": "rad/s", "lat": "1", "q": "rad/s"})
    lines = path.read_text().splitlines()
    units_line = next(line for line in lines if line.startswith("# units:"))
    assert "omega rad/s" in units_line and "phase_deg deg" in units_line and "magnitude_db dB" in units_line
    assert next(line for line in lines if line.startswith("# signal units:")) == \
        '# signal units: {"p": "rad/s", "lat": "1"}'  # only the response's own signals
    body = [line for line in lines if not line.startswith("#")]
    assert body[0].split(",") == ["output", "input", "omega", "H_real", "H_imag", "coherence", "random_error",
                                  "magnitude_db", "phase_deg", "biased"]
    back = FrequencyResponse.from_csv(path)
    assert back.provenance["signal_units"] == {"p": "rad/s", "lat": "1"}
    np.testing.assert_array_equal(back.H, fr.H)
    # written again without units=: the units come from the provenance
    again = back.to_csv(tmp_path / "again.csv")
    assert '# signal units: {"p": "rad/s", "lat": "1"}' in again.read_text()
    # a file of the earlier format (no units lines) reads with no signal units
    old = "\n".join(line for line in lines if not line.startswith(("# units:", "# signal units:")))
    (tmp_path / "old.csv").write_text(old + "\n")
    assert "signal_units" not in FrequencyResponse.from_csv(tmp_path / "old.csv").provenance
    bad = "\n".join(line if not line.startswith("# signal units:") else "# signal units: [1, 2]" for line in lines)
    (tmp_path / "bad.csv").write_text(bad + "\n")
    with pytest.raises(EstimationError, match="signal units"):
        FrequencyResponse.from_csv(tmp_path / "bad.csv")
