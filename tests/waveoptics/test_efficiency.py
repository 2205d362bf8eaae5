"""Tests for waveoptics.efficiency and waveoptics.prolate."""

import dataclasses

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import j0, j1

from waveoptics import ParameterError, SamplingError
from waveoptics.efficiency import (
    EfficiencyTable,
    aperture_transmission,
    efficiency_table,
    focus_schedule,
    sail_irradiance,
    transfer_efficiency,
    transfer_efficiency_2d,
)
from validation.analytic import segmented_eta_reference
from waveoptics.prolate import prolate_concentration, slepian_c

GEOM = dict(wavelength=1060e-9, sail_diameter=2.0, aperture_diameter=4000.0)


def _v(z):
    """Bessel argument at the sail rim, v = k a rho_s / z = pi D_b D_s / (2 lambda z)."""
    return np.pi * GEOM["aperture_diameter"] * GEOM["sail_diameter"] / (2 * GEOM["wavelength"] * z)


@pytest.mark.parametrize("z", [1.9e8, 1e9, 4e9, 3e10])
def test_focused_uniform_eta_is_airy_encircled_energy(z):
    """eta = 1 - J0^2(v) - J1^2(v) (Born & Wolf, Principles of Optics, §8.5.2);
    quadrature converged to rounding, so 1e-10."""
    res = transfer_efficiency(z, **GEOM)
    v = _v(z)
    assert res.eta == pytest.approx(1 - j0(v) ** 2 - j1(v) ** 2, abs=1e-10)
    assert res.eta_error < 1e-10
    assert res.spillover == pytest.approx(1 - res.eta, abs=1e-15)


def test_far_field_limit_is_area_product_over_lambda_z_squared():
    """For v -> 0 a focused uniform aperture puts A_s A_b/(lambda z)^2 on the sail
    (Goodman §4.4: peak irradiance P A_b/(lambda z)^2 times A_s). The relative
    correction is -v^2/8 (Taylor of 1 - J0^2 - J1^2 = v^2/4 - v^4/32 + ...): at v = 0.02
    that is 5e-5, so rel 1e-4."""
    z = _v(1.0) / 0.02
    res = transfer_efficiency(z, **GEOM)
    a_s = np.pi * GEOM["sail_diameter"] ** 2 / 4
    a_b = np.pi * GEOM["aperture_diameter"] ** 2 / 4
    assert res.eta == pytest.approx(a_s * a_b / (GEOM["wavelength"] * z) ** 2, rel=1e-4)


@pytest.mark.parametrize("t,eps", [(0.5, 0.0), (0.89, 0.0), (1.3, 0.25)])
def test_gaussian_aperture_transmission_matches_integrated_profile(t, eps):
    """Power of a Gaussian (1/e^2 radius w = t a) through eps a <= r <= a:
    exp(-2 eps^2/t^2) - exp(-2/t^2) (Siegman, Lasers, §17.1), checked by QUADPACK of
    the irradiance 2/(pi w^2) exp(-2 r^2/w^2) over the annulus (1e-12)."""
    w = t
    ref = quad(lambda r: 4 / w**2 * np.exp(-2 * r * r / w**2) * r, eps, 1.0, epsabs=1e-14)[0]
    assert aperture_transmission("gaussian", t, eps) == pytest.approx(ref, abs=1e-12)
    res = transfer_efficiency(4e9, beam="gaussian", truncation=t, aperture="annular" if eps else "circular",
                              **({"inner_diameter": eps * 4000.0} if eps else {}), **GEOM)
    assert res.aperture_transmission == pytest.approx(ref, abs=1e-12)


def test_prolate_small_c_series_and_c6_remainder():
    """lambda_0(c) = c^2/4 - c^4/32 + O(c^6): first-order perturbation of the kernel
    K_c = c^2/2 - c^4 (u^2 + u'^2)/16 + ... with trial function sqrt 2 (derived in
    waveoptics.prolate). The remainder must scale as c^6: r(c)/r(c/2) = 64 within 5 %."""
    def rem(c):
        return prolate_concentration(c).eigenvalue - (c * c / 4 - c**4 / 32)
    c = 0.4
    assert abs(rem(c)) < 1e-2 * c**6
    assert rem(c) / rem(c / 2) == pytest.approx(64, rel=0.05)


@pytest.mark.parametrize("alpha", [0.3, 0.8, 1.2, 2.0, 3.0])
def test_no_illumination_beats_slepian_bound(alpha):
    """Slepian's lambda_0(c), c = k a rho_s/z, bounds eta for every illumination
    (Slepian, BSTJ 43, 3009 (1964)); uniform, Gaussian and defocused beams stay below
    it (margin 1e-12, the eigenvalue's rounding)."""
    z = np.pi * GEOM["aperture_diameter"] * GEOM["sail_diameter"] / (4 * GEOM["wavelength"] * alpha**2)
    bound = prolate_concentration(slepian_c(z, **GEOM)).eigenvalue
    for kw in ({}, {"beam": "gaussian", "truncation": 0.89}, {"beam": "gaussian", "truncation": 0.5},
               {"focus": 1.1 * z}):
        assert transfer_efficiency(z, **kw, **GEOM).eta <= bound + 1e-12


def test_prolate_eigenfunction_attains_the_bound_through_the_hankel_path():
    """The optimal illumination, propagated by the independent encircled-power
    quadrature (Lommel kernel on Filon nodes), delivers lambda_0 (Slepian 1964).
    Checked via the Rayleigh quotient on a fresh Gauss-Legendre rule of different
    order (interpolated eigenfunction): 1e-6 from the interpolation."""
    from numpy.polynomial.legendre import leggauss
    from waveoptics.hankel import lommel_kernel
    c = 3.0
    pb = prolate_concentration(c)
    x, w = leggauss(37)
    uu, ww = (x + 1) / 2, w / 2
    g = np.interp(uu, pb.u, pb.illumination)
    quot = (ww * uu * g) @ lommel_kernel(uu, c) @ (ww * uu * g) / np.sum(ww * uu * g * g)
    assert quot == pytest.approx(pb.eigenvalue, abs=1e-6)


def test_focus_schedule_limits():
    """Seed §3.2: defocus fills the sail while it is resolved, zero once the sail
    subtends less than the Airy disk (x <= 1); -> fill V/2 for x -> inf."""
    lam, ds, db = GEOM["wavelength"], GEOM["sail_diameter"], GEOM["aperture_diameter"]
    z1 = ds * db / (2 * 3.8317059702075125 / np.pi * lam)  # x = 1
    assert focus_schedule(z1, **GEOM) < 1e-30  # rounding of x at x = 1
    assert focus_schedule(3 * z1, **GEOM) == 0.0
    assert focus_schedule(z1 * (1 - 1e-6), **GEOM) < 1e-12
    z = z1 / 1e3
    assert focus_schedule(z, **GEOM, fill=0.8) == pytest.approx(0.8 * _v(z) / 2, rel=1e-5)


def test_scheduled_beam_fills_the_sail_early_and_focuses_late():
    """With the schedule the peak irradiance at 1.9e8 m is far below the focused
    Airy peak (the beam is spread), and beyond x <= 1 it equals the focused beam."""
    spread = sail_irradiance(1.9e8, focus="schedule", n_radii=41, **GEOM)
    tight = sail_irradiance(1.9e8, focus="sail", n_radii=41, **GEOM)
    assert spread.peak < 0.05 * tight.peak
    far = 2e10
    assert transfer_efficiency(far, focus="schedule", **GEOM).eta == transfer_efficiency(far, **GEOM).eta


def test_sail_irradiance_encircled_curve_ends_at_eta():
    """The encircled-energy curve at the sail rim equals eta, and the profile integrates
    to it (trapezoid on 301 radii: O(h^2) ~ 1e-4 rel)."""
    z = 4e9
    irr = sail_irradiance(z, extent=1.0, **GEOM)
    eta = transfer_efficiency(z, **GEOM).eta
    assert irr.encircled[-1] == pytest.approx(eta, abs=1e-10)
    trap = np.trapezoid(irr.irradiance * 2 * np.pi * irr.radius, irr.radius)
    assert trap == pytest.approx(eta, rel=1e-3)
    assert irr.centroid == (0.0, 0.0)


def test_efficiency_table_interpolates_within_1e_6():
    """Spline in log z vs direct evaluation at 40 random distances (not nodes, not
    midpoints): < 1e-6 (the table's checked midpoint error is < 5e-7)."""
    table = efficiency_table([1.9e8, 3e10], beam="gaussian", truncation=0.89, **GEOM)
    rng = np.random.default_rng(20261213)
    zs = np.exp(rng.uniform(np.log(1.9e8), np.log(3e10), 40))
    direct = [transfer_efficiency(z, beam="gaussian", truncation=0.89, **GEOM).eta for z in zs]
    assert max(abs(table(z) - d) for z, d in zip(zs, direct)) < 1e-6
    assert table.interpolation_error < 5e-7
    assert isinstance(table(1e9), float)


def test_efficiency_table_is_frozen_reports_progress_and_refuses_extrapolation():
    """Frozen dataclass; progress(done, total) ends with done == total; outside the
    range __call__ raises ValueError naming the range."""
    calls = []
    table = efficiency_table([1e9, 1e10], n_nodes=8, progress=lambda d, t: calls.append((d, t)), **GEOM)
    assert isinstance(table, EfficiencyTable)
    assert calls[-1][0] == calls[-1][1] >= 15
    with pytest.raises(dataclasses.FrozenInstanceError):
        table.method = "x"
    with pytest.raises(ValueError, match="outside the table range"):
        table(1e11)
    assert table.parameters["beam"] == "uniform"


@pytest.mark.parametrize("kw,name", [({"sail_diameter": 0.0}, "sail_diameter"),
                                     ({"aperture_diameter": -4.0}, "aperture_diameter"),
                                     ({"beam": "gaussian", "truncation": 0.0}, "truncation"),
                                     ({"beam": "gaussian"}, "truncation"),
                                     ({"aperture": "annular"}, "inner_diameter")])
def test_bad_inputs_raise_naming_the_parameter(kw, name):
    """Non-physical inputs raise ParameterError naming the parameter."""
    args = dict(GEOM, **kw)
    with pytest.raises(ParameterError, match=name):
        transfer_efficiency(4e9, **args)


# ----------------------------------------------------------------------------- 2-D path
@pytest.mark.parametrize("kw", [{}, {"beam": "gaussian", "truncation": 0.89},
                                {"aperture": "annular", "inner_diameter": 1000.0}])
def test_2d_engine_matches_hankel_path(kw):
    """Independent methods (sampled 2-D aperture through waveoptics.plan vs the 1-D
    Hankel quadrature) agree to < 1e-5 absolute (issue 3 requirement) at 512^2
    (Richardson from 256^2; measured |diff| ~ 6e-6) and the 2-D error estimate
    covers the difference."""
    from waveoptics.efficiency import transfer_efficiency_2d
    z = 4e9
    ref = transfer_efficiency(z, **kw, **GEOM)
    res = transfer_efficiency_2d(z, n=512, n_out=256, **kw, **GEOM)
    assert abs(res.eta - ref.eta) < 1e-5
    assert abs(res.eta - ref.eta) < res.eta_error
    assert res.aperture_transmission == pytest.approx(ref.aperture_transmission, abs=1e-5)
    assert res.plan["steps"]


def test_hexagonal_segment_piston_errors_follow_coherent_sum():
    """Common piston changes nothing (a global phase); random pistons phi_j scale eta by
    the coherent-core factor |mean exp(i phi_j)|^2 (equal segments; Goodman §5.2 /
    Maréchal). The sail (1 m) is ~20x smaller than the segment halo (lambda z / 200 m =
    21 m), so halo light inside it is ~(1 - S) (1/21)^2 ~ 2e-4: tolerance 3e-3."""
    from waveoptics import Grid
    from waveoptics.apertures import hexagonal_segmented
    from waveoptics.efficiency import transfer_efficiency_2d
    kw = dict(aperture="hexagonal", segment_size=200.0, gap=0.5, n=512, n_out=256)
    k = hexagonal_segmented(Grid((64, 64), 4200 / 64), diameter=4000.0, segment_size=200.0,
                            gap=0.5).n_segments
    base = transfer_efficiency_2d(4e9, **kw, **GEOM)
    same = transfer_efficiency_2d(4e9, piston=np.full(k, 3e-7), **kw, **GEOM)
    assert same.eta == pytest.approx(base.eta, abs=1e-6)  # complex64 field: ~1e-7 rounding
    phi = np.random.default_rng(5).standard_normal(k) * 0.3
    noisy = transfer_efficiency_2d(4e9, piston=phi * GEOM["wavelength"] / (2 * np.pi), **kw, **GEOM)
    assert noisy.eta / base.eta == pytest.approx(abs(np.mean(np.exp(1j * phi))) ** 2, abs=3e-3)


def test_hexagonal_needs_segment_size():
    """aperture='hexagonal' without segment_size names the missing parameter."""
    with pytest.raises(ParameterError, match="segment_size"):
        transfer_efficiency(4e9, aperture="hexagonal", **GEOM)


def test_global_tilt_moves_the_2d_centroid_by_theta_z():
    """A global tilt theta (per-segment tilt plus piston theta x_j: phase k theta x) moves
    the spot by theta z (Goodman §4.2, shift theorem); the axis encircled curve at the
    rim reproduces eta. The centroid is taken over the 2 m window, which holds eta ~ 0.94
    of the power: the clipped tails bias it towards the centre by at most ~2 (1 - eta)."""
    from waveoptics import Grid
    from waveoptics.apertures import hexagonal_segmented
    from waveoptics.efficiency import sail_irradiance_from_field, transfer_efficiency_2d
    z, theta = 1e9, 1e-10
    seg = hexagonal_segmented(Grid((64, 64), 4300 / 64), diameter=4000.0, segment_size=200.0, gap=0.5)
    kw = dict(aperture="hexagonal", segment_size=200.0, gap=0.5, n=512, n_out=256)
    res, out = transfer_efficiency_2d(z, tilt=np.full(seg.n_segments, theta), piston=theta * seg.centers[:, 0],
                                      return_field=True, **kw, **GEOM)
    irr = sail_irradiance_from_field(out, GEOM["sail_diameter"], z=z)
    ratio = irr.centroid[0] / (theta * z)
    assert 1 - 2 * (1 - res.eta) < ratio < 1.01
    assert abs(irr.centroid[1]) < 1e-3
    assert irr.encircled[-1] == pytest.approx(res.plan["eta_unextrapolated"], rel=1e-6)


def test_prolate_bound_saturates_cheaply_at_large_c():
    """lambda_0 is non-decreasing in c and 1 - lambda_0(40) < 1e-14 (Slepian 1964: 1 - lambda_0
    decays like e^{-2c}; at c >= 20 the computed value is 1 to the eigensolver's ~5e-15
    rounding); above C_SATURATED the bound is 1 without an O(c^3) eigenproblem."""
    from waveoptics.prolate import C_SATURATED
    near = prolate_concentration(C_SATURATED)
    far = prolate_concentration(5000.0)
    assert 1 - near.eigenvalue < 1e-14
    assert far.eigenvalue == 1.0 and far.error < 1e-14
    assert prolate_concentration(20.0).eigenvalue <= near.eigenvalue + 1e-14  # eigh rounding ~5e-15


@pytest.mark.parametrize("n", [256, 512])
def test_segmented_eta_with_piston_is_within_its_error_estimate_of_an_independent_reference(n):
    """85 hexagons of 400 m (1 m gaps) with 80 nm rms piston, focused at 1e9 m: the 2-D η
    agrees with the analytic-transform reference within its reported error. Pixels that
    straddle two segments now hold both pistons weighted by coverage; assigning them one
    segment's phase was an O(dx) error 3.5x the Richardson estimate at n = 256
    (measured after the fix: |Δη| = 3.3e-6 against an estimate of 6.2e-5 at n = 256,
    8e-8 against 1.7e-5 at n = 512)."""
    from waveoptics import Grid
    from waveoptics.apertures import hexagonal_segmented

    lam, z, s = 1.06e-6, 1e9, 400.0
    centers = hexagonal_segmented(Grid(64, 80.0), diameter=4000.0, segment_size=s, gap=1.0).centers
    piston = np.random.default_rng(3).normal(0.0, 80e-9, len(centers))
    ref = segmented_eta_reference(centers, s, piston, wavelength=lam, z=z, sail_diameter=2.0)
    res = transfer_efficiency_2d(z, wavelength=lam, sail_diameter=2.0, aperture_diameter=4000.0,
                                 aperture="hexagonal", segment_size=s, gap=1.0, piston=piston, n=n)
    assert abs(res.eta - ref) <= res.eta_error
    assert abs(res.eta - ref) > 1e-3 * res.eta_error  # the estimate is not absurdly loose either


def test_two_d_refusal_names_an_n_that_is_accepted_including_its_half_grid():
    """At 1e7 m the 64-sample grid cannot carry the sail window (alias-free period λz/dx)
    and n/2 would be refused too: the message names n, and that n is accepted, with η
    within its error of the Hankel path (Goodman eq. 4-17 via the Hankel transform)."""
    kw = dict(wavelength=1.06e-6, sail_diameter=2.0, aperture_diameter=4000.0)
    with pytest.raises(SamplingError, match=r"with n = 64.*use n >= \d+") as e:
        transfer_efficiency_2d(1e7, n=64, n_out=3120, **kw)
    res = transfer_efficiency_2d(1e7, n=e.value.suggestion["n"], n_out=3120, **kw)
    ref = transfer_efficiency(1e7, method="hankel", **kw).eta
    assert abs(res.eta - ref) <= res.eta_error


def test_a_two_d_table_carries_the_two_d_method_label():
    """The table's method is the method of its nodes (a 2-D table was labelled hankel-1d)."""
    from waveoptics.efficiency import METHOD_2D

    table = efficiency_table([4e9, 8e9], wavelength=1.06e-6, sail_diameter=2.0, aperture_diameter=4000.0,
                             method="2d", n=128, tolerance=1e-2)
    assert table.method == METHOD_2D
