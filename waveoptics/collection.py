"""Return light collected at the projector: the projector beam focused on the sail,
reflected (:mod:`waveoptics.reflection`), propagated back over z at λ_r with the
planner, and summed over the projector aperture, each hexagonal segment and each
wave-front-sensor sub-aperture.

Unfolding the mirror, the reflected field is propagated forward over z to the
projector plane. Early in the launch (Airy spot ≪ sail) the focused beam is imaged
back onto the aperture (inverted, magnification −D² relative to the source): the
collected fraction → 1/D⁴ ≈ 1 (near-field limit). Late (spot ≫ sail) the uniformly lit
sail radiates an Airy pattern of angular scale λ_r/D_s and a projector of radius a
collects 1 − J0²(v) − J1²(v), v = π D_s a/(λ_r z) → A_s A_b/(λ_r z)² (far-field limit).

References
----------
Goodman, *Introduction to Fourier Optics*, 3rd ed., eqs. 4-17 and 4-26 (Fresnel
integral, Airy pattern); Born & Wolf, *Principles of Optics*, §8.5.2 (encircled
energy); Soummer et al., Opt. Express 15, 15935 (2007) (matrix Fourier transform).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._units import positive, si_array
from .field import Field
from .grid import Grid
from .errors import ParameterError
from .projector import RECEIVER_MARGIN, glass_radius, sail_window, source_grid
from .reflection import SailModel, diffuse_irradiance, reflected_field

__all__ = ["ReturnCollection", "airy_encircled", "sail_plane_field", "collect", "return_light"]


def _out(x: np.ndarray):
    return float(x) if np.ndim(x) == 0 else x


def airy_encircled(v):
    """Encircled power of an Airy pattern, 1 − J0²(v) − J1²(v), v = π D ρ/(λz).

    References
    ----------
    Born & Wolf, *Principles of Optics*, §8.5.2 (Rayleigh's formula).
    """
    from scipy.special import j0, j1

    vv = si_array(v, "", "v")
    small = vv < 1e-3
    series = vv**2 / 4 * (1 - vv**2 / 8)  # cancellation-free for small v
    return _out(np.where(small, series, 1 - j0(vv) ** 2 - j1(vv) ** 2))


# ----------------------------------------------------------------------------- wave optics
def sail_plane_field(z, *, wavelength, aperture_diameter, sail_diameter, n: int = 256,
                     n_sail: int = 256, segment_size=None, gap=0.0, power=1.0):
    """The projector beam focused on the sail, sampled on the sail window.

    A uniform (flat-top) circular aperture, or hexagonal segments when
    ``segment_size`` is given, focused at z (curvature −1/z, carried analytically),
    propagated with :func:`waveoptics.plan.plan_for_field` / :func:`execute` onto a
    window of D_s (1 + 4/n_sail) with ``n_sail`` samples.

    Returns
    -------
    (source, sail_field, aperture) : Field, Field, ndarray or SegmentedAperture
        The source field (``power`` after the aperture), the field at the sail and the
        aperture transmission on the source grid.
    """
    from .apertures import circular, hexagonal_segmented
    from .plan import execute, plan_for_field
    from .sources import from_aperture

    zz = positive(z, "m", "z")
    db = positive(aperture_diameter, "m", "aperture_diameter")
    ds = positive(sail_diameter, "m", "sail_diameter")
    seg = None if segment_size is None else positive(segment_size, "m", "segment_size")
    grid = source_grid(glass_radius(db, seg), n, RECEIVER_MARGIN)  # the one builder; also the receiver
    if segment_size is None:
        aperture = circular(grid, db)
    else:
        aperture = hexagonal_segmented(grid, diameter=db, segment_size=segment_size, gap=gap)
    source = from_aperture(grid, wavelength, aperture, power=power, focus=zz)
    window, window_dx = sail_window(ds, n_sail)
    plan = plan_for_field(source, zz, window=window, window_dx=window_dx)
    return source, execute(plan, source).field, aperture


@dataclass(frozen=True, eq=False)
class ReturnCollection:
    """Return light at the projector plane for one distance.

    Powers are fractions of the power reflected by the sail (specular + diffuse,
    R × power incident on the sail).

    Attributes
    ----------
    z, beta, wavelength : float
        Distance [m], v/c, return wavelength λ_r [m].
    incident_power : float
        Power incident on the sail, per W leaving the projector aperture (η).
    collected_fraction : float
        Fraction of the reflected power inside the projector aperture.
    specular_fraction, diffuse_fraction : float
        Its specular (wave optics) and diffuse (analytic) parts, each as a fraction of
        the total reflected power.
    segment_fractions : ndarray or None
        Per hexagonal segment (index = segment id).
    subaperture : dict
        Sub-aperture ``size`` [m], ``mean``, ``min``, ``max`` fractions over the
        sub-apertures fully inside the aperture, ``count`` and ``method``.
    irradiance : Field
        Projector-plane specular field scaled to 1 W reflected (|data|² in W/m² per W).
    diffuse_map : ndarray
        Diffuse irradiance per W reflected on the same grid [W/m² per W].
    plan : dict
        The return propagation plan.
    """

    z: float
    beta: float
    wavelength: float
    incident_power: float
    collected_fraction: float
    specular_fraction: float
    diffuse_fraction: float
    segment_fractions: object
    subaperture: dict
    irradiance: Field
    diffuse_map: np.ndarray
    plan: dict

    def irradiance_map(self) -> np.ndarray:
        """Total (specular + diffuse) irradiance per W reflected [W/m² per W]."""
        return self.irradiance.intensity + self.diffuse_map


def _box_overlap(edges_lo: np.ndarray, size: float, x: np.ndarray, dx: float) -> np.ndarray:
    """Matrix of overlap lengths / dx between cells [lo, lo+size] and pixels [x ± dx/2]."""
    lo = np.maximum(edges_lo[:, None], x[None, :] - dx / 2)
    hi = np.minimum(edges_lo[:, None] + size, x[None, :] + dx / 2)
    return np.clip(hi - lo, 0.0, None) / dx


def _subapertures(power_map: np.ndarray, trans: np.ndarray, grid: Grid, size: float) -> dict:
    """Sub-aperture statistics of a per-pixel power map on a square lattice of pitch
    ``size`` centred on the axis; sub-apertures below 2 pixels use the irradiance at
    the pixel centres times size² (the return irradiance varies on scales >= λz/D_s)."""
    glass = trans >= 1 - 1e-9
    if size < 2 * grid.dx:
        vals = (power_map / grid.dx**2 * size**2)[glass]
        method = "irradiance at pixel centres x size^2 (sub-aperture smaller than 2 pixels)"
    else:
        k = int(math.ceil(grid.extent[1] / (2 * size)))
        lo = np.arange(-k, k) * size  # cell j spans [j size, (j + 1) size]: corners on the axis
        oy, ox = _box_overlap(lo, size, grid.y, grid.dx), _box_overlap(lo, size, grid.x, grid.dx)
        p = oy @ power_map @ ox.T
        cover = oy @ trans @ ox.T * grid.dx**2 / size**2
        vals = p[cover >= 1 - 1e-6]
        method = "exact box integration of the pixel map over a square lattice (cell corners on the axis)"
    if vals.size == 0:
        return {"size": size, "mean": math.nan, "min": math.nan, "max": math.nan, "count": 0, "method": method}
    return {"size": size, "mean": float(vals.mean()), "min": float(vals.min()), "max": float(vals.max()),
            "count": int(vals.size), "method": method}


def collect(field_at_projector: Field, diffuse_map, aperture, *, reflected_power: float,
            diffuse_power: float, subaperture_size) -> tuple:
    """Collected fractions of the reflected power: whole aperture, per segment, per
    sub-aperture. ``aperture`` is a transmission map or a SegmentedAperture on the
    field's grid; powers are normalised by ``reflected_power + diffuse_power``."""
    trans = np.asarray(getattr(aperture, "transmission", aperture), dtype=float)
    total = reflected_power + diffuse_power
    dx2 = field_at_projector.grid.dx ** 2
    spec_map = field_at_projector.intensity * dx2 * trans  # area-weighted coverage: power on glass
    diff_map = diffuse_map * diffuse_power * dx2 * trans
    pixel = (spec_map + diff_map) / total
    seg = None
    ids = getattr(aperture, "segment_ids", None)
    if ids is not None:
        seg = np.bincount(ids[ids >= 0], weights=pixel[ids >= 0], minlength=aperture.n_segments)
    sub = _subapertures(pixel, trans, field_at_projector.grid, positive(subaperture_size, "m", "subaperture_size"))
    return float(spec_map.sum() / total), float(diff_map.sum() / total), seg, sub


def return_light(z, beta, *, wavelength, aperture_diameter, sail: SailModel, subaperture_size=0.1,
                 n: int = 256, n_sail: int = 256, segment_size=None, gap=0.0, rng=None) -> ReturnCollection:
    """Return light collected at the projector for the sail at distance z, speed β.

    Forward: :func:`sail_plane_field` (focused projector beam on the sail window);
    reflection: :func:`reflected_field`; return: planned propagation over z onto the
    projector's own grid at λ_r; collection: :func:`collect` (amplitude transmission
    as the glass fraction of each pixel: the aperture as a receiver). The diffuse part adds
    :func:`diffuse_irradiance` incoherently.

    Parameters
    ----------
    z : float or Quantity
        Projector-to-sail distance [m].
    beta : float
        v/c at the reflection.
    wavelength : float or Quantity
        Drive wavelength λ0 [m].
    aperture_diameter : float or Quantity
        Projector diameter D_b [m].
    sail : SailModel
    subaperture_size : float or Quantity
        Side of the square wave-front-sensor sub-apertures [m].
    n, n_sail : int
        Samples across the projector and the sail windows.
    segment_size, gap : optional
        Hexagonal segmentation of the projector (flat-to-flat size, gap) [m].
    rng : numpy.random.Generator, optional
        Needed when the sail has a figure error.

    Returns
    -------
    ReturnCollection

    References
    ----------
    Module notes; Goodman eq. 4-17; Soummer et al., Opt. Express 15, 15935 (2007).
    """
    from .apertures import circular
    from .plan import execute, plan_for_field

    zz = positive(z, "m", "z")
    source, incident, aperture = sail_plane_field(zz, wavelength=wavelength, aperture_diameter=aperture_diameter,
                                                  sail_diameter=sail.diameter, n=n, n_sail=n_sail,
                                                  segment_size=segment_size, gap=gap)
    on_sail = float(np.sum(incident.intensity * circular(incident.grid, sail.diameter))) * incident.grid.dx**2
    refl = reflected_field(incident, beta, sail, rng=rng)
    grid = source.grid
    plan = plan_for_field(refl, zz, window=grid.n * grid.dx, window_dx=grid.dx)
    back = execute(plan, refl).field
    aperture = _on_grid(aperture, back.grid, grid)
    reflected = sail.reflectivity * on_sail
    diffuse_power = reflected * sail.diffuse_fraction
    diff_map = diffuse_irradiance(back.grid, zz, sail)
    spec, diff, seg, sub = collect(back, diff_map, aperture, reflected_power=reflected - diffuse_power,
                                   diffuse_power=diffuse_power, subaperture_size=subaperture_size)
    scale = 1.0 / math.sqrt(reflected)
    irr = Field(back.data * scale, back.grid, back.wavelength, back.curvature)
    return ReturnCollection(zz, float(beta), refl.wavelength, on_sail, spec + diff, spec, diff, seg, sub,
                            irr, diff_map * diffuse_power / reflected, plan.as_dict())


def _on_grid(aperture, out_grid: Grid, src_grid: Grid):
    """The aperture map on the return grid (the planner returns the source grid here)."""
    if out_grid.shape == src_grid.shape and math.isclose(out_grid.dx, src_grid.dx, rel_tol=1e-9):
        return aperture
    raise ParameterError(f"return propagation landed on {out_grid}, not the projector grid {src_grid}; "
                         "choose n so the planner can reach the projector pitch")
