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


EXT_N, EXT_L0, EXT_COUNT = 16, 100.0, 800
EXT_LAGS = np.array([1, 8, 16, 32, 64, 128])   # rows: 1 px ... 8 widths


@pytest.fixture(scope="module")
def ribbons():
    """800 seeded ribbons, 16 px wide (history 4 widths), 12 widths extruded, last 10 kept."""
    rng = np.random.default_rng([7, 100])
    ext = screens.extruder(EXT_N, DX, R0, L0=EXT_L0)
    strip = screens.start_strip(ext, rng, count=EXT_COUNT)
    ribbon = screens.extrude(ext, strip, rng, rows=12 * EXT_N, keep_all=True)[:, -10 * EXT_N:]
    return ext, strip, ribbon


def _se(d):
    return d.mean(0), d.std(0, ddof=1) / math.sqrt(len(d))


def test_extruded_ribbon_structure_function_matches_its_exact_expectation(ribbons):
    """Along-flow D of extruded ribbons at 1 px ... 8 widths vs the estimator's exact mean,
    propagated through X = A Z + B ξ from the strip's exact covariance (Assémat et al.
    2006; screens.extruded_structure_function), two-sided within 4 SE. At 8 widths a
    10-width ribbon offers only 2 widths of start rows, so one ribbon's estimate has a
    relative spread ~1.3 (SE 4.6 % here): the old 4-SE-vs-theory check with 100-200 ribbons
    let a ratio of 0.66 (573 vs 864 rad²) pass. Here 4 SE must stay below that 34 %."""
    ext, _, ribbon = ribbons
    mean, se = _se(screens.structure_function_estimate(ribbon, EXT_LAGS, axis=-2))
    exact = screens.extruded_structure_function(ext, EXT_LAGS, rows=12 * EXT_N, keep=10 * EXT_N)
    assert np.all(np.abs(mean - exact) < Z * se), ((mean - exact) / se, se / exact)
    assert Z * se[-1] < 0.34 * exact[-1]


def test_extruded_rows_across_flow_are_von_karman(ribbons):
    """Each new row has the exact von Kármán C_xx (conditional Gaussian, Assémat et al.
    2006): across-flow D at 1, 4, 15 px vs von Kármán (Schmidt 2010 ch. 9) within 4 SE."""
    _, _, ribbon = ribbons
    lags = np.array([1, 4, EXT_N - 1])
    mean, se = _se(screens.structure_function_estimate(ribbon, lags, axis=-1))
    theory = spectra.structure_function(lags * DX, R0, EXT_L0)
    assert np.all(np.abs(mean - theory) < Z * se), ((mean - theory) / se, se / theory)


@pytest.mark.parametrize("L0", [100.0, 1e4])
def test_extruded_expectation_is_von_karman_within_the_stencil_memory(L0):
    """The exact expectation (no sampling error) equals von Kármán to 1e-3 up to 4 widths
    (the stencil's history) and is 2-3 % low at 8 widths, where only the sparse
    Fried & Clark (2008) rows remember: the true bias of this extruder, derived."""
    ext = screens.extruder(EXT_N, DX, R0, L0=L0)
    exact = screens.extruded_structure_function(ext, EXT_LAGS, rows=12 * EXT_N, keep=10 * EXT_N)
    ratio = exact / spectra.structure_function(EXT_LAGS * DX, R0, L0)
    assert np.all(np.abs(ratio[:-1] - 1) < 1e-3), ratio
    assert 0.97 < ratio[-1] < 0.99, ratio


def test_start_strip_structure_function_is_its_screen_models(ribbons):
    """The start strip is a crop of a "sampled" screen: its D along both axes at 1, 2, 8 px
    matches that model's exact expectation within 4 SE (Paulson et al. 2019 sampling,
    Schmidt 2010 §9.3 band limit), which is 7-8 % below von Kármán at 1 px (nothing above
    Nyquist) — resolved: von Kármán is rejected there by > 4 SE."""
    ext, strip, _ = ribbons
    lags = np.array([1, 2, 8])
    expected = screens.expected_structure_function(screens.start_strip_model(ext), lags * DX)
    theory = spectra.structure_function(lags * DX, R0, EXT_L0)
    for axis in (-1, -2):
        mean, se = _se(screens.structure_function_estimate(strip, lags, axis=axis))
        assert np.all(np.abs(mean - expected) < Z * se), ((mean - expected) / se, axis)
        assert theory[0] - mean[0] > Z * se[0]
    assert 0.91 < expected[0] / theory[0] < 0.935 and abs(expected[-1] / theory[-1] - 1) < 0.005


def test_extruded_covariance_first_row_is_the_conditional_of_the_strip():
    """Independent check of the recursion on one row: Cov(X, X) = A C_ZZ Aᵀ + B Bᵀ equals
    the von Kármán row covariance when C_ZZ is von Kármán (Assémat et al. 2006 eq. 6) —
    here C_ZZ is the strip's, so the identity is checked through Cov(X, Z) = A C_ZZ."""
    ext = screens.extruder(8, DX, R0, L0=EXT_L0, history=12)
    C = screens.extruded_covariance(ext, 1)
    h, w = ext.history, ext.width
    z = (h - ext.stencil[:, 0]) * w + ext.stencil[:, 1]
    assert np.allclose(C[h * w:, z], ext.A @ C[np.ix_(z, z)], rtol=1e-12, atol=1e-9)
    assert np.allclose(C, C.T, rtol=0, atol=1e-9)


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
                            wind_speed=10 * math.sqrt(2), dt=1e-3, steps=2, wind_direction=math.radians(45))
    err = (f[1][1:, 1:] - f[0][:-1, :-1])[6:-6, 6:-6]
    d1 = float(spectra.structure_function(DX, R0, 100.0))
    assert np.mean(err**2) < 0.1 * d1


def test_opd_screens_are_phase_times_wavelength_over_two_pi():
    """OPD = φ λ / 2π (wavelength-independent); the same seed gives the same draws."""
    kw = dict(count=3, L0=50.0)
    phase = screens.phase_screens(32, DX, R0, np.random.default_rng(3), wavelength=1e-6, **kw)
    opd = screens.opd_screens(32, DX, R0, np.random.default_rng(3), wavelength=1e-6, **kw)
    assert np.allclose(opd, phase * 1e-6 / (2 * math.pi), rtol=1e-14, atol=0)
    assert np.allclose(screens.opd_to_phase(opd, 2e-6), phase / 2, rtol=1e-14)
    other = screens.phase_screens(32, DX, R0, np.random.default_rng(4), wavelength=1e-6, **kw)
    assert not np.allclose(phase, other)


def test_coarse_pixel_is_refused_saying_by_how_much():
    with pytest.raises(ValueError, match=r"dx = 0\.08 m is 2x coarser than r0/2 = 0\.04 m"):
        screens.phase_screens(32, 0.08, 0.08, np.random.default_rng(0))
    with pytest.warns(UserWarning, match="resolve_r0=False"):
        assert screens.phase_screens(32, 0.08, 0.08, np.random.default_rng(0), resolve_r0=False).shape == (1, 32, 32)


def test_unresolved_screens_warn_with_the_missing_subpixel_variance():
    """resolve_r0=False with dx > r0/2 warns (stacklevel: the caller's line), naming the
    parameter, the missing variance ∫ Φ outside the Nyquist square (0.231 rad² at dx = r0,
    Kolmogorov; checked by 2-D quadrature, Schmidt 2010 §9.3) and the dx that satisfies it;
    resolved screens and extruders do not warn."""
    from scipy import integrate
    with pytest.warns(UserWarning, match=r"resolve_r0=False.*0\.231 rad².*dx <= 0\.04 m") as rec:
        screens.phase_screens(32, 0.08, 0.08, np.random.default_rng(0), resolve_r0=False)
    assert rec[0].filename == __file__
    with pytest.warns(UserWarning, match="resolve_r0=False"):
        screens.extruder(8, 0.08, 0.08, L0=100.0, resolve_r0=False)
    fn, c = 0.5 / 0.08, spectra.PSD_COEFFICIENT * 0.08 ** (-5 / 3)
    inner = integrate.dblquad(lambda fy, fx: c * (fx**2 + fy**2) ** (-11 / 6), fn, 60 * fn,
                              lambda fx: 0.0, lambda fx: fx, epsrel=1e-10)[0]
    tail = 2 * math.pi * c * 0.6 * (60 * fn) ** (-5 / 3) / 8   # beyond 60 f_N, one octant
    assert screens.subpixel_variance(0.08, 0.08) == pytest.approx(8 * (inner + tail), rel=2e-3)
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        screens.phase_screens(32, 0.04, 0.08, np.random.default_rng(0), resolve_r0=False)
        screens.start_strip(screens.extruder(8, 0.04, 0.08, L0=100.0), np.random.default_rng(0))


def test_storage_screens_hold_phase_to_float32_precision():
    """A Kolmogorov "sampled" screen carries a ~1e6 rad piston: cast to float32 as is it is
    rounded by up to 2^-24 × 1e6 ≈ 0.06 rad. storage_screens removes each screen's mean
    in float64 first: float32 data + the float64 piston reproduce the draw to
    storage_rounding_error (≈ 1e-6 rad), and differences are untouched."""
    model = screens.screen_model(64, DX, R0, method="sampled")
    raw = screens.screens_from_model(model, np.random.default_rng(9), 3)
    cube, piston = screens.storage_screens(model, np.random.default_rng(9), 3)
    assert cube.dtype == np.float32 and np.max(np.abs(piston)) > 1e4
    naive = np.max(np.abs(raw.astype(np.float32) - raw))
    bound = screens.storage_rounding_error(raw - raw.mean(axis=(-2, -1), keepdims=True))
    err = np.max(np.abs(cube.astype(float) + piston[:, None, None] - raw))
    assert err <= bound + 1e-9 * np.max(np.abs(piston)) and bound < 1e-4 < 1e-2 < naive
    assert np.allclose(cube.mean(axis=(-2, -1)), 0, atol=1e-5)


def test_expected_filtered_variance_of_a_pixel_difference_is_the_structure_function():
    """Σ W |ŵ|² with w = δ(x + r) − δ(x) is 2 Σ W [1 − cos 2π f·r] (Wiener–Khinchin), the
    expected_structure_function, along x and y, for every method (1e-10)."""
    for method in screens.METHODS:
        m = screens.screen_model(64, DX, R0, L0=30.0, method=method)
        w = np.zeros((2, 64, 64))
        w[:, 10, 10] = -1
        w[0, 10, 15] = w[1, 13, 10] = 1
        got = screens.expected_filtered_variance(m, w)
        ref = [screens.expected_structure_function(m, 5 * DX), screens.expected_structure_function(m, 3 * DX, math.pi / 2)]
        assert np.allclose(got, np.ravel(ref), rtol=1e-10), method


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
        data, hdr, piston = h[0].data, h[0].header, h["PISTON"].data["PISTON"]
    assert data.shape == (3, 32, 32) and png.stat().st_size > 0
    assert (hdr["PIXSCALE"], hdr["R0"], hdr["L0"], hdr["WAVELEN"], hdr["METHOD"], hdr["SEED"], hdr["BUNIT"]) == \
        (0.01, 0.1, 100.0, 5e-7, "sampled", 1, "rad")
    assert hdr["PISTONRM"] is True and 0 < hdr["QUANTERR"] < 1e-14 and "float64" in hdr["PRECISN"]
    again = screens.phase_screens(32, 0.01, 0.1, np.random.default_rng(1), count=3, L0=100.0)
    assert np.allclose(data + piston[:, None, None], again, rtol=0, atol=4 * np.spacing(np.abs(again).max()))
    assert np.allclose(data.mean(axis=(1, 2)), 0, atol=1e-12)


def test_cli_screens_float32_keeps_the_phase_to_its_precision_and_is_byte_reproducible(tmp_path):
    """float32 data + float64 piston recover the draw to QUANTERR (not the 0.06-0.125 rad
    of a float32 cast with a 1e6 rad piston in), and two runs give identical bytes."""
    from astropy.io import fits

    from lightsail.cli import main
    argv = ["atmosphere", "screens", "--n", "32", "--dx", "1cm", "--r0", "10cm", "--count", "2", "--seed", "3",
            "--quiet", "--out"]
    assert main([*argv, str(tmp_path / "a.fits")]) == 0
    assert main([*argv, str(tmp_path / "b.fits")]) == 0
    assert (tmp_path / "a.fits").read_bytes() == (tmp_path / "b.fits").read_bytes()
    with fits.open(tmp_path / "a.fits") as h:
        data, hdr, piston = h[0].data, h[0].header, h["PISTON"].data["PISTON"]
        history = "\n".join(str(x) for x in hdr["HISTORY"])
    draw = screens.phase_screens(32, 0.01, 0.1, np.random.default_rng(3), count=2)
    err = np.abs(data.astype(float) + piston[:, None, None] - draw).max()
    assert data.dtype.name == "float32" and np.abs(piston).max() > 1e4
    assert err <= hdr["QUANTERR"] * (1 + 1e-6) + np.spacing(np.abs(draw).max()) and hdr["QUANTERR"] < 1e-5
    assert "created_utc" not in history and "fft_backend" in history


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
