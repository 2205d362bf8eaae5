"""Extruded (infinite) von Kármán screens: conditional-Gaussian row extrusion, the
exact expectation of extruded ribbons, and frozen-flow layers.

A new row is drawn given a stencil of earlier pixels from the exact von Kármán
covariance (:class:`Extruder`); :func:`extruded_covariance` and
:func:`extruded_structure_function` give the exact expectation of the ribbons this
recursion produces, and :func:`frozen_flow` moves a layer with the wind (whole
pixels exactly, the rest by Fourier shifts and rotations, :mod:`atmosphere.shifts`).
Static screens live in :mod:`atmosphere.screens` (which re-exports these names).

References
----------
Assémat, F., Wilson, R. W. & Gendron, E., "Method for simulating infinitely long and
non stationary phase screens with optimized memory storage", Opt. Express 14, 988 (2006).
Fried, D. L. & Clark, T. A., "Extruding Kolmogorov-type phase screen ribbons", JOSA A
25, 463 (2008).
"""

from dataclasses import dataclass
import math
import warnings

import numpy as np

from . import spectra
from ._units import angle, nonnegative, positive
from .screens import ScreenModel, _low_order_nodes, _warn_unresolved, screen_model, screens_from_model
from .shifts import fourier_rotate, fourier_shift

__all__ = ["Extruder", "ExtrudedScreen", "extruder", "start_strip_model", "start_strip", "extrude", "extruded_covariance",
           "extruded_structure_function", "frozen_flow"]


@dataclass(frozen=True)
class Extruder:
    """Conditional-Gaussian row extrusion of a von Kármán screen (infinite screen).

    A new row X (``width`` pixels) is drawn given a stencil Z of earlier pixels,
    X = A Z + B ξ, with A = C_xz C_zz⁻¹ and B Bᵀ = C_xx − A C_zx from the exact
    von Kármán covariance (:func:`atmosphere.spectra.covariance`). The stencil holds
    the last two rows in full plus, as in Fried & Clark, sparse points on rows
    3, 4, 6, 8, 12, ... up to ``history`` rows back (column spacing about half the
    distance back), so correlations many screen widths along the flow are kept.
    A and B come from one Cholesky factorisation of the joint covariance.

    Attributes
    ----------
    width : int
        Row length [pixels].
    dx : float
        Pixel pitch [m].
    r0, L0 : float
        Fried parameter [m] at ``wavelength`` and outer scale [m] (finite).
    wavelength : float
        Wavelength of ``r0`` and of the phase [m].
    stencil : ndarray
        (K, 2) integer (rows back, column) of the stencil pixels.
    A, B : ndarray
        (width, K) and (width, width) operators.
    history : int
        Rows kept in a strip (the farthest stencil row).

    References
    ----------
    Assémat, F., Wilson, R. W. & Gendron, E., "Method for simulating infinitely long
    and non stationary phase screens with optimized memory storage", Opt. Express 14,
    988 (2006); Fried, D. L. & Clark, T. E., "Extruding Kolmogorov-type phase screen
    ribbons", JOSA A 25, 463 (2008).
    """

    width: int
    dx: float
    r0: float
    L0: float
    wavelength: float
    stencil: np.ndarray
    A: np.ndarray
    B: np.ndarray
    history: int


def extruder(width, dx, r0, *, L0, wavelength=5e-7, history=None, resolve_r0=True) -> Extruder:
    """Build the :class:`Extruder` for rows of ``width`` pixels.

    Parameters
    ----------
    width : int
        Row length [pixels].
    dx, r0, wavelength : float or Quantity
        Pixel pitch [m], Fried parameter [m] at ``wavelength`` [m].
    L0 : float or Quantity
        Outer scale [m]; must be finite (the Kolmogorov covariance does not exist).
    history : int, optional
        Farthest stencil row [rows]; default 4 × width.
    """
    r0, L0, _ = spectra.check_scales(r0, L0, 0.0)
    if math.isinf(L0):
        raise ValueError("L0 must be finite for extruded screens (they use the von Kármán "
                         "covariance); use e.g. L0=100 m, or 1e4 m for nearly Kolmogorov")
    dx = positive(dx, "m", "dx")
    if resolve_r0 and dx > r0 / 2:
        raise ValueError(f"dx = {dx:.4g} m is {2 * dx / r0:.3g}x coarser than r0/2 = {r0 / 2:.4g} m "
                         f"needed to resolve r0 = {r0:.4g} m; use dx <= {r0 / 2:.4g} m")
    if dx > r0 / 2:
        _warn_unresolved(dx, r0, L0, 0.0)
    if int(width) != width or width < 4:
        raise ValueError(f"width must be an integer >= 4 pixels, got {width!r}")
    width = int(width)
    history = 4 * width if history is None else int(history)
    stencil = _stencil(width, history)
    A, B = _conditional(stencil, width, dx, r0, L0)
    return Extruder(width, dx, r0, L0, positive(wavelength, "m", "wavelength"), stencil, A, B,
                    int(stencil[:, 0].max()))


def _stencil(width: int, history: int) -> np.ndarray:
    """(rows back, column) pairs: rows 1-2 full, then rows 3, 4, 6, 8, 12, ... sparse."""
    far = sorted({m * 2**k for m in (3, 4) for k in range(40) if m * 2**k <= max(history, 4)})
    if far[-1] < history:
        far.append(int(history))
    rows = [(1, np.arange(width)), (2, np.arange(width))]
    for d in far:
        step = int(np.clip(d // 2, 2, max(2, width // 4)))
        rows.append((d, np.unique(np.r_[0:width:step, width - 1])))
    return np.concatenate([np.stack([np.full(c.size, r), c], axis=1) for r, c in rows])


def _conditional(stencil, width, dx, r0, L0) -> tuple:
    """A = C_xz C_zz⁻¹ and B = chol(C_xx − A C_zx) via the joint Cholesky factor."""
    from scipy.linalg import cholesky, solve_triangular
    pts = np.concatenate([np.stack([-stencil[:, 0], stencil[:, 1]], axis=1),
                          np.stack([np.zeros(width, int), np.arange(width)], axis=1)]) * dx
    dist = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
    c = spectra.covariance(dist, r0, L0)
    c[np.diag_indices_from(c)] *= 1.0 + 1e-13
    L = cholesky(c, lower=True)
    k = len(stencil)
    A = solve_triangular(L[:k, :k], L[k:, :k].T, lower=True, trans="T").T
    return A, L[k:, k:]


def start_strip_model(ext: Extruder) -> ScreenModel:
    """The :class:`ScreenModel` (``"sampled"``, side 2 max(history, width)) that
    :func:`start_strip` crops: its :func:`expected_structure_function` is the strip's."""
    side = 2 * max(ext.history, ext.width)
    side += side % 2
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # the extruder has warned about dx > r0/2 already
        return screen_model(side, ext.dx, ext.r0, L0=ext.L0, wavelength=ext.wavelength, resolve_r0=False)


def start_strip(ext: Extruder, rng: np.random.Generator, count=None) -> np.ndarray:
    """A strip of ``ext.history`` rows × ``ext.width`` to start :func:`extrude` from.

    Cropped from a ``"sampled"`` screen (:func:`start_strip_model`). Its mean structure
    function is that model's :func:`expected_structure_function`, not von Kármán's at
    the pixel scale: the FFT lattice holds nothing above the Nyquist frequency, so
    D(1 px) is 7.7 % and D(2 px) 2.1 % below von Kármán (r0 = 10 px, L0 = 100 m; the
    deficit hardly depends on dx/r0), within 0.1 % from 8 px to half the side. The rows
    :func:`extrude` adds carry the point-sampled von Kármán D (conditional on the exact
    covariance), so the first ``history`` extruded rows are a transition; the exact
    covariance of the whole ribbon is :func:`extruded_covariance`.
    Rows are ordered oldest first; shape (history, width) or (count, history, width).
    """
    s = screens_from_model(start_strip_model(ext), rng, 1 if count is None else int(count))
    s = s[:, :ext.history, :ext.width]
    return s[0] if count is None else s


def extrude(ext: Extruder, strip, rng: np.random.Generator, rows=1, keep_all=False) -> np.ndarray:
    """Append ``rows`` new rows to ``strip`` (newest last), dropping as many old ones.

    The noise of all rows is drawn at once (the same numbers, in the same order, as
    one (count, width) draw per row) and multiplied by B in one matrix product; only the
    conditional mean A Z is sequential (one matrix-vector product per row). To add rows
    a few at a time, use :class:`ExtrudedScreen`, which keeps its strip and batches
    internally instead of copying the strip on every call.

    Parameters
    ----------
    strip : ndarray
        Shape (history, width) or (count, history, width) [rad].
    rows : int
        Rows to add.
    keep_all : bool
        Return the whole ribbon (old strip followed by every new row) instead.
    """
    s = np.asarray(strip, dtype=float)
    batch = s.ndim == 3
    s = s if batch else s[None]
    if s.shape[-2] < ext.history or s.shape[-1] != ext.width:
        raise ValueError(f"strip must be (..., >= {ext.history}, {ext.width}), got {s.shape}")
    h, rows = s.shape[1], int(rows)
    out = np.empty((s.shape[0], h + rows, ext.width))
    out[:, :h] = s
    noise = _noise(ext, rng, rows, s.shape[0])
    with _one_blas_thread():
        for j in range(rows):
            _next_row(ext, out, h + j, noise[j])
    out = out if keep_all else out[:, rows:]
    return out if batch else out[0]


def _noise(ext: Extruder, rng, rows: int, count: int) -> np.ndarray:
    """B ξ for ``rows`` rows of ``count`` screens, shape (rows, count, width): one draw
    (row-major like per-row draws) and one matrix product."""
    xi = rng.standard_normal((rows, count, ext.width))
    return (xi.reshape(-1, ext.width) @ ext.B.T).reshape(rows, count, ext.width)


def _one_blas_thread():
    """BLAS on one thread for the row recursion: each row is one memory-bound
    matrix-vector product of ~9 MB (W = 512), where a second BLAS thread only adds its
    synchronisation (measured on 2 loaded cores: 4.2 ms per product with two threads,
    0.12–0.23 ms with one)."""
    from threadpoolctl import threadpool_limits

    return threadpool_limits(1, user_api="blas")


def _next_row(ext: Extruder, out: np.ndarray, k: int, noise: np.ndarray) -> None:
    """out[:, k] = A Z + noise, Z the stencil pixels behind row k (a matrix-vector
    product for one screen: a 1-row matrix product is several times slower in BLAS)."""
    back, col = ext.stencil[:, 0], ext.stencil[:, 1]
    if out.shape[0] == 1:
        np.add(ext.A @ out[0, k - back, col], noise[0], out=out[0, k])
    else:
        np.add(out[:, k - back, col] @ ext.A.T, noise, out=out[:, k])


class ExtrudedScreen:
    """An infinite screen delivered row by row: :func:`extrude` with the strip kept
    inside, so asking for one row at a time costs what asking for many does.

    Rows live in a buffer of ``history + batch`` rows; when it is full the last
    ``history`` rows move to its start (one copy per ``batch`` rows). Noise is drawn
    ``batch`` rows ahead, in the order :func:`extrude` draws it, so the rows equal
    ``extrude(ext, strip, rng, rows=k)``'s (to rounding of the matrix products) for
    the same generator, however they are requested. The stencil pixels of a row are
    one ``take`` of precomputed flat offsets (5 µs at W = 512, against 16 µs for the
    two-index gather), so a row costs its matrix-vector product A Z (~9 MB of A at
    W = 512, memory-bound) plus ~50 µs. (A single-precision A would halve the traffic but
    is not used: Z holds the ribbon's wandering piston, ~100 rad after 2,000 rows, and A's
    large cancelling coefficients turn its rounding into errors of ~4e-4 of that.)

    Parameters
    ----------
    ext : Extruder
    strip : ndarray
        (>= history, width) starting strip [rad] (:func:`start_strip`).
    rng : numpy.random.Generator
    batch : int
        Rows drawn and buffered at a time.
    """

    def __init__(self, ext: Extruder, strip, rng: np.random.Generator, batch: int = 256):
        s = np.asarray(strip, dtype=float)
        if s.ndim != 2 or s.shape[0] < ext.history or s.shape[1] != ext.width:
            raise ValueError(f"strip must be (>= {ext.history}, {ext.width}), got {s.shape}")
        self.ext, self.rng, self.batch = ext, rng, int(batch)
        self._buf = np.empty((1, ext.history + self.batch, ext.width))
        self._buf[0, :ext.history] = s[-ext.history:]
        self._flat = self._buf.reshape(-1)
        self._offsets = ext.width * -ext.stencil[:, 0].astype(np.intp) + ext.stencil[:, 1]
        self._filled = ext.history
        self._noise, self._used = np.empty((0, 1, ext.width)), 0
        from threadpoolctl import ThreadpoolController
        self._blas = _Limit(ThreadpoolController())

    def rows(self, count: int = 1) -> np.ndarray:
        """The next ``count`` rows [rad], shape (count, width), oldest first."""
        h, w, out = self.ext.history, self.ext.width, np.empty((int(count), self.ext.width))
        with self._blas:
            for i in range(int(count)):
                if self._filled == self._buf.shape[1]:
                    self._buf[0, :h] = self._buf[0, -h:]
                    self._filled = h
                if self._used == len(self._noise):
                    self._noise, self._used = _noise(self.ext, self.rng, self.batch, 1), 0
                z = self._flat.take(self._offsets + self._filled * w)
                np.add(self.ext.A @ z, self._noise[self._used, 0], out=out[i])
                self._buf[0, self._filled] = out[i]
                self._filled += 1
                self._used += 1
        return out

    def strip(self) -> np.ndarray:
        """The current strip (the last ``history`` rows), a copy."""
        return self._buf[0, self._filled - self.ext.history:self._filled].copy()


class _Limit:
    """Re-enterable ``with``: one BLAS thread inside (a cached controller: ~30 µs)."""

    def __init__(self, controller):
        self._controller, self._active = controller, None

    def __enter__(self):
        self._active = self._controller.limit(limits=1, user_api="blas")
        return self

    def __exit__(self, *exc):
        self._active.restore_original_limits()
        self._active = None


def _strip_covariance(ext: Extruder) -> np.ndarray:
    """Exact covariance [rad²] of the :func:`start_strip` pixels (row-major, oldest row
    first): C(Δ) = Σ_lattice W cos(2π f·Δ) + the low-order cells' in-cell average, from
    :func:`start_strip_model`."""
    m = start_strip_model(ext)
    h, w = ext.history, ext.width
    lat = np.fft.fft2(m.lattice_weights).real           # Σ W cos(2π k·Δ/n), W even
    dy, dx_ = np.arange(-(h - 1), h), np.arange(-(w - 1), w)
    table = lat[np.ix_(dy % m.n, dx_ % m.n)]
    fx, fy, cw = _low_order_nodes(m)
    ay, ax = 2 * np.pi * np.outer(fy, dy) * m.dx, 2 * np.pi * np.outer(fx, dx_) * m.dx
    table = table + (cw[:, None] * np.cos(ay)).T @ np.cos(ax) - (cw[:, None] * np.sin(ay)).T @ np.sin(ax)
    r, c = np.divmod(np.arange(h * w), w)
    return table[(r[None, :] - r[:, None]) + h - 1, (c[None, :] - c[:, None]) + w - 1]


_MAX_COVARIANCE_SIDE = 12000


def extruded_covariance(ext: Extruder, rows: int) -> np.ndarray:
    """Exact covariance [rad²] of the ribbon ``extrude(ext, start_strip(ext), rows=rows,
    keep_all=True)``: (history + rows) × width pixels, row-major, oldest row first.

    The strip's covariance is that of :func:`start_strip_model`; each new row is
    X = A Z + B ξ, so Cov(X, ·) = A Cov(Z, ·) and Cov(X, X) = A C_ZZ Aᵀ + B Bᵀ
    (symmetrised each row: the recursion amplifies the rounding asymmetry otherwise).
    Memory grows as ((history + rows) width)² × 8 bytes (refused above 12000²).

    References
    ----------
    Assémat et al. (2006) eqs. (5)–(8) (the conditional recursion).
    """
    h, w, rows = ext.history, ext.width, int(rows)
    N = (h + rows) * w
    if N > _MAX_COVARIANCE_SIDE:
        raise ValueError(f"(history + rows) × width = {N} pixels exceeds {_MAX_COVARIANCE_SIDE} "
                         f"(a {8 * N * N / 1e9:.1f} GB matrix); use fewer rows or a narrower extruder")
    C = np.zeros((N, N))
    C[:h * w, :h * w] = _strip_covariance(ext)
    BB = ext.B @ ext.B.T
    back, col = ext.stencil[:, 0], ext.stencil[:, 1]
    for k in range(h, h + rows):
        z, new = (k - back) * w + col, slice(k * w, (k + 1) * w)
        cx = ext.A @ C[z, :k * w]
        C[new, :k * w], C[:k * w, new] = cx, cx.T
        xx = ext.A @ C[np.ix_(z, z)] @ ext.A.T + BB
        C[new, new] = 0.5 * (xx + xx.T)
    return C


def extruded_structure_function(ext: Extruder, lags, rows: int, keep=None) -> np.ndarray:
    """Exact mean [rad²] of ``structure_function_estimate(ribbon[-keep:], lags, axis=-2)``
    for ``ribbon = extrude(ext, start_strip(ext), rows=rows, keep_all=True)``.

    The along-flow estimator averages [φ(k + L, c) − φ(k, c)]² over every row k of the
    kept part and every column c; its expectation is the same average of
    C(k, k) + C(k + L, k + L) − 2 C(k, k + L) from :func:`extruded_covariance`. It
    departs from von Kármán where the sparse stencil forgets: 2.0–2.6 % low at 8
    widths for a history of 4 widths (32 px, L0 = 100 m and 16 px, 100 m and 10 km),
    < 0.1 % up to 4 widths.

    Parameters
    ----------
    lags : sequence of int
        Along-flow separations [rows].
    rows : int
        Extruded rows.
    keep : int, optional
        Newest rows the estimator sees (default: the whole ribbon).
    """
    C = extruded_covariance(ext, rows)
    w = ext.width
    total = ext.history + int(rows)
    start = total - (total if keep is None else int(keep))
    var = np.diag(C).reshape(total, w)
    out = []
    for L in lags:
        k = np.arange(start, total - int(L))
        i = (k[:, None] * w + np.arange(w)).ravel()
        cross = C[i, i + int(L) * w].reshape(len(k), w)
        out.append(np.mean(var[k] + var[k + int(L)] - 2 * cross))
    return np.array(out)



def frozen_flow(n, dx, r0, rng: np.random.Generator, *, L0, wind_speed, dt, steps,
                wind_direction=0.0, wavelength=5e-7, margin=16, resolve_r0=True) -> np.ndarray:
    """Phase screens [rad] of a frozen-flow layer at t = 0, dt, ..., (steps − 1) dt.

    φ_t(x) = φ_0(x − v t) with v = ``wind_speed`` toward ``wind_direction`` (from the
    +x axis, counter-clockwise). The screen is an extruded (infinite) von Kármán
    ribbon (:class:`Extruder`), so it never repeats; whole-pixel motion is exact,
    the sub-pixel remainder a Fourier phase ramp on a mirror-padded window, and a
    direction that is not a multiple of 90° a three-shear Fourier rotation of a
    larger window (mirror-padded, then cropped). Whole-pixel steps along a multiple
    of 90° reproduce translated pixels exactly; in other directions successive frames
    agree with the translation to ~0.07 rad rms for r0 = 10 pixels (~4 % of D(1 px)),
    the aliasing of a screen whose spectrum fills the square lattice up to Nyquist.

    Parameters
    ----------
    n : int
        Output side [pixels].
    dx, r0, L0, wavelength : see :func:`extruder`.
    wind_speed : float or Quantity
        Speed [m/s] (>= 0).
    dt : float or Quantity
        Time step [s].
    steps : int
        Number of screens.
    wind_direction : float or Quantity
        Direction the layer moves toward [rad] (a Quantity in any angle unit).
    margin : int
        Padding [pixels] around the window for the Fourier operations.

    Returns
    -------
    ndarray
        Shape (steps, n, n) [rad].

    References
    ----------
    Assémat et al. (2006); Fried & Clark (2008); Larkin et al. (1997).
    """
    v = nonnegative(wind_speed, "m/s", "wind_speed")
    dt = positive(dt, "s", "dt")
    theta = angle(wind_direction, "wind_direction")
    dx = positive(dx, "m", "dx")
    quarter = abs(math.remainder(theta, math.pi / 2)) < 1e-12
    side = int(n) if quarter else int(math.ceil(n * math.sqrt(2))) + 2 * margin
    side += side % 2
    travel = v * dt / dx * (int(steps) - 1)
    ext = extruder(side, dx, r0, L0=L0, wavelength=wavelength, resolve_r0=resolve_r0)
    ribbon = extrude(ext, start_strip(ext, rng), rng, int(math.ceil(travel)) + side + 2 * margin + 2,
                     keep_all=True)
    j0 = ribbon.shape[0] - int(math.ceil(travel)) - side - margin - 2
    frames = [_wind_window(ribbon, j0, k * v * dt / dx, side, margin) for k in range(int(steps))]
    return np.stack([_orient(f, theta, n) for f in frames])


def _wind_window(ribbon, j0, s, side, margin):
    """Rows j0 + s ... j0 + s + side − 1 of the ribbon (sub-pixel by a mirrored Fourier shift),
    newest row first, so the content moves toward +row index as s grows."""
    i0, f = int(math.floor(s)), s - math.floor(s)
    seg = ribbon[j0 + i0 - margin: j0 + i0 + side + margin + 1]
    if f:
        seg = _mirror_shift(seg, -f, axis=0)
    return seg[margin: margin + side][::-1]


def _mirror_shift(a, s, axis):
    """Fourier shift along ``axis`` of the even (mirror) extension of ``a``, cropped back."""
    ext = np.concatenate([a, np.flip(a, axis=axis)], axis=axis)
    shifted = fourier_shift(ext, s, 0.0) if axis in (1, -1) else fourier_shift(ext, 0.0, s)
    return np.take(shifted, np.arange(a.shape[axis]), axis=axis)


def _orient(window, theta, n):
    """Turn a wind-frame window (flow toward +row) so the flow points along ``theta``; crop n×n."""
    rot = theta - math.pi / 2
    quarter = int(np.round(rot / (math.pi / 2)))
    w = window
    for _ in range(quarter % 4):   # about the window centre (n − 1)/2: not periodic
        w = np.flip(np.swapaxes(w, -1, -2), axis=-1)
    rest = rot - quarter * math.pi / 2
    if abs(rest) > 1e-12:
        pad = w.shape[-1] // 2
        big = np.pad(w, pad, mode="symmetric")
        w = fourier_rotate(big, rest)[pad:-pad, pad:-pad]
    c0 = (w.shape[-1] - n) // 2
    return np.ascontiguousarray(w[c0:c0 + n, c0:c0 + n])
