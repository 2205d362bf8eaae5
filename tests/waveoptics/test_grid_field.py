"""Core types: Grid coordinates/frequencies and the immutable Field."""

import numpy as np
import pytest
import astropy.units as u

from waveoptics import Field, Grid, ParameterError


def test_grid_coordinates_are_fft_centred():
    """Index n//2 is the origin for even and odd n (numpy.fft.fftshift convention)."""
    for n in (8, 9):
        g = Grid(n, 0.5)
        assert g.x[n // 2] == 0.0
        np.testing.assert_allclose(np.fft.fftshift(np.fft.fftfreq(n, 0.5)), g.freqs()[0][0])
        assert g.extent == (n * 0.5, n * 0.5)


def test_grid_takes_si_floats_and_quantities_through_their_own_conversion():
    assert Grid(4, 2e-3).dx == pytest.approx(2e-3)
    assert Grid(4, 3 * u.um).dx == pytest.approx(3e-6)
    assert Grid((4, 6), 1.0).shape == (4, 6)


@pytest.mark.parametrize("bad", [0, -1e-3, float("nan"), "3 kg", "abc"])
def test_grid_rejects_bad_pitch(bad):
    with pytest.raises(ParameterError, match="dx"):
        Grid(8, bad)


def _gauss_field(n=64, dx=1e-3, w=8e-3, wavelength=1e-6):
    g = Grid(n, dx)
    return Field(np.exp(-g.r2() / w**2), g, wavelength)


def test_field_is_immutable_and_copies_input():
    data = np.ones((4, 4), complex)
    f = Field(data, Grid(4, 1.0), 1e-6)
    data[0, 0] = 5
    assert f.data[0, 0] == 1
    with pytest.raises(ValueError):
        f.data[0, 0] = 2
    with pytest.raises(Exception):
        f.wavelength = 2e-6


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_field_rejects_non_finite_data(bad):
    data = np.ones((4, 4), complex)
    data[1, 2] = bad
    with pytest.raises(ParameterError, match="NaN or inf"):
        Field(data, Grid(4, 1.0), 1e-6)


@pytest.mark.parametrize("bad", [0, -1e-6, 0 * u.nm, float("nan")])
def test_field_rejects_non_positive_wavelength(bad):
    with pytest.raises(ParameterError, match="wavelength"):
        Field(np.ones((4, 4)), Grid(4, 1.0), bad)


def test_field_power_is_sum_of_irradiance_times_pixel_area():
    """Power of exp(-r²/w²) is π w²/2 (Gaussian integral); sampled sum is spectrally accurate."""
    f = _gauss_field()
    assert f.power == pytest.approx(np.pi * 8e-3**2 / 2, rel=1e-12)


def test_arithmetic_refuses_mismatched_sampling_wavelength_or_curvature():
    f = _gauss_field()
    with pytest.raises(ParameterError, match="sampling"):
        f + _gauss_field(dx=2e-3)
    with pytest.raises(ParameterError, match="wavelength"):
        f + _gauss_field(wavelength=2e-6)
    with pytest.raises(ParameterError, match="curvature"):
        f + f.replace(curvature=0.1)
    np.testing.assert_array_equal((f + f).data, 2 * f.data)
    np.testing.assert_array_equal((2 * f).data, (f * 2).data)


def test_pad_then_crop_is_identity_and_keeps_power():
    f = _gauss_field(n=63)
    g = f.pad((100, 128))
    assert g.power == pytest.approx(f.power, rel=1e-15)
    np.testing.assert_array_equal(g.crop((63, 63)).data, f.data)
    with pytest.raises(ParameterError):
        f.crop((80, 80))


def test_resample_is_exact_for_band_limited_fields():
    """Trigonometric interpolation reproduces a Gaussian sampled far above Nyquist
    (spectrum at the Nyquist frequency exp(-(π w f_N)²) ~ 1e-27, edge value
    exp(-(N dx / 2w)²) ~ 1e-18, so periodic trigonometric interpolation is exact to rounding)."""
    f = _gauss_field(n=64, dx=1e-3, w=5e-3)
    g = Grid(50, 0.77e-3)
    out = f.resample(g)
    np.testing.assert_allclose(out.data, np.exp(-g.r2() / 5e-3**2), atol=1e-13)


def test_with_curvature_keeps_the_physical_field():
    f = _gauss_field().replace(curvature=2.0)
    g = f.with_curvature(-1.0)
    np.testing.assert_allclose(g.physical(), f.physical(), atol=1e-14)


@pytest.mark.parametrize("call, name", [
    (lambda: Grid(4, "2 mm"), "dx"),
    (lambda: Field(np.ones((4, 4)), Grid(4, 1.0), "1064 nm"), "wavelength"),
    (lambda: Grid(4, 3 * u.kg), "dx"),
])
def test_text_and_wrong_dimensions_are_refused_naming_the_parameter(call, name):
    """waveoptics takes SI numbers: text with units is refused (the one parser is
    lightsail.units), a Quantity of the wrong dimension is refused by its own
    conversion; both as ParameterError naming the parameter."""
    with pytest.raises(ParameterError, match=name):
        call()


def test_import_waveoptics_loads_no_astropy():
    """Units only at the edge: the physics package never imports astropy."""
    import subprocess
    import sys

    code = "import sys, waveoptics, waveoptics.efficiency, waveoptics.radiometry; print('astropy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("budget, expected", [("4 GiB", 4 * 2**30), ("10MiB", 10 * 2**20), ("1e9 B", 10**9),
                                              (123456, 123456), (2 * u.GiB, 2 * 2**30)])
def test_memory_budget_reads_bytes_from_int_text_or_quantity(budget, expected):
    from waveoptics._units import to_bytes

    assert to_bytes(budget) == expected
