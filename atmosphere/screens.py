"""Random phase screens: FFT, subharmonic and randomized low-order ("sampled") methods,
their exact expected structure functions and estimators.

Every method writes a screen as a sum of Fourier components,

    φ(x) = Re Σ_k c_k exp(2πi f_k·x),   c_k complex Gaussian, E|c_k|² = 2 W_k,

so that its expected structure function is exactly D(r) = 2 Σ_k W_k [1 − cos(2π f_k·r)]
(:func:`expected_structure_function` evaluates it). The methods differ in the
frequencies f_k and weights W_k [rad²]:

``"fft"``
    The N×N FFT lattice f = (m, n)/(N dx), W = Φ(f) Δf², W(0) = 0.
``"subharmonic"``
    ``"fft"`` plus Lane et al.'s three levels of 3×3 subharmonics of spacing
    Δf/3^p inside the central cell, W = Φ(f_p) (Δf/3^p)² (Lane et al. 1992, three
    levels as in Schmidt 2010 §9.3; the Johansson & Gavel 1994 variant is not
    reproduced).
``"sampled"`` (default; the method of this package)
    Outside a block of (2M+1)² low-order lattice cells: the FFT lattice with the
    exact cell integrals W = ∫_cell Φ d²f (Gauss–Legendre) instead of the midpoint
    value. Inside the block: every lattice cell but the central one, and a
    geometric nest of 3×3 subharmonic cells down to below 1/(30 L0), each
    contributes one component at a frequency drawn uniformly inside the cell with
    W = Φ(f) · area (the offsets are drawn per column and per row of each level, so
    the frequencies form a tensor product and the sum costs one rank-(9 + 3P)
    matrix product). Averaged over the draws, each cell then contributes exactly
    2 ∫_cell Φ [1 − cos(2π f·r)] d²f: the low orders are unbiased, not just
    approximated (randomized spectral sampling in the sense of Paulson, Wu & Davis
    2019, stratified on the subharmonic nest). Conditioned on the frequencies the
    screen is Gaussian (unconditionally its lowest orders are a Gaussian scale
    mixture: slightly heavier-tailed, same second moments); its mean structure
    function is that of the spectrum except
    for the FFT lattice's own quadrature above the block and nothing above the
    Nyquist frequency.

Screens are phase [rad] at ``wavelength`` (the wavelength at which ``r0`` is given)
or optical path difference [m] (wavelength-independent: OPD = φ λ / 2π).

Static screens live here; extruded (infinite) screens and frozen flow in
:mod:`atmosphere.extrusion`, Fourier shifts and rotations in :mod:`atmosphere.shifts`
(their names stay importable from this module).

References
----------
Lane, R. G., Glindemann, A. & Dainty, J. C., "Simulation of a Kolmogorov phase
screen", Waves in Random Media 2, 209 (1992).
Johansson, E. M. & Gavel, D. T., "Simulation of stellar speckle imaging", Proc.
SPIE 2200, 372 (1994).
Schmidt, J. D., *Numerical Simulation of Optical Wave Propagation* (SPIE 2010), §9.3.
Paulson, D. A., Wu, C. & Davis, C. C., "Randomized spectral sampling for efficient
simulation of laser propagation through optical turbulence", JOSA B 36, 3249 (2019).
"""


from dataclasses import dataclass
import math
import os
from types import MappingProxyType
import warnings

import numpy as np

from . import spectra
from ._fft import aligned_empty, inverse_fft2_in_place
from ._units import positive

__all__ = [
    "METHODS",
    "ScreenModel",
    "screen_model",
    "phase_screens",
    "opd_screens",
    "phase_to_opd",
    "opd_to_phase",
    "expected_structure_function",
    "structure_function_estimate",
    "fourier_shift",
    "fourier_rotate",
    "Extruder",
    "extruder",
    "start_strip",
    "extrude",
    "frozen_flow",
    "screens_from_model",
    "subpixel_variance",
    "expected_filtered_variance",
    "expected_filtered_covariance",
    "start_strip_model",
    "extruded_covariance",
    "extruded_structure_function",
    "remove_piston",
    "storage_screens",
    "storage_rounding_error",
]

METHODS = ("fft", "subharmonic", "sampled")

_BLOCK = 4          # half-width M of the low-order block of the "sampled" method [cells]
_EXACT_CELLS = 24   # lattice cells with |m|, |n| <= this get Gauss–Legendre cell integrals
_LANE_LEVELS = 3    # subharmonic levels of the classic method


@dataclass(frozen=True)
class ScreenModel:
    """What a screen method samples: the FFT lattice weights and the low-order levels.

    The low orders are ``levels``: rows (m, h) of a (2m+1)×(2m+1) set of square cells
    of side h [1/m] centred on (i h, j h), |i|, |j| <= m, the central cell excluded
    (it is the next level, or dropped after the last one).

    Attributes
    ----------
    n, dx : int, float
        Screen side [pixels] and pixel pitch [m].
    r0, L0, l0 : float
        Fried parameter [m] (at ``wavelength``), outer and inner scales [m].
    wavelength : float
        Wavelength at which ``r0`` holds and phase is returned [m].
    method : str
        One of :data:`METHODS`.
    lattice_weights : ndarray
        W on the FFT lattice (FFT order, shape (n, n)) [rad²].
    levels : tuple
        ((m, h), ...) of the low-order cells; empty for ``"fft"``.
    randomized : bool
        True: one frequency per cell drawn uniformly inside it, W = Φ(f) h²
        (``"sampled"``); False: the cell centre, W = Φ(centre) h² (``"subharmonic"``).
    """

    n: int
    dx: float
    r0: float
    L0: float
    l0: float
    wavelength: float
    method: str
    lattice_weights: np.ndarray
    levels: tuple
    randomized: bool

    def psd(self, f):
        """The phase PSD being sampled [rad² m²] at frequency magnitude f [1/m]."""
        return spectra.phase_psd(f, self.r0, self.L0, self.l0)

    def cells(self) -> np.ndarray:
        """All low-order cells as rows (fx_lo, fy_lo, fx_hi, fy_hi) [1/m]."""
        out = [np.zeros((0, 4))]
        for m, h in self.levels:
            k = np.arange(-m, m + 1)
            i, j = [a.ravel() for a in np.meshgrid(k, k, indexing="xy")]
            keep = (i != 0) | (j != 0)
            i, j = i[keep], j[keep]
            out.append(np.stack([(i - 0.5) * h, (j - 0.5) * h, (i + 0.5) * h, (j + 0.5) * h], axis=1))
        return np.concatenate(out)


def screen_model(n, dx, r0, *, L0=math.inf, l0=0.0, method="sampled", wavelength=5e-7,
                 resolve_r0=True) -> ScreenModel:
    """Build the :class:`ScreenModel` for a screen method (validated inputs).

    Parameters
    ----------
    n : int
        Screen side [pixels] (even, >= 16).
    dx : float or Quantity
        Pixel pitch [m].
    r0 : float or Quantity
        Fried parameter [m] at ``wavelength``.
    L0, l0 : float or Quantity
        Outer scale [m] (inf: Kolmogorov) and inner scale [m].
    method : str
        ``"fft"``, ``"subharmonic"`` or ``"sampled"``.
    wavelength : float or Quantity
        Wavelength of ``r0`` and of the returned phase [m].
    resolve_r0 : bool
        Require dx <= r0/2 (two pixels per r0) so that the screen resolves r0.

    Raises
    ------
    ValueError
        Non-physical input, unknown method, or (with ``resolve_r0``) a pixel
        coarser than r0/2, saying by how much.
    """
    if int(n) != n or n < 16 or n % 2:
        raise ValueError(f"n (screen side) must be an even integer >= 16, got {n!r}")
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    r0, L0, l0 = spectra.check_scales(r0, L0, l0)
    dx = positive(dx, "m", "dx")
    wavelength = positive(wavelength, "m", "wavelength")
    if resolve_r0 and dx > r0 / 2:
        raise ValueError(f"dx = {dx:.4g} m is {2 * dx / r0:.3g}x coarser than r0/2 = {r0 / 2:.4g} m "
                         f"needed to resolve r0 = {r0:.4g} m; use dx <= {r0 / 2:.4g} m "
                         "(or resolve_r0=False, CLI --allow-unresolved, for screens that do not resolve r0)")
    if dx > r0 / 2:
        _warn_unresolved(dx, r0, L0, l0)
    return _model(int(n), dx, r0, L0, l0, wavelength, method)


_model_cache: dict = {}   # the last few models built (read-only arrays): a screen series pays the weights once


def _model(n, dx, r0, L0, l0, wavelength, method) -> ScreenModel:
    """The ScreenModel of validated SI inputs, from a small cache (four models)."""
    key = (n, dx, r0, L0, l0, wavelength, method)
    model = _model_cache.get(key)
    if model is None:
        model = _build_model(*key)
        if len(_model_cache) >= 4:
            _model_cache.pop(next(iter(_model_cache)))
        _model_cache[key] = model
    return model


def _build_model(n, dx, r0, L0, l0, wavelength, method) -> ScreenModel:
    df = 1.0 / (n * dx)
    weights = _lattice_weights(n, dx, r0, L0, l0, exact=(method == "sampled"))
    if method == "fft":
        levels = ()
    elif method == "subharmonic":
        levels = tuple((1, df / 3.0**p) for p in range(1, _LANE_LEVELS + 1))
    else:
        weights = _clear_block(weights, _BLOCK)
        levels = ((_BLOCK, df),) + tuple((1, df / 3.0**p) for p in range(1, _levels(n * dx, L0) + 1))
    weights.setflags(write=False)
    return ScreenModel(n, dx, r0, L0, l0, wavelength, method, weights, levels, method == "sampled")


def subpixel_variance(dx, r0, L0=math.inf, l0=0.0) -> float:
    """Phase variance [rad²] a pixel-sampled screen cannot hold: Φ outside the Nyquist square.

        σ²_sub = ∫∫_{max(|fx|, |fy|) > 1/(2 dx)} Φ(f) d²f
               = 8 ∫_0^{π/4} ∫_{f_N / cos θ}^∞ Φ(f) f df dθ,   f_N = 1/(2 dx),

    in closed form per angle for von Kármán, ∫_ρ^∞ C_Φ r0^(−5/3) (f² + L0^(−2))^(−11/6) f df
    = (3/5) C_Φ r0^(−5/3) (ρ² + L0^(−2))^(−5/6) (radial quadrature with an inner scale).
    Kolmogorov: σ²_sub = 0.2313 (dx/r0)^(5/3) (0.073 rad² at dx = r0/2; 0.23 at dx = r0).
    Every FFT-lattice screen misses it (its D(1 px) is 7–8 % below von Kármán at any
    dx/r0); it is a phase error only when it is large, i.e. when dx is not well below r0.

    Parameters
    ----------
    dx : float
        Pixel pitch [m].
    r0, L0, l0 : float
        Fried parameter [m], outer and inner scales [m] (see :func:`spectra.phase_psd`).

    References
    ----------
    Schmidt (2010) §9.3 (FFT screens are band-limited to the Nyquist frequency).
    """
    from scipy import integrate
    r0, L0, l0 = spectra.check_scales(r0, L0, l0)
    fn = 0.5 / positive(dx, "m", "dx")
    x, w = np.polynomial.legendre.leggauss(32)
    th = (x + 1) * math.pi / 8
    rho = fn / np.cos(th)
    if l0 == 0:
        radial = 0.6 * spectra.PSD_COEFFICIENT * r0 ** (-5 / 3) * (rho**2 + L0**-2.0) ** (-5 / 6)
    else:
        radial = np.array([integrate.quad(lambda f: spectra.phase_psd(f, r0, L0, l0) * f, a, np.inf)[0]
                           for a in rho])
    return float(8 * np.sum(w * radial) * math.pi / 8)


def _warn_unresolved(dx, r0, L0, l0):
    """Warn (stacklevel to the first call from outside this package: the user's) that a
    screen with dx > r0/2 drops sub-pixel phase."""
    import inspect
    missing = subpixel_variance(dx, r0, L0, l0)
    level = 2
    here = os.path.dirname(os.path.abspath(__file__))
    for i, frame in enumerate(inspect.stack()[1:], start=1):
        if os.path.dirname(os.path.abspath(frame.filename)) != here:
            level = i + 1
            break
    warnings.warn(f"resolve_r0=False with dx = {dx:.4g} m > r0/2 = {r0 / 2:.4g} m: the screen holds no "
                  f"phase above 1/(2 dx); the missing sub-pixel variance is {missing:.3g} rad² "
                  f"(coherent factor exp(-σ²) = {math.exp(-missing):.3g}); dx <= {r0 / 2:.4g} m "
                  "(resolve_r0=True) keeps it below 0.073 rad²", UserWarning, stacklevel=level)


def _levels(width: float, L0: float) -> int:
    """Subharmonic levels so that the last cell is below 1/(30 L0) (at most 14)."""
    if math.isinf(L0):
        return 14
    return int(min(14, max(3, math.ceil(math.log(30.0 * L0 / width) / math.log(3.0)))))


def _lattice_weights(n, dx, r0, L0, l0, exact: bool) -> np.ndarray:
    """W on the FFT lattice: Φ(f) Δf², or cell integrals near the origin if ``exact``."""
    df = 1.0 / (n * dx)
    fx = np.fft.fftfreq(n, dx)
    w = spectra.phase_psd(np.hypot(fx[:, None], fx[None, :]), r0, L0, l0) * df**2
    w[0, 0] = 0.0
    if exact:
        m = min(_EXACT_CELLS, n // 2 - 1)
        idx = np.r_[0:m + 1, n - m:n]
        sub = np.array([[fx[i] - df / 2, fx[j] - df / 2, fx[i] + df / 2, fx[j] + df / 2]
                        for i in idx for j in idx])
        w[np.ix_(idx, idx)] = _cell_integrals(sub, r0, L0, l0).reshape(len(idx), len(idx)).T
        w[0, 0] = 0.0
    return w


def _clear_block(w: np.ndarray, m: int) -> np.ndarray:
    """Zero the lattice cells with max(|i|, |j|) <= m (they are sampled separately)."""
    idx = np.r_[0:m + 1, w.shape[0] - m:w.shape[0]]
    w[np.ix_(idx, idx)] = 0.0
    return w


def _gauss_points(cells, q):
    """Gauss–Legendre nodes (fx, fy) and weights (area-scaled), shape (cells, q*q)."""
    x, w = np.polynomial.legendre.leggauss(q)
    cx, cy = (cells[:, 0] + cells[:, 2]) / 2, (cells[:, 1] + cells[:, 3]) / 2
    hx, hy = (cells[:, 2] - cells[:, 0]) / 2, (cells[:, 3] - cells[:, 1]) / 2
    fx = (cx[:, None, None] + hx[:, None, None] * x[None, :, None]) + 0 * x[None, None, :]
    fy = (cy[:, None, None] + hy[:, None, None] * x[None, None, :]) + 0 * x[None, :, None]
    ww = (hx * hy)[:, None, None] * w[None, :, None] * w[None, None, :]
    return fx.reshape(len(cells), -1), fy.reshape(len(cells), -1), ww.reshape(len(cells), -1)


def _cell_integrals(cells, r0, L0, l0, q=6) -> np.ndarray:
    """∫_cell Φ d²f by q×q Gauss–Legendre [rad²] (cells not containing f = 0)."""
    fx, fy, ww = _gauss_points(cells, q)
    return np.sum(spectra.phase_psd(np.hypot(fx, fy), r0, L0, l0) * ww, axis=1)


def phase_screens(n, dx, r0, rng: np.random.Generator, *, count=1, L0=math.inf, l0=0.0,
                  method="sampled", wavelength=5e-7, resolve_r0=True, progress=None):
    """Random phase screens [rad] at ``wavelength``, shape (count, n, n).

    Parameters
    ----------
    n : int
        Screen side [pixels] (even).
    dx : float or Quantity
        Pixel pitch [m].
    r0 : float or Quantity
        Fried parameter [m] at ``wavelength``.
    rng : numpy.random.Generator
        Source of every random draw.
    count : int
        Number of independent screens.
    L0, l0 : float or Quantity
        Outer scale [m] (inf: Kolmogorov) and inner scale [m].
    method : str
        ``"sampled"`` (default), ``"subharmonic"`` or ``"fft"`` (see the module notes).
    wavelength : float or Quantity
        Wavelength [m] at which r0 is given and phase is returned.
    resolve_r0 : bool
        Refuse pixels coarser than r0/2.
    progress : callable, optional
        ``progress(done, total)`` after each pair of screens.

    Returns
    -------
    ndarray
        Phase [rad], shape (count, n, n), float64.

    References
    ----------
    Lane et al. (1992); Johansson & Gavel (1994); Schmidt (2010) §9.3;
    Paulson, Wu & Davis (2019).
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    if int(count) != count or count < 1:
        raise ValueError(f"count (number of screens) must be a positive integer, got {count!r}")
    model = screen_model(n, dx, r0, L0=L0, l0=l0, method=method, wavelength=wavelength,
                         resolve_r0=resolve_r0)
    return screens_from_model(model, rng, int(count), progress=progress)


def screens_from_model(model: ScreenModel, rng: np.random.Generator, count: int, progress=None):
    """Draw ``count`` screens [rad] of a :class:`ScreenModel` (see :func:`phase_screens`).

    Cost per screen of a pair (measured at N = 2048 on 2 cores): N² standard-normal
    draws in float32 (the Gaussian coefficients need no more than float32's 24 bits:
    the screen is a sum of N² of them, its statistics are set by the weights, which
    stay float64), half of one complex128 inverse FFT (FFTW, measured plan, all cores),
    and the low-order sum as one real matrix product of rank 2K.
    """
    out = np.empty((count, model.n, model.n))
    amp = np.sqrt(model.lattice_weights)
    x = (np.arange(model.n) - model.n // 2) * model.dx
    for start in range(0, count, 2):
        a = _lattice_pair(amp, rng)
        out[start] = a.real
        if start + 1 < count:
            out[start + 1] = a.imag
        del a
        for s in range(start, min(start + 2, count)):
            out[s] += _low_order(model, rng, x)
        if progress is not None:
            progress(min(start + 2, count), count)
    return out


_DRAW_CHUNKS = 2   # row blocks of the lattice draws, one Generator each (fixed: results never depend on the cores)


def _draw_coefficients(buf: np.ndarray, amp: np.ndarray, rng) -> None:
    """buf = (a + i b) amp with a, b standard normal (float32 draws), in row blocks drawn
    concurrently from child generators seeded from ``rng`` (numpy releases the GIL
    while drawing)."""
    from concurrent.futures import ThreadPoolExecutor

    n = amp.shape[0]
    seeds = rng.integers(0, 2**63, size=_DRAW_CHUNKS)
    bounds = np.linspace(0, n, _DRAW_CHUNKS + 1).astype(int)

    def fill(i):
        lo, hi = bounds[i], bounds[i + 1]
        draws = np.random.default_rng(seeds[i]).standard_normal((hi - lo, 2 * n), dtype=np.float32)
        np.multiply(draws.view(np.complex64), amp[lo:hi], out=buf[lo:hi])

    workers = min(_DRAW_CHUNKS, os.cpu_count() or 1)
    if workers == 1 or n < 1024:  # below ~1024² a thread pool costs more than it saves
        for i in range(_DRAW_CHUNKS):
            fill(i)
        return
    with ThreadPoolExecutor(workers) as pool:
        list(pool.map(fill, range(_DRAW_CHUNKS)))


def _lattice_pair(amp: np.ndarray, rng) -> np.ndarray:
    """Σ c exp(2πi f·x) on the FFT lattice, E|c|² = 2 amp²: real and imaginary parts are
    two independent screens. Draws straight into an aligned buffer, one in-place
    inverse FFT on all cores (:func:`atmosphere._fft.inverse_fft2_in_place`)."""
    buf = aligned_empty(amp.shape, "complex128")
    _draw_coefficients(buf, amp, rng)
    return inverse_fft2_in_place(buf)


def _low_order(model: ScreenModel, rng, x) -> np.ndarray:
    """Re Σ c_ij exp(2πi (fx_i x + fy_j y)) over the low-order levels, one screen [rad].

    Per level the frequencies form a tensor product fx_i = (i + u_i) h, fy_j = (j + v_j) h
    (offsets u, v uniform in ±1/2 per column/row when randomized, else 0), so each
    cell's frequency is uniform in the cell and the sum costs one rank-K product,
    evaluated as the real product [Re E, Im E] [Re T; −Im T] (rank 2K: half the work of
    the complex product and no complex N² array).
    """
    if not model.levels:
        return 0.0
    ey, t = [], []
    for m, h in model.levels:
        k = np.arange(-m, m + 1, dtype=float)
        off = rng.random((2, k.size)) - 0.5 if model.randomized else np.zeros((2, k.size))
        fx, fy = (k + off[0]) * h, (k + off[1]) * h
        w = model.psd(np.hypot(fx[None, :], fy[:, None])) * h**2
        w[m, m] = 0.0
        c = (rng.standard_normal(w.shape) + 1j * rng.standard_normal(w.shape)) * np.sqrt(w)
        ey.append(np.exp(2j * np.pi * np.outer(x, fy)))
        t.append(c @ np.exp(2j * np.pi * np.outer(fx, x)))
    e, tt = np.concatenate(ey, axis=1), np.concatenate(t, axis=0)
    return np.concatenate([e.real, e.imag], axis=1) @ np.concatenate([tt.real, -tt.imag], axis=0)


def opd_screens(n, dx, r0, rng: np.random.Generator, *, wavelength=5e-7, **kwargs):
    """Random optical-path-difference screens [m], shape (count, n, n).

    ``r0`` [m] is the Fried parameter at ``wavelength`` [m]; the OPD itself does not
    depend on wavelength (phase at λ' = 2π OPD / λ'). Other arguments as in
    :func:`phase_screens`.
    """
    wl = positive(wavelength, "m", "wavelength")
    return phase_to_opd(phase_screens(n, dx, r0, rng, wavelength=wl, **kwargs), wl)


def phase_to_opd(phase, wavelength):
    """Optical path difference [m] = phase [rad] × wavelength [m] / 2π."""
    return np.asarray(phase) * (positive(wavelength, "m", "wavelength") / (2.0 * math.pi))


def opd_to_phase(opd, wavelength):
    """Phase [rad] = 2π × OPD [m] / wavelength [m]."""
    return np.asarray(opd) * (2.0 * math.pi / positive(wavelength, "m", "wavelength"))


def expected_structure_function(model: ScreenModel, r, direction=0.0, q=8):
    """Exact mean structure function [rad²] of ``model``'s screens along ``direction``.

    D(r) = 2 Σ_lattice W [1 − cos(2π f·r)] + low-order part: for ``"subharmonic"``
    2 Σ W_k [1 − cos(2π f_k·r)]; for ``"sampled"`` the average over the uniform
    frequency draw, 2 Σ_cells ∫_cell Φ [1 − cos(2π f·r)] d²f (q×q Gauss–Legendre per
    cell; the innermost cell, never sampled, contributes nothing).

    Parameters
    ----------
    model : ScreenModel
    r : array_like
        Separations [m].
    direction : float
        Angle of the separation from the x axis [rad].
    q : int
        Gauss–Legendre order per cell.
    """
    r = np.asarray(r, dtype=float)
    ux, uy = math.cos(direction), math.sin(direction)
    fx = np.fft.fftfreq(model.n, model.dx)
    d = np.zeros(r.shape)
    w = model.lattice_weights
    for i, ri in np.ndenumerate(r):
        phase = np.cos(2 * np.pi * ri * ux * fx)[None, :] * np.cos(2 * np.pi * ri * uy * fx)[:, None] \
            - np.sin(2 * np.pi * ri * ux * fx)[None, :] * np.sin(2 * np.pi * ri * uy * fx)[:, None]
        d[i] = 2.0 * np.sum(w * (1.0 - phase))
    if not model.levels:
        return d
    cells = model.cells()
    if not model.randomized:
        cx, cy = (cells[:, 0] + cells[:, 2]) / 2, (cells[:, 1] + cells[:, 3]) / 2
        area = (cells[:, 2] - cells[:, 0]) * (cells[:, 3] - cells[:, 1])
        cw = model.psd(np.hypot(cx, cy)) * area
        arg = 2 * np.pi * r[..., None] * (ux * cx + uy * cy)
        return d + 2.0 * np.sum(cw * (1.0 - np.cos(arg)), axis=-1)
    gx, gy, gw = _gauss_points(cells, q)
    wpsd = model.psd(np.hypot(gx, gy)) * gw
    arg = 2 * np.pi * r[..., None, None] * (ux * gx + uy * gy)
    return d + 2.0 * np.sum(wpsd * (1.0 - np.cos(arg)), axis=(-2, -1))


def _low_order_nodes(model: ScreenModel, q=8):
    """Frequencies (fx, fy) [1/m] and weights [rad²] of the low-order cells, flattened:
    cell centres with Φ(centre) area (not randomized) or q×q Gauss–Legendre nodes with
    Φ(f) × node weight (randomized: the average over the uniform in-cell draw)."""
    if not model.levels:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    cells = model.cells()
    if not model.randomized:
        cx, cy = (cells[:, 0] + cells[:, 2]) / 2, (cells[:, 1] + cells[:, 3]) / 2
        area = (cells[:, 2] - cells[:, 0]) * (cells[:, 3] - cells[:, 1])
        return cx, cy, model.psd(np.hypot(cx, cy)) * area
    gx, gy, gw = _gauss_points(cells, q)
    return gx.ravel(), gy.ravel(), (model.psd(np.hypot(gx, gy)) * gw).ravel()


def expected_filtered_variance(model: ScreenModel, weights, q=8) -> np.ndarray:
    """Exact mean of (Σ_x w(x) φ(x))² [rad² × (unit of w)²] over ``model``'s screens.

    With φ = Re Σ_k c_k exp(2πi f_k·x), E|c_k|² = 2 W_k (module notes),

        E[(Σ_x w φ)²] = Σ_k W_k |ŵ(f_k)|²,   ŵ(f) = Σ_x w(x) exp(−2πi f·x),

    on the FFT lattice by one FFT of w, and for the low-order cells averaged over the
    in-cell frequency draw (q×q Gauss–Legendre). A zero-sum w (a difference of two
    segment averages, w = δ(x + r) − δ(x) for D(r)) does not see the unsampled piston.

    Parameters
    ----------
    model : ScreenModel
    weights : array_like
        Weight maps on the screen grid, shape (..., n, n) (axis −1 is x).
    q : int
        Gauss–Legendre order per low-order cell.

    Returns
    -------
    ndarray
        Shape (...,).

    References
    ----------
    Schmidt (2010) §9.3 (FFT screens); Paulson, Wu & Davis (2019) (in-cell draws).
    """
    w = np.asarray(weights, dtype=float)
    flat = w.reshape((-1,) + w.shape[-2:])
    return np.array([expected_filtered_covariance(model, wi[None], q)[0, 0] for wi in flat]).reshape(w.shape[:-2])


def expected_filtered_covariance(model: ScreenModel, weights, q=8) -> np.ndarray:
    """Exact E[(Σ w_a φ)(Σ w_b φ)] = Σ_k W_k Re[ŵ_a(f_k) ŵ_b(f_k)*] for K weight maps (K, n, n),
    shape (K, K) (see :func:`expected_filtered_variance`). For segment averages w_i,
    C_ii + C_jj − 2 C_ij is the expected piston structure function of the screens."""
    w = np.asarray(weights, dtype=float)
    if w.ndim != 3 or w.shape[-2:] != (model.n, model.n):
        raise ValueError(f"weights must have shape (K, {model.n}, {model.n}), got {w.shape}")
    F = np.fft.fft2(w).reshape(len(w), -1)
    C = ((F * model.lattice_weights.ravel()) @ F.conj().T).real
    fx, fy, cw = _low_order_nodes(model, q)
    if cw.size:
        iy, ix = np.nonzero(np.any(w != 0, axis=0))
        E = np.exp(-2j * np.pi * (np.outer(fx, ix) + np.outer(fy, iy)) * model.dx)
        H = w[:, iy, ix] @ E.T                                   # (K, nodes)
        C = C + ((H * cw) @ H.conj().T).real
    return C


def structure_function_estimate(screens, lags, axis=-1):
    """Per-screen mean of [φ(x + lag) − φ(x)]² over all pairs inside each screen.

    Parameters
    ----------
    screens : ndarray
        Shape (..., ny, nx) [rad].
    lags : sequence of int
        Separations [pixels] (0 < lag < size along ``axis``).
    axis : int
        -1 for separations along x, -2 along y.

    Returns
    -------
    ndarray
        Shape (..., len(lags)) [rad²]: one estimate per screen, so the spread over
        screens gives the standard error of the mean.
    """
    s = np.moveaxis(np.asarray(screens, dtype=float), axis, -1)
    out = [np.mean((s[..., lag:] - s[..., :-lag]) ** 2, axis=(-2, -1)) for lag in lags]
    return np.stack(out, axis=-1)



def remove_piston(screens) -> tuple:
    """Screens minus their own mean (piston), and the pistons [rad or m].

    Parameters
    ----------
    screens : array_like
        Shape (..., ny, nx).

    Returns
    -------
    (ndarray, ndarray)
        The zero-mean screens (float64) and the pistons, shape (...,).
    """
    s = np.asarray(screens, dtype=float)
    piston = s.mean(axis=(-2, -1))
    return s - piston[..., None, None], piston


def storage_screens(model: ScreenModel, rng: np.random.Generator, count: int, *, dtype="float32",
                    progress=None) -> tuple:
    """Screens for storage: :func:`screens_from_model` with each screen's piston removed in
    float64 before the cast to ``dtype``, and the pistons [rad] returned separately.

    A ``"sampled"`` Kolmogorov screen carries a piston of order 1e6 rad (its lowest
    subharmonic cells reach 1e-6 of the screen frequency); cast to float32 with the
    piston in, its phase is rounded to the float32 spacing at 1e6 rad (0.06–0.125 rad).
    Without it the rounding is half a unit in the last place of the largest remaining
    value (:func:`storage_rounding_error`). The piston does not change any difference,
    structure function or beam (a uniform phase); add it back to recover the draw.

    Returns
    -------
    (ndarray, ndarray)
        Zero-mean screens of ``dtype``, shape (count, n, n), and pistons (count,) float64.
    """
    cube, piston = remove_piston(screens_from_model(model, rng, int(count), progress=progress))
    return cube.astype(dtype), piston


def storage_rounding_error(screens, dtype="float32") -> float:
    """Largest rounding error [units of ``screens``] of casting them to ``dtype``:
    half the spacing of ``dtype`` at max |value| (2^-24 max|x| for float32)."""
    top = float(np.max(np.abs(np.asarray(screens, dtype=float)), initial=0.0))
    return 0.5 * float(np.spacing(np.asarray(top, dtype=dtype)))



# Moved to their own modules (one concept each); still importable from here.
_MOVED = MappingProxyType({
    "fourier_shift": "shifts", "fourier_rotate": "shifts", "Extruder": "extrusion", "ExtrudedScreen": "extrusion", "extruder": "extrusion",
    "start_strip_model": "extrusion", "start_strip": "extrusion", "extrude": "extrusion",
    "extruded_covariance": "extrusion", "extruded_structure_function": "extrusion", "frozen_flow": "extrusion",
})


def __getattr__(name):
    """``atmosphere.screens.<moved name>``: the name from :mod:`atmosphere.extrusion` or
    :mod:`atmosphere.shifts` (lazy: those modules build on this one)."""
    if name in _MOVED:
        import importlib
        return getattr(importlib.import_module(f"{__package__}.{_MOVED[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
