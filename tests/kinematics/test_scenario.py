"""The SI Scenario of the kinematics: validation of values, Quantities converted
through their own methods, text refused (scenario files and text with units are read
by lightsail.scenario, tests/lightsail/test_scenario.py)."""

import dataclasses
import subprocess
import sys

import pytest

from kinematics import C, FIELDS, Scenario

# The seed's Table 3 with D_b = 4 km, in SI (lightsail/scenarios/table3.toml reads to these).
TABLE3 = Scenario(name="Seed Table 3", r0=190e6, v0=6e3, v_f=60e6, t_end=600.0, dt=1e-6, laser_power=35e9,
                  eta_a=1.0, aperture_diameter=4000.0, wavelength=1060e-9, sail_diameter=2.0, mass=1e-3,
                  reflectivity=0.999, absorptivity=0.001, sail_temperature=100.0)


def test_import_kinematics_loads_no_astropy():
    code = "import sys, kinematics; sys.exit('astropy' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


def test_accel_scale_is_seed_eq12_at_rest():
    """a_s = η_a P_l (A + 2R)/(m c): seed eqs. 7, 10, 12-13 at η_b = 1, β = 0."""
    assert TABLE3.accel_scale == pytest.approx(35e9 * 1.999 / (1e-3 * 299792458.0), rel=1e-15)


def test_speed_of_light_is_the_si_definition():
    assert C == 299792458.0


@pytest.mark.parametrize("key, value, words", [
    ("mass", 0.0, ["mass", "> 0"]),
    ("mass", -1e-3, ["mass", "> 0"]),
    ("reflectivity", -0.1, ["reflectivity", ">= 0"]),
    ("absorptivity", -1e-3, ["absorptivity", ">= 0"]),
    ("reflectivity", 0.9995, ["R + A", "<= 1"]),
    ("v0", -1.0, ["v0", "0 <= v0 < c"]),
    ("v0", C, ["v0", "< c"]),
    ("sail_diameter", 0.0, ["sail_diameter", "> 0"]),
    ("aperture_diameter", -4000.0, ["aperture_diameter", "> 0"]),
    ("wavelength", 0.0, ["wavelength", "> 0"]),
    ("r0", 0.0, ["r0", "> 0"]),
    ("laser_power", -5.0, ["laser_power", "> 0"]),
    ("eta_a", 1.5, ["eta_a", "(0, 1]"]),
    ("v_f", 1e3, ["v_f", "v0 < v_f < c"]),
    ("mass", float("nan"), ["mass", "finite"]),
    ("mass", True, ["mass", "boolean"]),
])
def test_nonphysical_input_names_parameter_and_constraint(key, value, words):
    with pytest.raises(ValueError) as err:
        TABLE3.replace(**{key: value})
    for w in words:
        assert w in str(err.value)


def test_text_is_refused_pointing_at_the_parser():
    with pytest.raises(ValueError, match="wavelength.*lightsail"):
        TABLE3.replace(wavelength="1064 nm")


def test_quantities_convert_through_their_own_methods_with_the_dimension_checked():
    u = pytest.importorskip("astropy.units")
    s = TABLE3.replace(laser_power=100 * u.GW, wavelength=1064 * u.nm, v0=6 * u.km / u.s)
    assert (s.laser_power, s.v0) == (pytest.approx(1e11, rel=1e-15), pytest.approx(6e3, rel=1e-15))
    assert s.wavelength == pytest.approx(1064e-9, rel=1e-15)
    with pytest.raises(ValueError, match="wavelength"):
        TABLE3.replace(wavelength=2 * u.s)


def test_unknown_key_is_rejected_with_the_known_keys():
    with pytest.raises(ValueError, match="unknown scenario key.*'wavelenght'.*wavelength"):
        TABLE3.replace(wavelenght=1e-6)


def test_every_field_has_an_si_unit_written_in_records():
    assert set(FIELDS) <= {f.name for f in dataclasses.fields(TABLE3)}
    record = TABLE3.as_dict()
    assert record["v0"] == {"value": 6e3, "unit": "m / s"} and record["eta_a"]["unit"] == ""
