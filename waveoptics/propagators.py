"""Scalar free-space propagators, each a pure function ``Field -> Field`` whose returned
grid *is* the output sampling.

Conventions: time dependence exp(-iωt), forward FFT kernel exp(-2πi f·x), a field
propagating to +z acquires exp(+ikz) (Goodman, *Introduction to Fourier Optics*, 3rd
ed., §3.10 and §4.2). A field's ``curvature`` c is an analytic spherical reference
exp(ikcr²/2); the transfer-function propagators honour it exactly (in the paraxial
sense) through the Fresnel scaling theorem (Siegman, *Lasers*, §20.3; Schmidt 2010,
eq. 8.17): propagating ``data`` with reference curvature c over z equals propagating
``data`` alone over z_e = z/M, M = 1 + cz, on a grid whose pitch is |M| dx, with the new
reference curvature c/M and amplitude 1/M. That is the adaptive grid rescaling which
replaces hand-placed resampling planes: a converging beam's grid shrinks with the beam.

Transfer functions are cached (keyed by every parameter that enters them), never
rebuilt per call.
"""

import math
import os
from collections import OrderedDict

import numpy as np

from ._fft import get_backend
from ._units import positive, to_si
from .errors import ParameterError, SamplingError
from .field import Field
from .grid import Grid

__all__ = ["angular_spectrum", "fresnel_tf", "fresnel_ir", "scaled_fresnel", "zoom_fresnel",
           "magnification", "clear_cache", "chirp_sampling_ratio"]


# --------------------------------------------------------------------------- caching
class _ArrayCache:
    """Least-recently-used cache of read-only arrays bounded by total bytes."""

    def __init__(self, max_bytes: int):
        self.max_bytes, self._items, self._bytes = max_bytes, OrderedDict(), 0

    def get(self, key, build):
        if key in self._items:
            self._items.move_to_end(key)
            return self._items[key]
        value = build()
        for arr in value if isinstance(value, tuple) else (value,):
            arr.setflags(write=False)
        size = sum(a.nbytes for a in (value if isinstance(value, tuple) else (value,)))
        self._items[key] = value
        self._bytes += size
        while self._bytes > self.max_bytes and len(self._items) > 1:
            _, old = self._items.popitem(last=False)
            self._bytes -= sum(a.nbytes for a in (old if isinstance(old, tuple) else (old,)))
        return value

    def clear(self):
        self._items.clear()
        self._bytes = 0


_tf_cache = _ArrayCache(max_bytes=1 << 30)


def clear_cache() -> None:
    """Drop cached transfer functions and MFT matrices (frees memory)."""
    _tf_cache.clear()


# --------------------------------------------------------------------------- helpers
def _fft_freqs(n: int, dx: float) -> np.ndarray:
    """Spatial frequencies [1/m] in FFT order."""
    return np.fft.fftfreq(n, dx)


def _plane_phase(z: float, wavelength: float) -> complex:
    """exp(ikz) computed from z mod λ so it stays exact for z/λ ~ 1e16."""
    return complex(np.exp(2j * np.pi * math.fmod(z, wavelength) / wavelength))


def magnification(curvature: float, z: float) -> float:
    """Grid scale factor M = 1 + c z of the Fresnel scaling theorem (Siegman §20.3)."""
    return 1.0 + curvature * z


def chirp_sampling_ratio(curvature: float, wavelength: float, r_max: float, dx: float) -> float:
    """Phase step of exp(ikcr²/2) between neighbouring pixels at radius r_max, over π.

    Values <= 1 mean the chirp is Nyquist-sampled (Schmidt 2010, §7.2 and eq. 8.28).
    """
    return abs(curvature) * (2 * np.pi / wavelength) * r_max * dx / np.pi


def _check_z(z) -> float:
    z = to_si(z, "m", "z")
    if z == 0:
        raise ParameterError("z must be non-zero (a zero-distance propagation is the identity)")
    return z


def _pad_shape(shape, pad: int) -> tuple:
    if int(pad) != pad or pad < 1:
        raise ParameterError(f"pad must be an integer >= 1, got {pad!r}")
    return (shape[0] * int(pad), shape[1] * int(pad))


def _rescaled(field: Field, z: float):
    """Effective distance, magnification and output curvature for ``field.curvature``."""
    m = magnification(field.curvature, z)
    if abs(m) < 1e-12:
        raise SamplingError(
            f"z = {z:.6g} m is the focus of the field's reference sphere (M = 1 + c z = {m:.3g});"
            " a transfer-function step cannot reach the focus: use zoom_fresnel or fresnel_ir")
    return z / m, m, field.curvature / m


def _flip_if_inverted(a: np.ndarray, m: float) -> np.ndarray:
    """Past a focus (M < 0) the image is inverted: x_out = M x_e; reorder so the
    returned array is sampled on the centred grid of pitch |M| dx."""
    if m > 0:
        return a
    out = a[::-1, ::-1]
    return np.roll(out, (1 - a.shape[0] % 2, 1 - a.shape[1] % 2), axis=(0, 1))


def _transfer_step(field: Field, z: float, pad: int, backend, tf_factory, n_out=None) -> Field:
    """Shared body of the transfer-function propagators (FFT, multiply, inverse FFT:
    the backend's ``transfer``: on a column band when padded).

    ``tf_factory(shape, dx, z_e, scale)`` returns a function that multiplies a
    spectrum (FFT order) in place by the transfer function times ``scale``, and whose
    ``rows(block, start)`` does the same to rows ``start ..`` of it (a padded step's
    row blocks: :mod:`waveoptics._band`). The output keeps the central ``n_out``
    samples of the padded window (default: the input's shape).
    """
    z_e, m, c_out = _rescaled(field, z)
    shape = _pad_shape(field.grid.shape, pad)
    keep = _keep_shape(field.grid.shape, shape, n_out)
    be = get_backend(backend)
    scale = _plane_phase(z - z_e, field.wavelength) / (m * shape[0] * shape[1])
    multiply = tf_factory(shape, field.grid.dx, z_e, field.wavelength, scale, field.data.dtype)
    transfer = getattr(be, "transfer", None)
    if transfer is None:  # a backend with only the fft2 interface
        from ._fft import _transfer_full
        out = _transfer_full(be, field.data, shape, multiply, keep)
    else:
        out = transfer(field.data, shape, multiply, keep)
    out = _flip_if_inverted(out, m)
    return Field._trusted(out, Grid(keep, abs(m) * field.grid.dx), field.wavelength, c_out)


def _keep_shape(shape, padded, n_out) -> tuple:
    """Output shape: the input's, or ``n_out`` x ``n_out`` inside the padded window."""
    if n_out is None:
        return tuple(shape)
    if int(n_out) != n_out or not 2 <= n_out <= min(padded):
        raise ParameterError(f"n_out must be an integer in [2, {min(padded)}] (the padded window), got {n_out!r}")
    return (int(n_out), int(n_out))


def _centre_slices(big, small) -> tuple:
    return tuple(slice(b // 2 - s // 2, b // 2 - s // 2 + s) for b, s in zip(big, small))


# ----------------------------------------------------------------- transfer functions
def _angular_spectrum_tf(band_limit: bool):
    def factory(shape, dx, z, wavelength, scale, dtype):
        key = ("asm", shape, dx, z, wavelength, complex(scale), np.dtype(dtype).str, band_limit)
        h = _tf_cache.get(key, lambda: _build_asm(shape, dtype, dx, z, wavelength, scale, band_limit))
        return _HalfTF(h, shape[0])
    return factory


class _HalfTF:
    """Multiply by a transfer function H of ``n`` rows stored as its rows 0..n/2
    (:func:`_build_asm`; row n − i is row i): the whole spectrum, or a block of rows."""

    def __init__(self, h: np.ndarray, n: int):
        self.h, self.n = h, n

    def __call__(self, buf: np.ndarray) -> None:
        self.rows(buf, 0)

    def rows(self, block: np.ndarray, start: int) -> None:
        """block *= H[start : start + len(block)] in place."""
        qy, stop = self.h.shape[0], start + block.shape[0]
        mid = min(max(qy, start), stop)  # rows start..mid are stored as they are, mid..stop mirrored
        if mid > start:
            np.multiply(block[:mid - start], self.h[start:mid], out=block[:mid - start])
        if stop > mid:
            lower = block[mid - start:]
            np.multiply(lower, self.h[self.n - mid:self.n - stop:-1], out=lower)


def _build_asm(shape, dtype, dx, z, wavelength, scale, band_limit) -> np.ndarray:
    """exp(ikz(√(1-λ²f²) - 1)) · exp(ikz) · scale in FFT order, evanescent waves removed.

    The −1 is taken out analytically (−λ²f²/(1+√(1−λ²f²))) so the phase stays exact
    for kz ~ 1e12. Band limit of Matsushima & Shimobaba, Opt. Express 17, 19662 (2009),
    eq. 13: |f| < 1/(λ √((2 z/L)² + 1)) per axis, L = the (padded) window width.
    Built in blocks of 32k-128k samples (float64 arithmetic; <= 2 MiB temporaries) so
    the only full-size array is the result: a step's peak memory stays at input +
    output + transfer function.
    H depends on fx² and fy² only and fftfreq's negative frequencies are the exact
    negatives of the positive ones, so one quadrant (indices 0..N/2 on each axis) is
    computed and mirrored (the full evaluation to 1 ulp: numpy's vectorised exp may
    round a sample differently by its position in a block), at a quarter of the cost,
    its blocks on two threads (the first step of a new geometry pays it); on a square
    grid fy = fx, so only the quadrant's upper triangle is evaluated and the rest is
    its transpose (with the larger blocks, measured at 2048²: 32 -> 18 ms). Only rows
    0..N/2 are kept (:class:`_HalfTF` reads row N − i as row i): half the memory of
    the cached TF and half its traffic in every step's multiply.
    """
    qy, qx = shape[0] // 2 + 1, shape[1] // 2 + 1
    rows = max(1, 32768 // shape[1], min(131072 // shape[1], -(-qy // 8)))  # 32k-128k samples a block, 8+ if it can
    fy = _fft_freqs(shape[0], dx)[:qy]
    fx = _fft_freqs(shape[1], dx)[None, :qx]
    k = 2 * np.pi / wavelength
    factor = complex(scale) * _plane_phase(z, wavelength)
    keep_x = np.abs(wavelength * fx) < 1.0
    keep_y = np.ones(qy, bool)
    if band_limit:
        keep_x &= np.abs(fx) < 1.0 / (wavelength * math.hypot(2 * z / (shape[1] * dx), 1.0))
        keep_y = np.abs(fy) < 1.0 / (wavelength * math.hypot(2 * z / (shape[0] * dx), 1.0))
    h = np.empty((qy, shape[1]), dtype)
    square = shape[0] == shape[1]  # then fy = fx and the quadrant is symmetric: H[i, j] = H[j, i]

    def fill(start):
        sl = slice(start, min(start + rows, qy))
        c0 = start if square else 0  # a square grid's rows need only the columns from the diagonal on
        s = (wavelength * fx[:, c0:]) ** 2 + (wavelength * fy[sl, None]) ** 2
        phase = -k * z * s / (1.0 + np.sqrt(np.maximum(1.0 - s, 0.0)))
        block = factor * np.exp(1j * phase)
        block[(s >= 1.0) | ~keep_x[:, c0:] | ~keep_y[sl, None]] = 0
        h[sl, c0:qx] = block

    def finish(start):  # once every block is filled: reads only the upper triangle of rows above
        sl = slice(start, min(start + rows, qy))
        if square:  # below the diagonal: the transpose of what is above it (exactly symmetric)
            h[sl, :start] = h[:start, sl].T
            d = h[sl, sl]
            lower = np.tril_indices(d.shape[0], -1)
            d[lower] = d.T[lower]
        h[sl, qx:] = h[sl, shape[1] - qx:0:-1]   # column N - j mirrors column j

    starts = range(0, qy, rows)
    _blocks(fill, starts)
    _blocks(finish, starts)
    return h


def _blocks(fill, starts) -> None:
    """``fill(start)`` for every block, on two threads when there are many (numpy's
    transcendental loops release the GIL): the first step of a new geometry builds its
    transfer function in half the time."""
    starts = list(starts)
    if len(starts) < 8 or (os.cpu_count() or 1) < 2:
        for start in starts:
            fill(start)
        return
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(2) as pool:
        list(pool.map(fill, starts))


def _fresnel_tf_factory(shape, dx, z, wavelength, scale, dtype):
    """exp(ikz) exp(−iπλz(fx² + fy²)) (Goodman eq. 4-21), applied as two 1-D factors."""
    key = ("fresnel", shape, dx, z, wavelength, complex(scale), np.dtype(dtype).str)

    def build():
        hy = np.exp(-1j * np.pi * wavelength * z * _fft_freqs(shape[0], dx) ** 2)
        hx = np.exp(-1j * np.pi * wavelength * z * _fft_freqs(shape[1], dx) ** 2)
        hx = hx * scale * _plane_phase(z, wavelength)
        return hy[:, None].astype(dtype), hx[None, :].astype(dtype)

    return _SeparableTF(*_tf_cache.get(key, build))


class _SeparableTF:
    """Multiply by H = hy(fy) · hx(fx), given as a column and a row: the whole
    spectrum, or a block of rows."""

    def __init__(self, hy: np.ndarray, hx: np.ndarray):
        self.hy, self.hx = hy, hx

    def __call__(self, buf: np.ndarray) -> None:
        self.rows(buf, 0)

    def rows(self, block: np.ndarray, start: int) -> None:
        """block *= H[start : start + len(block)] in place."""
        np.multiply(block, self.hx, out=block)
        np.multiply(block, self.hy[start:start + block.shape[0]], out=block)


# ----------------------------------------------------------------------- propagators
def angular_spectrum(field: Field, z, *, pad: int = 1, band_limit: bool = True, n_out=None,
                     backend=None) -> Field:
    """Angular-spectrum propagation with the exact transfer function.

    H(f) = exp(ikz√(1 − λ²|f|²)), evanescent components dropped, band-limited after
    Matsushima & Shimobaba (2009) so the sampled H does not alias. A non-zero
    ``field.curvature`` is propagated by the Fresnel scaling theorem (module notes):
    the output pitch is |1 + cz|·dx.

    The band limit is right for an *isolated* source (zero outside its support, the
    padded window an approximation of infinite space): it removes the frequencies
    whose rays would travel more than about half the padded window and wrap around.
    It is wrong for a *periodic* field (a grating, a lattice): there the wrap-around
    is the physics, and the band limit deletes true diffraction orders (a 16-period
    binary grating at its Talbot distance loses 0.22 of its amplitude). Propagate
    periodic fields with ``band_limit=False`` (the planner does so for
    ``periodic=True``); the planner chooses it for isolated sources and checks that
    the limit keeps every frequency that reaches the observation window.

    Parameters
    ----------
    field : Field
        Input field.
    z : float or Quantity
        Distance [m] (negative propagates backwards).
    pad : int
        Zero-padding factor of the FFT window (2 makes the circular convolution
        linear for fields filling the grid; Schmidt 2010 eq. 7.28).
    band_limit : bool
        Apply the Matsushima–Shimobaba band limit (isolated sources; see above).
    n_out : int, optional
        Keep the central ``n_out`` x ``n_out`` samples of the padded window (default:
        the input's size); a window larger than the source keeps light that spread.
    backend : str or backend, optional
        FFT backend (see :mod:`waveoptics._fft`).

    References
    ----------
    Goodman, *Introduction to Fourier Optics*, eq. 3-74; Matsushima & Shimobaba,
    Opt. Express 17, 19662 (2009).
    """
    return _transfer_step(field, _check_z(z), pad, backend, _angular_spectrum_tf(band_limit), n_out)


def fresnel_tf(field: Field, z, *, pad: int = 1, backend=None) -> Field:
    """Fresnel (paraxial) transfer-function propagation, H = exp(ikz − iπλz|f|²).

    Exact Fresnel integral for the band-limited periodic field; the quadratic TF is
    sampled without aliasing while z <= N dx²/λ (Schmidt 2010 §7.3; Voelz 2011 §5.1).
    Curvature is handled by grid rescaling as in :func:`angular_spectrum`.

    References
    ----------
    Goodman, *Introduction to Fourier Optics*, eq. 4-21.
    """
    return _transfer_step(field, _check_z(z), pad, backend, _fresnel_tf_factory)


def _check_chirp(field: Field, curvature: float, what: str) -> None:
    r_max = math.hypot(*field.grid.extent) / 2
    support = _support_radius(field)
    ratio = chirp_sampling_ratio(curvature, field.wavelength, support, field.grid.dx)
    if ratio > 1.0:
        dx_ok = field.grid.dx / ratio
        raise SamplingError(
            f"{what}: the quadratic phase exp(ik c r²/2) with c = {curvature:.6g} 1/m aliases at the "
            f"field's edge r = {support:.6g} m (phase step {ratio:.3g}π per pixel > π); "
            f"need dx <= {dx_ok:.6g} m or a smaller support (grid half-diagonal {r_max:.6g} m)")


def _support_radius(field: Field, threshold: float = 1e-12) -> float:
    """Radius enclosing every sample with |U|² above ``threshold`` × peak [m]."""
    inten = np.abs(field.data) ** 2
    peak = inten.max()
    if peak == 0:
        return 0.0
    mask = inten > threshold * peak
    return float(np.sqrt(field.grid.r2()[mask].max())) + field.grid.dx


def fresnel_ir(field: Field, z, *, pad: int = 1, backend=None) -> Field:
    """Single-FFT Fresnel propagation (impulse-response / Fraunhofer form).

    U2(x2) = e^{ikz}/(iλz) e^{ikx2²/2z} F[U1 e^{ik(c+1/z)x1²/2}](x2/λz). The output
    pitch is λ|z|/(N dx) with N the padded size; the output reference curvature is
    1/z (not sampled). The input chirp c + 1/z must be Nyquist-sampled over the
    field's support, otherwise :class:`SamplingError`. For a field focused at z
    (c = −1/z) this is the exact Fraunhofer pattern.

    References
    ----------
    Goodman, *Introduction to Fourier Optics*, eq. 4-17; Schmidt 2010, Listing 6.1.
    """
    z = _check_z(z)
    c_in = field.curvature + 1.0 / z
    _check_chirp(field, c_in, "fresnel_ir")
    shape = _pad_shape(field.grid.shape, pad)
    be = get_backend(backend)
    buf = be.empty(shape, field.data.dtype)
    buf[...] = 0
    sl = _centre_slices(shape, field.grid.shape)
    buf[sl] = field.data * np.exp(0.5j * field.k * c_in * field.grid.r2())
    buf[...] = np.fft.ifftshift(buf)
    be.fft2(buf)
    out = np.fft.fftshift(buf)
    dx_out = field.wavelength * abs(z) / (shape[1] * field.grid.dx)
    if shape[0] != shape[1]:
        raise ParameterError(f"fresnel_ir needs a square grid, got {field.grid.shape}")
    if z < 0:  # F with exp(+2πi) kernel for negative z: mirror the output coordinates
        out = _flip_if_inverted(out, -1.0)
    out *= _plane_phase(z, field.wavelength) * field.grid.dx**2 / (1j * field.wavelength * z)
    return Field._trusted(out, Grid(shape, dx_out), field.wavelength, 1.0 / z)


def scaled_fresnel(field: Field, z, dx_out, *, pad: int = 1, backend=None) -> Field:
    """Fresnel propagation onto a grid of chosen pitch ``dx_out`` (same N).

    Re-expresses the field against the reference sphere c' = (m − 1)/z, m =
    dx_out/dx, and propagates with :func:`fresnel_tf` (grid rescaling by m). The
    change of reference multiplies data by exp(ik(c − c')r²/2), which must be
    sampled (Schmidt 2010 eq. 8.28 constraint); otherwise :class:`SamplingError`.

    References
    ----------
    Schmidt, *Numerical Simulation of Optical Wave Propagation* (SPIE 2010),
    §8.3, Listing 8.1 (``ang_spec_prop``).
    """
    z = _check_z(z)
    m = positive(dx_out, "m", "dx_out") / field.grid.dx
    c_ref = (m - 1.0) / z
    _check_chirp(field, field.curvature - c_ref, "scaled_fresnel")
    return fresnel_tf(field.with_curvature(c_ref), z, pad=pad, backend=backend)


def zoom_fresnel(field: Field, z, out_grid: Grid) -> Field:
    """Fresnel diffraction integral evaluated on an arbitrary output window by a
    matrix Fourier transform (separable; cost O(N² M + N M²)).

    U2(x2) = e^{ikz}/(iλz) e^{ikx2²/2z} Σ U1 e^{ik(c+1/z)x1²/2} e^{−2πi x1·x2/λz} dx1²,
    returned with reference curvature 1/z, so neither the aperture's focus nor the
    output sphere is sampled. The input chirp c + 1/z must be sampled over the
    field's support (:class:`SamplingError` otherwise). Power falling outside
    ``out_grid`` is simply not returned: compare ``power``. This is
    :class:`waveoptics.operators.ZoomOperator` applied once; build the operator to
    apply the same geometry to many fields or to use its adjoint.

    References
    ----------
    Soummer et al., Opt. Express 15, 15935 (2007) (matrix Fourier transform);
    Goodman eq. 4-17.
    """
    from .operators import ZoomOperator

    z = _check_z(z)
    if not isinstance(out_grid, Grid):
        raise ParameterError(f"out_grid must be a waveoptics.Grid, got {type(out_grid).__name__}")
    _check_chirp(field, field.curvature + 1.0 / z, "zoom_fresnel")  # before any matrix is built
    op = ZoomOperator(field.grid, out_grid, field.wavelength, z, field.curvature, field.data.dtype)
    return Field._trusted(op.apply(field.data), out_grid, field.wavelength, 1.0 / z)


def _mft_matrix(x_out: np.ndarray, x_in: np.ndarray, lz: float, dtype) -> np.ndarray:
    key = ("mft", x_out.size, float(x_out[0]), float(x_out[-1]), x_in.size, float(x_in[0]),
           float(x_in[-1]), lz, np.dtype(dtype).str)
    return _tf_cache.get(key, lambda: np.exp(-2j * np.pi * np.outer(x_out, x_in) / lz).astype(dtype))
