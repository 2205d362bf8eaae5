"""Scenario files with units (lightsail.scenario): the seed's Table 3, TOML round trip,
unit discipline (a dimensional value without its unit is refused, in a file as at the
CLI), validation messages naming the file and the parameter."""

import dataclasses

import pytest

from kinematics import C, FIELDS
from lightsail.errors import InputError, UnitError
from lightsail.scenario import (default_scenario, load_scenario, scenario_from_dict, scenario_toml,
                                with_overrides)


def test_default_scenario_is_seed_table3_with_4km_aperture():
    """Seed paper Table 3, with D_b = 4 km (the printed "4000 [km]" is a unit misprint)."""
    s = default_scenario()
    assert (s.r0, s.v0, s.v_f, s.dt) == (190e6, 6e3, 60e6, 1e-6)
    assert (s.laser_power, s.aperture_diameter, s.wavelength) == (35e9, 4000.0, pytest.approx(1060e-9, rel=1e-15))
    assert (s.sail_diameter, s.mass, s.reflectivity, s.absorptivity) == (2.0, 1e-3, 0.999, 0.001)
    assert (s.sail_temperature, s.eta_a, s.t_end) == (100.0, 1.0, 600.0)
    assert "lightsail/scenarios/table3.toml" in s.source


def test_scenario_toml_round_trips_exactly(tmp_path):
    s = with_overrides(default_scenario(), {"laser_power": "100 GW", "wavelength": "1064 nm", "name": 'x "quoted"'})
    path = tmp_path / "s.toml"
    path.write_text(scenario_toml(s))
    back = load_scenario(path)
    assert dataclasses.replace(back, source=s.source) == s


def test_scenario_file_with_units_overrides_table3(tmp_path):
    path = tmp_path / "abstract.toml"
    path.write_text('laser_power = "100 GW"\nwavelength = "1064 nm"\nmass = "3.6 g"\nr0 = "60000 km"\n')
    s = load_scenario(path)
    assert (s.laser_power, s.mass, s.r0) == (pytest.approx(1e11), pytest.approx(3.6e-3), pytest.approx(6e7))
    assert s.wavelength == pytest.approx(1064e-9, rel=1e-14)
    assert s.aperture_diameter == 4000.0  # untouched keys keep Table 3
    assert str(path) in s.source


@pytest.mark.parametrize("line", ["wavelength = 1064", "wavelength = 1064.0", 'wavelength = "1064"'])
def test_bare_number_for_a_dimensional_key_in_a_file_is_refused_with_the_unit_hint(tmp_path, line):
    """TOML `wavelength = 1064` used to mean 1064 m (β = 0): now refused, as `--set` is."""
    path = tmp_path / "bare.toml"
    path.write_text(line + "\n")
    with pytest.raises(UnitError, match=r"bare.toml: wavelength needs a unit, e\.g\. 1060nm"):
        load_scenario(path)


def test_dimensionless_keys_stay_plain_numbers_in_a_file(tmp_path):
    path = tmp_path / "plain.toml"
    path.write_text("eta_a = 0.5\nreflectivity = 0.9\nabsorptivity = 0.01\n")
    s = load_scenario(path)
    assert (s.eta_a, s.reflectivity, s.absorptivity) == (0.5, 0.9, 0.01)


def test_python_numbers_are_si_and_text_needs_its_unit():
    s = with_overrides(default_scenario(), {"laser_power": 1e11, "t_end": "300 s"})
    assert (s.laser_power, s.t_end) == (1e11, 300.0)
    with pytest.raises(UnitError, match="sail_diameter needs a unit, e.g. 2m"):
        with_overrides(default_scenario(), {"sail_diameter": "5"})


@pytest.mark.parametrize("key, value, words", [
    ("mass", "-1 g", ["mass", "> 0"]),
    ("sail_diameter", "0 m", ["sail_diameter", "> 0"]),
    ("wavelength", "0 nm", ["wavelength", "> 0"]),
    ("laser_power", "-5 W", ["laser_power", "> 0"]),
    ("v_f", "1 km/s", ["v_f", "v0 < v_f < c"]),
    ("v0", f"{C} m/s", ["v0", "< c"]),
    ("wavelength", "2 s", ["wavelength", "cannot read"]),
    ("reflectivity", 0.9995, ["R + A", "<= 1"]),
])
def test_nonphysical_input_names_parameter_and_constraint(key, value, words):
    with pytest.raises(InputError) as err:
        with_overrides(default_scenario(), {key: value})
    for w in words:
        assert w in str(err.value)


def test_unknown_key_is_rejected_with_the_known_keys():
    with pytest.raises(InputError, match="unknown scenario key.*'wavelenght'.*wavelength"):
        scenario_from_dict({"wavelenght": "1 um"})


def test_invalid_toml_raises_input_error_naming_the_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("mass = = 3\n")
    with pytest.raises(InputError, match="broken.toml.*not a valid TOML"):
        load_scenario(path)


def test_missing_file_raises_input_error_naming_the_file(tmp_path):
    with pytest.raises(InputError, match="cannot read scenario file.*nothere.toml"):
        load_scenario(tmp_path / "nothere.toml")


def test_invalid_value_in_file_names_file_and_parameter(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("reflectivity = 0.9\nabsorptivity = 0.2\n")
    with pytest.raises(InputError, match=r"bad.toml: reflectivity \+ absorptivity must be <= 1"):
        load_scenario(path)


def test_every_key_of_the_built_in_file_is_a_scenario_field():
    assert set(FIELDS) <= {f.name for f in dataclasses.fields(default_scenario())}
