"""The pruned FFTW transfer step (issue 16) equals the whole-transform path of scipy.fft
to rounding, for every padding, output window, odd sizes and both dtypes; cached plans
are re-pointed, never stale."""

import numpy as np
import pytest

from waveoptics import Field, Grid
from waveoptics._fft import FFTWBackend, ScipyBackend
from waveoptics.propagators import _apply_half, _build_asm, angular_spectrum


@pytest.mark.parametrize("n, pad, n_out", [(32, 2, None), (30, 2, 40), (33, 3, 21), (32, 1, 16)])
@pytest.mark.parametrize("dtype, tol", [(np.complex128, 1e-12), (np.complex64, 2e-5)])
def test_pruned_transfer_equals_whole_transforms(n, pad, n_out, dtype, tol, rng):
    g = Grid(n, 1e-4)
    data = (rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n))).astype(dtype)
    f = Field(data, g, 1.064e-6)
    be = FFTWBackend(effort="FFTW_ESTIMATE", wisdom=False)
    for z in (0.05, 0.2):  # the second call reuses the cached plans on new buffers
        a = angular_spectrum(f, z, pad=pad, n_out=n_out, backend=be).data
        b = angular_spectrum(f, z, pad=pad, n_out=n_out, backend=ScipyBackend()).data
        np.testing.assert_allclose(a, b, rtol=0, atol=tol * np.abs(b).max())


def test_transfer_function_half_and_mirror_match_direct_evaluation():
    shape, dx, z, wl = (12, 9), 1e-4, 0.3, 1.064e-6
    half = _build_asm(shape, np.complex128, dx, z, wl, 1.0, False)  # rows 0..N/2; row N - i is row i
    h = np.ones(shape, complex)
    _apply_half(h, half)
    fy, fx = np.fft.fftfreq(shape[0], dx)[:, None], np.fft.fftfreq(shape[1], dx)[None, :]
    s = (wl * fx) ** 2 + (wl * fy) ** 2
    ref = np.exp(1j * (-2 * np.pi / wl * z * s / (1 + np.sqrt(1 - s)))) * np.exp(2j * np.pi * np.fmod(z, wl) / wl)
    np.testing.assert_allclose(h, ref, rtol=1e-12)


@pytest.mark.parametrize("n", [12, 13, 64, 65, 300])
@pytest.mark.parametrize("band_limit", [False, True])
def test_square_grid_transfer_function_from_its_upper_triangle_matches_direct_evaluation(n, band_limit):
    """On a square grid only the quadrant's upper triangle is evaluated (fy = fx) and the
    rest transposed and mirrored: equal, to the last bit of numpy's exp (which may round
    a sample differently by its place in a block: 1 ulp), to the same formula evaluated
    directly on the whole grid, band limit (Matsushima & Shimobaba 2009, eq. 13) and
    evanescent cut included, and exactly symmetric (H[i, j] = H[j, i]). The formula
    itself is checked against Goodman's exact transfer function above."""
    from waveoptics.propagators import _plane_phase

    dx, z, wl = 0.4e-6, 2e-3, 1.064e-6  # λ/dx = 2.66: evanescent corners; z: the band limit cuts
    half = _build_asm((n, n), np.complex128, dx, z, wl, 1.0, band_limit)
    h = np.ones((n, n), complex)
    _apply_half(h, half)
    f = np.fft.fftfreq(n, dx)
    s = (wl * f[None, :]) ** 2 + (wl * f[:, None]) ** 2
    ref = _plane_phase(z, wl) * np.exp(1j * (-2 * np.pi / wl * z * s / (1.0 + np.sqrt(np.maximum(1.0 - s, 0.0)))))
    cut = s >= 1
    if band_limit:
        out = np.abs(f) >= 1 / (wl * np.hypot(2 * z / (n * dx), 1))
        cut |= out[None, :] | out[:, None]
    ref[cut] = 0
    assert cut.any() and not cut.all()
    np.testing.assert_allclose(h, ref, rtol=0, atol=2 * np.spacing(1.0))
    np.testing.assert_array_equal(h, h.T)
