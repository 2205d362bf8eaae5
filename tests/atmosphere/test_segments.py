"""Tests of atmosphere.segments: hexagon transform, segment-piston statistics on the
lattice vs quadrature and vs r0-resolved screens, AO residual bookkeeping."""

import math

import numpy as np
import pytest

from atmosphere import ao, screens, segments as sg, zernike
from atmosphere.spectra import structure_function

SQ3 = math.sqrt(3.0)


def test_hexagon_transform_matches_direct_integration():
    """Polygon-formula Ŝ(f) (Lee & Mittra 1983) vs the area-weighted pixel sum of
    cos(2π f·r) over the hexagon (600² pixels, 8×8 sub-samples: edge error ~1e-5)."""
    n = 600
    c = (np.arange(n) - (n - 1) / 2) * (1.2 / n)
    X, Y = np.meshgrid(c, c)
    w = sg.segment_weights(X, Y, [[0.0, 0.0]], 1.0, supersample=8)[0]
    for fx, fy in [(0.3, 0.1), (1.1, -0.4), (2.5, 1.7)]:
        direct = np.sum(w * np.cos(2 * np.pi * (fx * X + fy * Y))) / w.sum()
        assert sg.segment_transform(fx, fy, 1.0) == pytest.approx(direct, abs=1e-4)


def test_hexagon_transform_vanishes_on_reciprocal_lattice_and_has_hexagon_second_moment():
    """A tiling cell's transform is zero at every G ≠ 0 (Σ_R s(r−R) = 1), and
    Ŝ ≈ 1 − 2π² f² <x²> with <x²> = 5 s²/72 for the regular hexagon (the next term,
    (2πf)⁴<(x)⁴>/24 <= (2πf)⁴ (s/√3)⁴/24 = 7e-12 at f s = 1e-3, bounds the tolerance)."""
    lat = sg.Lattice(1.0)
    B = lat.reciprocal
    for g in [(1, 0), (0, 1), (1, 1), (2, -1), (3, 2)]:
        G = g[0] * B[0] + g[1] * B[1]
        assert abs(sg.segment_transform(G[0], G[1], 1.0)) < 1e-14
    f = 1e-3
    assert sg.segment_transform(f, 0.0, 1.0) == pytest.approx(1 - 2 * np.pi**2 * f**2 * 5 / 72, abs=1e-11)


def _hexagon_points(s, n=24):
    """Points of an n² grid over a hexagon of flat-to-flat s with normalised
    coverage weights (8× supersampled edges): a quadrature rule for pupil averages."""
    c = (np.arange(n) - (n - 1) / 2) * (1.2 * s / n)
    X, Y = np.meshgrid(c, c)
    w = sg.segment_weights(X, Y, [[0.0, 0.0]], s, supersample=8)[0]
    m = w > 0
    return X[m], Y[m], w[m] / w[m].sum()



def test_piston_structure_function_matches_pair_quadrature():
    """D_p(d) = <D(r − r' + d)> − <D(r − r')> over r, r' uniform on the hexagon (the
    piston-difference identity) by a 24² weighted point grid, vs the Fourier
    quadrature: two independent integrals; they agree to 1e-4 (grid error)."""
    s, r0 = 1.0, 0.3
    x, y, w = _hexagon_points(s)
    dx, dy, W = x[:, None] - x, y[:, None] - y, w[:, None] * w
    base = np.sum(W * structure_function(np.hypot(dx, dy), r0))
    d = np.array([(1.0, 0.0), (0.5, SQ3 / 2), (2.0, 0.0), (3.0, 0.0)])
    pair = [np.sum(W * structure_function(np.hypot(dx + a, dy + b), r0)) - base for a, b in d]
    assert np.allclose(sg.piston_structure_function(d, s, r0), pair, rtol=5e-4)


def _pairs(centers, dist):
    r = np.hypot(*(centers[:, None, :] - centers[None, :, :]).transpose(2, 0, 1))
    return np.nonzero(np.isclose(r, dist))


def _pair_mean_and_se(p, i, j):
    """Mean over draws of the pair-averaged (p_i − p_j)² and its standard error (draws are
    independent; pairs inside one draw are not)."""
    v = ((p[:, i] - p[:, j]) ** 2).mean(axis=1)
    return v.mean(), v.std(ddof=1) / math.sqrt(len(v))


def test_lattice_draws_match_piston_structure_function_kolmogorov():
    """Segment pistons drawn on the lattice (FFT + randomised low-order cells, whose mean is
    the G = 0 cell integral: Paulson et al. 2019) vs the quadrature D_p for Kolmogorov
    turbulence, 19 segments, 3000 draws, two-sided within 4 SE (SE ~1.4 %). A plain FFT
    lattice draw would be 25-40 % low (checked below), so the test resolves the
    low-order treatment."""
    c = sg.hexagonal_lattice(2, 1.0)
    rng = np.random.default_rng(20261213)
    p = sg.segment_draws(c, 1.0, 0.3, np.inf, rng, wavelength=2 * np.pi, count=3000)[..., 0]
    for dist, vec in [(1.0, (1.0, 0.0)), (SQ3, (0.0, SQ3)), (2.0, (2.0, 0.0))]:
        mean, se = _pair_mean_and_se(p, *_pairs(c, dist))
        model = float(sg.piston_structure_function(np.array(vec), 1.0, 0.3))
        assert abs(mean - model) < 4 * se, (dist, mean / model, se / model)
    plain = sg.lattice_structure_function(sg.Lattice(1.0), (16, 16), np.array([[1, 0]]), 1.0, 0.3)
    assert plain[0] < 0.8 * float(sg.piston_structure_function(np.array([1.0, 0.0]), 1.0, 0.3))


def test_plain_lattice_spectrum_is_exact_for_finite_outer_scale():
    """With L0 = 20 pitches inside a 64-pitch patch, the point-sampled alias sum
    reproduces the quadrature D_p to < 1e-4 (the spectrum is flat below 1/L0)."""
    lat = sg.Lattice(1.0)
    nn = np.array([[1, 0], [1, 1], [3, 0], [5, 0]])
    q = sg.piston_structure_function(nn @ lat.vectors, 1.0, 0.3, 20.0)
    assert np.allclose(sg.lattice_structure_function(lat, (64, 64), nn, 1.0, 0.3, 20.0), q, rtol=1e-4)


def test_r0_resolved_screen_pistons_match_their_exact_expectation():
    """Segment pistons from r0-resolved von Kármán screens (atmosphere.screens "sampled",
    64² pixels of 1 cm, r0 = 2.5 cm, L0 = 10 m, 600 screens) averaged over the 19
    hexagons (exact pixel area weights w_i). Their exact mean is
    Σ_k W_k |ŵ_i(f_k) − ŵ_j(f_k)|² over the frequencies the screens sample
    (screens.expected_filtered_covariance): 0.997-0.999 of the hexagon-filter quadrature
    D_p (pixelised hexagons, no power above Nyquist; asserted within 0.5 %), and the
    measured mean matches it two-sided within 4 SE (SE 2.2-3.4 %). The validation
    case's "0.94-0.96 in every row" at 200 screens is one fluctuation: all separations
    come from the same screens, so the rows move together."""
    n, dx, s, r0, L0 = 64, 0.01, 0.08, 0.025, 10.0
    c = sg.hexagonal_lattice(2, s)
    x = (np.arange(n) - n / 2) * dx
    X, Y = np.meshgrid(x, x)
    W = sg.segment_weights(X, Y, c, s)
    W /= W.sum(axis=(1, 2), keepdims=True)
    model = screens.screen_model(n, dx, r0, L0=L0)
    C = screens.expected_filtered_covariance(model, W)
    P = np.einsum("knm,snm->sk", W, screens.screens_from_model(model, np.random.default_rng(7), 600))
    for dist in (s, SQ3 * s, 2 * s, 3 * s):
        i, j = _pairs(c, dist)
        exact = np.mean(C[i, i] + C[j, j] - 2 * C[i, j])
        quad = float(sg.piston_structure_function(np.array([dist, 0.0]), s, r0, L0))
        assert exact == pytest.approx(quad, rel=5e-3), dist / s
        mean, se = _pair_mean_and_se(P, i, j)
        assert abs(mean - exact) < 4 * se, (dist / s, mean / exact, se / exact)


def test_segment_errors_ao_bookkeeping():
    """Corrected terms become the measurement noise (rms as asked, ±5 % for 1027
    samples: SE 2.2 %), uncorrected ones are left; seeded draws are reproducible;
    η_a = exp(−σ²_intra − σ²_seg) with the hexagon <x²> = 5 s²/72."""
    c = sg.hexagonal_lattice(18, 0.5)
    kw = dict(wavelength=1.064e-6, piston_noise=20e-9, tilt_noise=0.1e-6)
    e = sg.segment_errors(c, 0.5, 0.12, 30.0, np.random.default_rng(1), **kw)
    assert np.std(e.residual_piston) == pytest.approx(20e-9, rel=0.05)
    assert np.std(e.residual_tip) == pytest.approx(0.1e-6, rel=0.05)
    e2 = sg.segment_errors(c, 0.5, 0.12, 30.0, np.random.default_rng(1), **kw)
    assert np.array_equal(e.piston, e2.piston)
    e3 = sg.segment_errors(c, 0.5, 0.12, 30.0, np.random.default_rng(1), correct=("piston",), **kw)
    assert np.array_equal(e3.residual_tip, e3.tip) and np.array_equal(e3.residual_tilt, e3.tilt)
    k = 2 * np.pi / 1.064e-6
    rp = e.residual_piston - e.residual_piston.mean()
    seg = k**2 * (np.mean(rp**2) + 5 * 0.25 / 72 * np.mean(e.residual_tip**2 + e.residual_tilt**2))
    assert e.eta_a == pytest.approx(math.exp(-e.intra_variance - seg), rel=1e-12)


def test_intrasegment_strehl_is_noll_delta3_of_equal_area_circle():
    """exp(−Δ_3 (d/r0)^(5/3)) with d = s √(2√3/π) (equal area; Noll 1976)."""
    d = 0.5 * math.sqrt(2 * SQ3 / math.pi)
    assert sg.intrasegment_strehl(0.5, 0.12, 3) == pytest.approx(
        math.exp(-zernike.noll_residual(3) * (d / 0.12) ** (5 / 3)), rel=1e-12)


def test_bad_input_raises():
    """Off-lattice centres, segments larger than the pitch, unknown corrections."""
    c = sg.hexagonal_lattice(1, 1.0)
    rng = np.random.default_rng(0)
    bad = c.copy()
    bad[3] += 0.1
    with pytest.raises(ValueError, match="lattice"):
        sg.segment_draws(bad, 1.0, 0.1, 10.0, rng, wavelength=1e-6)
    with pytest.raises(ValueError, match="pitch"):
        sg.segment_draws(c, 1.5, 0.1, 10.0, rng, wavelength=1e-6)
    with pytest.raises(ValueError, match="correct"):
        sg.segment_errors(c, 1.0, 0.1, 10.0, rng, wavelength=1e-6, correct=("focus",))
    with pytest.raises(ValueError, match="shape"):
        sg.segment_transform(0.1, 0.1, 1.0, shape="square")


def _boundary_gtilt_points(centers, s, order=12):
    """Gauss–Legendre points on the six edges of each hexagon and the weights that turn
    point phases into the mean gradient (1/A) ∮ φ n dl (divergence theorem)."""
    g, gw = np.polynomial.legendre.leggauss(order)
    ang = np.pi / 6 + np.arange(6) * np.pi / 3
    V = (s / SQ3) * np.stack([np.cos(ang), np.sin(ang)], 1)
    pts, wts = [], []
    for k in range(6):
        a, b = V[k], V[(k + 1) % 6]
        mid = (a + b) / 2
        pts.append(mid + np.outer(g, (b - a) / 2))
        wts.append((gw * np.hypot(*(b - a)) / 2)[:, None] * (mid / np.hypot(*mid)))
    pts, wts = np.concatenate(pts), np.concatenate(wts) / sg.hexagon_area(s)
    return np.concatenate([pts + c for c in centers]), wts


def test_lattice_tip_tilt_match_exact_boundary_gradient_draws():
    """Segment G-tilts from the lattice model vs the mean gradient (1/A)∮φ n dl of
    exact von Kármán point draws on the hexagon edges (ao.point_screens, 12-point
    Gauss–Legendre per edge), 4000 draws each: single-segment variance and the
    structure function to the +x neighbour, for tilt (x-gradient, longitudinal) and
    tip (y-gradient, transverse: ~2.3× smaller, so a swapped convention fails).
    Each estimate has relative SE sqrt(2/4000) = 2.2 %, the difference 3.2 %; ±13 %
    is 4 SE."""
    s, r0, L0 = 1.0, 0.3, 20.0
    c = sg.hexagonal_lattice(1, s)
    P, w = _boundary_gtilt_points(c, s)
    ph = ao.point_screens(P[:, 0], P[:, 1], r0, np.random.default_rng(31), 4000, L0=L0).reshape(4000, len(c), -1)
    ref = {"tilt": ph @ w[:, 0], "tip": ph @ w[:, 1]}
    X = sg.segment_draws(c, s, r0, L0, np.random.default_rng(32), wavelength=2 * np.pi, count=4000)
    got = {"tip": X[..., 1], "tilt": X[..., 2]}
    j = int(np.argmin(np.hypot(c[:, 0] - 1, c[:, 1])))
    for key in ("tip", "tilt"):
        a, b = ref[key], got[key]
        assert np.var(b[:, 0]) == pytest.approx(np.var(a[:, 0]), rel=0.13), key
        assert np.mean((b[:, 0] - b[:, j]) ** 2) == pytest.approx(np.mean((a[:, 0] - a[:, j]) ** 2), rel=0.13), key


def test_hexagon_intrasegment_residual_matches_exact_draws():
    """Intra-segment residual of a hexagon after piston (J = 1) and after piston +
    G-tilt (J = 3) by quadrature vs 3000 exact Kolmogorov draws on a 24-px weighted
    point grid (mean gradient from the boundary integral). Relative SE 1.6 % (J = 1)
    and 0.8 % (J = 3); point-grid bias < 1 % (Noll test: 0.2-0.7 % at 24 px);
    asserted 4 SE + 1 %. Also: Noll's Δ_1 for the equal-area circle is within 1 %
    of the hexagon (the circle-equivalent approximation), while the G-tilt residual
    exceeds Noll's Δ_3 (Z-tilt) by > 8 %."""
    s, r0 = 1.0, 0.25
    x, y, w = _hexagon_points(s)
    B, bw = _boundary_gtilt_points(np.zeros((1, 2)), s, 16)
    P = np.concatenate([np.stack([x, y], 1), B])
    ph = ao.point_screens(P[:, 0], P[:, 1], r0, np.random.default_rng(41), 3000)
    inner, edge = ph[:, :x.size], ph[:, x.size:]
    piston = inner @ w
    prem = inner - piston[:, None]
    grem = prem - (edge @ bw[:, 0])[:, None] * x - (edge @ bw[:, 1])[:, None] * y
    h1 = sg.intrasegment_variance(s, r0, 1, shape="hexagon")
    h3 = sg.intrasegment_variance(s, r0, 3, shape="hexagon")
    assert np.mean(prem**2 @ w) == pytest.approx(h1, rel=4 * 0.016 + 0.01)
    assert np.mean(grem**2 @ w) == pytest.approx(h3, rel=4 * 0.008 + 0.01)
    assert h1 == pytest.approx(sg.intrasegment_variance(s, r0, 1), rel=0.01)
    assert h3 > 1.08 * sg.intrasegment_variance(s, r0, 3)


def test_corrected_eta_a_is_the_mean_coherent_fraction_of_noise_draws():
    """corrected_eta_a = exp(−σ²_intra) exp(−k²(σ_p² + 5s²/72 · 2σ_t²)) must equal the
    average of SegmentErrors.eta_a's segment term over the AO's noise draws — for K
    segments the sample variance of K Gaussian pistons averages to σ_p²(K−1)/K
    (array mean removed) — and reduce to the intra-segment Strehl without noise."""
    from atmosphere.segments import corrected_eta_a, intrasegment_strehl, segment_errors

    lam, s, r0 = 1.06e-6, 0.1, 0.12
    centers = sg.hexagonal_lattice(1, s)
    rng = np.random.default_rng(11)
    sp, st = 20e-9, 0.05e-6
    seg_var = [segment_errors(centers, s, r0, 30.0, rng, wavelength=lam, piston_noise=sp,
                              tilt_noise=st).segment_phase_variance for _ in range(60)]
    k, K = 2 * np.pi / lam, len(centers)
    expected = k**2 * (sp**2 * (K - 1) / K + 5 * s**2 / 72 * 2 * st**2)
    se = np.std(seg_var) / np.sqrt(len(seg_var))
    assert abs(np.mean(seg_var) - expected) < 4 * se
    eta = corrected_eta_a(s, r0, wavelength=lam, L0=30.0, piston_noise=sp, tilt_noise=st)
    intra = intrasegment_strehl(s, r0, 3, L0=30.0, shape="hexagon")
    assert eta == pytest.approx(intra * np.exp(-k**2 * (sp**2 + 5 * s**2 / 72 * 2 * st**2)), rel=1e-12)
    assert corrected_eta_a(s, r0, wavelength=lam, L0=30.0) == pytest.approx(intra, rel=1e-12)
    with pytest.raises(ValueError, match="piston_noise"):
        corrected_eta_a(s, r0, wavelength=lam, piston_noise=-1.0)


def test_segment_errors_batch_of_one_is_segment_errors():
    """The batch shares one spectrum; with count=1 it draws exactly what segment_errors
    draws from the same generator state (same turbulence, same AO noise)."""
    from atmosphere.segments import segment_errors, segment_errors_batch

    centers = sg.hexagonal_lattice(2, 0.5)
    kw = dict(wavelength=1e-6, piston_noise=1e-8, tilt_noise=1e-7)
    one = segment_errors(centers, 0.5, 0.1, 20.0, np.random.default_rng(3), **kw)
    (batch,) = segment_errors_batch(centers, 0.5, 0.1, 20.0, np.random.default_rng(3), count=1, **kw)
    for name in ("piston", "tip", "tilt", "residual_piston", "residual_tip", "residual_tilt"):
        np.testing.assert_array_equal(getattr(one, name), getattr(batch, name))
    many = segment_errors_batch(centers, 0.5, 0.1, 20.0, np.random.default_rng(4), count=3, **kw)
    assert len(many) == 3 and not np.array_equal(many[0].piston, many[1].piston)
