"""Vehicle files: format, provenance, units, user vehicles, scaling a vehicle."""

from __future__ import annotations

import pytest

from minirotor.scaling import MACH, Vehicle, load_vehicle, scale_vehicle, vehicle_characteristics, vehicle_names


def test_every_shipped_value_has_a_source_and_derived_ones_say_so():
    for name in vehicle_names():
        v = load_vehicle(name)
        for key, q in v.quantities.items():
            assert q.source, f"{name} {key} has no source"
            assert q.derived == q.source.startswith("derived"), f"{name} {key}: derived flag and source disagree"


def test_lookup_is_case_insensitive_and_unknown_names_fail_clearly():
    assert load_vehicle("cmu r-50").name == "CMU R-50"
    with pytest.raises(ValueError, match="unknown vehicle 'Chinook'.*UH-1H"):
        load_vehicle("Chinook")
    with pytest.raises(FileNotFoundError):
        load_vehicle("missing.toml")


def test_user_vehicle_in_other_units(tmp_path):
    f = tmp_path / "mine.toml"
    f.write_text(
        'name = "Mine"\n[weight]\nvalue = 20.0\nsource = "scale"\n'
        '[radius]\nvalue = 2.0\nunit = "ft"\nsource = "tape"\n'
        '[rotor_speed]\nvalue = 1500\nunit = "rpm"\nsource = "tach"\n'
    )
    v = load_vehicle(f)
    assert v.radius == pytest.approx(0.6096) and v.rotor_speed == pytest.approx(157.08, rel=1e-4)
    c = vehicle_characteristics(v)
    assert c.thrust_to_weight_max is None and c.tip_reynolds is None  # no blade data: not computed
    assert Vehicle.from_file(_roundtrip(v, tmp_path)).quantities == v.quantities


def _roundtrip(v, tmp_path):
    p = tmp_path / "out.toml"
    p.write_text(v.to_toml())
    return p


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ('name = "x"\n[weight]\nvalue = 1.0\nsource = "s"\n', "lacks the required quantity 'radius'"),
        ('name = "x"\n[weight]\nvalue = 1.0\n', r"\[weight\] needs at least 'value' and 'source'"),
        ('name = "x"\n[mass]\nvalue = 1.0\nsource = "s"\n', "unknown entry 'mass'"),
        ('name = "x"\n[weight]\nvalue = 1.0\nunit = "m"\nsource = "s"\n', "converts to 'm', expected 'N'"),
        ('name = "x"\n[weight]\nvalue = "heavy"\nsource = "s"\n', "'heavy' is not a number"),
        ('name = "x"\nweight = [\n', "not valid TOML"),
    ],
)
def test_bad_vehicle_files_are_rejected_with_the_reason(tmp_path, text, match):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(ValueError, match=match):
        Vehicle.from_file(f)


def test_negative_radius_is_rejected(tmp_path):
    f = tmp_path / "neg.toml"
    f.write_text(
        'name = "x"\n[weight]\nvalue = 1.0\nsource = "s"\n[radius]\nvalue = -1.0\nsource = "s"\n'
        '[rotor_speed]\nvalue = 10.0\nsource = "s"\n'
    )
    with pytest.raises(ValueError, match="radius = -1.0 must be positive"):
        Vehicle.from_file(f)


def test_mach_scaled_r50_is_an_xcell_sized_rotor():
    x = scale_vehicle(load_vehicle("R-50"), MACH, 2.0)
    assert x.radius == pytest.approx(0.76) and x.rotor_speed == pytest.approx(178.0)
    assert x.weight == pytest.approx(431.0 / 8) and x["blade_area"] == pytest.approx(0.3364 / 4)
    assert "heave_acceleration_max" not in scale_vehicle(load_vehicle("CMU R-50"), MACH, 2.0).quantities
    assert all(q.derived for k, q in x.quantities.items() if k in ("radius", "weight", "rotor_speed"))
    # tip Mach unchanged, T_max/W doubled (Mach law)
    c0, c1 = vehicle_characteristics("R-50"), vehicle_characteristics(x)
    assert float(c1.tip_mach) == pytest.approx(float(c0.tip_mach))
    assert float(c1.thrust_to_weight_max) == pytest.approx(2 * float(c0.thrust_to_weight_max))


def test_shipped_vehicle_round_trips_through_to_toml(tmp_path):
    v = load_vehicle("R-50")
    p = tmp_path / "r50.toml"
    p.write_text(v.to_toml())
    w = Vehicle.from_file(p)
    assert (w.quantities, w.printed, w.printed_notes, w.preset) == (v.quantities, v.printed, v.printed_notes, v.preset)
