"""The atmosphere package takes SI floats (units live at the application's edge,
lightsail.units): Quantities convert through their own methods with their dimension
checked, text is refused with a pointer to the parser, and astropy is never imported."""

import math
import subprocess
import sys

import pytest

from atmosphere import _units, cn2, screens, spectra


def test_import_atmosphere_loads_no_astropy():
    code = "import sys, atmosphere; sys.exit('astropy' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


@pytest.mark.parametrize("call", [
    lambda: spectra.phase_psd(1.0, "10 cm"),
    lambda: cn2.fried_parameter(cn2.hv57(), "1064 nm"),
    lambda: cn2.fried_parameter(cn2.hv57(), 1.064e-6, "30 deg"),
    lambda: screens.opd_to_phase(1.0, "1 um"),
])
def test_text_with_units_is_refused_pointing_at_the_parser(call):
    with pytest.raises(ValueError, match="lightsail.units"):
        call()


def test_quantity_converts_itself_and_its_dimension_is_checked():
    u = pytest.importorskip("astropy.units")
    assert _units.angle(30 * u.deg, "zenith") == pytest.approx(math.radians(30), rel=1e-15)
    assert _units.to_si(5 * u.km / u.s, "m/s", "wind_speed") == 5000.0
    with pytest.raises(ValueError, match="r0"):
        spectra.phase_psd(1.0, 1 * u.s)
    with pytest.raises(ValueError, match="zenith"):
        cn2.fried_parameter(cn2.hv57(), 1e-6, 1 * u.m)


def test_infinite_outer_scale_is_unbounded_in_any_spelling():
    u = pytest.importorskip("astropy.units")
    assert _units.length_or_inf(None, "L0") == _units.length_or_inf(math.inf, "L0") == math.inf
    assert _units.length_or_inf(math.inf * u.km, "L0") == math.inf
    assert _units.length_or_inf(2 * u.km, "L0") == 2000.0
    with pytest.raises(ValueError, match="L0"):
        _units.length_or_inf("inf", "L0")


@pytest.mark.parametrize("bad", [True, math.nan, math.inf, "1"])
def test_booleans_non_finite_and_text_are_refused_naming_the_parameter(bad):
    with pytest.raises(ValueError, match="wavelength"):
        _units.positive(bad, "m", "wavelength")
