"""A small simulated fleet: 3 vehicles × 3 flights of the R-50's roll axis (examples/r50_roll.toml).

Every flight is two lateral sweeps with its own noise seed and a 20 ms equivalent delay on lat; vehicle
``heli-B``'s third flight has a 60 ms delay instead (a slower servo after a repair: the change the fleet
report must name), and ``heli-C``'s second flight is a corrupt log (its CSV cut in the middle of a line
and followed by garbage), which must fail its own row only.  The roll-only model keeps each
identification under a second, so the serial and the distributed run of the tests stay short.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from minirotor.flight.io import write_csv
from minirotor.flight.simulate import simulate_flight_test
from minirotor.model import LinearModel, load_preset

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "r50_roll.toml"
VEHICLES = ("heli-A", "heli-B", "heli-C")
FLIGHTS = ("f1", "f2", "f3")
DELAY = 0.02
CHANGED = ("heli-B", "f3", 0.06)
CORRUPT = ("heli-C", "f2")


def make_fleet(folder: Path) -> Path:
    """Write the fleet's logs and a TOML manifest into ``folder``; return the manifest's path."""
    preset = load_preset(EXAMPLE)
    lines = ["[defaults]", f'start = "{EXAMPLE}"', ""]
    seed = 10
    for v in VEHICLES:
        for f in FLIGHTS:
            seed += 1
            delay = CHANGED[2] if (v, f) == CHANGED[:2] else DELAY
            model = LinearModel.from_parameters(preset.structure, preset.parameters.with_values(tau_lat=delay))
            records = simulate_flight_test(model, axes=("lat",), sweeps_per_axis=2, seed=seed)
            files = []
            for k, rec in enumerate(records, 1):
                path = folder / v / f"{f}_sweep{k}.csv"
                path.parent.mkdir(exist_ok=True)
                write_csv(rec, path)
                files.append(path.relative_to(folder).as_posix())
            if (v, f) == CORRUPT:
                bad = folder / files[0]
                text = bad.read_text()
                bad.write_text(text[: len(text) // 2] + "\n\x00\x01garbage,,\n")
            lines += ["[[entry]]", f'vehicle = "{v}"', f'flight = "{f}"', f"files = {files!r}".replace("'", '"'), ""]
    manifest = folder / "fleet.toml"
    manifest.write_text("\n".join(lines))
    return manifest


@pytest.fixture(scope="session")
def small_fleet(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_fleet(tmp_path_factory.mktemp("fleet"))
