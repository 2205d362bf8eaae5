"""Phase screens: mean structure function vs each method's exact expectation and vs
von Kármán theory (seeded, two-sided, tolerances from the standard error), extruded
screens over many widths, exact Fourier shifts and bad input."""

import math

import numpy as np
import pytest

from atmosphere import screens, spectra

N, DX, R0 = 256, 0.01, 0.1
LAGS = np.array([2, 8, 32, N // 4, N // 2])   # pixels: 2 px ... N/4 ... N/2
Z = 4.0   # two-sided: a false failure per comparison has probability 6e-5 for Gaussian means


def _mean_and_se(s, lags):
    """Mean of the per-screen D estimates (x and y averaged per screen) and its standard
    error over screens (screens are independent; x and y of one screen are not)."""
    d = 0.5 * (screens.structure_function_estimate(s, lags, -1)
               + screens.structure_function_estimate(s, lags, -2))
    return d.mean(0), d.std(0, ddof=1) / math.sqrt(len(d))


@pytest.fixture(scope="module")
def measured():
    """200 seeded 256² screens per method and outer scale (the issue's setting)."""
    out = {}
    for i, L0 in enumerate((100.0, 1e4)):
        for j, method in enumerate(screens.METHODS):
            rng = np.random.default_rng([2026, i, j])   # one stream per case, no reuse
            model = screens.screen_model(N, DX, R0, L0=L0, method=method)
            mean, se = _mean_and_se(screens.screens_from_model(model, rng, 200), LAGS)
            expected = screens.expected_structure_function(model, LAGS * DX)
            out[L0, method] = (mean, se, expected, spectra.structure_function(LAGS * DX, R0, L0))
    return out


@pytest.mark.parametrize("L0", [100.0, 1e4])
@pytest.mark.parametrize("method", screens.METHODS)
def test_screen_structure_function_matches_its_exact_expectation(measured, method, L0):
    """The mean over 200 screens agrees with 2 Σ W [1 − cos 2π f·r] of the frequencies and
    weights the method samples (module notes; Lane et al. 1992) within 4 standard errors."""
    mean, se, expected, _ = measured[L0, method]
    assert np.all(np.abs(mean - expected) < Z * se), (mean / expected, se / expected)


@pytest.mark.parametrize("L0", [100.0, 1e4])
def test_sampled_screen_structure_function_matches_von_karman(measured, L0):
    """Goal of issue 5: within ±5 % of von Kármán (Schmidt 2010 ch. 9) from 2 px to N/4
    and ±10 % at N/2, for the method's exact expectation, and for the measured mean
    within that band widened by 4 standard errors."""
    mean, se, expected, theory = measured[L0, "sampled"]
    band = np.where(LAGS < N // 2, 0.05, 0.10)
    assert np.all(np.abs(expected / theory - 1) <= band), expected / theory
    assert np.all(np.abs(mean - theory) <= band * theory + Z * se), (mean / theory, se / theory)


@pytest.mark.parametrize("method", ["fft", "subharmonic"])
def test_fft_and_lane_screens_miss_low_orders_detectably(measured, method):
    """The test has power: at N/2 with L0 = 10 km the FFT (~1/6 of D) and 3-level Lane
    subharmonic screens (~0.7, the peers' 0.66) are rejected against theory by > 4 SE."""
    mean, se, _, theory = measured[1e4, method]
    assert (theory[-1] - mean[-1]) > Z * se[-1]


def test_expected_structure_function_of_fft_lattice_equals_wiener_khinchin():
    """For the FFT lattice, 2 Σ W [1 − cos] equals 2 [ΣW − C(r)] with C the inverse FFT of
    the weights (Wiener–Khinchin theorem): an independent evaluation."""
    model = screens.screen_model(64, DX, R0, L0=30.0, method="fft")
    c = np.fft.fft2(model.lattice_weights).real
    lags = np.arange(1, 33)
    independent = 2 * (model.lattice_weights.sum() - c[0, lags])
    assert np.allclose(screens.expected_structure_function(model, lags * DX), independent, rtol=1e-12)
    along_y = screens.expected_structure_function(model, lags * DX, direction=math.pi / 2)
    assert np.allclose(along_y, 2 * (model.lattice_weights.sum() - c[lags, 0]), rtol=1e-12)


@pytest.mark.parametrize("L0", [100.0, 1e4])
def test_extruded_screen_keeps_along_flow_statistics_over_many_widths(L0):
    """Extruded rows (Assémat et al. 2006 with a Fried & Clark 2008 sparse stencil): the
    along-flow D at 1/2, 1, 2, 4 and 8 screen widths over a ribbon of 10 widths (all rows
    extruded) agrees with von Kármán within 4 SE over 200 seeded ribbons, as does the
    across-flow D (rows are conditionally exact)."""
    n = 32
    rng = np.random.default_rng([7, int(L0)])
    ext = screens.extruder(n, DX, R0, L0=L0)
    strip = screens.start_strip(ext, rng, count=200)
    ribbon = screens.extrude(ext, strip, rng, rows=12 * n, keep_all=True)[:, -10 * n:]
    lags = np.array([n // 2, n, 2 * n, 4 * n, 8 * n])
    d = screens.structure_function_estimate(ribbon, lags, axis=-2)
    mean, se = d.mean(0), d.std(0, ddof=1) / math.sqrt(len(d))
    theory = spectra.structure_function(lags * DX, R0, L0)
    assert np.all(np.abs(mean - theory) < Z * se), (mean / theory, se / theory)
    across = screens.structure_function_estimate(ribbon, [1, 4, 16, n - 1], axis=-1)
    m2, se2 = across.mean(0), across.std(0, ddof=1) / math.sqrt(len(across))
    th2 = spectra.structure_function(np.array([1, 4, 16, n - 1]) * DX, R0, L0)
    assert np.all(np.abs(m2 - th2) < Z * se2), (m2 / th2, se2 / th2)


def test_extrusion_requires_finite_outer_scale():
    with pytest.raises(ValueError, match="L0 must be finite"):
        screens.extruder(16, DX, R0, L0=math.inf)


@pytest.mark.parametrize("n", [32, 33])
def test_integer_fourier_shift_equals_roll(n):
    """Shift theorem: a whole-pixel phase ramp is an exact circular shift (to 1e-12)."""
    a = np.random.default_rng(1).standard_normal((n, n + 2))
    assert np.max(np.abs(screens.fourier_shift(a, 3, -5) - np.roll(a, (-5, 3), axis=(0, 1)))) < 1e-12


def test_two_half_shifts_equal_one_whole_for_band_limited_arrays():
    """Phase ramps compose (e^{−iπk/n})² = e^{−2πik/n}; exact (1e-12) when the Nyquist bin is
    empty, as it must be for any real shift operator (module notes)."""
    rng = np.random.default_rng(2)
    spec = np.fft.fft2(rng.standard_normal((32, 32)))
    spec[16, :] = 0
    spec[:, 16] = 0
    a = np.fft.ifft2(spec).real
    half = screens.fourier_shift(screens.fourier_shift(a, 0.5, 0.5), 0.5, 0.5)
    assert np.max(np.abs(half - np.roll(a, (1, 1), axis=(0, 1)))) < 1e-12
    parts = screens.fourier_shift(screens.fourier_shift(a, 0.3, -0.2), 0.45, -0.6)
    assert np.max(np.abs(parts - screens.fourier_shift(a, 0.75, -0.8))) < 1e-12


def test_fourier_rotation_of_a_gaussian_matches_the_rotated_gaussian():
    """Three-shear rotation (Larkin et al. 1997) of a well-sampled Gaussian vs the analytic
    rotated Gaussian (band-limited to < 1e-13 of its peak): 1e-10."""
    x = np.arange(64) - 32
    for theta in (0.3, math.pi / 2, 2.3, -2.0):
        c, s = math.cos(theta), math.sin(theta)
        g = np.exp(-((x[None, :] - 5) ** 2 + (x[:, None] - 1) ** 2) / 20.0)
        ref = np.exp(-((x[None, :] - (5 * c - s)) ** 2 + (x[:, None] - (5 * s + c)) ** 2) / 20.0)
        assert np.max(np.abs(screens.fourier_rotate(g, theta) - ref)) < 1e-10


@pytest.mark.parametrize("direction", [0.0, math.pi / 2, math.pi, -math.pi / 2])
def test_frozen_flow_whole_pixel_steps_are_exact_translations(direction):
    """φ_t(x) = φ_0(x − v t): with v dt = 1 px along an axis, frame k equals frame 0
    translated by k pixels on the overlap, to rounding (1e-12)."""
    f = screens.frozen_flow(32, DX, R0, np.random.default_rng(5), L0=100.0, wind_speed=10.0,
                            dt=1e-3, steps=4, wind_direction=direction)
    ux, uy = round(math.cos(direction)), round(math.sin(direction))
    for k in (1, 3):
        moved = np.roll(f[0], (k * uy, k * ux), axis=(0, 1))
        sl = (slice(max(k * uy, 0), 32 + min(k * uy, 0)), slice(max(k * ux, 0), 32 + min(k * ux, 0)))
        assert np.max(np.abs(f[k][sl] - moved[sl])) < 1e-12


def test_frozen_flow_subpixel_and_diagonal_steps_approximate_translation():
    """Diagonal flow of √2 px per step moves the screen by (1, 1) px; the band-limited Fourier
    shift/rotation of a screen with power up to Nyquist cannot be exact: the residual
    variance must stay below 10 % of D(1 px) (aliasing of the spectrum's corners)."""
    f = screens.frozen_flow(48, DX, R0, np.random.default_rng(6), L0=100.0,
                            wind_speed=10 * math.sqrt(2), dt=1e-3, steps=2, wind_direction="45 deg")
    err = (f[1][1:, 1:] - f[0][:-1, :-1])[6:-6, 6:-6]
    d1 = float(spectra.structure_function(DX, R0, 100.0))
    assert np.mean(err**2) < 0.1 * d1


def test_opd_screens_are_phase_times_wavelength_over_two_pi():
    """OPD = φ λ / 2π (wavelength-independent); the same seed gives the same draws."""
    kw = dict(count=3, L0=50.0)
    phase = screens.phase_screens(32, DX, R0, np.random.default_rng(3), wavelength=1e-6, **kw)
    opd = screens.opd_screens(32, DX, R0, np.random.default_rng(3), wavelength="1 um", **kw)
    assert np.allclose(opd, phase * 1e-6 / (2 * math.pi), rtol=1e-14, atol=0)
    assert np.allclose(screens.opd_to_phase(opd, 2e-6), phase / 2, rtol=1e-14)
    other = screens.phase_screens(32, DX, R0, np.random.default_rng(4), wavelength=1e-6, **kw)
    assert not np.allclose(phase, other)


def test_coarse_pixel_is_refused_saying_by_how_much():
    with pytest.raises(ValueError, match=r"dx = 0\.08 m is 2x coarser than r0/2 = 0\.04 m"):
        screens.phase_screens(32, "8 cm", "8 cm", np.random.default_rng(0))
    assert screens.phase_screens(32, 0.08, 0.08, np.random.default_rng(0), resolve_r0=False).shape == (1, 32, 32)


@pytest.mark.parametrize("kwargs, error, word", [
    (dict(r0=0.0), ValueError, "r0"), (dict(r0=-0.1), ValueError, "r0"),
    (dict(L0=0.01, l0=0.02), ValueError, "l0"), (dict(method="zernike"), ValueError, "method"),
    (dict(count=0), ValueError, "count"), (dict(n=31), ValueError, "even"),
])
def test_bad_screen_input_is_refused(kwargs, error, word):
    args = dict(n=32, dx=DX, r0=R0, rng=np.random.default_rng(0)) | kwargs
    with pytest.raises(error, match=word):
        screens.phase_screens(**args)


def test_rng_must_be_a_generator():
    with pytest.raises(TypeError, match="Generator"):
        screens.phase_screens(32, DX, R0, 42)


def test_cli_screens_writes_fits_cube_with_header_and_preview(tmp_path, capsys):
    """`lightsail atmosphere screens` writes phase [rad] with pitch, r0, L0, wavelength,
    method and seed in the header, reproducibly from the seed, plus a PNG preview."""
    from astropy.io import fits

    from lightsail.cli import main
    out, png = tmp_path / "s.fits", tmp_path / "p.png"
    argv = ["atmosphere", "screens", "--n", "32", "--dx", "1cm", "--r0", "10cm", "--outer-scale", "100m",
            "--count", "3", "--seed", "1", "--out", str(out), "--plot", str(png), "--dtype", "float64", "--quiet"]
    assert main(argv) == 0
    with fits.open(out) as h:
        data, hdr = h[0].data, h[0].header
    assert data.shape == (3, 32, 32) and png.stat().st_size > 0
    assert (hdr["PIXSCALE"], hdr["R0"], hdr["L0"], hdr["WAVELEN"], hdr["METHOD"], hdr["SEED"], hdr["BUNIT"]) == \
        (0.01, 0.1, 100.0, 5e-7, "sampled", 1, "rad")
    again = screens.phase_screens(32, 0.01, 0.1, np.random.default_rng(1), count=3, L0=100.0)
    assert np.array_equal(data, again)


@pytest.mark.parametrize("extra, word", [
    (["--r0=-1cm"], "r0"), (["--r0", "10cm", "--outer-scale", "1mm", "--inner-scale", "2mm"], "l0"),
    (["--r0", "1cm"], "coarser"),
])
def test_cli_screens_bad_input_exits_2_with_one_line(extra, word, tmp_path, capsys):
    from lightsail.cli import main
    argv = ["atmosphere", "screens", "--dx", "1cm", "--seed", "1", "--out", str(tmp_path / "x.fits"), *extra]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and word in err[0], err
    assert not (tmp_path / "x.fits").exists()
