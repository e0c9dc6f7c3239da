"""Start-up cost of the command line: which modules ``import minirotor.cli`` pulls in.

``minirotor --version`` and every verb's argument parsing must not pay for numpy, scipy, matplotlib or
python-control (scipy.signal alone took ~1 s on a 2-core machine); the verbs import them when they run. The
check is on the module list reported by ``python -X importtime`` in a fresh interpreter, not on a time,
so it cannot flake on a busy machine.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
HEAVY = ("numpy", "scipy", "matplotlib", "control", "pandas")


def _imported(code: str) -> set[str]:
    env = dict(os.environ, PYTHONPATH=str(SRC) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    done = subprocess.run([sys.executable, "-X", "importtime", "-c", code], env=env, check=True,
                          capture_output=True, text=True)
    names = set()
    for line in done.stderr.splitlines():
        if line.startswith("import time:") and "|" in line:
            names.add(line.rsplit("|", 1)[1].strip())
    assert "minirotor" in names, done.stderr[-2000:]  # the parse found the import lines
    return names


def _heavy(names: set[str]) -> list[str]:
    return sorted(n for n in names if any(n == h or n.startswith(h + ".") for h in HEAVY))


@pytest.mark.parametrize("code", [
    "import minirotor.cli",
    "import minirotor.cli; minirotor.cli.build_parser()",  # what `minirotor --version` and --help run
    "import minirotor",
])
def test_start_up_imports_no_heavy_module(code: str) -> None:
    assert _heavy(_imported(code)) == []


def test_front_door_names_still_resolve() -> None:
    """The lazy front door gives the same objects as the layer packages."""
    import minirotor as mr
    from minirotor.flight import FlightRecord
    from minirotor.model import load_preset

    assert mr.load_preset is load_preset and mr.FlightRecord is FlightRecord
    assert "load_preset" in dir(mr)
    with pytest.raises(AttributeError, match="no_such_name"):
        mr.no_such_name  # noqa: B018


def test_using_a_verb_does_import_scipy_linalg() -> None:
    """The check above can fail: the same parse sees scipy.linalg once the model layer is used."""
    assert "scipy.linalg" in _imported("import minirotor; minirotor.LinearModel")


def test_the_frequency_responses_do_not_import_scipy_signal() -> None:
    """scipy.signal (with scipy.interpolate and scipy.stats: 0.8 s of CPU, a third of a `minirotor
    frequency` run, measured) and scipy.optimize are imported only by the functions that use them."""
    names = _imported("import minirotor.ident.frespid, minirotor.flight.readers, minirotor.cli.frequency")
    assert not {"scipy.signal", "scipy.interpolate", "scipy.optimize"} & names


def test_a_frequency_run_imports_no_scipy_at_all(tmp_path: Path) -> None:
    """``minirotor frequency`` uses numpy alone: scipy (0.3 s of imports through scipy.linalg, pulled in
    by the simulator and the model when the layer packages imported every module; 2.56 s for four
    120 s sweeps against a 1.5 s target, issue 18) is not imported by any module the run touches, and
    minirotor._threads limits scipy's BLAS without importing it."""
    import numpy as np

    t = np.arange(3000) * 0.02
    rng = np.random.default_rng(0)
    lat = rng.standard_normal(t.size)
    rows = np.column_stack([t, lat, np.convolve(lat, [0.5, 0.3, 0.1])[:t.size] + 0.1 * rng.standard_normal(t.size)])
    csv = tmp_path / "sweep.csv"
    np.savetxt(csv, rows, delimiter=",", header="time,lat,p", comments="", fmt="%.17g")
    env = dict(os.environ, PYTHONPATH=str(SRC) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    done = subprocess.run([sys.executable, "-X", "importtime", "-m", "minirotor", "frequency", str(csv), "-o",
                           str(tmp_path / "out.csv"), "--quiet", "--band", "1", "20"], env=env, capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    assert (tmp_path / "out.csv").exists()
    names = {line.rsplit("|", 1)[1].strip() for line in done.stderr.splitlines()
             if line.startswith("import time:") and "|" in line}
    assert "minirotor.ident.frespid" in names  # the parse saw the run's imports
    assert sorted(n for n in names if n == "scipy" or n.startswith("scipy.")) == []
