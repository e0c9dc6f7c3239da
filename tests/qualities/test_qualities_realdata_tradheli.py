"""Issue 18, done-when: the TradHeli example identified from the real chirp gives flying qualities
consistent with its own modes.

``examples/tradheli_x8_roll.toml`` (p' = L_p p + L_b b, tau_f b' = -b + B_lat lat) identified by its
header command has L_p = +1.74 1/s.  The seed's formula of names, -L_b tau_f, printed -14.3 1/s for
its effective damping; the model's matrices give (L_p)_e = L_p, its unstable mode.  Skips (saying
so) without ../shared/data/real.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from minirotor.cli import main
from minirotor.model import Preset
from minirotor.qualities import flying_qualities, residualize

pytestmark = pytest.mark.realdata

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def identified(tmp_path_factory, request) -> Path:
    from tests.conftest import real_data_dir  # the same folder the real_data fixture uses

    folder = real_data_dir()
    path = None if folder is None else folder / "tradheli_x8_roll_mixer_chirp.csv"
    if path is None or not path.exists():
        pytest.skip("tradheli_x8_roll_mixer_chirp.csv not found in ../shared/data/real or $MINIROTOR_REAL_DATA")
    out = tmp_path_factory.mktemp("x8") / "x8-roll.toml"
    code = main(["identify", str(path), "--start", str(EXAMPLES / "tradheli_x8_roll.toml"), "--mapping",
                 str(EXAMPLES / "tradheli_x8_roll_mapping.toml"), "--band-all", "1", "60", "--band", "p/lat=3:50",
                 "--quiet", "--json", "-o", str(out)])
    assert code == 0
    return out


def test_tradheli_flying_qualities_agree_with_its_modes(identified, capsys):
    capsys.readouterr()
    preset = Preset.from_file(identified)
    model = preset.model()
    lp = preset.parameters.value("Lp")
    assert lp == pytest.approx(1.74, abs=0.01)  # the header's measured L_p = +1.7 1/s
    unstable = [m for m in model.modes() if m.eigenvalue.real > 0]
    assert len(unstable) == 1 and unstable[0].eigenvalue.real == pytest.approx(lp, rel=1e-9)
    fq = flying_qualities(preset)
    # the effective damping is the model's unstable roll mode, and residualize(model, ["b"]) agrees
    assert fq.roll_bare.damping == pytest.approx(lp, rel=1e-12)
    assert fq.roll_bare.damping == pytest.approx(residualize(model, ["b"]).A[0, 0], rel=1e-12)
    assert fq.roll_bare.damping != pytest.approx(-preset.parameters.value("Lb") * preset.parameters.value("tau_f"),
                                                 rel=0.5)  # not the -14.3 1/s of the closed form
    # no steady state, so no rate sensitivity or time constant; the reason names the mode
    assert fq.roll_bare.rate_sensitivity is None and fq.roll_bare.time_constant is None
    assert f"time to double {math.log(2) / lp:.3g} s" in fq.roll_bare.absent["time_constant"]
    assert fq.roll is None and "no stabilizer-bar state" in fq.absent["roll"]  # flybarless
    # the qualities verb names the instability instead of failing on the phase
    assert main(["qualities", str(identified)]) == 0
    out = capsys.readouterr().out
    assert f"unstable mode of the model: λ = {lp:+.3g} 1/s" in out and "no bandwidth" in out
    assert main(["qualities", str(identified), "--json"]) == 0
    v = json.loads(capsys.readouterr().out)["vehicles"][0]
    assert v["qualities"]["roll_bare"]["damping"] == pytest.approx(lp, rel=1e-12)
    assert v["qualities"]["roll_bare"]["time_constant"] is None
    assert np.isfinite(v["frequency"][0]["gain_at_1rad_s"])


def test_tradheli_report_qualities_section_matches_the_modes_table(identified, tmp_path, capsys):
    out = tmp_path / "report"
    assert main(["report", str(identified), "-o", str(out), "--quiet"]) == 0
    md = (out / "report.md").read_text(encoding="utf-8")
    lp = Preset.from_file(identified).parameters.value("Lp")
    assert f"| {lp:.4g} |" in md  # the modes table: the unstable roll mode
    assert f"| Effective damping | 1/s | absent | {lp:.3g} |" in md  # the qualities table: the same mode
    assert "| Rate response time constant | s | absent | absent |" in md
    assert "-14.3" not in md
