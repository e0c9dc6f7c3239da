"""The reports the browser tests render, built once a session, and the browser that renders them.

Each report kind is built by the command a user types (``minirotor demo``, ``identify --report``,
``report``); the demo and the two vehicle reports are the session's own (tests/conftest.py), which the
text tests of those commands read too.  Every kind is rendered once per width (:func:`rendered`).
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from browser_kinds import EXAMPLES, HOSTILE_TITLE, KINDS, LAYOUT_JS, PROJECT, Width  # noqa: E402
from chromium import INSTALL, Chromium, executable  # noqa: E402

from minirotor.model import load_preset  # noqa: E402


@pytest.fixture(scope="session")
def browser():
    """One headless Chromium for the session; skips (with the install command) where there is none."""
    if executable() is None:
        message = f"no chromium on PATH: the browser tests need Debian's package ({INSTALL}, as root)"
        if os.environ.get("CI"):  # .ci/run installs it: CI must run these tests, not skip them
            pytest.fail(message)
        pytest.skip(message)
    with Chromium() as b:
        yield b


@pytest.fixture(scope="session")
def xcell_identification(tmp_path_factory, cli_run) -> tuple[Path, dict]:
    """README's untrustworthy example: the R-50's simulated flight test identified from the X-Cell preset
    (``simulate r50-hover --axis all``; ``identify sweep_*.csv --start xcell-hover --report``)."""
    from minirotor.errors import ConvergenceWarning

    folder = tmp_path_factory.mktemp("xcell-start")
    code, _, err = cli_run(["simulate", "r50-hover", "--axis", "all", "-o", str(folder / "flight"), "--quiet"])
    assert code == 0, err
    sweeps = sorted(str(p) for p in (folder / "flight").glob("sweep_*.csv"))
    with pytest.warns(ConvergenceWarning):
        code, out, err = cli_run(["identify", *sweeps, "--start", "xcell-hover", "--report", str(folder / "report"),
                               "--json", "--quiet"])
    assert code == 0, err
    return folder / "report", json.loads(out)


@pytest.fixture(scope="session")
def tradheli_identification(tmp_path_factory, cli_run) -> tuple[Path, dict]:
    """The real-data example: examples/tradheli_x8_roll.toml on the TradHeli X8 roll-mixer chirp, as its
    header gives the command."""
    # where tests/conftest.py's real_data_dir looks (that module is not importable from here by name)
    folders = [Path(os.environ["MINIROTOR_REAL_DATA"])] if os.environ.get("MINIROTOR_REAL_DATA") else []
    folders.append(PROJECT.parent / "shared" / "data" / "real")
    chirp = next((f / "tradheli_x8_roll_mixer_chirp.csv" for f in folders
                  if (f / "tradheli_x8_roll_mixer_chirp.csv").exists()), None)
    if chirp is None:
        pytest.skip("real flight logs not found: ../shared/data/real/tradheli_x8_roll_mixer_chirp.csv")
    folder = tmp_path_factory.mktemp("tradheli") / "report"
    code, out, err = cli_run(["identify", str(chirp), "--start", str(EXAMPLES / "tradheli_x8_roll.toml"),
                           "--mapping", str(EXAMPLES / "tradheli_x8_roll_mapping.toml"), "--band-all", "1", "60",
                           "--band", "p/lat=3:50", "--report", str(folder), "--json", "--quiet"])
    assert code == 0, err
    return folder, json.loads(out)


@pytest.fixture(scope="session")
def hostile_vehicle_report(tmp_path_factory, cli_run) -> tuple[Path, dict]:
    """``minirotor report FILE`` of the R-50 preset with a title and a note made of Markdown and HTML."""
    folder = tmp_path_factory.mktemp("hostile")
    preset = load_preset("r50-hover")
    text = preset.to_toml()
    path = folder / "hostile.toml"
    path.write_text(text.replace(f"title = {json.dumps(preset.title)}", f"title = {json.dumps(HOSTILE_TITLE)}"),
                    encoding="utf-8")
    assert HOSTILE_TITLE.splitlines()[0] in path.read_text(encoding="utf-8")
    code, out, err = cli_run(["report", str(path), "-o", str(folder / "report"), "--json"])
    assert code == 0, err
    return folder / "report", json.loads(out)


_RENDERED: dict[tuple[str, str], dict[str, Any]] = {}


@pytest.fixture(scope="session")
def shots(tmp_path_factory) -> Path:
    """Folder of the first-screen screenshots (a test artefact: ``<pytest temp>/browser-shots*/``)."""
    return tmp_path_factory.mktemp("browser-shots")


@pytest.fixture
def rendered(request, browser, shots):
    """``rendered(kind, width)``: the page of ``kind`` measured by layout.js at ``width`` (rendered once a
    session), with ``"data"`` (the command's JSON) and ``"screenshot"`` (the first screen's PNG path)."""

    def render(kind: str, width: Width) -> dict[str, Any]:
        key = (kind, width.name)
        if key not in _RENDERED:
            folder, data = request.getfixturevalue(KINDS[kind].fixture)
            with browser.page(width.width, width.height, mobile=width.mobile) as page:
                page.open(folder / "index.html")
                measured = page.evaluate(LAYOUT_JS)
                shot = shots / f"{kind}-{width.name}.png"
                shot.write_bytes(page.screenshot())
            _RENDERED[key] = {**measured, "data": data, "screenshot": shot, "folder": folder}
        return _RENDERED[key]

    return render
