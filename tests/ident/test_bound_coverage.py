"""The trustworthy-but-far fit of issue 19, kept: a flight test of validation/independent_sim.py (not
minirotor's simulator) on which the residual-level bound max(c·s, f)·CR put τ_f 4.9 bounds from the
truth while the verdict said trustworthy.  Why it was missed: the fit's residuals run correlated along
frequency (a delay–τ_f trade: both cyclic delays 1.5–2 ms long, τ_f 6 % short), so s·CR,
which assumes independent residuals, is 2.5× too small for τ_f.  The calibrated bound is now c_i times
the sandwich bound of the residuals (minirotor.ident.hac), which sees the correlation; measured on the
separate calibration and check sets of validation/bound_coverage.py (docs/conventions.md)."""

from __future__ import annotations

import json
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_the_fit_the_residual_level_bound_missed_is_within_its_calibrated_bound(monkeypatch):
    sys.path.insert(0, str(ROOT / "validation"))
    try:
        import independent_sim as sim
    finally:
        sys.path.remove(str(ROOT / "validation"))
    import minirotor as mr
    from minirotor.flight.io import read_csv
    from minirotor.ident.accuracy import CRAMER_RAO_FACTORS, CRAMER_RAO_FLOOR

    # validation/servo_study.py --case fast --seeds 10:11: 2 % noise, L_b, M_a x2.5, tau_f, tau_s /1.58
    monkeypatch.setattr(sim, "NOISE_FRAC", 0.02)
    monkeypatch.setattr(sim, "SERVO_TAU", 0.0)
    monkeypatch.setattr(sim, "FAST_ROTOR", True)
    preset = mr.load_preset("r50-hover")
    with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim.main(tmp, 10, 1, quiet=True)
        vdir = Path(tmp) / "v1_rand"
        truth = json.loads((vdir / "truth.json").read_text())["truth"]
        result = mr.identify([read_csv(vdir / f"sweep_{a}.csv") for a in sim.INPUTS], preset.structure,
                             preset.parameters)
    acc = result.fit.accuracy
    i = acc.index("tau_f")
    err = result.fit.parameters.value("tau_f") - truth["tau_f"]
    cr, s = float(acc.cramer_rao[i]), acc.residual_std
    assert result.trustworthy
    # measured: tau_f -6.4 % of the truth, 1.25 plain CR; the previous bound max(1.85 s, 0.12) CR: 4.9 of them
    assert err / truth["tau_f"] == pytest.approx(-0.064, abs=0.01)
    assert abs(err) / cr == pytest.approx(1.25, abs=0.1)
    assert abs(err) / (cr * max(1.85 * s, CRAMER_RAO_FLOOR)) > 4.5
    # the residuals are correlated: the sandwich is 2.5x s·CR (measured 2.49; > 2 asserted), and with it tau_f
    # lies within 3 calibrated bounds (measured 2.36)
    assert float(acc.robust_cramer_rao[i]) > 2.0 * s * cr
    cal = float(acc.calibrated_cramer_rao[i])
    assert cal == pytest.approx(CRAMER_RAO_FACTORS["tau_f"] * float(acc.robust_cramer_rao[i]), rel=1e-12)
    assert abs(err) / cal < 3.0
    assert np.isfinite(cal) and "tau_f" not in result.not_determined
