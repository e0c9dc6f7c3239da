"""Shared test fixtures: seeded random generators, the real-data folder, the random-vehicle generator."""

from __future__ import annotations

import importlib.util
import os
import re
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

PROJECT_ROOT = Path(__file__).resolve().parents[1]

# The library never chooses a matplotlib backend; the tests draw off screen (a test importing pyplot
# would otherwise open windows on a desktop).
os.environ.setdefault("MPLBACKEND", "Agg")


def real_data_dir() -> Path | None:
    """The folder of real flight logs: ``<project>/../shared/data/real`` or ``$MINIROTOR_REAL_DATA``."""
    candidates = [PROJECT_ROOT.parent / "shared" / "data" / "real"]
    if os.environ.get("MINIROTOR_REAL_DATA"):
        candidates.insert(0, Path(os.environ["MINIROTOR_REAL_DATA"]))
    for c in candidates:
        if c.is_dir():
            return c
    return None


def pytest_report_header(config: pytest.Config) -> list[str]:
    """Say at the top of every run where the real flight logs were looked for, and what was found, so a
    run without them does not skip their tests silently."""
    folder = real_data_dir()
    if folder is not None:
        return [f"minirotor real flight logs: {folder}"]
    return ["minirotor real flight logs: NOT FOUND (looked in ../shared/data/real beside the checkout); set "
            "MINIROTOR_REAL_DATA=/path/to/logs to run the realdata tests, which skip without them"]


@pytest.fixture
def real_data() -> Path:
    """Path of the real-data folder; skips the test when it is absent."""
    folder = real_data_dir()
    if folder is None:
        pytest.skip("real flight logs not found: ../shared/data/real beside the checkout (or $MINIROTOR_REAL_DATA)")
    return folder


@pytest.fixture
def real_data_or_none() -> Path | None:
    """Path of the real-data folder, or None when it is absent (for tests that run partly without it)."""
    return real_data_dir()


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator: every random test is reproducible."""
    return np.random.default_rng(20040101)


@pytest.fixture(scope="session")
def random_vehicles() -> ModuleType:
    """``validation/random_vehicles.py`` as a module (the validation scripts are not a package)."""
    spec = importlib.util.spec_from_file_location("random_vehicles", PROJECT_ROOT / "validation" / "random_vehicles.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


# ------------------------------------------------------------------------------------- built reports
# Reports that several test modules read (the browser tests render them): each is built once a session.
def _cli(argv: list[str]) -> tuple[int, str, str]:
    import contextlib
    import io

    from minirotor.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="session")
def cli_run():
    """``minirotor ARGS`` in process: ``cli_run(argv) -> (exit code, stdout, stderr)``."""
    return _cli


@pytest.fixture(scope="session")
def demo_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    """``minirotor demo --json --report DIR``, once: (the report folder, the JSON it printed)."""
    import json

    folder = tmp_path_factory.mktemp("demo") / "report"
    code, out, err = _cli(["demo", "--json", "--report", str(folder)])
    assert code == 0, err
    return folder, json.loads(out)


@pytest.fixture(scope="session")
def vehicle_report_compared(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    """``minirotor report r50-hover --compare xcell-hover -o DIR --json``, once."""
    import json

    folder = tmp_path_factory.mktemp("report-compared")
    code, out, err = _cli(["report", "r50-hover", "--compare", "xcell-hover", "-o", str(folder), "--json"])
    assert code == 0, err
    return folder, json.loads(out)


@pytest.fixture(scope="session")
def vehicle_report_scaled(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    """``minirotor report xcell-hover --scale 2 --law froude -o DIR --json``, once."""
    import json

    folder = tmp_path_factory.mktemp("report-scaled")
    code, out, err = _cli(["report", "xcell-hover", "--scale", "2", "--law", "froude", "-o", str(folder), "--json"])
    assert code == 0, err
    return folder, json.loads(out)


_PERCENT = re.compile(r"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|inf|nan)\s*%", re.I)


def huge_percentages(text: str, limit: float = 1e6) -> list[str]:
    """Every printed percentage in ``text`` above ``limit`` % (or not finite): issue 18's "no meaningless
    numbers" (a delay's "I = 6.49e+41 %").  Returns the offending snippets."""
    out = []
    for m in _PERCENT.finditer(text):
        number = float(m.group(1))
        if not np.isfinite(number) or abs(number) > limit:
            out.append(text[max(0, m.start() - 40):m.end()])
    return out


@pytest.fixture
def no_huge_percentages():
    """A check that fails with the offending snippets when a text prints a percentage above 10⁶ %."""
    def check(text: str, where: str) -> None:
        bad = huge_percentages(text)
        assert not bad, f"{where} prints percentages above 1e6 %: {bad}"

    return check
