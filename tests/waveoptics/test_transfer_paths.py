"""The pruned FFTW transfer step (issue 16) equals the whole-transform path of scipy.fft
to rounding, for every padding, output window, odd sizes and both dtypes; cached plans
are re-pointed, never stale."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from waveoptics import Field, Grid
from waveoptics._fft import FFTWBackend, ScipyBackend
from waveoptics.propagators import _build_asm, _HalfTF, angular_spectrum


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
    _HalfTF(half, h.shape[0])(h)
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
    _HalfTF(half, h.shape[0])(h)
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


def _whole_padded(data, shape, h, keep):
    """The reference: zero-pad to ``shape``, numpy's full FFT, times H, full inverse FFT
    (unnormalised); (the centred ``keep`` window, the peak of the whole output: the
    scale of the rounding error anywhere in it)."""
    from waveoptics._fft import _centre

    a = np.zeros(shape, complex)
    a[_centre(shape, data.shape)] = data
    out = np.fft.ifft2(np.fft.fft2(a) * h) * (shape[0] * shape[1])
    return out[_centre(shape, keep)], np.abs(out).max()


class _RowsOf:
    """A multiply with ``rows`` over a full H (what the band schedule asks of a TF)."""

    def __init__(self, h):
        self.h = h

    def __call__(self, buf):
        buf *= self.h

    def rows(self, block, start):
        block *= self.h[start:start + block.shape[0]]


@settings(max_examples=40, deadline=None, derandomize=True)
@given(ny=st.integers(2, 41), nx=st.integers(2, 41), py_extra=st.integers(0, 40), px_extra=st.integers(0, 40),
       ky=st.integers(1, 81), kx=st.integers(1, 81), block_bytes=st.sampled_from([64, 4096, 1 << 19]),
       single=st.booleans())
def test_band_schedule_equals_whole_padded_transforms(ny, nx, py_extra, px_extra, ky, kx, block_bytes, single):
    """The band schedule of a padded step (:mod:`waveoptics._band`) against numpy's whole
    padded FFTs with the same H: any data shape (odd, even, not square), padding, output
    window (smaller or larger than the data) and row-block size (short last blocks, one
    row per block). Tolerance: rounding of two length-≤81 FFT passes per
    axis, ~1e-15 (complex128) / ~1e-7 (complex64) of the peak, times a margin of 10."""
    from unittest import mock

    from waveoptics import _band

    shape = (ny + py_extra, nx + px_extra)
    keep = (min(ky, shape[0]), min(kx, shape[1]))
    dtype, tol = (np.complex64, 1e-6) if single else (np.complex128, 1e-14)
    r = np.random.default_rng(ny * 1000 + nx)
    data = (r.standard_normal((ny, nx)) + 1j * r.standard_normal((ny, nx))).astype(dtype)
    h = np.exp(1j * r.uniform(0, 2 * np.pi, shape)).astype(dtype)
    be = FFTWBackend(effort="FFTW_ESTIMATE", wisdom=False, threads=1)  # block rows = BLOCK_BYTES / row bytes
    with mock.patch.object(_band, "BLOCK_BYTES", block_bytes):
        got = _band.band_transfer(be, data.copy(), shape, _RowsOf(h), keep)
    ref, peak = _whole_padded(data, shape, h, keep)
    assert got.shape == keep and got.dtype == dtype
    np.testing.assert_allclose(got, ref, rtol=0, atol=tol * peak)


@pytest.mark.parametrize("n, pad, n_out", [(130, 2, None), (129, 2, 200), (96, 3, 61)])
@pytest.mark.parametrize("propagator", ["angular_spectrum", "fresnel_tf"])
def test_padded_steps_on_two_fftw_threads_equal_scipy_whole_transforms(n, pad, n_out, propagator, rng):
    """Padded steps (the band schedule, FFTW on 2 threads, several row blocks) equal
    scipy.fft's whole padded transforms (the ScipyBackend path) to rounding, with the
    real transfer functions (half-stored ASM, separable Fresnel), twice (cached plans
    re-pointed at new buffers)."""
    from waveoptics.propagators import fresnel_tf

    g = Grid(n, 2e-5)
    f = Field((rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n))), g, 1.064e-6)
    be = FFTWBackend(effort="FFTW_ESTIMATE", wisdom=False, threads=2)
    for z in (0.01, 0.05):
        if propagator == "angular_spectrum":
            a = angular_spectrum(f, z, pad=pad, n_out=n_out, backend=be).data
            b = angular_spectrum(f, z, pad=pad, n_out=n_out, backend=ScipyBackend()).data
        else:
            if n_out is not None:
                continue
            a, b = (fresnel_tf(f, z, pad=pad, backend=x).data for x in (be, ScipyBackend()))
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.abs(b).max())


def test_half_tf_rows_match_the_whole_multiply():
    """_HalfTF.rows on any row block equals the same rows of H built independently from
    its stored half: row i is stored row min(i, n - i) (fy(n - i) = -fy(i) in FFT
    order), for even and odd n."""
    for n in (8, 9):
        half = _build_asm((n, 7), np.complex128, 1e-4, 0.3, 1.064e-6, 1.0, False)
        assert half.shape[0] == n // 2 + 1
        whole = np.array([half[min(i, n - i)] for i in range(n)])
        for start in range(n):
            for stop in range(start + 1, n + 1):
                block = np.ones((stop - start, 7), complex)
                _HalfTF(half, n).rows(block, start)
                np.testing.assert_array_equal(block, whole[start:stop])


def test_concurrent_padded_steps_on_one_backend_equal_serial_ones(rng):
    """Two threads running padded steps on one backend at once (a threaded Dask worker)
    get the serial results exactly: the band schedule's cached plans are held by one
    step at a time."""
    import threading

    be = FFTWBackend(effort="FFTW_ESTIMATE", wisdom=False, threads=2)
    fields = [Field(rng.standard_normal((128, 128)) + 0j, Grid(128, 2e-5), 1.064e-6) for _ in range(2)]
    serial = [angular_spectrum(f, 0.02, pad=2, backend=be).data for f in fields]
    got = [[], []]

    def run(i):
        for _ in range(5):
            got[i].append(angular_spectrum(fields[i], 0.02, pad=2, backend=be).data)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for results, b in zip(got, serial):
        assert len(results) == 5
        for a in results:
            np.testing.assert_array_equal(a, b)


_FRESH_PADDED_STEP = """
import sys
import numpy as np
from waveoptics import Field, Grid
from waveoptics._fft import FFTWBackend
from waveoptics.propagators import angular_spectrum
be = FFTWBackend()  # reads the wisdom file
learnt = []
be._notice = lambda *a: learnt.append(a)
f = Field(np.ones((48, 48), sys.argv[1]), Grid(48, 1e-5), 1.064e-6)
angular_spectrum(f, 0.01, pad=2, backend=be)
print(len(learnt))
"""


@pytest.mark.parametrize("dtype", ["complex128", "complex64"])
def test_plan_ahead_covers_every_transform_of_a_padded_step(dtype, tmp_path):
    """After ``plan_ahead(n, pad=2)`` (what `lightsail wisdom` runs) has written the
    wisdom file, a second process plans nothing for a 2x padded step of that size: every
    band-schedule plan (column passes, row blocks) is in the file."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    env = dict(os.environ, LIGHTSAIL_CACHE_DIR=str(tmp_path))
    root = Path(__file__).resolve().parents[2]
    code = f"from waveoptics._fft import plan_ahead; plan_ahead(48, {dtype!r}, 2)"
    subprocess.run([sys.executable, "-c", code], check=True, env=env, cwd=root, timeout=120)
    assert (tmp_path / "fftw-wisdom.json").is_file()
    out = subprocess.run([sys.executable, "-c", _FRESH_PADDED_STEP, dtype], capture_output=True, text=True,
                         env=env, cwd=root, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "0"
