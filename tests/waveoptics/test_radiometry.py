"""Return-light radiometry: Doppler against astropy, photon and energy bookkeeping,
Planck integrals against independent quadrature and astropy, and the wave-optics
return in its far-field (Airy of the sail) and near-field (imaging) limits, with the
reciprocity of the planned propagators."""

import math

import astropy.constants as const
import astropy.units as u
import numpy as np
import pytest
from scipy import integrate, special

from waveoptics import Field, Grid, ParameterError, execute, plan_for_field
from waveoptics import radiometry as rad
from waveoptics.apertures import circular

H, C, K = const.h.si.value, const.c.si.value, const.k_B.si.value
LAM0 = 1.06e-6
BETAS = np.array([0.0, 1e-6, 4.7e-4, 0.02, 0.14, 0.5, 0.9])


def test_return_wavelength_matches_astropy_doppler_composed_twice():
    """Reception by the receding sail, then re-emission by it (astropy
    doppler_relativistic: λ_obs = λ_rest √((1+β)/(1−β)) for a receding pair)."""
    v = BETAS * const.c
    lam_s = v.to(u.m, equivalencies=u.doppler_relativistic(LAM0 * u.m)).value
    lam_r = np.array([(vi).to_value(u.m, equivalencies=u.doppler_relativistic(ls * u.m))
                      for vi, ls in zip(v, lam_s)])
    np.testing.assert_allclose(rad.sail_wavelength(LAM0, BETAS), lam_s, rtol=1e-13)
    np.testing.assert_allclose(rad.return_wavelength(LAM0, BETAS), lam_r, rtol=1e-13)
    np.testing.assert_allclose(rad.return_shift(LAM0, BETAS), lam_r - LAM0, rtol=1e-9, atol=1e-22)


def test_beta_for_shift_inverts_return_shift_and_crossing_time_interpolates():
    """β* = Δ/(2λ0+Δ) gives Δλ = Δ; the crossing of a straight line is exact."""
    b = rad.beta_for_shift(LAM0, 1e-9)
    assert rad.return_shift(LAM0, b) == pytest.approx(1e-9, rel=1e-13)
    t = np.linspace(0, 10, 11)
    assert rad.crossing_time(t, 2 * t, 7.0) == pytest.approx(3.5, rel=1e-14)
    assert rad.crossing_time(t, 2 * t, 100.0) is None
    with pytest.raises(ParameterError, match="beta"):
        rad.doppler_factor(1.0)


def test_photon_rate_times_photon_energy_is_return_power():
    """Bookkeeping closes: Ṅ_return hc/λ_r = P_return (module notes)."""
    p_b = np.full(BETAS.shape, 3.5e10)
    rate = rad.return_photon_rate(p_b, LAM0, BETAS, reflectivity=0.999, collected_fraction=0.3)
    power = rad.return_power(p_b, BETAS, reflectivity=0.999, collected_fraction=0.3)
    np.testing.assert_allclose(rate * H * C / rad.return_wavelength(LAM0, BETAS), power, rtol=1e-14)
    # and the rate is R Ṅ0 (1-β)/(1+β) f with Ṅ0 = P_b λ0/hc
    np.testing.assert_allclose(rate, 0.999 * p_b * LAM0 / (H * C) * (1 - BETAS) / (1 + BETAS) * 0.3, rtol=1e-14)


@pytest.mark.parametrize("r, a", [(0.999, 0.001), (0.9, 0.05), (0.0, 0.2)])
def test_sail_frame_photons_and_energy_are_conserved(r, a):
    """Sail frame: reflected + absorbed + transmitted = incident (T = 1 − R − A), for
    photon rates and powers; P'_s = P_b (1−β)/(1+β) (seed eq. 9); rate × E_s = power."""
    s = rad.sail_frame_budget(np.full(BETAS.shape, 2e10), LAM0, BETAS, reflectivity=r, absorptivity=a)
    np.testing.assert_allclose(s.reflected_rate + s.absorbed_rate + s.transmitted_rate, s.incident_rate, rtol=1e-14)
    np.testing.assert_allclose(s.reflected_power + s.absorbed_power + s.transmitted_power, s.incident_power,
                               rtol=1e-14)
    np.testing.assert_allclose(s.transmitted_rate, (1 - r - a) * s.incident_rate, rtol=1e-12, atol=1e-30)
    np.testing.assert_allclose(s.incident_power, 2e10 * (1 - BETAS) / (1 + BETAS), rtol=1e-14)
    np.testing.assert_allclose(s.incident_rate * s.photon_energy, s.incident_power, rtol=1e-14)
    with pytest.raises(ParameterError, match="R \\+ A"):
        rad.sail_frame_budget(1.0, LAM0, 0.1, reflectivity=0.9, absorptivity=0.2)


def test_lab_energy_balance_of_a_perfect_mirror_is_the_work_rate():
    """Lab frame, R = 1: intercepted power P_b(1−β) minus the power the mirror emits
    back, R Ṅ0(1−β) hc/λ_r = P_return (1+β), equals F v with the seed's force
    F = 2 P'_s / c (eq. 10), P'_s = P_b (1−β)/(1+β). Tests the photon-energy factor of
    return_power against momentum conservation (Einstein 1905 §8)."""
    b = BETAS[1:]
    p_b = 1e9
    emitted = rad.return_power(p_b, b, reflectivity=1.0) * (1 + b)
    work = 2 * p_b * (1 - b) / (1 + b) / C * b * C
    # the difference of two ~P_b numbers: rounding ~ a few ulp of P_b
    np.testing.assert_allclose(p_b * (1 - b) - emitted, work, rtol=1e-12, atol=8 * np.finfo(float).eps * p_b)


def test_planck_radiance_matches_astropy_blackbody():
    """B_λ against astropy.modeling BlackBody (independent implementation)."""
    from astropy.modeling.models import BlackBody

    lam = np.array([0.5e-6, 1.06e-6, 10e-6, 100e-6])
    for t in (100.0, 300.0, 5772.0):
        ref = BlackBody(temperature=t * u.K)(lam * u.m).to_value(u.W / u.m**2 / u.sr / u.m,
                                                                   equivalencies=u.spectral_density(lam * u.m))
        np.testing.assert_allclose(rad.planck_radiance(lam, t), ref, rtol=1e-10)


@pytest.mark.parametrize("t, band", [(100.0, (1.0e-6, 1.5e-6)), (300.0, (5e-6, 30e-6)), (5772.0, (0.3e-6, 2e-6))])
def test_band_photon_radiance_matches_quadrature(t, band):
    """The exponential series of ∫ N_λ dλ against adaptive quadrature (relative
    tolerance 1e-11 requested from quad)."""
    ref = integrate.quad(lambda x: rad.planck_photon_radiance(x, t), *band, epsabs=0, epsrel=1e-12,
                         limit=200)[0]
    assert rad.band_photon_radiance(*band, t) == pytest.approx(ref, rel=1e-9)


def test_whole_spectrum_photon_radiance_is_zeta3_law():
    """∫ N_λ dλ over all λ = 4ζ(3)(kT)³/(h³c²) (Rybicki & Lightman §1.5); the band
    stops at x = 0.02 where the Rayleigh–Jeans remainder ∫_0^x t²/(e^t−1) = x²/2 − x³/6 + x⁴/48
    + O(x⁶) (series of t/(e^t−1) in Bernoulli numbers)."""
    t = 100.0
    x_long = 0.02
    lam_long = H * C / (x_long * K * t)
    got = rad.band_photon_radiance(1e-9, lam_long, t)
    remainder = 2 * (K * t) ** 3 / (H**3 * C**2) * (x_long**2 / 2 - x_long**3 / 6 + x_long**4 / 48)
    assert got + remainder == pytest.approx(4 * special.zeta(3) * (K * t) ** 3 / (H**3 * C**2), rel=1e-9)


def test_thermal_photon_rate_scales_as_doppler_factor_cubed_over_all_wavelengths():
    """Bolometric photon flux of a receding thermal source ∝ δ³, δ = 1/D (Rybicki &
    Lightman §4.9); with (nearly) the whole spectrum inside the band the band edges drop
    out: the band ends at x = hc/λkT = 0.03, missing x²/(4ζ(3)) ≈ 2e-4 of the photons."""
    kw = dict(wavelength_min=1e-8, wavelength_max=H * C / (0.03 * K * 100.0), temperature=100.0, sail_diameter=2.0,
              collecting_area=1e7, emissivity=0.5)
    n0 = rad.thermal_photon_rate(0.0, 1e9, **kw)
    ref0 = 0.5 * math.pi * 1.0 * 1e7 / 1e18 * rad.band_photon_radiance(1e-8, kw["wavelength_max"], 100.0)
    assert n0 == pytest.approx(ref0, rel=1e-14)
    for b in (0.02, 0.14):
        d = rad.doppler_factor(b)
        # the band in the sail frame is [λ1/D, λ2/D]: the missing tail changes by < 2e-4
        assert rad.thermal_photon_rate(b, 1e9, **kw) / n0 == pytest.approx(d**-3, rel=4e-4)


def test_filter_passes_in_band_and_rejects_by_optical_density():
    """Top hat centred on λ_r: T = 1 inside |λ − λ_r| <= w/2, 10^−OD outside."""
    f = rad.TopHatFilter(1e-9, optical_density=6)
    lam_r = np.array([LAM0 + 0.4e-9, LAM0 + 0.6e-9])
    leak = rad.leak_photon_rate(3.5e10, LAM0, lam_r, filter=f, backscatter_fraction=1e-6)
    base = 1e-6 * 3.5e10 * LAM0 / (H * C)
    np.testing.assert_allclose(leak, [base, base * 1e-6], rtol=1e-14)


def test_point_ahead_at_the_equator_is_twice_rotation_speed_over_c():
    """Ω_E R_E = 465.10 m/s at the equator; point-ahead 2v/c = 3.103 µrad."""
    v = rad.earth_rotation_velocity(0.0, math.pi / 2)
    assert v == pytest.approx(465.10, abs=0.01)
    assert rad.point_ahead_angle(v) == pytest.approx(2 * 465.10 / C, rel=1e-4)
    assert rad.earth_rotation_velocity(math.radians(60), math.pi / 2) == pytest.approx(v / 2, rel=1e-12)


def test_surface_figure_has_the_requested_rms_and_correlation():
    """Ensemble variance σ² exactly; sample rms within 5 standard errors
    (≈ N_cells^-1/2 relative, N_cells = (L/ℓ)² independent cells); the sample
    autocorrelation at lag ℓ is e^-1 of the variance within the same error."""
    g = Grid(256, 0.01)
    rng = np.random.default_rng(11)
    h = rad.surface_figure(g, 50e-9, 0.05, rng)
    n_cells = (2.56 / 0.05) ** 2
    assert np.std(h) == pytest.approx(50e-9, rel=5 / math.sqrt(n_cells))
    lag = 5  # 5 pixels = ℓ
    corr = np.mean(h * np.roll(h, lag, axis=1)) / np.mean(h * h)
    assert corr == pytest.approx(math.exp(-1), abs=5 / math.sqrt(n_cells))


def test_lambertian_map_integrates_to_the_closed_form_fraction():
    """Σ E dA over a disk of radius a equals a²/(a²+z²) (Lambertian) and
    1 − exp(−a²/2σ²z²) (Gaussian lobe); pixel quadrature error ~ (dx/a)... area-weighted
    edge pixels make it O(dx²) relative: 1e-4 at 256 pixels."""
    g = Grid(256, 20.0)
    mask = circular(g, 4000.0)
    for sail, z in ((rad.SailModel(2.0, diffuse_fraction=0.1), 5e3),
                    (rad.SailModel(2.0, diffuse_fraction=0.1, diffuse="gaussian", diffuse_width=1e-7), 1e10)):
        got = float(np.sum(rad.diffuse_irradiance(g, z, sail) * mask)) * g.dx**2
        assert got == pytest.approx(rad.diffuse_collected_fraction(2000.0, z, sail), rel=2e-3)


# ------------------------------------------------------------------------- wave optics
def _uniform_sail_field(z, n_sail=64, ds=2.0):
    window = ds * (1 + 4.0 / n_sail)
    g = Grid(n_sail, window / n_sail)
    return Field(np.ones(g.shape, complex), g, LAM0, 1.0 / z)


def test_return_of_a_uniformly_lit_sail_is_the_airy_pattern_of_the_sail():
    """A uniformly lit D_s disk (reflected at β = 0) gives at distance z the Airy
    irradiance I0 [2J1(v)/v]², v = π D_s ρ/(λz), I0 = P A_s/(λz)² (Goodman eq. 4-26).
    The pixelised (area-weighted) disk departs from the ideal one by edge-pixel terms of
    relative order (dx/D_s)² = 6e-5 of I0 (dx = 1.6 cm)."""
    z = 2e9
    sail = rad.SailModel(2.0, reflectivity=1.0, absorptivity=0.0)
    refl = rad.reflected_field(_uniform_sail_field(z, 128), 0.0, sail)
    plan = plan_for_field(refl, z, window=8000.0, window_dx=8000.0 / 128)
    out = execute(plan, refl).field
    rho = out.grid.radius()
    v = np.pi * 2.0 * rho / (LAM0 * z)
    area = float(np.sum(circular(refl.grid, 2.0))) * refl.grid.dx**2
    i0 = area * area / (LAM0 * z) ** 2  # |∫U dA|² / (λz)² with |U| = 1 on the disk
    airy = i0 * np.where(v > 0, 2 * special.j1(v) / np.where(v > 0, v, 1), 1.0) ** 2
    assert np.max(np.abs(out.intensity - airy)) < 1e-4 * i0


@pytest.mark.parametrize("z", [2e11, 2e12])
def test_far_field_collected_fraction_matches_airy_encircled_energy(z):
    """Late in the launch (spot ≫ sail) the focused beam lights the sail uniformly
    (taper (πD_bD_s/2λz)²/8 < 5e-4 here, entering the fraction at second order) and the
    collected fraction is Rayleigh's 1 − J0² − J1² at v = π D_s a/(λ_r z); for a small
    projector (v ≪ 1) → A_s A_b/(λ_r z)² (1 − v²/8)."""
    beta = 0.14
    sail = rad.SailModel(2.0)
    res = rad.return_light(z, beta, wavelength=LAM0, aperture_diameter=4000.0, sail=sail, n=96, n_sail=48)
    lam_r = rad.return_wavelength(LAM0, beta)
    v = np.pi * 2.0 * 2000.0 / (lam_r * z)
    assert res.collected_fraction == pytest.approx(rad.airy_encircled(v), rel=1e-5)
    small = (np.pi * 1.0**2) * (np.pi * 2000.0**2) / (lam_r * z) ** 2
    assert res.collected_fraction == pytest.approx(small, rel=v**2 / 8 + 1e-5)


def test_near_field_collected_fraction_lies_between_reciprocity_bound_and_one():
    """Early (Airy spot 0.12 m ≪ 2 m sail) the flat sail images the focused beam back
    onto the aperture: the collected fraction f_c of the reflected power satisfies
    |∫_sail U_s² dA|² / (η P) <= f_c <= 1 (reciprocity of the Fresnel kernel +
    Cauchy–Schwarz with the aperture field as test function), and both ends → 1 as
    the sail grows: so f_c → 1 and the round trip → R η (the fraction on the sail)."""
    z = 1.9e8
    for ds in (2.0, 6.0):
        sail = rad.SailModel(ds, reflectivity=1.0, absorptivity=0.0)
        src, inc, _ = rad.sail_plane_field(z, wavelength=LAM0, aperture_diameter=4000.0, sail_diameter=ds,
                                           n=128, n_sail=96 if ds == 2.0 else 288)
        res = rad.return_light(z, 0.0, wavelength=LAM0, aperture_diameter=4000.0, sail=sail, n=128,
                               n_sail=96 if ds == 2.0 else 288)
        mask = circular(inc.grid, ds)
        phys = inc.data * np.exp(0.5j * inc.k * inc.curvature * inc.grid.r2())
        eta = float(np.sum(mask * np.abs(phys) ** 2)) * inc.grid.dx**2
        bound = abs(np.sum(mask * phys**2) * inc.grid.dx**2) ** 2 / eta  # source nominal power 1 W
        assert bound <= res.collected_fraction <= 1.0 + 1e-9
        assert res.incident_power == pytest.approx(eta, rel=1e-12)
        assert 1 - bound < 2.5 * (1 - eta)  # the bound itself closes as the spill-over η → 1
    assert bound > 0.99


def test_forward_and_return_propagation_are_reciprocal_at_equal_wavelength():
    """∫ B (P_z A) dA_sail = ∫ A (P_z B) dA_projector (unconjugated: the Fresnel kernel
    is symmetric, Lorentz reciprocity) with the planner's propagators in both
    directions; the spheres of the reference curvatures are multiplied analytically.
    Both sides are the same discrete double sum: agreement to rounding."""
    z = 1.9e8
    src, inc, _ = rad.sail_plane_field(z, wavelength=LAM0, aperture_diameter=4000.0, sail_diameter=2.0,
                                       n=96, n_sail=64)
    g_s = inc.grid
    x, y = g_s.coords()
    b = Field(circular(g_s, 2.0) * np.exp(1j * (40 * x + 15 * y**2)), g_s, LAM0, 0.0)
    forward = np.sum(b.data * inc.data * np.exp(0.5j * inc.k * (inc.curvature + b.curvature) * g_s.r2())) * g_s.dx**2
    g_p = src.grid
    plan = plan_for_field(b, z, window=g_p.n * g_p.dx, window_dx=g_p.dx)
    back = execute(plan, b).field
    assert back.grid == g_p
    c_sum = src.curvature + back.curvature  # −1/z + 1/z = 0: the product of spheres is sampled
    reverse = np.sum(src.data * back.data * np.exp(0.5j * src.k * c_sum * g_p.r2())) * g_p.dx**2
    assert abs(forward - reverse) <= 1e-9 * abs(forward)
    coupling = [abs(v) ** 2 / (src.power * b.power) for v in (forward, reverse)]
    assert coupling[0] == pytest.approx(coupling[1], rel=1e-9)


def test_receding_mirror_magnifies_the_returned_image_by_doppler_squared():
    """Reflection keeps the transverse wave vector, so angles grow by D² = (1+β)/(1−β)
    and the aperture's image at the projector is magnified by D²: the rms radius of
    the returned irradiance (inside 1.5 image radii, cutting the far tails) scales by D²
    against β = 0 within the blur of the sail edge (λz/D_s ≈ 100 m on 2 km: few %)."""
    z = 1.9e8
    sail = rad.SailModel(2.0, reflectivity=1.0, absorptivity=0.0)

    def rms(beta):
        res = rad.return_light(z, beta, wavelength=LAM0, aperture_diameter=4000.0, sail=sail, n=128, n_sail=96)
        i = res.irradiance.intensity
        r2 = res.irradiance.grid.r2()
        keep = r2 < (1.5 * 2000.0 * rad.doppler_factor(beta) ** 2) ** 2
        return math.sqrt(np.sum(i * r2 * keep) / np.sum(i * keep))

    d2 = rad.doppler_factor(0.05) ** 2
    assert rms(0.05) / rms(0.0) == pytest.approx(d2, rel=0.02)


def test_segments_partition_the_collected_power_and_share_a_uniform_return():
    """Per-segment fractions sum to the whole-aperture fraction (the segment ids
    partition the glass); in the far field the return is uniform over the projector to
    v²/4 (Airy curvature, v = π D_s a/(λ_r z) = 0.12 here) so each full segment collects
    in proportion to its area: spread within 2 v²/4 = 0.7 % plus the assignment of
    pixels shared by two segments to one of them (segment_ids): ~1 pixel per 13-pixel
    edge, up to ~8 %; bound 12 %."""
    sail = rad.SailModel(2.0)
    res = rad.return_light(1e11, 0.14, wavelength=LAM0, aperture_diameter=4000.0, sail=sail, n=128, n_sail=48,
                           segment_size=500.0)
    seg = res.segment_fractions
    assert seg.sum() == pytest.approx(res.collected_fraction, rel=1e-12)
    full = seg[:7]  # centre and first ring lie well inside the window and the aperture
    assert np.ptp(full) / full.mean() < 0.12


def test_subaperture_fraction_matches_on_axis_irradiance_times_area():
    """Far field, small projector: the return irradiance per W reflected is
    A_s/(λ_r z)² (Airy peak) across the aperture to v²/4 = 3e-3; a sub-aperture of side
    d collects A_s d²/(λ_r z)² — by box integration (d = 200 m >= 2 pixels) and by
    pixel-centre sampling (d = 10 cm)."""
    z, beta = 2e11, 0.1
    lam_r = rad.return_wavelength(LAM0, beta)
    ref_per_m2 = np.pi * 1.0**2 / (lam_r * z) ** 2
    v = np.pi * 2.0 * 2000.0 / (lam_r * z)
    for d in (200.0, 0.1):
        res = rad.return_light(z, beta, wavelength=LAM0, aperture_diameter=4000.0, sail=rad.SailModel(2.0),
                               n=96, n_sail=48, subaperture_size=d)
        assert res.subaperture["mean"] == pytest.approx(ref_per_m2 * d * d, rel=v**2 / 4 + 1e-4)
        assert res.subaperture["count"] > 0


def test_diffuse_part_adds_lambertian_fraction_to_the_scaled_specular_return():
    """With a fraction f_d of R diffuse (Lambertian), f_c = (1 − f_d) f_spec + f_d a²/(a²+z²)
    (McCluney §2): the specular part scales exactly; the diffuse map's pixel sum meets
    the closed form to the aperture's area-weighted sampling (1e-6: the map is flat
    over the aperture)."""
    z = 1.9e8
    kw = dict(wavelength=LAM0, aperture_diameter=4000.0, n=96, n_sail=64)
    clean = rad.return_light(z, 0.0, sail=rad.SailModel(2.0), **kw)
    mixed = rad.return_light(z, 0.0, sail=rad.SailModel(2.0, diffuse_fraction=0.3), **kw)
    assert mixed.specular_fraction == pytest.approx(0.7 * clean.collected_fraction, rel=1e-12)
    lam = 0.3 * 2000.0**2 / (2000.0**2 + z**2)
    assert mixed.diffuse_fraction == pytest.approx(lam, rel=1e-6)


def test_figure_error_reduces_the_far_field_return_by_the_strehl_factor():
    """A random figure error of phase rms σ = 2 k_s h (reflection doubles the height)
    and correlation ℓ ≪ D_s scales the on-axis far-field return by e^{−σ²} (coherent
    part) plus the halo σ² π ℓ²/A_s (first order), Goodman *Statistical Optics* §8.
    Two-sided against the standard error of the mean over 8 independent streams."""
    z, beta = 2e12, 0.0
    sigma_phi, ell = 0.5, 0.04
    h = sigma_phi / (2 * 2 * np.pi / LAM0)
    kw = dict(wavelength=LAM0, aperture_diameter=4000.0, n=48, n_sail=192)
    clean = rad.return_light(z, beta, sail=rad.SailModel(2.0), **kw).collected_fraction
    rough = rad.SailModel(2.0, figure_rms=h, figure_correlation=ell)
    streams = np.random.SeedSequence(606).spawn(8)
    ratios = np.array([rad.return_light(z, beta, sail=rough, rng=np.random.default_rng(s), **kw).collected_fraction
                       for s in streams]) / clean
    expected = np.exp(-sigma_phi**2) + sigma_phi**2 * np.pi * ell**2 / (np.pi * 1.0**2)
    sem = ratios.std(ddof=1) / np.sqrt(ratios.size)
    assert abs(ratios.mean() - expected) < 4 * sem + 0.002  # + neglected O(σ⁴ ℓ²/A_s) halo terms
    assert sem < 0.03
