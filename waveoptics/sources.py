"""Beam sources: Gaussian (optionally truncated), flat-top, arbitrary aperture maps,
with focus or defocus carried as the Field's analytic reference curvature.

Power convention for apertured beams: "power after the aperture" is the power the
physical (hard-edged) aperture transmits, Σ |A|² T dx² with T the exact pixel
coverage of :mod:`waveoptics.apertures`. The sampled field U = A·T holds slightly less,
Σ |A|² T² dx² (edge pixels have T² < T): the difference, O(dx / a) of the power, is the
hard edge's scattering beyond the grid's Nyquist angle λ/(2dx), which no sampled field
can hold; the band the grid does hold (the diffraction pattern, the power on a distant
sail) then converges at O(dx²). Compare propagated powers against the nominal power,
not ``Field.power``; ``normalize="samples"`` instead makes ``Field.power`` exact.

Resolution: a source the grid does not resolve raises :class:`SamplingError` naming the
parameter and the pitch that would resolve it (before, a w0 = 1 mm beam on a 1 m grid
carried 6.4e5 W of a requested 1 W). Gaussians need w0 >= ``MIN_WAIST_PIXELS = 2`` pixels
(:func:`gaussian`), hard-edged apertures a diameter or segment width >=
``apertures.MIN_FEATURE_PIXELS = 4`` pixels (:mod:`waveoptics.apertures` notes).
"""

import warnings

import numpy as np

from ._units import positive, to_si
from .apertures import _check_fits, _half_width, circular, require_resolved
from .errors import ParameterError
from .field import Field
from .grid import Grid

__all__ = ["gaussian", "flat_top", "from_aperture", "focus_curvature", "defocus_curvature",
           "gaussian_aperture_transmission", "MIN_WAIST_PIXELS"]

MIN_WAIST_PIXELS = 2.0  # smallest Gaussian w0 the grid resolves [pixels] (see gaussian)


def focus_curvature(focus) -> float:
    """Reference-sphere curvature [1/m] of a beam focused at distance ``focus`` [m].

    Parameters
    ----------
    focus : float or Quantity
        Distance to the focus [m], nonzero; > 0 converging (real focus downstream),
        < 0 diverging from a virtual focus ``|focus|`` behind the source.

    Returns
    -------
    float
        ``-1 / focus`` (the Field convention: > 0 diverging, < 0 converging).

    References
    ----------
    Thin-lens phase exp(-i k r² / (2f)) (Goodman, *Introduction to Fourier Optics*,
    3rd ed., eq. 5-10), time dependence exp(-iωt).
    """
    f = to_si(focus, "m", "focus")
    if f == 0:
        raise ParameterError("focus must be a nonzero distance [m] (use focus=None for a collimated beam)")
    return -1.0 / f


def defocus_curvature(defocus_waves, aperture_radius, wavelength) -> float:
    """Curvature [1/m] giving ``defocus_waves`` waves of defocus at ``aperture_radius``.

    The reference-sphere phase k c r² / 2 reaches 2π W at r = a, so c = 2 W λ / a².

    Parameters
    ----------
    defocus_waves : float
        Peak defocus W at the aperture edge [waves]; > 0 diverging, < 0 converging.
    aperture_radius : float or Quantity
        Radius a at which the defocus is W waves [m], > 0.
    wavelength : float or Quantity
        Wavelength [m], > 0.

    Returns
    -------
    float
        Curvature c [1/m].

    References
    ----------
    Defocus OPD W λ (r/a)² (Born & Wolf, *Principles of Optics*, §9.2, the W_020 term).
    """
    w = to_si(defocus_waves, "", "defocus_waves")
    a = positive(aperture_radius, "m", "aperture_radius")
    return 2.0 * w * positive(wavelength, "m", "wavelength") / a**2


def _curvature(focus, defocus_waves, radius, wavelength) -> float:
    """Sum of the focus and defocus curvatures [1/m] (either may be None)."""
    c = 0.0 if focus is None else focus_curvature(focus)
    if defocus_waves is not None:
        if radius is None:
            raise ParameterError(
                "defocus_waves needs aperture_radius [m]: the radius at which the defocus is given")
        c += defocus_curvature(defocus_waves, radius, wavelength)
    return c


def gaussian_aperture_transmission(w0, diameter) -> float:
    """Fraction of a centred Gaussian beam's power passing a circular aperture.

    Parameters
    ----------
    w0 : float or Quantity
        1/e² intensity radius of the beam at the aperture [m], > 0.
    diameter : float or Quantity
        Aperture diameter D = 2a [m], > 0.

    Returns
    -------
    float
        1 − exp(−2 a² / w0²).

    References
    ----------
    Siegman, *Lasers* (1986), §17.1, eq. 17.3 (power through an aperture of radius a).
    """
    w = positive(w0, "m", "w0")
    a = 0.5 * positive(diameter, "m", "diameter")
    return float(-np.expm1(-2.0 * a**2 / w**2))


def _warn_gaussian_clip(grid: Grid, w: float) -> None:
    """Warn (to the caller of :func:`gaussian`) if the window clips > 1e-6 of the beam's power."""
    half = _half_width(min(grid.shape), grid.dx)
    clipped = np.exp(-2.0 * half**2 / w**2)  # power outside the inscribed circle (upper bound)
    if clipped > 1e-6:
        n_fit = int(np.ceil(2 * w * np.sqrt(0.5 * np.log(1e6)) / grid.dx)) + 1
        warnings.warn(f"the grid clips up to {clipped:.2g} of the Gaussian's power (w0 = {w:.6g} m, "
                      f"window ±{half:.6g} m): use N >= {n_fit} or an aperture_diameter", stacklevel=3)


def gaussian(grid: Grid, wavelength, *, w0, power=1.0, aperture_diameter=None, focus=None,
             defocus_waves=None) -> Field:
    """A Gaussian beam at its waist plane, optionally truncated by a circular aperture.

    ``U(r) = sqrt(2P / (π w0²)) exp(−r² / w0²) · T(r)``, T the area-weighted transmission
    of the aperture (1 without one), so the beam carries power P before the aperture and
    P (1 − exp(−2a²/w0²)) after it (:func:`gaussian_aperture_transmission`; see the module
    notes on edge pixels).

    The grid must resolve the beam, w0 >= ``MIN_WAIST_PIXELS`` dx = 2 dx, else
    :class:`SamplingError`. By Poisson summation the sampled power of a centred beam is
    P (1 + 2 Σ_m exp(−π² m² w0²/(2dx²)))², relative error ~4 exp(−π² w0²/(2dx²)), and the
    spectrum at the Nyquist frequency is exp(−π² w0²/(4dx²)) of its peak. Measured
    (sub-pixel offsets included) and, for the field, relative L2 error after Fresnel
    transfer-function propagation to 0.3, 1 and 3 z_R vs the analytic beam (Siegman
    eq. 17.5 with q(z)):

    ======  ============  ====================
    w0/dx   power error   field error (≤ 3 z_R)
    ======  ============  ====================
    1.0     2.9e-2        7.8e-2
    1.5     6.0e-5        3.0e-3
    2.0     1.1e-8        3.4e-5
    2.5     1.6e-13       1.2e-7
    ======  ============  ====================

    So at the threshold the power is exact to 1.1e-8 and the propagated field to < 5e-5,
    30× inside the 1e-3 the propagator tests ask; at 1.5 dx the field error (3e-3) already
    exceeds it. A window clipping > 1e-6 of the power only warns (the planner reports the
    energy). With ``aperture_diameter`` the aperture must also span
    ``apertures.MIN_FEATURE_PIXELS`` = 4 pixels.

    Parameters
    ----------
    grid : Grid
        Sampling.
    wavelength : float or Quantity
        Wavelength [m], > 0.
    w0 : float or Quantity
        1/e² intensity radius [m], > 0.
    power : float or Quantity, optional
        Power of the untruncated beam [W], > 0.
    aperture_diameter : float or Quantity, optional
        Diameter of the truncating circular aperture [m].
    focus : float or Quantity, optional
        Focus distance [m]; sets ``curvature = -1/focus`` (never sampled).
    defocus_waves : float, optional
        Defocus [waves] at the aperture edge (at r = w0 without an aperture); adds
        ``2 W λ / a²`` to the curvature.

    Returns
    -------
    Field

    References
    ----------
    Siegman, *Lasers* (1986), eq. 17.5 (TEM00 amplitude normalised to power P).
    """
    lam = positive(wavelength, "m", "wavelength")
    w = positive(w0, "m", "w0")
    p = positive(power, "W", "power")
    require_resolved(grid, w, "w0", "Gaussian beam", MIN_WAIST_PIXELS)
    amp = np.sqrt(2.0 * p / (np.pi * w**2)) * np.exp(-grid.r2() / w**2)
    if aperture_diameter is None:
        _warn_gaussian_clip(grid, w)
        radius = w
    else:
        radius = 0.5 * positive(aperture_diameter, "m", "aperture_diameter")
        _check_fits(grid, radius, radius, f"aperture_diameter = {2 * radius:.6g} m")
        require_resolved(grid, 2 * radius, "aperture_diameter", "circular aperture")
        amp = amp * circular(grid, 2 * radius)
    return Field(amp.astype(complex), grid, lam, _curvature(focus, defocus_waves, radius, lam))


def flat_top(grid: Grid, wavelength, *, diameter, power=1.0, focus=None, defocus_waves=None,
             normalize="aperture") -> Field:
    """Uniform illumination of a circular aperture (area-weighted edge), power P.

    Parameters
    ----------
    grid : Grid
        Sampling; the aperture must lie inside its window.
    wavelength : float or Quantity
        Wavelength [m], > 0.
    diameter : float or Quantity
        Aperture diameter D [m], >= ``apertures.MIN_FEATURE_PIXELS`` dx = 4 dx (else
        :class:`SamplingError`; central-lobe power then errs by ≈ 1.1 (dx/D)², < 8 %,
        and ``Field.power`` falls short of P by < 2 dx/D; :mod:`waveoptics.apertures`).
    power : float or Quantity, optional
        Power after the aperture [W], > 0.
    focus, defocus_waves : optional
        As for :func:`gaussian`; defocus is given at the edge r = D/2.
    normalize : {"aperture", "samples"}
        See :func:`from_aperture`; with "aperture" the irradiance is exactly
        4P / (πD²) [W/m²] inside.

    Returns
    -------
    Field

    References
    ----------
    Goodman, *Introduction to Fourier Optics*, §4.4.2 (uniformly illuminated circular
    aperture, the Airy-pattern source).
    """
    d = positive(diameter, "m", "diameter")
    require_resolved(grid, d, "diameter", "circular aperture")
    return from_aperture(grid, wavelength, circular(grid, d), power=power, focus=focus,
                         defocus_waves=defocus_waves, aperture_radius=0.5 * d, normalize=normalize)


def _check_map(grid: Grid, values, name: str) -> np.ndarray:
    """``values`` as a finite float array of shape ``grid.shape``."""
    arr = np.asarray(values)
    if arr.shape != grid.shape:
        raise ParameterError(f"{name} shape {arr.shape} does not match grid shape {grid.shape}")
    if np.iscomplexobj(arr) or not np.isfinite(arr).all():
        raise ParameterError(f"{name} must be real and finite everywhere")
    return arr.astype(float)


def _require_resolved_map(grid: Grid, transmission, t: np.ndarray) -> None:
    """SamplingError if the map (or a SegmentedAperture's segments) is below resolution."""
    size = getattr(transmission, "segment_size", None)
    if size is not None:
        require_resolved(grid, size, "segment_size", "hexagonal segment")
    d_eq = np.sqrt(4 * float(np.sum(t)) * grid.dx**2 / np.pi)
    require_resolved(grid, d_eq, "transmission's area-equivalent diameter D_eq = √(4 Σ T dx²/π)",
                     "aperture", symbol="D_eq")


def from_aperture(grid: Grid, wavelength, transmission, *, power=1.0, phase=None, focus=None,
                  defocus_waves=None, aperture_radius=None, normalize="aperture") -> Field:
    """Uniform illumination of any amplitude-transmission map, scaled to power P.

    ``U = c · T · exp(i φ)`` with c set by ``normalize``:

    * ``"aperture"`` (default): c² Σ T dx² = P, the power the physical aperture passes
      (exact for the area-weighted maps of :mod:`waveoptics.apertures`); ``Field.power``
      is then P Σ T² / Σ T, lower by the unresolvable edge scatter (module notes);
    * ``"samples"``: c² Σ T² dx² = P, so ``Field.power == P`` exactly.

    Resolution (:class:`SamplingError` otherwise): the map's area-equivalent diameter
    √(4 Σ T dx² / π) must span ``apertures.MIN_FEATURE_PIXELS`` = 4 pixels -- the disk
    rule of :mod:`waveoptics.apertures`, and for a Gaussian amplitude map exp(−r²/w²)
    exactly the w >= 2 dx of :func:`gaussian`. This catches a source smaller than the grid
    resolves, not fine structure inside a large map; a SegmentedAperture (passed as the
    object, not its ``transmission`` array) is also checked segment by segment,
    ``segment_size >= 4 dx``.

    Parameters
    ----------
    grid : Grid
        Sampling.
    wavelength : float or Quantity
        Wavelength [m], > 0.
    transmission : array_like, shape ``grid.shape``, or SegmentedAperture
        Amplitude transmission in [0, 1], not all zero (an object with a
        ``transmission`` attribute, e.g. a SegmentedAperture, is read through it).
    power : float or Quantity, optional
        Power after the aperture [W], > 0.
    phase : array_like, optional
        Phase map [rad] (e.g. :meth:`SegmentedAperture.phase`).
    focus : float or Quantity, optional
        Focus distance [m]; ``curvature = -1/focus``.
    defocus_waves : float, optional
        Defocus [waves] at ``aperture_radius`` (required with it).
    aperture_radius : float or Quantity, optional
        Radius [m] at which ``defocus_waves`` is given.
    normalize : {"aperture", "samples"}
        Which power equals P (above).

    Returns
    -------
    Field

    References
    ----------
    Power Σ |U|² dx² of a sampled field (Parseval); box-filtered aperture sampling as in
    Schmidt, *Numerical Simulation of Optical Wave Propagation* (2010), §3.
    """
    lam = positive(wavelength, "m", "wavelength")
    p = positive(power, "W", "power")
    t = _check_map(grid, getattr(transmission, "transmission", transmission), "transmission")
    if t.min() < 0 or t.max() > 1:
        raise ParameterError(f"transmission must lie in [0, 1], got range [{t.min():.6g}, {t.max():.6g}]")
    if normalize not in ("aperture", "samples"):
        raise ParameterError(f"normalize must be 'aperture' or 'samples', got {normalize!r}")
    weight = float(np.sum(t if normalize == "aperture" else t * t)) * grid.dx**2
    if weight == 0:
        raise ParameterError("transmission is zero everywhere: the aperture passes no light")
    _require_resolved_map(grid, transmission, t)
    data = np.sqrt(p / weight) * t.astype(complex)
    if phase is not None:
        data *= np.exp(1j * _check_map(grid, phase, "phase"))
    return Field(data, grid, lam, _curvature(focus, defocus_waves, aperture_radius, lam))
