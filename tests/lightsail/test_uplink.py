"""Tests of lightsail.uplink: split-step uplink through Cn² layers and the segment-level
atmospheric factor η_a (composition of atmosphere and waveoptics)."""

import math

import numpy as np
import pytest

from atmosphere import cn2, screens, segments
from lightsail import uplink as U
from waveoptics import Field, Grid, angular_spectrum, gaussian

LAM = 1.0e-6


def _plane_wave(n=256, dx=5e-3):
    return Field(np.ones((n, n), complex), Grid((n, n), dx), LAM)


def test_thin_screen_scintillation_matches_rytov():
    """Plane wave, one thin Kolmogorov screen (r0 = 40 cm), L = 400 m to the observation plane:
    σ_I² = 4 Σ W_k sin²(π λ L f_k²) on the screen's own FFT lattice (first-order Rytov,
    Andrews & Phillips 2005 §8.3; Schmidt 2010 §9.4). 20 seeded realisations; the
    tolerance is 3 standard errors of the mean over realisations plus the size of the
    next (log-normal) order, exp(σ²) − 1 − σ² ≈ σ⁴/2 = 3e-5 at σ_I² = 0.0075."""
    f, h, L = _plane_wave(), 10.0, 400.0
    prof = cn2.layered([h], [cn2.cn2_from_r0(0.4, LAM)], [0.0])
    rng = np.random.default_rng(20261213)
    ref = U.uplink(f, prof, rng=rng, top=h + L, method="fft")
    vals = [ref.scintillation_index] + [U.uplink(f, prof, rng=rng, top=h + L, method="fft",
                                                 reference=ref).scintillation_index for _ in range(19)]
    model = screens.screen_model(256, 5e-3, ref.layers[0].r0, method="fft", wavelength=LAM)
    fx = np.fft.fftfreq(256, 5e-3)
    theory = U.thin_screen_scintillation(model.lattice_weights, fx[None, :], fx[:, None], LAM, L)
    se = np.std(vals, ddof=1) / math.sqrt(len(vals))
    assert abs(np.mean(vals) - theory) < 3 * se + 0.5 * theory**2
    assert 0.005 < theory < 0.02  # weak fluctuations, and not trivially small
    assert se < 0.02 * theory  # the test resolves a 6 % error


def test_scintillation_index_of_known_field():
    """σ_I² of I = 1 + a cos(2πx/p) over whole periods is a²/2 (definition,
    Andrews & Phillips eq. 8.1); with a reference equal to I it is 0."""
    x = np.arange(256) / 256.0
    i = np.tile(1.0 + 0.3 * np.cos(2 * np.pi * 8 * x), (4, 1))
    core = np.ones_like(i, bool)
    assert U.scintillation_index(i, core) == pytest.approx(0.045, rel=1e-12)
    assert abs(U.scintillation_index(i, core, reference=i)) < 1e-15


def _gaussian_field(n=128, dx=4e-3, w0=0.05):
    return gaussian(Grid((n, n), dx), LAM, w0=w0)


def test_zero_turbulence_reproduces_vacuum():
    """Zero OPD screens give the vacuum run of the same plan (to rounding), and the split steps
    equal one angular-spectrum step over the same distance (transfer functions
    multiply; Goodman eq. 3-74) up to what the absorbers take: the angular-spectrum
    step is unitary, so ||split − one||₂ <= Σ_planes ||U_j (1 − A)||₂ (triangle
    inequality), evaluated on the vacuum field at each plane."""
    from waveoptics.plan import absorbing_boundary

    f = _gaussian_field()
    zs = [30.0, 200.0, 500.0]
    plan = U.uplink_plan(f, zs[:2], zs[2])
    zeros = [np.zeros(g.shape) for g in plan.screen_grids[:-1]]
    a = U.propagate_uplink(plan, f, zeros).field.data
    b = U.propagate_uplink(plan, f, [z.copy() for z in zeros]).field.data
    one = angular_spectrum(f, 500.0).data
    absorb = 1.0 - absorbing_boundary(f.grid)
    bound = sum(np.linalg.norm(angular_spectrum(f, z).data * absorb) for z in zs)
    assert np.max(np.abs(a - b)) < 1e-13 * np.max(np.abs(a))  # FFTW may pick another algorithm
    assert 0 < np.linalg.norm(a - one) <= 1.01 * bound
    assert bound < 1e-6 * np.linalg.norm(one)


def test_weak_profile_tends_to_vacuum():
    """A layer 1e-12 times weaker than the test layer: scintillation and field change
    vanish (σ_I² ∝ Cn², Rytov), the peak ratio is 1."""
    f = _gaussian_field()
    prof = cn2.layered([50.0, 300.0], [1e-24, 1e-24], [0.0, 0.0])
    res = U.uplink(f, prof, rng=np.random.default_rng(7), top=1000.0)
    assert res.scintillation_index < 1e-9
    assert abs(res.peak_ratio - 1.0) < 1e-6
    i, i0 = res.field.intensity, res.vacuum.field.intensity  # (a Kolmogorov piston may remain)
    assert np.max(np.abs(i - i0)) < 1e-6 * np.max(i0)


def test_absorbed_fraction_small_when_beam_fits_and_large_when_not():
    """Energy accounting. Vacuum, w0 = 0.05 m (z_R = 7.9 km, no spread over 400 m): each
    absorber A = exp(−(r/W)^16) takes ∫I(1 − A²) ≈ 2 E[(r/W)^16] = 2·8!·(w0²/2W²)^8 of the
    power (r² exponential with mean w0²/2), two planes: to 2 % (next order). With the
    screen a beam of w0 = 1/10 of the width still loses < 1e-6; w0 = 1/3 of the width
    loses > 1 %; always power_out = power_in (1 − lost_fraction)."""
    prof = cn2.layered([100.0], [cn2.cn2_from_r0(0.2, LAM)], [0.0])
    small = U.uplink(_gaussian_field(w0=0.05), prof, rng=np.random.default_rng(1), top=400.0)
    with pytest.warns(UserWarning, match="clips"):
        big = U.uplink(_gaussian_field(w0=0.17), prof, rng=np.random.default_rng(2), top=400.0)
    W = 0.47 * 0.512
    assert small.vacuum.absorbed_fraction == pytest.approx(2 * 2 * 40320 * (0.05**2 / (2 * W * W)) ** 8, rel=0.02)
    assert small.propagation.absorbed_fraction < 1e-6
    assert big.propagation.absorbed_fraction > 0.01
    for r in (small, big):
        p = r.propagation
        assert p.power_out == pytest.approx(p.power_in * (1 - p.lost_fraction), rel=1e-12)
        assert r.layers[0].lost_fraction <= p.lost_fraction + 1e-15


def test_opd_screens_give_phase_scaling_with_wavelength():
    """Stored OPD is wavelength independent: phase(λ1)/phase(λ2) = λ2/λ1 exactly
    (φ = 2π OPD/λ, PHYSICS.md §6), and a run at λ2 with the stored OPD reports layer
    phase rms scaled by λ1/λ2 and the same OPD rms."""
    f1 = _gaussian_field()
    prof = cn2.layered([60.0, 250.0], [cn2.cn2_from_r0(0.3, LAM)] * 2, [0.0, 0.0])
    r1 = U.uplink(f1, prof, rng=np.random.default_rng(3), top=500.0)
    lam2 = 1.55e-6
    p1, p2 = U.phase_screens_at(r1.opd, LAM), U.phase_screens_at(r1.opd, lam2)
    for a, b in zip(p1, p2):
        nz = a != 0
        assert np.allclose(a[nz] / b[nz], lam2 / LAM, rtol=4e-16, atol=0)
    f2 = gaussian(f1.grid, lam2, w0=0.05)
    r2 = U.uplink(f2, prof, rng=np.random.default_rng(99), top=500.0, opd=r1.opd)
    for l1, l2 in zip(r1.layers, r2.layers):
        assert l2.opd_rms == l1.opd_rms
        assert l2.phase_rms == pytest.approx(l1.phase_rms * LAM / lam2, rel=1e-14)


def test_layer_fried_parameters_combine_to_profile_r0():
    """Σ r0_i^(−5/3) = r0^(−5/3) (r0 ∝ (∫Cn²)^(−3/5), Fried 1966) for HV5/7 reduced to
    5 layers at 30° zenith; slant distances are h sec ζ."""
    prof = cn2.equivalent_layers(cn2.hv57(), 5)
    r0s = U.layer_fried_parameters(prof, 1.064e-6, "30 deg")
    total = cn2.fried_parameter(prof, 1.064e-6, math.radians(30))
    assert np.sum(r0s ** (-5 / 3)) ** (-3 / 5) == pytest.approx(total, rel=1e-12)
    assert np.allclose(U.layer_distances(prof, "30 deg"), prof.heights / math.cos(math.pi / 6), rtol=1e-14)


def test_uplink_rejects_layers_above_top_and_at_the_ground():
    prof = cn2.layered([100.0, 5000.0], [1e-13, 1e-13], [0.0, 0.0])
    with pytest.raises(ValueError, match="top"):
        U.uplink(_gaussian_field(), prof, rng=np.random.default_rng(0), top=1000.0)
    ground = cn2.layered([0.0, 100.0], [1e-13, 1e-13], [0.0, 0.0])
    with pytest.raises(ValueError, match="ground layer"):
        U.uplink(_gaussian_field(), ground, rng=np.random.default_rng(0), top=1000.0)


def test_uplink_reduces_profile_to_equivalent_layers():
    """layers=n gives n screens whose r0 combine to the profile's r0 (equivalent layers keep
    ∫Cn², Fried 1966)."""
    f = gaussian(Grid((128, 128), 0.01), 1.064e-6, w0=0.1)
    res = U.uplink(f, cn2.hv57(), rng=np.random.default_rng(4), top=20e3, layers=3)
    assert len(res.layers) == 3 and len(res.plan.screen_grids) == 4
    r0 = np.sum(np.array([l.r0 for l in res.layers]) ** (-5 / 3)) ** (-3 / 5)
    assert r0 == pytest.approx(cn2.fried_parameter(cn2.hv57(), 1.064e-6), rel=1e-9)


# ----------------------------------------------------------------- segmented aperture
def _small_array(rings, n=96, sail=0.006):
    return U.focused_segments(aperture_diameter=1.0 + 2.0 * rings, segment_size=1.0, wavelength=LAM,
                              z=1e4, sail_diameter=sail, n=n, n_out=64, rings=rings)


def test_piston_strehl_matches_independent_segment_limit():
    """Independent Gaussian segment pistons of phase variance σ² = 0.5: the mean on-axis
    Strehl is e^(−σ²) + (1 − e^(−σ²)) Σa_j²/(Σa_j)² → e^(−σ²) + (1 − e^(−σ²))/K
    (Troy & Chanan 2003). 300 seeded draws, K = 19; tolerance 3 standard errors; the
    sampled segment areas equal 1/K to 1e-3."""
    fs = _small_array(2)
    K = fs.aperture.n_segments
    ids, t = fs.aperture.segment_ids, fs.aperture.transmission
    a = np.array([t[ids == j].sum() for j in range(K)])
    assert np.sum(a * a) / np.sum(a) ** 2 == pytest.approx(1.0 / K, rel=1e-3)
    _, on0 = fs.efficiency()
    rng = np.random.default_rng(19)
    sigma_opd = math.sqrt(0.5) * LAM / (2 * math.pi)
    s = np.array([fs.efficiency(piston=rng.normal(0, sigma_opd, K))[1] / on0 for _ in range(300)])
    expect = U.piston_strehl_expectation(0.5, a)
    assert abs(s.mean() - expect) < 3 * s.std(ddof=1) / math.sqrt(len(s))
    assert abs(expect - (math.exp(-0.5) + (1 - math.exp(-0.5)) / K)) < 1e-3


def test_sail_power_with_correlated_pistons_matches_structure_function():
    """Turbulent pistons from the lattice model (atmosphere.segments.segment_draws) fed to
    the aperture's phase(): mean power in the sail equals Σ_jl e^(−D_jl/2) ∫U_j U_l*
    with D_jl from the independent quadrature piston_structure_function (Gaussian
    characteristic function; Troy & Chanan 2003). K = 7, r0 = 2.5 segment widths,
    300 draws; tolerance 3 standard errors."""
    fs = _small_array(1)
    r0 = 2.5
    D = U.piston_structure_matrix(fs.aperture.centers, 1.0, r0)
    assert 0.3 < D[0, 1] < 3.0  # neighbours partly coherent: a test of the statistics
    expect = U.correlated_piston_expectation(fs.segment_fields(), D, fs.mask, fs.plan.output_grid.dx)
    X = segments.segment_draws(fs.aperture.centers, 1.0, r0, math.inf, np.random.default_rng(11),
                               wavelength=LAM, count=300)
    eta = np.array([fs.efficiency(piston=x[:, 0])[0] for x in X])
    assert abs(eta.mean() - expect) < 3 * eta.std(ddof=1) / math.sqrt(len(eta))
    assert expect < 0.9 * fs.efficiency()[0]  # the turbulence costs something


def test_atmospheric_eta_a_with_piston_noise_matches_expectation():
    """AO leaving white piston noise (rms λ/8 OPD) on every segment, no tilt noise: the
    lattice ratio <η_atm>/η_vac equals the exact expectation for independent pistons
    (σ² = (2π/8)² off-diagonal D = 2σ²), within 3 standard errors over 40 draws;
    η_a = ratio × intra-segment Strehl exp(−Δ3 (d/r0)^(5/3)) (Noll 1976)."""
    r0 = 0.5
    res = U.atmospheric_eta_a(aperture_diameter=5.0, segment_size=1.0, r0=r0, wavelength=LAM, z=1e4,
                              sail_diameter=0.006, rng=np.random.default_rng(5), draws=40,
                              piston_noise=LAM / 8, n=96, n_out=64)
    fs = U.focused_segments(aperture_diameter=5.0, segment_size=1.0, wavelength=LAM, z=1e4,
                            sail_diameter=0.006, n=96, n_out=64)
    K = fs.aperture.n_segments
    var = (2 * math.pi / 8) ** 2
    D = 2 * var * (1 - np.eye(K))
    expect = U.correlated_piston_expectation(fs.segment_fields(), D, fs.mask, fs.plan.output_grid.dx)
    assert res.eta_vacuum == pytest.approx(fs.efficiency()[0], rel=1e-12)
    assert abs(res.lattice_ratio - expect / res.eta_vacuum) < 3 * res.lattice_ratio_error
    assert res.intra_strehl == pytest.approx(segments.intrasegment_strehl(1.0, r0, 3), rel=1e-12)
    assert res.eta_a == pytest.approx(res.lattice_ratio * res.intra_strehl, rel=1e-12)
    assert res.segment_variance == pytest.approx(var, rel=0.3)  # sample variance of 19 x 40 draws


def test_atmospheric_eta_a_rejects_single_draw():
    with pytest.raises(ValueError, match="draws"):
        U.atmospheric_eta_a(aperture_diameter=5.0, segment_size=1.0, r0=0.5, wavelength=LAM, z=1e4,
                            sail_diameter=0.006, rng=np.random.default_rng(5), draws=1)


def test_focused_beam_reaches_gaussian_focus_at_the_sail():
    """A Gaussian (w0 = 5 cm) focused at 2 km through a negligible layer: the split steps
    rescale the grid (M = 1 − z/f, Fresnel scaling theorem) and the vacuum planner goes on
    to the sail; the peak there is 2P/(π w_f²), w_f = λf/(π w0) (focal plane = Fourier
    plane, Goodman §5.2; Siegman ch. 17), to 1e-3; with turbulence 1e-12 weaker than
    the tests above, the sail peak ratio is 1."""
    f = gaussian(Grid((128, 128), 4e-3), LAM, w0=0.05, focus=2000.0)
    prof = cn2.layered([100.0], [1e-24], [0.0])
    res = U.uplink(f, prof, rng=np.random.default_rng(8), top=500.0, z_sail=2000.0, sail_window=0.1, sail_n=128)
    assert res.plan.screen_grids[-1].dx == pytest.approx(4e-3 * 0.75, rel=1e-12)
    w_f = LAM * 2000.0 / (math.pi * 0.05)
    peak = res.sail_vacuum.intensity.max()
    assert peak == pytest.approx(2 * f.power / (math.pi * w_f**2), rel=1e-3)
    assert res.sail_peak_ratio == pytest.approx(1.0, abs=1e-6)
