"""Vehicle files are read by the one TOML reader of presets (minirotor._toml): the same checks, ScalingError."""

import pytest

from minirotor.errors import MissingQuantityError, ModelError, ScalingError
from minirotor.model import Preset
from minirotor.scaling import load_vehicle
from minirotor.scaling.vehicles import Vehicle


@pytest.mark.parametrize(("content", "match"), [
    ("", "is empty; expected a vehicle TOML file"),
    (b"\x89PNG\r\n", "is not UTF-8 text \\(byte 0x89 at offset 0\\)"),
    ('name = "x"\nweight = [\n', "is not valid TOML"),
])
def test_bad_vehicle_files_name_the_file(tmp_path, content, match):
    path = tmp_path / "v.toml"
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    with pytest.raises(ScalingError, match=match) as info:
        Vehicle.from_file(path)
    assert repr(str(path)) in str(info.value)
    with pytest.raises(ModelError, match=match.replace("vehicle", "preset")):  # presets: same reader
        Preset.from_file(path)


def test_directory_missing_file_and_missing_quantity(tmp_path):
    with pytest.raises(ScalingError, match="is a directory; expected a vehicle TOML file"):
        Vehicle.from_file(tmp_path)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_vehicle(tmp_path / "none.toml")
    with pytest.raises(ScalingError, match="unknown vehicle 'Chinook'"):
        load_vehicle("Chinook")
    r50 = load_vehicle("R-50")
    with pytest.raises(MissingQuantityError, match="does not give 'rotor_polar'") as info:
        r50["rotor_polar"]
    assert isinstance(info.value, KeyError) and str(info.value).startswith("vehicle ")  # unquoted message
