"""Vehicle lookup by loose name and by model preset."""

import pytest

from minirotor.scaling.vehicles import load_vehicle


@pytest.mark.parametrize(("name", "expected"), [
    ("cmu r-50", "CMU R-50"), ("CMU-R50", "CMU R-50"), ("mit x-cell", "MIT X-Cell"), ("uh1h", "UH-1H"),
    # a preset names the flight-tested airframe: the vehicle whose weight is the preset's physical W
    ("r50-hover", "CMU R-50"), ("xcell-hover", "MIT X-Cell"),
])
def test_loose_and_preset_names_find_the_vehicle(name, expected):
    assert load_vehicle(name).name == expected


def test_unknown_vehicle_lists_the_shipped_ones():
    with pytest.raises(ValueError, match="shipped vehicles: UH-1H"):
        load_vehicle("bell-206")
