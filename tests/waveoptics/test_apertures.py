"""Tests of waveoptics.apertures: exact pixel coverage, areas, convergence with N,
segmented-lattice geometry and per-segment phase maps."""

import astropy.units as u
import numpy as np
import pytest
from scipy.special import j1

from waveoptics import Grid, ParameterError, SamplingError
from waveoptics.apertures import (_NORMALS, MIN_FEATURE_PIXELS, _lattice, _segment_coverage, annular,
                                  circular, hexagon_area, hexagonal_segmented, require_resolved)

SQRT3 = np.sqrt(3.0)


def _supersample(grid, iy, ix, inside, m=200):
    """Coverage of pixels (iy, ix) by an m × m midpoint rule (independent method)."""
    sub = ((np.arange(m) + 0.5) / m - 0.5) * grid.dx
    x = grid.x[ix][:, None, None] + sub[None, None, :]
    y = grid.y[iy][:, None, None] + sub[None, :, None]
    return inside(x, y).mean(axis=(1, 2))


def _in_hexagons(centers, size):
    """Point-in-hexagon test against the three centres nearest each pixel (P, m, m)."""
    def inside(x, y):
        mid = np.stack([x.mean(axis=(1, 2)), y.mean(axis=(1, 2))], 1)
        near = np.argsort(np.hypot(*(mid[:, None] - centers[None]).transpose(2, 0, 1)), axis=1)[:, :3]
        out = np.zeros(np.broadcast_shapes(x.shape, y.shape), bool)
        for c in centers[near].transpose(1, 0, 2):
            ok = np.ones_like(out)
            for n in _NORMALS:
                ok &= n[0] * (x - c[:, 0, None, None]) + n[1] * (y - c[:, 1, None, None]) <= size / 2
            out |= ok
        return out
    return inside


def _ft(grid, t, fx, fy):
    """Σ T exp(-2πi f·x) dx²: the sampled aperture's Fourier transform [m²] at (fx, fy)."""
    return (np.exp(-2j * np.pi * fy * grid.y) @ t @ np.exp(-2j * np.pi * fx * grid.x)) * grid.dx**2


def _hexagon_ft(fx, fy, size):
    """Analytic FT of a centred hexagon (divergence theorem: a sum over its edges).

    References: Lee & Mittra, IEEE Trans. Antennas Propag. 31, 99 (1983).
    """
    q = 2 * np.pi * np.array([fx, fy])
    t = size / SQRT3
    ang = np.pi / 6 + np.arange(7) * np.pi / 3  # vertices of the flats-along-y hexagon
    verts = t * np.stack([np.cos(ang), np.sin(ang)], 1)
    total = 0.0
    for a, b, n in zip(verts[:-1], verts[1:], np.roll(_NORMALS, -1, axis=0)):
        edge, mid = b - a, 0.5 * (a + b)
        total += (q @ n) * np.linalg.norm(edge) * np.exp(-1j * q @ mid) * np.sinc(q @ edge / (2 * np.pi))
    return 1j * total / (q @ q)


def _ft_many(grid, t, fx, fy):
    """Σ T exp(-2πi f·x) dx² at each of the points (fx[i], fy[i]) [m²]."""
    ey, ex = np.exp(-2j * np.pi * np.outer(fy, grid.y)), np.exp(-2j * np.pi * np.outer(fx, grid.x))
    return np.einsum("iy,yx,ix->i", ey, t, ex) * grid.dx**2


def _polar(fmax, n_r=15, n_t=24):
    """Midpoint polar nodes (fx, fy) and area weights of the disk |f| < fmax."""
    r = (np.arange(n_r) + 0.5) * fmax / n_r
    rr, tt = np.meshgrid(r, np.linspace(0, 2 * np.pi, n_t, endpoint=False))
    return (rr * np.cos(tt)).ravel(), (rr * np.sin(tt)).ravel(), rr.ravel()


def _airy(fx, fy, diameter):
    """FT of a centred clear disk, πD²/4 · 2J1(v)/v, v = πDρ (Goodman eq. 4-31) [m²]."""
    v = np.pi * diameter * np.hypot(fx, fy)
    return 0.25 * np.pi * diameter**2 * 2 * j1(v) / v


def _lobe_power_error(grid, t, exact, fx, fy, w, shift):
    """Relative error of Σ w |FT|² of ``t`` (centre ``shift``) against ``exact``."""
    s = _ft_many(grid, t, fx, fy) * np.exp(2j * np.pi * (fx * shift[0] + fy * shift[1]))
    return np.sum(w * np.abs(s) ** 2) / np.sum(w * np.abs(exact) ** 2) - 1


def _order(dxs, errors):
    """Least-squares slope of log|error| against log dx (the convergence order)."""
    return np.polyfit(np.log(dxs), np.log(np.abs(errors)), 1)[0]


# --- circular / annular ---------------------------------------------------------------
def test_circular_coverage_matches_supersampling():
    """Each pixel holds the disk's area fraction. Independent 200×200 midpoint rule per
    pixel: its error on a pixel the circle crosses is <= ~2√2/200 (sub-cells cut by the
    arc) and in practice ~1e-4 on smooth arcs; 5e-4 allows that."""
    grid = Grid(32, 0.1)
    t = circular(grid, 2.3, center=(0.037, -0.051))
    iy, ix = np.nonzero((t > 0) & (t < 1))
    ref = _supersample(grid, iy, ix, lambda x, y: (x - 0.037) ** 2 + (y + 0.051) ** 2 <= 1.15**2)
    assert np.abs(t[iy, ix] - ref).max() < 5e-4
    x, y = grid.coords()
    far = np.hypot(np.abs(x - 0.037) + 0.05, np.abs(y + 0.051) + 0.05) <= 1.15  # pixel wholly inside
    near = np.hypot(np.maximum(np.abs(x - 0.037) - 0.05, 0), np.maximum(np.abs(y + 0.051) - 0.05, 0))
    assert np.all(t[far] == 1) and np.all(t[near >= 1.15] == 0)  # wholly outside
    assert t.min() == 0.0 and t.max() == 1.0


def test_circular_area_is_exact_at_every_n_unlike_binary_mask():
    """Σ T dx² = πR² (exact coverage: round-off only, ~1e-16 (R/dx)²), whereas the
    binary mask's error (lattice points in a disk, Gauss circle problem) is ~1e-4 and
    jumps irregularly with N."""
    radius, c = 0.75, (0.0123, 0.00731)
    binary_errors = []
    for n in (64, 128, 256, 512, 1024):
        grid = Grid(n, 2.0 / n)
        area = circular(grid, 2 * radius, center=c).sum() * grid.dx**2
        assert area == pytest.approx(np.pi * radius**2, rel=1e-13)
        x, y = grid.coords()
        mask = (x - c[0]) ** 2 + (y - c[1]) ** 2 <= radius**2
        binary_errors.append(abs(mask.sum() * grid.dx**2 / (np.pi * radius**2) - 1))
    assert max(binary_errors) > 1e-4
    assert np.any(np.diff(binary_errors) > 0)  # not monotone: staircase jitter


def test_circular_fourier_transform_converges_at_second_order():
    """The sampled aperture's FT tends to the Airy amplitude πR² 2J1(v)/v (Goodman §4.4.2)
    with error −(πρdx)²/6 (the box filter's sinc(fx dx) sinc(fy dx)): fitted order 2 ±
    0.15; coefficient within 15 % (aliased orders add O(dx^2.5) wiggle)."""
    radius, c, fx, fy = 0.75, (0.0123, 0.00731), 0.6, 0.35
    rho = np.hypot(fx, fy)
    v = 2 * np.pi * radius * rho
    exact = np.pi * radius**2 * 2 * j1(v) / v * np.exp(-2j * np.pi * (fx * c[0] + fy * c[1]))
    dxs, errors = [], []
    for n in (128, 256, 512, 1024):
        grid = Grid(n, 2.0 / n)
        err = _ft(grid, circular(grid, 2 * radius, center=c), fx, fy) / exact - 1
        dxs.append(grid.dx)
        errors.append(err)
        assert err.real == pytest.approx(-(np.pi * rho * grid.dx) ** 2 / 6, rel=0.15)
    assert _order(dxs, errors) == pytest.approx(2.0, abs=0.15)


def test_annular_area_matches_difference_of_disks():
    """Σ T dx² = π(R² − r²) to round-off; T stays in [0, 1]."""
    grid = Grid(200, 0.01)
    t = annular(grid, 1.6, 50 * u.cm, center=(0.05, 0.0))
    assert t.sum() * grid.dx**2 == pytest.approx(np.pi * (0.8**2 - 0.25**2), rel=1e-13)
    assert 0 <= t.min() and t.max() <= 1
    assert t[100, 105] == 0.0  # the obscured centre


def test_disk_central_lobe_error_justifies_four_pixel_source_threshold():
    """Power in the Airy central lobe (Goodman §4.4.2) of the sampled disk vs analytic, worst
    over sub-pixel centres: ≈ 1.1 (dx/D)² -- over 0.1 at D = 2 dx (the first zero 1.22/D
    nears Nyquist 1/(2dx)), ≈ 7 % (< 8 %) at the threshold D = 4 dx, < 2 % at 8 dx."""
    rng = np.random.default_rng(11)
    worst = {}
    for d_px in (2.0, 4.0, 8.0):
        grid = Grid(int(d_px) + 8, 1.0)
        fx, fy, w = _polar(1.22 / d_px)
        worst[d_px] = max(abs(_lobe_power_error(grid, circular(grid, d_px, center=tuple(c)),
                                                _airy(fx, fy, d_px), fx, fy, w, c))
                          for c in rng.uniform(-0.5, 0.5, (6, 2)))
    assert worst[2.0] > 0.1 and worst[4.0] < 0.08 and worst[8.0] < 0.02
    assert worst[8.0] < 1.2 / 8**2 and MIN_FEATURE_PIXELS == 4


def test_hexagon_central_lobe_error_matches_the_disk_rule():
    """The same for one hexagon of flat-to-flat f vs its analytic transform (Lee & Mittra
    1983), lobe |f| < 1/f: over 0.1 at f = 2 dx, ≈ 7 % (< 8 %) at 4 dx, < 2 % at 8 dx."""
    rng = np.random.default_rng(12)
    worst = {}
    for f_px in (2.0, 4.0, 8.0):
        grid = Grid(int(f_px) + 8, 1.0)
        fx, fy, w = _polar(1.0 / f_px, 10, 18)
        exact = np.array([_hexagon_ft(a, b, f_px) for a, b in zip(fx, fy)])
        errs = []
        for c in rng.uniform(-0.5, 0.5, (4, 2)):
            t = _segment_coverage(grid, c[None, :], f_px)[0]
            errs.append(abs(_lobe_power_error(grid, t, exact, fx, fy, w, c)))
        worst[f_px] = max(errs)
    assert worst[2.0] > 0.1 and worst[4.0] < 0.08 and worst[8.0] < 0.02


def test_subpixel_central_stop_adds_no_far_field_error():
    """An annulus whose stop is 1 pixel wide: central-lobe power vs Airy(D_out) − Airy(D_in)
    (Goodman §4.4.2, linearity) errs as little as the clear disk (< 1e-3 at D_out = 40 dx),
    so the stop is not refused."""
    grid = Grid(48, 1.0)
    fx, fy, w = _polar(1.22 / 40.0)
    c = (0.21, -0.33)
    clear = _lobe_power_error(grid, annular(grid, 40.0, 0.0, center=c), _airy(fx, fy, 40.0), fx, fy, w, c)
    stop = _lobe_power_error(grid, annular(grid, 40.0, 1.0, center=c),
                             _airy(fx, fy, 40.0) - _airy(fx, fy, 1.0), fx, fy, w, c)
    assert abs(clear) < 1e-3 and abs(stop) < 1e-3 and abs(stop - clear) < 2e-4


def test_require_resolved_message_gives_a_pitch_that_passes():
    """One line naming the parameter, the constraint and dx rounded down to 4 figures;
    applying that dx passes."""
    grid = Grid(16, 1.0)
    with pytest.raises(SamplingError) as e:
        require_resolved(grid, 1.23456789, "diameter", "circular aperture")
    assert str(e.value) == ("diameter = 1.23457 m spans 1.23 pixels (dx = 1 m): the grid does not "
                            "resolve the circular aperture (diameter >= 4 dx needed); use dx <= 0.3086 m")
    require_resolved(Grid(16, 0.3086), 1.23456789, "diameter", "circular aperture")
    require_resolved(Grid(16, 1 / 3), 4 / 3, "diameter", "circular aperture")  # exactly 4 pixels


# --- segmented ------------------------------------------------------------------------
def test_hexagon_coverage_matches_supersampling():
    """Exact clipped coverage vs a 200×200 midpoint rule per pixel (straight edges:
    midpoint error ~1/200² per crossed sub-row, observed ~1e-5; 5e-4 bound as above)."""
    grid = Grid(32, 0.1)
    seg = hexagonal_segmented(grid, diameter=2.0, segment_size=0.55, gap=0.03)
    t = seg.transmission
    iy, ix = np.nonzero((t > 0) & (t < 1))
    ref = _supersample(grid, iy, ix, _in_hexagons(seg.centers, 0.55))
    assert np.abs(t[iy, ix] - ref).max() < 5e-4
    iy, ix = (i.ravel() for i in np.indices(grid.shape))  # all pixels, full and empty too
    coarse = _supersample(grid, iy, ix, _in_hexagons(seg.centers, 0.55), m=8)
    assert np.abs(t.ravel() - coarse).max() < 0.2  # 8×8 rule: catches misclassified pixels


@pytest.mark.parametrize("rings", [0, 1, 2, 3, 4])
def test_segment_count_matches_hexagonal_numbers_for_circular_selection(rings):
    """With n p < D/2 < (n+1) p √3/2 (ring n's farthest centres in, ring n+1's nearest
    out; possible for n <= 6) the circle keeps exactly 3n(n+1)+1 segments."""
    pitch = 1.0
    d = 2 * pitch * (rings + 0.5 * ((rings + 1) * SQRT3 / 2 - rings))
    seg = hexagonal_segmented(Grid(64, 0.25), diameter=d, segment_size=0.9, gap=0.1)
    assert seg.n_segments == 3 * rings * (rings + 1) + 1


def test_segment_count_with_rings_matches_hexagonal_numbers():
    """The rings option keeps rings 0..n: 3n(n+1)+1 segments, each at hexagonal distance
    <= n, nearest-neighbour spacing p (Keck/JWST-style lattice)."""
    for n in (5, 8):
        seg = hexagonal_segmented(Grid(96, 0.25), diameter=40.0, segment_size=0.9, gap=0.1, rings=n)
        assert seg.n_segments == 3 * n * (n + 1) + 1
        dist = np.hypot(*(seg.centers[:, None, :] - seg.centers[None]).transpose(2, 0, 1))
        assert np.min(dist + 99 * np.eye(seg.n_segments)) == pytest.approx(1.0, rel=1e-12)
    assert np.allclose(seg.centers[0], 0.0)


def test_segmented_area_and_fill_factors_match_analytic():
    """Σ T dx² = K (√3/2) f² to round-off (Keck: f flat-to-flat); the glass fraction of the
    K lattice cells (√3/2)(f+g)² is (f/(f+g))² exactly; fill_factor = area / (πD²/4)."""
    f, g = 0.5, 0.04
    for n in (96, 192):
        grid = Grid(n, 4.8 / n)
        seg = hexagonal_segmented(grid, diameter=4.0, segment_size=f, gap=g)
        measured = seg.transmission.sum() * grid.dx**2
        assert measured == pytest.approx(seg.n_segments * SQRT3 / 2 * f**2, rel=1e-12)
        cells = seg.n_segments * SQRT3 / 2 * (f + g) ** 2
        assert measured / cells == pytest.approx((f / (f + g)) ** 2, rel=1e-12)
        assert seg.lattice_fill_factor == pytest.approx((f / (f + g)) ** 2, rel=1e-15)
        assert seg.fill_factor == pytest.approx(seg.area / (np.pi * 4.0**2 / 4), rel=1e-15)
    assert hexagon_area(2.0) == pytest.approx(3 * SQRT3 / 2 * (2 / SQRT3) ** 2)


def test_segmented_fourier_transform_converges_at_second_order():
    """FT of the sampled segmented pupil vs the analytic Σ_j exp(−2πi f·c_j) F_hex(f)
    (edge-sum formula). Box-filter term −(πρdx)²/6, plus aliases of the flats' slowly
    decaying (1/q) transform, also O(dx²) but with a coefficient that changes as the
    lattice shifts against the pixels (observed 0.64–1.86×): so each error is bounded by
    2.5× the box term and the fitted order over four doublings is 2 ± 0.3, while the
    binary (T >= 0.5) mask is >= 5× worse at every N."""
    fx, fy = 0.7, 0.45
    dxs, errors = [], []
    for n in (64, 128, 256, 512, 1024):
        grid = Grid(n, 4.0 / n)
        seg = hexagonal_segmented(grid, diameter=3.0, segment_size=0.6, gap=0.05, obscuration=0.15)
        shifts = np.exp(-2j * np.pi * (fx * seg.centers[:, 0] + fy * seg.centers[:, 1]))
        exact = shifts.sum() * _hexagon_ft(fx, fy, 0.6)
        err = _ft(grid, seg.transmission, fx, fy) / exact - 1
        binary = _ft(grid, (seg.transmission >= 0.5).astype(float), fx, fy) / exact - 1
        assert abs(err) < 2.5 * (np.pi * grid.dx) ** 2 * (fx**2 + fy**2) / 6
        assert abs(binary) > 5 * abs(err)
        dxs.append(grid.dx)
        errors.append(err)
    assert _order(dxs, errors) == pytest.approx(2.0, abs=0.3)


@pytest.mark.parametrize("gap_px", [0.0125, 0.2])
def test_subpixel_gap_coverage_keeps_lobe_and_first_lattice_order(gap_px):
    """7 segments of f = 25 dx, sub-pixel gaps (0.0125 dx is the launch's 5 cm at dx = 4 m):
    against the analytic transform Σ_j exp(−2πi f·c_j) H(f) (Lee & Mittra 1983), the
    central-lobe power errs as without gaps (~2e-4, the segment edges' O(dx²)), and the
    first lattice order |f| = 2/(√3 p), the gaps' low-angle light, errs by the pixel
    transfer factor 1 − sinc²(|f| dx) ≈ 7e-3 whatever the gap (±25 %)."""
    f, pitch = 25.0, 25.0 + gap_px
    grid = Grid(int(3.4 * pitch) + 4, 1.0)
    centers = _lattice(2.2 * pitch, pitch, 0.0, 1) + np.array([0.17, -0.29])

    def exact(fx, fy):
        h = np.array([_hexagon_ft(a, b, f) for a, b in zip(fx, fy)])
        return h * np.exp(-2j * np.pi * (np.outer(fx, centers[:, 0]) + np.outer(fy, centers[:, 1]))).sum(1)

    t = _segment_coverage(grid, centers, f)[0]
    fx, fy, w = _polar(1.22 / (3 * pitch), 8, 12)
    assert abs(_lobe_power_error(grid, t, exact(fx, fy), fx, fy, w, (0.0, 0.0))) < 3e-4
    g1 = 2 / (SQRT3 * pitch)
    ang = np.pi / 6 + np.arange(6) * np.pi / 3
    ox, oy = g1 * np.cos(ang), g1 * np.sin(ang)
    err = _lobe_power_error(grid, t, exact(ox, oy), ox, oy, np.ones(6), (0.0, 0.0))
    assert -err == pytest.approx(1 - np.sinc(g1 * grid.dx) ** 2, rel=0.25)


def test_obscuration_removes_segments_with_centres_inside_it():
    """With D = 6 p: obscuration 0.2 (radius 0.6 p) removes the centre only (ring 1 lies at
    p); 0.4 (radius 1.2 p) also removes ring 1 but keeps ring 2 (nearest at √3 p)."""
    grid = Grid(64, 0.2)
    full = hexagonal_segmented(grid, diameter=6.0, segment_size=0.95, gap=0.05)
    one = hexagonal_segmented(grid, diameter=6.0, segment_size=0.95, gap=0.05, obscuration=0.2)
    two = hexagonal_segmented(grid, diameter=6.0, segment_size=0.95, gap=0.05, obscuration=0.4)
    assert one.n_segments == full.n_segments - 1
    assert two.n_segments == full.n_segments - 7
    assert np.hypot(*two.centers.T).min() > 1.2


def test_segment_ids_mark_glass_and_pick_largest_coverage():
    """−1 exactly where T = 0; with gap 0 a pixel split 0.7 / 0.3 across the shared flat at
    x = f/2 belongs to the 0.7 side and is fully transmitting."""
    dx, m = 0.05, 6
    f = 2 * (m + 0.2) * dx  # flat at x = (m + 0.2) dx: pixel column m is 70 % inside
    grid = Grid(64, dx)
    seg = hexagonal_segmented(grid, diameter=2.2 * f, segment_size=f, rings=1)
    assert np.array_equal(seg.segment_ids < 0, seg.transmission == 0)
    row, col = 32, 32 + m
    assert seg.segment_ids[row, col] == 0
    assert seg.segment_ids[row, col + 1] != 0
    assert seg.transmission[row, col] == pytest.approx(1.0, abs=1e-12)
    ids_inside = seg.segment_ids[seg.transmission == 1]
    assert set(np.unique(ids_inside)) == set(range(seg.n_segments))


def test_phase_is_piston_tip_tilt_about_each_centre():
    """phase = k (piston + tip (y − y_j) + tilt (x − x_j)) (k = 2π/λ): a least-squares plane
    on each segment's pixels recovers the inputs to 1e-9 and leaves no residual."""
    grid = Grid(128, 0.05)
    seg = hexagonal_segmented(grid, diameter=5.0, segment_size=0.8, gap=0.05)
    rng = np.random.default_rng(20261213)
    piston, tip, tilt = (rng.normal(0, s, seg.n_segments) for s in (1e-7, 1e-6, 1e-6))
    wavelength = 1.064e-6
    phase = seg.phase(wavelength, piston=piston, tip=tip, tilt=tilt)
    k = 2 * np.pi / wavelength
    x, y = np.broadcast_arrays(*grid.coords())
    for j, (cx, cy) in enumerate(seg.centers):
        on = seg.segment_ids == j
        a = np.stack([np.ones(on.sum()), x[on] - cx, y[on] - cy], 1)
        coef, *_ = np.linalg.lstsq(a, phase[on], rcond=None)
        assert coef == pytest.approx(k * np.array([piston[j], tilt[j], tip[j]]), rel=1e-9, abs=1e-9)
        assert np.abs(a @ coef - phase[on]).max() < 1e-9
    assert phase[64, 64] == pytest.approx(k * piston[0], rel=1e-12)  # pixel on the centre
    assert np.all(phase[seg.segment_ids < 0] == 0)


def test_phase_accepts_quantities_and_scalars():
    """Piston 100 nm on every segment at 1 µm is 0.2π rad; tip in µrad converts to rad."""
    grid = Grid(64, 0.1)
    seg = hexagonal_segmented(grid, diameter=4.0, segment_size=0.9, gap=0.05)
    phase = seg.phase(1 * u.um, piston=100 * u.nm)
    assert np.allclose(phase[seg.segment_ids >= 0], 0.2 * np.pi, rtol=1e-12)
    a = seg.phase(1e-6, tip=2 * u.urad)
    b = seg.phase(1e-6, tip=2e-6)
    assert np.array_equal(a, b)


# --- bad input ------------------------------------------------------------------------
@pytest.mark.parametrize("call, words", [
    (lambda g: circular(g, 0.0), "diameter must be > 0"),
    (lambda g: circular(g, float("nan")), "diameter must be finite"),
    (lambda g: circular(g, 3.0), "N >= 301"),
    (lambda g: circular(g, 1.0, center=(0.9, 0)), "dx >="),
    (lambda g: annular(g, 1.0, 1.0), "inner_diameter"),
    (lambda g: hexagonal_segmented(g, diameter=2.0, segment_size=-1), "segment_size"),
    (lambda g: hexagonal_segmented(g, diameter=2.0, segment_size=0.3, gap=-0.01), "gap"),
    (lambda g: hexagonal_segmented(g, diameter=2.0, segment_size=0.3, obscuration=1.0), "obscuration"),
    (lambda g: hexagonal_segmented(g, diameter=2.0, segment_size=0.3, rings=1.5), "rings"),
    (lambda g: hexagonal_segmented(g, diameter=2.5, segment_size=0.3), "segmented aperture"),
    (lambda g: hexagonal_segmented(g, diameter=1.0, segment_size=0.3, obscuration=0.9), "no segment"),
    (lambda g: hexagonal_segmented(g, diameter=2.0, segment_size=0.3).phase(1e-6, piston=[1, 2]), "piston"),
    (lambda g: hexagonal_segmented(g, diameter=2.0, segment_size=0.3).phase(1e-6, tilt="1 m"), "tilt"),
    (lambda g: hexagonal_segmented(g, diameter=2.0, segment_size=0.3).phase(0.0), "wavelength"),
])
def test_bad_input_raises_parameter_error_naming_it(call, words):
    """Non-physical input raises ParameterError naming the parameter / the fix."""
    with pytest.raises(ParameterError, match=words):
        call(Grid(256, 0.01))


def test_complex_transmission_weights_each_segment_by_its_pixel_coverage():
    """Σ_j a_j exp(iφ_j): zero piston gives the coverage map; one full wave on every
    segment gives it again (exp(2πi) = 1); half a wave on one segment makes a pixel it
    shares with a neighbour hold the difference of the two coverages, |a_1 − a_2|."""
    from waveoptics import Grid
    from waveoptics.apertures import hexagonal_segmented

    seg = hexagonal_segmented(Grid(64, 1.0), diameter=30.0, segment_size=14.0, gap=0.3, rings=1)
    lam = 1e-6
    assert np.array_equal(seg.complex_transmission(lam), seg.transmission.astype(complex))
    np.testing.assert_allclose(seg.complex_transmission(lam, piston=lam), seg.transmission, atol=1e-12)
    piston = np.zeros(seg.n_segments)
    piston[0] = lam / 2
    t = seg.complex_transmission(lam, piston=piston)
    flat, ids, cov = seg.edges
    shared = [p for p in np.unique(flat) if {0} < set(ids[flat == p]) and len(set(ids[flat == p])) == 2]
    assert shared, "expected pixels shared by the central segment and a neighbour"
    for p in shared[:20]:
        a = {j: c for j, c in zip(ids[flat == p], cov[flat == p])}
        others = sum(c for j, c in a.items() if j != 0)
        assert t.ravel()[p] == pytest.approx(others - a[0], abs=1e-12)
