"""Area-weighted (anti-aliased) apertures: circular, annular, hexagonal-segmented.

Every edge pixel carries the exact fraction of its square ``dx × dx`` covered by the
aperture (a box-filtered, then sampled, transmission), so summed areas are exact to
round-off at every N and the aperture's Fourier transform -- what diffraction uses --
converges smoothly, at second order in dx (the box filter multiplies it by
``sinc(fx dx) sinc(fy dx)``), instead of with the staircase jitter of a binary mask.

* Disks: the pixel ∩ disk area is evaluated in closed form (inclusion–exclusion of the
  disk's quadrant integral); only pixels the circle crosses are computed.
* Hexagons: a pixel crossed by one edge takes the exact half-plane ∩ square area; one
  crossed by several (near a vertex) is clipped (Sutherland–Hodgman) by the six edge
  half-planes and its area taken with the shoelace formula: exact, vertices included.

Resolution. The coverage maps are exact at any size (an integration mask may be
sub-pixel), but a *source* aperture is refused (:func:`require_resolved`, called by
:mod:`waveoptics.sources`) when its smallest hard-edged feature spans fewer than
``MIN_FEATURE_PIXELS = 4`` pixels. Measured: the power in the central lobe of the sampled
map's Fourier transform (what reaches a distant sail) errs by ≈ 1.1 (dx/D)² for a disk of
diameter D (worst over sub-pixel centres: 0.26 at D = 2 dx, 0.13 at 3 dx, 0.07 at 4 dx,
0.017 at 8 dx, 0.004 at 16 dx vs the Airy pattern, Goodman §4.4.2) and likewise for a
hexagon of flat-to-flat width f (0.28, 0.12, 0.066, 0.017, 0.004 vs its analytic transform);
below D = 2.44 dx the first Airy zero lies beyond the grid's Nyquist frequency 1/(2dx),
so the central lobe itself is not held. At 4 pixels the lobe and first dark ring are
inside the band and the error is ≈ 7 % (< 8 %), falling as (dx/D)². Features that only remove
area -- gaps between segments, an annulus's central stop -- are not refused: their area
is exact and their light leaves the band (see :func:`hexagonal_segmented`, :func:`annular`).
"""

from dataclasses import dataclass

import numpy as np

from ._units import positive, si_array, to_si
from .errors import ParameterError, SamplingError
from .grid import Grid

__all__ = ["circular", "annular", "hexagonal_segmented", "SegmentedAperture",
           "hexagon_area", "require_resolved", "MIN_FEATURE_PIXELS"]

_SQRT3 = np.sqrt(3.0)
# Edge normals of a segment: flats perpendicular to 0°, 60°, ..., 300° (flats parallel
# to y, vertices on ±y), so nearest neighbours sit along ±x and at ±60°.
_NORMALS = np.stack([np.cos(np.arange(6) * np.pi / 3), np.sin(np.arange(6) * np.pi / 3)], 1)
_CHUNK_PIXELS = 2_000_000  # bounding-box samples processed per vectorised batch
MIN_FEATURE_PIXELS = 4.0  # smallest source disk diameter / segment width [pixels] (module notes)


# --- grid checks ----------------------------------------------------------------------
def _half_width(n: int, dx: float) -> float:
    """Half-width [m] of the symmetric window covered by n pixels centred as in Grid."""
    return ((n - 1) // 2 + 0.5) * dx


def _check_fits(grid: Grid, half_x: float, half_y: float, what: str) -> None:
    """Raise if ``|x| <= half_x, |y| <= half_y`` [m] is not inside the sampled window."""
    ny, nx = grid.shape
    if half_x <= _half_width(nx, grid.dx) and half_y <= _half_width(ny, grid.dx):
        return
    need = max(half_x, half_y)
    n_fit = int(np.ceil(2 * need / grid.dx)) + 1
    dx_fit = 2 * need / (min(ny, nx) - 1) if min(ny, nx) > 1 else np.inf
    raise ParameterError(
        f"{what} needs a window of ±{need:.6g} m but the grid {grid} covers only "
        f"±{_half_width(min(ny, nx), grid.dx):.6g} m: use N >= {n_fit} at this dx, "
        f"or dx >= {dx_fit:.6g} m at this N")


def _floor_sig(x: float, digits: int = 4) -> float:
    """``x`` > 0 rounded down to ``digits`` significant figures (a pitch that, applied, passes)."""
    s = float(f"{x:.{digits}g}")
    return s if s <= x else float(f"{x * (1 - 10.0 ** -(digits - 1)):.{digits}g}")


def require_resolved(grid: Grid, size: float, name: str, feature: str,
                     min_pixels: float = MIN_FEATURE_PIXELS, symbol: str | None = None) -> None:
    """Raise :class:`SamplingError` unless ``size`` [m] spans >= ``min_pixels`` pixels.

    Parameters
    ----------
    grid : Grid
        Sampling of the source.
    size : float
        Length [m] of the feature (disk diameter, segment flat-to-flat width, beam w0).
    name : str
        Parameter named in the message.
    feature : str
        What the grid must resolve ("circular aperture", "hexagonal segment", ...).
    min_pixels : float
        Required ``size / dx``; the default ``MIN_FEATURE_PIXELS`` is justified in the
        module notes.
    symbol : str, optional
        Short name for the constraint (default ``name``).

    Raises
    ------
    SamplingError
        One line: ``"<name> = <size> m spans <s> pixels (dx = <dx> m): the grid does not
        resolve the <feature> (<symbol> >= <min> dx needed); use dx <= <fit> m"``, ``<fit>``
        rounded down so that applying it passes.
    """
    if size >= min_pixels * grid.dx * (1 - 1e-12):
        return
    raise SamplingError(
        f"{name} = {size:.6g} m spans {size / grid.dx:.3g} pixels (dx = {grid.dx:.6g} m): the grid "
        f"does not resolve the {feature} ({symbol or name} >= {min_pixels:g} dx needed); "
        f"use dx <= {_floor_sig(size / min_pixels):.4g} m")


# --- disks ----------------------------------------------------------------------------
def _quadrant(x, y, radius):
    """Signed ∫_0^x ∫_0^y 1[X² + Y² <= R²] dY dX [m²] (odd in x and in y)."""
    xa, ya = np.minimum(np.abs(x), radius), np.minimum(np.abs(y), radius)

    def chord(t):  # √(R² − t²), factored so that t ≈ R keeps its digits
        return np.sqrt((radius - t) * (radius + t))

    def prim(t):  # ∫_0^t √(R² − X²) dX; atan2 is well conditioned where asin(t/R) is not
        return 0.5 * (t * chord(t) + radius**2 * np.arctan2(t, chord(t)))

    xb = chord(ya)  # where the arc meets Y = ya
    area = np.where(xa <= xb, xa * ya, ya * xb + prim(xa) - prim(xb))
    return np.sign(x) * np.sign(y) * area


def _disk_pixel_area(x, y, h, radius):
    """Exact area [m²] of the square ``[x-h, x+h] × [y-h, y+h]`` inside the disk."""
    return (_quadrant(x + h, y + h, radius) - _quadrant(x - h, y + h, radius)
            - _quadrant(x + h, y - h, radius) + _quadrant(x - h, y - h, radius))


def _disk(grid: Grid, radius: float, cx: float, cy: float) -> np.ndarray:
    """Area-weighted transmission of a disk of ``radius`` [m] centred at (cx, cy) [m]."""
    h = 0.5 * grid.dx
    ax = np.abs(grid.x - cx)[None, :]
    ay = np.abs(grid.y - cy)[:, None]
    # per row: pixels entirely inside (|x| + h <= x_in) and not entirely outside (|x| - h < x_out)
    x_in = np.where(ay + h <= radius, np.sqrt(np.maximum(radius**2 - (ay + h) ** 2, 0.0)), -np.inf)
    x_out = np.sqrt(np.maximum(radius**2 - np.maximum(ay - h, 0.0) ** 2, 0.0))
    full = ax + h <= x_in
    iy, ix = np.nonzero((ax - h < x_out) & ~full & (np.maximum(ay - h, 0.0) < radius))
    out = full.astype(float)
    xe, ye = grid.x[ix] - cx, grid.y[iy] - cy
    out[iy, ix] = np.clip(_disk_pixel_area(xe, ye, h, radius) / grid.dx**2, 0.0, 1.0)
    return out


def circular(grid: Grid, diameter, *, center=(0.0, 0.0)) -> np.ndarray:
    """Area-weighted transmission of a clear circular aperture.

    Parameters
    ----------
    grid : Grid
        Sampling.
    diameter : float or Quantity
        Aperture diameter [m], > 0; the disk must lie inside the sampled window.
    center : pair of float or Quantity, optional
        ``(x, y)`` position of the centre [m].

    Returns
    -------
    numpy.ndarray of float, shape ``grid.shape``
        Fraction of each pixel's area inside the disk, in [0, 1]; its sum times dx²
        equals πD²/4 to round-off (edge pixels carry ~4e-16 (D/2dx)² absolute error
        from cancellation between the quadrant integrals: 4e-10 at D/2dx = 1000).

    Notes
    -----
    Any diameter is accepted: as an integration mask (encircled energy, a sail) the
    coverage is exact at every size. A *source* disk must span ``MIN_FEATURE_PIXELS``
    (module notes); :func:`waveoptics.sources.flat_top` and ``from_aperture`` check it.

    References
    ----------
    Pixel ∩ disk area from the disk's quadrant integral ∫ √(R² − X²) dX = ½(X√(R² − X²)
    + R² asin(X/R)) (e.g. Gradshteyn & Ryzhik 2.271.3) by inclusion–exclusion.
    """
    radius = 0.5 * positive(diameter, "m", "diameter")
    cx, cy = (to_si(c, "m", name) for c, name in zip(center, ("center[0]", "center[1]")))
    _check_fits(grid, abs(cx) + radius, abs(cy) + radius,
                f"circular aperture (diameter {2 * radius:.6g} m)")
    return _disk(grid, radius, cx, cy)


def annular(grid: Grid, outer_diameter, inner_diameter, *, center=(0.0, 0.0)) -> np.ndarray:
    """Area-weighted transmission of an annulus (circular aperture with a central stop).

    Parameters
    ----------
    grid : Grid
        Sampling.
    outer_diameter : float or Quantity
        Outer diameter [m], > 0.
    inner_diameter : float or Quantity
        Diameter of the central obscuration [m], 0 <= inner < outer.
    center : pair, optional
        ``(x, y)`` centre [m].

    Returns
    -------
    numpy.ndarray of float
        Coverage in [0, 1]; sum × dx² = π(D_out² − D_in²)/4 to round-off.

    Notes
    -----
    As a source the outer diameter must span ``MIN_FEATURE_PIXELS`` (module notes); the
    central stop need not: its area is exact and a sub-pixel stop adds no measurable
    far-field error (D_out = 40 dx, worst over sub-pixel centres, central-lobe power vs
    the difference of two Airy patterns: 6.4e-4 with no stop, 6.1e-4 to 6.5e-4 for
    D_in = 0.5 to 4 dx). A ring thinner than ~2 pixels is accurate in the central lobe
    (<= 1.1e-3 at widths 0.25 to 2 dx) but not across the whole band |f| < 1/(2dx): there
    its power errs by 8 % at width 2 dx and 15-18 % at 0.25 to 1 dx.

    References
    ----------
    Difference of two exact disk coverages (:func:`circular`): the inner disk lies
    inside the outer one, so coverages subtract pixel by pixel.
    """
    outer = positive(outer_diameter, "m", "outer_diameter")
    inner = to_si(inner_diameter, "m", "inner_diameter")
    if not 0 <= inner < outer:
        raise ParameterError(
            f"inner_diameter must satisfy 0 <= inner_diameter < outer_diameter = {outer:.6g} m,"
            f" got {inner:.6g} m")
    out = circular(grid, outer, center=center)
    if inner > 0:
        out = np.clip(out - circular(grid, inner, center=center), 0.0, 1.0)
    return out


# --- hexagons -------------------------------------------------------------------------
def hexagon_area(segment_size) -> float:
    """Area [m²] of a regular hexagon of flat-to-flat width ``segment_size`` [m].

    References
    ----------
    A = (√3/2) f² for flat-to-flat f, i.e. (3√3/2) t² for side t = f/√3.
    """
    f = positive(segment_size, "m", "segment_size")
    return 0.5 * _SQRT3 * f**2


def _clip(poly: np.ndarray, normal: np.ndarray, offset: float) -> np.ndarray:
    """Clip convex polygons ``poly`` (P, M, 2) by ``normal · p <= offset``.

    Rows are padded by repeating their last vertex (zero-area repeats), so every row
    has the same length; the result has M + 1 vertices per row (all zeros if empty).
    """
    nxt = np.roll(poly, -1, axis=1)
    s0, s1 = poly @ normal - offset, nxt @ normal - offset
    in0, in1 = s0 <= 0, s1 <= 0
    denom = np.where(in0 != in1, s0 - s1, 1.0)
    cross = poly + (s0 / denom)[..., None] * (nxt - poly)
    cand = np.stack([poly, cross], axis=2).reshape(poly.shape[0], -1, 2)
    keep = np.stack([in0, in0 != in1], axis=2).reshape(poly.shape[0], -1)
    order = np.argsort(~keep, axis=1, kind="stable")[:, :poly.shape[1] + 1]
    count = keep.sum(axis=1)
    pick = np.minimum(np.arange(order.shape[1])[None, :], np.maximum(count - 1, 0)[:, None])
    out = np.take_along_axis(cand, np.take_along_axis(order, pick, 1)[..., None], axis=1)
    out[count == 0] = 0.0
    return out


def _shoelace(poly: np.ndarray) -> np.ndarray:
    """Area [m²] of each polygon row of ``poly`` (P, M, 2), counter-clockwise."""
    x, y = poly[..., 0], poly[..., 1]
    return 0.5 * np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1)


def _halfplane_cover(margin, normal, h):
    """Exact fraction of the square ``[-h, h]²`` where ``normal · q <= margin``.

    The square's area projected on the unit ``normal`` is a trapezoid, the convolution
    of boxes of widths A = 2h|n_x| and B = 2h|n_y|; its cumulative integral is linear in
    the middle and quadratic within (A+B)/2 of either end.
    """
    a, b = sorted((2 * h * abs(normal[0]), 2 * h * abs(normal[1])), reverse=True)
    tail = np.maximum(0.5 * (a + b) - np.abs(margin), 0.0) ** 2 / (2 * a * max(b, 1e-300))
    ramp = np.where(margin < 0, tail, 1.0 - tail)
    return np.where(np.abs(margin) <= 0.5 * (a - b), 0.5 + margin / a, ramp)


def _hex_pixel_area(u_, v_, h, apothem):
    """Exact fraction of pixel squares centred at (u_, v_) [m] inside the hexagon.

    Pixels cut by one edge use the half-plane formula; the few cut by several (near
    vertices) are clipped polygonally.
    """
    margins = apothem - (np.stack([u_, v_], -1) @ _NORMALS.T)  # (P, 6)
    support = h * np.abs(_NORMALS).sum(1)
    cut = np.abs(margins) < support
    cover = np.ones(len(u_))
    for e in range(6):
        one = cut[:, e] & (cut.sum(1) == 1)
        cover[one] = _halfplane_cover(margins[one, e], _NORMALS[e], h)
    many = cut.sum(1) > 1
    corners = np.array([[-h, -h], [h, -h], [h, h], [-h, h]])
    poly = np.stack([u_[many], v_[many]], -1)[:, None, :] + corners[None]
    for normal in _NORMALS:
        poly = _clip(poly, normal, apothem)
    cover[many] = np.maximum(_shoelace(poly), 0.0) / (2 * h) ** 2
    cover[(margins <= -support).any(1)] = 0.0
    return cover


def _lattice(diameter: float, pitch: float, obscuration: float, rings) -> np.ndarray:
    """Centres (K, 2) [m] of the hexagonal lattice sites selected by the aperture rules.

    Kept: centre within ``diameter / 2``, not strictly within ``obscuration * diameter / 2``,
    ring (hexagonal distance from the centre site) <= ``rings`` if given. Ordered by ring,
    then counter-clockwise angle from +x.
    """
    n = int(np.floor(diameter / (_SQRT3 * pitch))) + 1
    n = n if rings is None else min(n, rings)
    q, r = (a.ravel() for a in np.mgrid[-n:n + 1, -n:n + 1])
    ring = np.maximum.reduce([np.abs(q), np.abs(r), np.abs(q + r)])
    xy = pitch * np.stack([q + 0.5 * r, 0.5 * _SQRT3 * r], 1)
    rho = np.hypot(xy[:, 0], xy[:, 1])
    keep = ((ring <= n) & (rho <= 0.5 * diameter * (1 + 1e-12))
            & ~(rho < 0.5 * obscuration * diameter * (1 - 1e-12)))
    angle = np.mod(np.arctan2(xy[:, 1], xy[:, 0]), 2 * np.pi)
    order = np.lexsort((np.round(angle, 12), ring))
    return xy[order[keep[order]]]


def _segment_boxes(grid: Grid, centers: np.ndarray, size: float):
    """Pixel index arrays (k, By) and (k, Bx) of each segment's bounding box."""
    ny, nx = grid.shape
    bx, by = int(np.ceil(size / grid.dx)) + 2, int(np.ceil(2 * size / _SQRT3 / grid.dx)) + 2
    i0 = np.floor((centers[:, 0] - 0.5 * size) / grid.dx + 0.5).astype(int) + nx // 2
    j0 = np.floor((centers[:, 1] - size / _SQRT3) / grid.dx + 0.5).astype(int) + ny // 2
    return j0[:, None] + np.arange(by), i0[:, None] + np.arange(bx)


def _classify(grid: Grid, centers, size, iy, ix):
    """Offsets (U, V) [m] from each centre and masks (full, partial) of the box pixels."""
    ny, nx = grid.shape
    u_ = ((ix - nx // 2) * grid.dx - centers[:, :1])[:, None, :]
    v_ = ((iy - ny // 2) * grid.dx - centers[:, 1:])[:, :, None]
    h, a = 0.5 * grid.dx, 0.5 * size
    full = np.ones(np.broadcast_shapes(u_.shape, v_.shape), bool)
    out = np.zeros_like(full)
    for n in _NORMALS[:3]:  # the hexagon is |n·p| <= a for these three normals
        d, support = np.abs(n[0] * u_ + n[1] * v_), h * (abs(n[0]) + abs(n[1]))
        full &= d + support <= a
        out |= d - support >= a
    valid = ((iy >= 0) & (iy < ny))[:, :, None] & ((ix >= 0) & (ix < nx))[:, None, :]
    return u_, v_, full & valid, ~full & ~out & valid


def _segment_coverage(grid: Grid, centers: np.ndarray, size: float):
    """Area-weighted transmission and segment-id map of hexagons at ``centers``."""
    trans = np.zeros(grid.shape)
    ids = np.full(grid.shape, -1, dtype=np.int32)
    iy_all, ix_all = _segment_boxes(grid, centers, size)
    chunk = max(1, _CHUNK_PIXELS // (iy_all.shape[1] * ix_all.shape[1]))
    parts = []
    for start in range(0, len(centers), chunk):
        sl = slice(start, start + chunk)
        iy, ix = iy_all[sl], ix_all[sl]
        u_, v_, full, partial = _classify(grid, centers[sl], size, iy, ix)
        seg = np.arange(start, start + len(iy))[:, None, None]
        k, j, i = np.nonzero(full)
        trans[iy[k, j], ix[k, i]] = 1.0
        ids[iy[k, j], ix[k, i]] = seg[k, 0, 0]
        k, j, i = np.nonzero(partial)
        cov = _hex_pixel_area(u_[k, 0, i], v_[k, j, 0], 0.5 * grid.dx, 0.5 * size)
        parts.append((iy[k, j] * grid.shape[1] + ix[k, i], seg[k, 0, 0], cov))
    edges = _merge_partial(trans, ids, parts)
    return trans, ids, edges


def _merge_partial(trans: np.ndarray, ids: np.ndarray, parts) -> tuple:
    """Add edge-pixel coverages into ``trans``; give each unassigned pixel the id of the
    segment covering most of it (in place). Returns the edge pixels' (flat index,
    segment, coverage) arrays: a pixel shared by several segments appears once each."""
    flat, seg, cov = (np.concatenate(c) for c in zip(*parts)) if parts else ([], [], [])
    flat, seg, cov = np.asarray(flat, int), np.asarray(seg, int), np.asarray(cov, float)
    free = (ids.ravel()[flat] < 0) & (cov > 0)
    flat, seg, cov = flat[free], seg[free], cov[free]
    t = trans.ravel()
    np.add.at(t, flat, cov)
    np.clip(t, 0.0, 1.0, out=t)
    order = np.lexsort((cov, flat))  # per pixel, the largest coverage comes last
    last = np.r_[flat[order][1:] != flat[order][:-1], True]
    ids.ravel()[flat[order][last]] = seg[order][last]
    return flat, seg, cov


def _per_segment(value, unit, name: str, k: int) -> np.ndarray:
    """``value`` (None, scalar, array or Quantity) as k SI floats, one per segment."""
    if value is None:
        return np.zeros(k)
    arr = si_array(value, unit, name)
    if arr.ndim > 1 or arr.size not in (1, k):
        raise ParameterError(
            f"{name} must be a scalar or hold one value per segment ({k}), got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ParameterError(f"{name} must be finite for every segment")
    return np.broadcast_to(arr.ravel(), (k,)).copy()


@dataclass(frozen=True, eq=False)
class SegmentedAperture:
    """A sampled hexagonal-segmented aperture (build it with :func:`hexagonal_segmented`).

    Attributes
    ----------
    grid : Grid
        Sampling of the maps.
    transmission : numpy.ndarray of float
        Area-weighted amplitude transmission in [0, 1] (read-only).
    segment_ids : numpy.ndarray of int32
        -1 outside the glass, else the index of the segment covering the largest
        part of the pixel (read-only).
    centers : numpy.ndarray, shape (K, 2)
        Segment centres [m], columns x then y; ordered by ring, then counter-clockwise
        angle from +x (index 0 is the central segment when it is present).
    segment_size : float
        Flat-to-flat width of one segment [m].
    gap : float
        Distance between facing edges of neighbouring segments [m].
    diameter : float
        Diameter of the circle the segment centres must lie in [m].
    obscuration : float
        Central obscuration as a fraction of ``diameter``.
    edges : tuple of numpy.ndarray
        Edge pixels (flat index, segment index, coverage): each segment's share of a
        pixel it covers partly; used by :meth:`complex_transmission`.
    """

    grid: Grid
    transmission: np.ndarray
    segment_ids: np.ndarray
    centers: np.ndarray
    segment_size: float
    gap: float
    diameter: float
    obscuration: float
    edges: tuple = (np.zeros(0, int), np.zeros(0, int), np.zeros(0))

    @property
    def n_segments(self) -> int:
        """Number of segments K."""
        return len(self.centers)

    @property
    def area(self) -> float:
        """Analytic glass area K (√3/2) f² [m²] (f = flat-to-flat segment size)."""
        return self.n_segments * hexagon_area(self.segment_size)

    @property
    def fill_factor(self) -> float:
        """Glass area / area of the circle of ``diameter``: K (√3/2) f² / (π D²/4)."""
        return self.area / (0.25 * np.pi * self.diameter**2)

    @property
    def lattice_fill_factor(self) -> float:
        """Glass fraction of the segments' own lattice cells, (f / (f + gap))².

        References
        ----------
        A hexagon's area scales as its flat-to-flat width squared and the lattice cell
        of pitch f + gap is a hexagon of that flat-to-flat width.
        """
        return (self.segment_size / (self.segment_size + self.gap)) ** 2

    def __repr__(self) -> str:
        return (f"SegmentedAperture({self.n_segments} segments, segment_size={self.segment_size:.6g} m, "
                f"gap={self.gap:.6g} m, diameter={self.diameter:.6g} m, obscuration={self.obscuration:.3g}, "
                f"fill_factor={self.fill_factor:.4f}, {self.grid!r})")

    def complex_transmission(self, wavelength, piston=None, tip=None, tilt=None) -> np.ndarray:
        """Area-weighted complex transmission Σ_j a_j exp(iφ_j) of each pixel.

        a_j is segment j's coverage of the pixel and φ_j its phase (as :meth:`phase`)
        at the pixel centre. A pixel that straddles the boundary between two segments
        with different pistons thus holds both, weighted by area; assigning it one
        segment's phase (``transmission · exp(i phase)``) is an O(dx) error that a
        Richardson estimate in dx² does not see (measured: 14x the estimate at
        1024² for 80 nm rms piston on 200 m segments). With the coverage sum the map
        is the box-filtered (pixel-averaged) field up to the O(dx²) variation of
        φ_j inside the pixel.

        Parameters
        ----------
        wavelength, piston, tip, tilt
            As for :meth:`phase`.

        Returns
        -------
        numpy.ndarray of complex, shape ``grid.shape``

        References
        ----------
        Box-filtered aperture sampling: Schmidt, *Numerical Simulation of Optical Wave
        Propagation* (2010), §3; phase = k × OPD (Goodman §5.1).
        """
        out = self.transmission * np.exp(1j * self.phase(wavelength, piston, tip, tilt))
        flat, seg, cov = self.edges
        if flat.size == 0:
            return out
        phi = self._segment_phase(wavelength, piston, tip, tilt, flat, seg)
        o = out.ravel()
        o[flat] = 0.0
        np.add.at(o, flat, cov * np.exp(1j * phi))
        return out

    def _segment_phase(self, wavelength, piston, tip, tilt, flat, seg) -> np.ndarray:
        """Phase [rad] of segment ``seg`` at the centres of pixels ``flat``."""
        k = 2 * np.pi / positive(wavelength, "m", "wavelength")
        n = self.n_segments
        p, t_y, t_x = (_per_segment(v, unit, name, n) for v, unit, name in
                       ((piston, "m", "piston"), (tip, "rad", "tip"), (tilt, "rad", "tilt")))
        x, y = (np.broadcast_to(c, self.grid.shape).ravel()[flat] for c in self.grid.coords())
        return k * (p[seg] + t_y[seg] * (y - self.centers[seg, 1]) + t_x[seg] * (x - self.centers[seg, 0]))

    def phase(self, wavelength, piston=None, tip=None, tilt=None) -> np.ndarray:
        """Phase map [rad] of per-segment piston, tip and tilt.

        On segment j's pixels (``segment_ids == j``)::

            phase = (2π/λ) [piston_j + tip_j (y − y_j) + tilt_j (x − x_j)]

        so tip tilts the wavefront about the x axis (a gradient along y) and tilt about
        the y axis (a gradient along x), both about the segment centre (x_j, y_j);
        0 outside the glass.

        Parameters
        ----------
        wavelength : float or Quantity
            Wavelength [m], > 0.
        piston : scalar or array of K, float or Quantity, optional
            Optical path difference of each segment [m].
        tip, tilt : scalar or array of K, float or Quantity, optional
            Wavefront angle [rad] about x (tip) and about y (tilt).

        References
        ----------
        Phase = k × OPD, k = 2π/λ (Goodman, *Introduction to Fourier Optics*, §5.1).
        """
        k = 2 * np.pi / positive(wavelength, "m", "wavelength")
        n = self.n_segments
        p, t_y, t_x = (_per_segment(v, unit, name, n) for v, unit, name in
                       ((piston, "m", "piston"), (tip, "rad", "tip"), (tilt, "rad", "tilt")))
        on = self.segment_ids >= 0
        j = self.segment_ids[on]
        x, y = np.broadcast_arrays(*self.grid.coords())
        opd = p[j] + t_y[j] * (y[on] - self.centers[j, 1]) + t_x[j] * (x[on] - self.centers[j, 0])
        out = np.zeros(self.grid.shape)
        out[on] = k * opd
        return out


def hexagonal_segmented(grid: Grid, *, diameter, segment_size, gap=0.0, obscuration=0.0,
                        rings=None) -> SegmentedAperture:
    """Hexagonal segments on a hexagonal lattice, area-weighted (exact pixel coverage).

    Segments are regular hexagons of flat-to-flat width ``segment_size`` (the usual
    convention for segmented mirrors) with flats parallel to y (vertices on ±y), on a
    lattice of pitch ``segment_size + gap`` whose nearest neighbours lie along ±x and
    at ±60°; a segment is kept when its *centre* lies within ``diameter / 2`` (so glass
    may reach up to one vertex radius f/√3 beyond it) and outside the central
    obscuration circle ``obscuration * diameter / 2``. Gaps narrower than a pixel are
    kept as the reduced coverage of the pixels they cross, so the glass area stays exact.

    Sub-pixel gaps are accepted, and this is what the coverage representation costs
    (measured on 7 segments of f = 25 dx and f = 8 dx, g = 0.0125 dx to 1 dx, worst over
    sub-pixel lattice offsets, against the analytic transform of the ideal segments):

    * the central far-field lobe: power error 2.1e-4 (f = 25 dx) and 2.5e-3 (f = 8 dx), the
      same with and without gaps -- the segments' own O((dx/D)²) edge error; the
      zeroth order is the glass area, exact;
    * the first lattice diffraction order (|f| = 2/(√3 p), p = f + g), which carries the
      gaps' low-angle light, (g/p)²-small (1.7e-7 of the zeroth order at the launch's
      g/p = 5 cm/100 m): its power errs by 0.76-0.86 % (f = 25 dx) and 5.7-7.8 % (f = 8 dx)
      independent of g/dx, i.e. by the pixel transfer factor 1 − sinc²(|f| dx) ≈
      4.4 (dx/p)²;
    * the rest of the gaps' light goes to angles ~λ/g, beyond the grid's λ/(2dx); the
      sampled field does not hold it (``Field.power`` falls short of the glass power by
      it and by the segment edges' own scatter; see :mod:`waveoptics.sources`).

    So the representation holds wherever the receiver (the sail window the planner
    accepts) lies inside the band λ/(2dx) and segments satisfy the source rule,
    f >= ``MIN_FEATURE_PIXELS`` dx, which :func:`waveoptics.sources.from_aperture` checks
    when given this object; building one on a coarser grid (e.g. to count segments) is
    allowed.

    Parameters
    ----------
    grid : Grid
        Sampling; every kept segment must lie inside the sampled window.
    diameter : float or Quantity
        Diameter of the circle holding the segment centres [m], > 0.
    segment_size : float or Quantity
        Flat-to-flat segment width f [m], > 0.
    gap : float or Quantity, optional
        Distance between facing edges of neighbouring segments [m], >= 0.
    obscuration : float, optional
        Central obscuration as a fraction of ``diameter``, in [0, 1): segments whose
        centres lie strictly inside it are removed.
    rings : int, optional
        Keep only rings 0..rings (ring n of a full hexagon holds 6n segments, so rings
        0..n hold 3n(n+1)+1).

    Returns
    -------
    SegmentedAperture

    References
    ----------
    Hexagonal lattice geometry: e.g. Nelson & Mast, "Keck primary mirror" (segment
    lattice, flat-to-flat sizing); coverage by convex clipping (Sutherland & Hodgman,
    Commun. ACM 17, 32 (1974)) and the shoelace area formula.
    """
    d = positive(diameter, "m", "diameter")
    f = positive(segment_size, "m", "segment_size")
    g = to_si(gap, "m", "gap")
    eps = to_si(obscuration, "", "obscuration")
    if g < 0:
        raise ParameterError(f"gap must be >= 0, got {g!r} m")
    if not 0 <= eps < 1:
        raise ParameterError(f"obscuration is a fraction of the diameter and must be in [0, 1), got {eps!r}")
    if rings is not None and (int(rings) != rings or rings < 0):
        raise ParameterError(f"rings must be a non-negative integer, got {rings!r}")
    centers = _lattice(d, f + g, eps, rings)
    if len(centers) == 0:
        raise ParameterError(f"no segment centre lies in the annulus {eps:.3g}·D/2 <= r <= D/2 = "
                             f"{d / 2:.6g} m; enlarge diameter or reduce obscuration")
    _check_fits(grid, np.abs(centers[:, 0]).max() + f / 2, np.abs(centers[:, 1]).max() + f / _SQRT3,
                f"segmented aperture ({len(centers)} segments of {f:.6g} m)")
    trans, ids, edges = _segment_coverage(grid, centers, f)
    for a in (trans, ids, centers, *edges):
        a.setflags(write=False)
    return SegmentedAperture(grid, trans, ids, centers, f, g, d, eps, edges)
