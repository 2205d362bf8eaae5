"""Random phase screens: FFT, subharmonic and randomized low-order ("sampled") methods,
their exact expected structure functions, Fourier sub-pixel shifts and estimators.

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
import warnings

import numpy as np

from . import spectra
from ._units import length_or_inf, nonnegative, positive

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


def _fft():
    """scipy.fft-compatible module: pyfftw's interface if importable, else scipy.fft."""
    try:
        from pyfftw.interfaces import scipy_fft
        return scipy_fft
    except ImportError:  # pragma: no cover - pyfftw is a dependency
        import scipy.fft
        return scipy.fft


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
    n, df = int(n), 1.0 / (int(n) * dx)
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
    """Warn (stacklevel to the user's call) that a screen with dx > r0/2 drops sub-pixel phase."""
    import inspect
    missing = subpixel_variance(dx, r0, L0, l0)
    level = 2
    for i, frame in enumerate(inspect.stack()[1:], start=1):
        if frame.filename != __file__:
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
    """Draw ``count`` screens [rad] of a :class:`ScreenModel` (see :func:`phase_screens`)."""
    out = np.empty((count, model.n, model.n))
    amp = np.sqrt(model.lattice_weights)
    x = (np.arange(model.n) - model.n // 2) * model.dx
    for start in range(0, count, 2):
        a = _lattice_pair(amp, rng)
        out[start] = a.real
        if start + 1 < count:
            out[start + 1] = a.imag
        for s in range(start, min(start + 2, count)):
            out[s] += _low_order(model, rng, x)
        if progress is not None:
            progress(min(start + 2, count), count)
    return out


def _lattice_pair(amp: np.ndarray, rng) -> np.ndarray:
    """Σ c exp(2πi f·x) on the FFT lattice, E|c|² = 2 amp²: real and imaginary parts are
    two independent screens. Draws straight into an aligned buffer, one in-place FFT."""
    n = amp.shape[0]
    try:
        import pyfftw
    except ImportError:  # pragma: no cover - pyfftw is a dependency
        c = rng.standard_normal((n, 2 * n)).view(np.complex128) * amp
        import scipy.fft
        return scipy.fft.ifft2(c, norm="forward", overwrite_x=True)
    buf = pyfftw.empty_aligned((n, n), dtype="complex128")
    rng.standard_normal(out=buf.view(np.float64))
    buf *= amp
    plan = pyfftw.FFTW(buf, buf, axes=(0, 1), direction="FFTW_BACKWARD",
                       flags=("FFTW_ESTIMATE",), threads=1, normalise_idft=False)
    plan.execute()
    return buf


def _low_order(model: ScreenModel, rng, x) -> np.ndarray:
    """Re Σ c_ij exp(2πi (fx_i x + fy_j y)) over the low-order levels, one screen [rad].

    Per level the frequencies form a tensor product fx_i = (i + u_i) h, fy_j = (j + v_j) h
    (offsets u, v uniform in ±1/2 per column/row when randomized, else 0), so each
    cell's frequency is uniform in the cell and the sum costs one rank-K product.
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
    return (np.concatenate(ey, axis=1) @ np.concatenate(t, axis=0)).real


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


def fourier_shift(screen, shift_x, shift_y=0.0):
    """Shift ``screen`` periodically by (shift_x, shift_y) pixels with Fourier phase ramps.

    Output(x) = screen(x − shift). Integer shifts equal ``np.roll`` (to rounding).
    At the Nyquist frequency of an even axis the ramp is replaced by its real part
    cos(π s) (the only choice that keeps a real array real): it is ±1 for integer
    shifts, and shifts compose exactly (two half shifts = one whole) for arrays
    with no Nyquist content (such as band-limited screens).

    Parameters
    ----------
    screen : ndarray
        Real array, shape (..., ny, nx).
    shift_x, shift_y : float
        Shifts along x (last axis) and y (second last) [pixels].

    References
    ----------
    Bracewell, *The Fourier Transform and Its Applications* (shift theorem).
    """
    a = np.asarray(screen, dtype=float)
    fft = _fft()
    spec = fft.fft2(a, axes=(-2, -1))
    ramp = _ramp(a.shape[-1], shift_x)[None, :] * _ramp(a.shape[-2], shift_y)[:, None]
    return fft.ifft2(spec * ramp, axes=(-2, -1)).real


def _ramp(n: int, s: float) -> np.ndarray:
    """exp(−2πi k s / n) on the FFT frequencies k, cos(π s) at the Nyquist bin."""
    k = np.fft.fftfreq(n) * n
    r = np.exp(-2j * np.pi * k * s / n)
    if n % 2 == 0:
        r[n // 2] = math.cos(math.pi * s)
    return r


def fourier_rotate(screen, angle: float):
    """Rotate ``screen`` (periodically) by ``angle`` [rad] counter-clockwise, band-limited.

    Quarter turns are exact (``np.rot90``); the rest (|θ| <= 45°) is three shears,
    each a row- or column-dependent :func:`fourier_shift` (no interpolation).
    Pad a non-periodic screen before rotating and crop afterwards.

    References
    ----------
    Larkin, K. G., Oldfield, M. A. & Klemm, H., "Fast Fourier method for the accurate
    rotation of sampled images", Opt. Commun. 139, 99 (1997); Unser, M., Thévenaz, P.
    & Yaroslavsky, L., IEEE Trans. Image Process. 4, 1371 (1995).
    """
    a = np.asarray(screen, dtype=float)
    quarter = int(np.round(angle / (math.pi / 2)))
    for _ in range(quarter % 4):
        a = _quarter_turn(a)
    rest = angle - quarter * math.pi / 2
    if rest == 0:
        return np.array(a)
    a = _shear(a, -math.tan(rest / 2), axis=-1)
    a = _shear(a, math.sin(rest), axis=-2)
    return _shear(a, -math.tan(rest / 2), axis=-1)


def _quarter_turn(a: np.ndarray) -> np.ndarray:
    """b(x, y) = a(y, −x) about the pixel (n//2, n//2): a 90° counter-clockwise turn."""
    b = np.swapaxes(a, -1, -2)
    return np.roll(np.flip(b, axis=-1), 1 if b.shape[-1] % 2 == 0 else 0, axis=-1)


def _shear(a: np.ndarray, t: float, axis: int) -> np.ndarray:
    """Shift each line along ``axis`` by t × (its centred index on the other axis) [pixels]."""
    fft = _fft()
    n, m = a.shape[axis], a.shape[-1 if axis == -2 else -2]
    other = np.arange(m) - m // 2
    ramps = np.stack([_ramp(n, t * o) for o in other])  # (m, n)
    if axis == -2:
        ramps = ramps.T
    return fft.ifft(fft.fft(a, axis=axis) * ramps, axis=axis).real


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

    Parameters
    ----------
    strip : ndarray
        Shape (history, width) or (count, history, width) [rad].
    rows : int
        Rows to add.
    keep_all : bool
        Return the whole ribbon (old strip followed by every new row) instead.
    """
    s = np.array(strip, dtype=float)
    batch = s.ndim == 3
    s = s if batch else s[None]
    if s.shape[-2] < ext.history or s.shape[-1] != ext.width:
        raise ValueError(f"strip must be (..., >= {ext.history}, {ext.width}), got {s.shape}")
    back, col = ext.stencil[:, 0], ext.stencil[:, 1]
    h = s.shape[1]
    out = np.concatenate([s, np.empty((s.shape[0], int(rows), ext.width))], axis=1)
    for k in range(h, h + int(rows)):
        z = out[:, k - back, col]                             # (count, K)
        out[:, k] = z @ ext.A.T + rng.standard_normal((s.shape[0], ext.width)) @ ext.B.T
    out = out if keep_all else out[:, int(rows):]
    return out if batch else out[0]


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
        Direction the layer moves toward [rad] (strings/Quantities any angle unit).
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
    from ._units import angle, nonnegative as _nonneg
    v = _nonneg(wind_speed, "m/s", "wind_speed")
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
