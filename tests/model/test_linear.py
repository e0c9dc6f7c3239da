"""LinearModel: R-50 eigenvalues, DC gain, frequency response and simulation against scipy/python-control."""

import control
import numpy as np
import pytest
import scipy.signal

from minirotor.errors import ModelError, UnstableModelWarning
from minirotor.model import LinearModel, load_preset

# docs/vehicles.md §1.3: eigenvalues of A = M⁻¹F for the R-50 preset's conversion
# (seed angular values, smaller N_v/N_w). Printed to 3 decimals, so the tolerance is 0.0015.
R50_EIGENVALUES = [
    0.307 + 0.094j, -0.402 + 0.086j, -0.608 + 0j, -1.705 + 8.191j,
    -2.667 + 11.561j, -6.197 + 8.199j, -20.316 + 4.741j,
]


@pytest.fixture(scope="module")
def r50():
    return load_preset("r50-hover").model()


def test_r50_eigenvalues_match_vehicle_data(r50):
    lam = r50.eigenvalues()
    upper = lam[lam.imag >= -1e-9]
    assert len(upper) == len(R50_EIGENVALUES)
    for expected in R50_EIGENVALUES:
        assert np.min(np.abs(upper - expected)) < 0.0015, expected


def test_modes_report_frequency_and_damping(r50):
    modes = r50.modes()
    assert len(modes) == 7
    unstable = [m for m in modes if not m.is_stable]
    assert len(unstable) == 1 and unstable[0].frequency == pytest.approx(abs(0.307 + 0.094j), abs=2e-3)
    rf = min(modes, key=lambda m: abs(m.eigenvalue - (-1.705 + 8.191j)))
    assert rf.frequency == pytest.approx(8.366, abs=2e-3)
    assert rf.damping == pytest.approx(1.705 / 8.366, abs=1e-3)
    assert rf.is_oscillatory and {"q", "p"} & set(rf.dominant_states)


def test_frequency_response_at_zero_is_dc_gain(r50):
    H = r50.frequency_response(np.array([1e-9]))[:, :, 0]
    assert np.allclose(H.real, r50.dc_gain(), rtol=1e-6, atol=1e-9)
    assert np.allclose(H.imag, 0.0, atol=1e-6)


def test_frequency_response_matches_python_control(r50):
    omega = np.logspace(-1, 2, 200)
    ours = r50.frequency_response(omega)
    theirs = control.frequency_response(r50.to_control(), omega)
    H = theirs.magnitude * np.exp(1j * theirs.phase)
    assert np.allclose(ours, H, rtol=1e-9, atol=1e-12)


def test_frequency_response_delay_is_exact_phase_shift(r50):
    delayed = LinearModel(r50.A, r50.B, r50.C, r50.D, r50.states, r50.inputs, r50.outputs, (0.05, 0.0, 0.0, 0.02))
    omega = np.array([1.0, 10.0])
    pair = (["p"], ["lat", "col"])
    ratio = delayed.frequency_response(omega, *pair) / r50.frequency_response(omega, *pair)
    assert np.allclose(ratio[0, 0], np.exp(-1j * omega * 0.05))
    assert np.allclose(ratio[0, 1], np.exp(-1j * omega * 0.02))
    # to_control represents delays by Padé approximants: close at low frequency
    pade = control.frequency_response(delayed.to_control(pade_order=5), omega)
    H = pade.magnitude * np.exp(1j * pade.phase)
    assert np.allclose(H[:, :, 0], delayed.frequency_response(omega)[:, :, 0], rtol=1e-6, atol=1e-9)


def test_simulate_matches_scipy_lsim_with_zero_order_hold(r50, rng):
    t = np.arange(0, 5, 0.01)
    u = rng.normal(size=(4, t.size)) * 0.05
    ours = r50.simulate(t, u)
    _, y, x = scipy.signal.lsim((r50.A, r50.B, r50.C, r50.D), u.T, t, interp=False)
    assert np.allclose(ours.outputs, y.T, rtol=1e-8, atol=1e-10)
    resp = control.forced_response(r50.to_control().sample(0.01, "zoh"), t, u)
    assert np.allclose(ours.outputs, resp.outputs, rtol=1e-8, atol=1e-10)


def test_simulate_fractional_delay_equals_fine_step_simulation(r50):
    """A 0.037 s delay on a 0.01 s ZOH input equals a 0.001 s simulation with a 37-sample shift."""
    delayed = LinearModel(r50.A, r50.B, r50.C, r50.D, r50.states, r50.inputs, r50.outputs, (0.037, 0, 0, 0))
    t = np.arange(0, 3, 0.01)
    u = np.zeros((4, t.size))
    u[0, 10:60] = 0.1
    u[0, 60:110] = -0.1
    coarse = delayed.simulate(t, u)
    tf = np.arange(0, 3, 0.001)
    uf = np.repeat(u, 10, axis=1)
    uf = np.concatenate([np.zeros((4, 37)), uf[:, :-37]], axis=1)
    fine = r50.simulate(tf, uf)
    assert np.allclose(coarse.outputs, fine.outputs[:, ::10], rtol=1e-8, atol=1e-10)


def test_unstable_long_simulation_warns(r50):
    t = np.arange(0, 60, 0.05)
    with pytest.warns(UnstableModelWarning, match="unstable"):
        r50.simulate(t, {"lat": np.zeros(t.size)})


def test_singular_mass_matrix_is_refused():
    preset = load_preset("r50-hover")
    # the presets bound time constants below by 1 ms (docs/conventions.md): a zero is refused as a bound
    with pytest.raises(ModelError, match=r"tau_f' = 0.0 lies outside its bounds \[0.001, inf\]"):
        preset.parameters.with_values(tau_f=0.0)
    widened = preset.parameters.bound("tau_f", lower=0.0).with_values(tau_f=0.0)
    with pytest.raises(ModelError, match="M is singular"):
        preset.with_parameters(widened).model()


def test_select_keeps_labels(r50):
    sub = r50.select(outputs=["p", "q"], inputs=["lat"])
    assert sub.outputs == ("p", "q") and sub.inputs == ("lat",)
    with pytest.raises(ModelError, match="not in the model"):
        r50.select(outputs=["zz"])
