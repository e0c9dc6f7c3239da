"""A zero eigenvalue of A is an integrator mode: damping and time constant None, not nan and inf.

The roll-only model of docs/guide.md §1 without L_v (``remove = ["F[p,v]"]``) has one: nothing feeds
v or phi back into the roll moment.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from minirotor.cli import main
from minirotor.model import LinearModel, load_preset

ROLL_TOML = (Path(__file__).resolve().parents[2] / "examples" / "r50_roll.toml").read_text(encoding="utf-8")


def _model(A):
    n = len(A)
    names = tuple(f"x{i}" for i in range(n))
    return LinearModel(np.array(A, float), np.ones((n, 1)), np.eye(n), np.zeros((n, 1)), names, ("u",), names)


def test_double_integrator_textbook_modes():
    # x'' = -2 x' : eigenvalues 0 (position integrator) and -2 (rate lag, T = 0.5 s, zeta = 1)
    modes = _model([[0.0, 1.0], [0.0, -2.0]]).modes()
    integ, lag = modes
    assert integ.is_integrator and integ.eigenvalue == 0 and integ.frequency == 0.0
    assert integ.damping is None and integ.time_constant is None and not integ.is_stable
    assert integ.dominant_states == ("x0",)
    assert not lag.is_integrator and lag.damping == pytest.approx(1.0, rel=1e-12)
    assert lag.time_constant == pytest.approx(0.5, rel=1e-12)
    assert integ.to_dict()["integrator"] is True and lag.to_dict()["time_constant_s"] == pytest.approx(0.5)


def test_rounding_sized_eigenvalue_is_an_integrator_but_a_slow_mode_is_not():
    assert _model([[1e-15, 0.0], [0.0, -3.0]]).modes()[0].is_integrator  # 1e-15 of |lambda|max = 3: rounding
    slow = _model([[-1e-6, 0.0], [0.0, -3.0]]).modes()[0]  # a real 1e6 s time constant is kept
    assert not slow.is_integrator and slow.time_constant == pytest.approx(1e6, rel=1e-9)


def test_every_r50_mode_keeps_float_damping_and_time_constant():
    for m in load_preset("r50-hover").model().modes():
        assert not m.is_integrator and isinstance(m.damping, float) and isinstance(m.time_constant, float)
        assert math.isfinite(m.damping) and math.isfinite(m.time_constant)


def test_model_verb_prints_and_dumps_the_integrator(tmp_path, capsys):
    path = tmp_path / "roll.toml"
    path.write_text(ROLL_TOML)
    assert main(["model", str(path)]) == 0
    out = capsys.readouterr().out
    assert not re.search(r"\b(nan|inf)\b", out)
    row = next(line for line in out.splitlines() if line.strip().startswith("0 "))
    assert row.split()[:4] == ["0", "0", "integrator", "—"]
    assert "integrator: λ = 0" in out
    assert main(["model", str(path), "--json"]) == 0
    modes = json.loads(capsys.readouterr().out)["modes"]
    assert modes[0]["integrator"] is True and modes[0]["damping"] is None and modes[0]["time_constant_s"] is None
    assert [m["integrator"] for m in modes[1:]] == [False] * 3
    assert modes[1]["time_constant_s"] == pytest.approx(1 / 0.1539, rel=1e-9)  # the side-speed lag -Y_v
