"""Propagators and planner against analytic diffraction results.

Tolerances: a Gaussian sampled with >= 25 px per waist and a grid >= 7 waists wide is
band-limited and periodic to ~1e-18, so every exact-in-Fresnel method must reproduce
the paraxial Gaussian beam to rounding (we ask 1e-3 as the issue does, and measure
~1e-11). Hard-edged apertures are not band-limited: their sampled model converges at
rates set by the edge, derived per test.
"""

import math

import numpy as np
import pytest
from scipy import special

from validation.analytic import (against_reference_sphere, gaussian_beam, gaussian_w_R_gouy,
                                     relative_l2, square_aperture_error)
from waveoptics import Field, Grid, ParameterError, SamplingError
from waveoptics._fft import ScipyBackend, use_backend
from waveoptics.apertures import circular
from waveoptics.plan import execute, plan_for_field
from waveoptics.propagators import (angular_spectrum, fresnel_ir, fresnel_tf, scaled_fresnel,
                                    zoom_fresnel)

WAVELENGTH = 1.064e-6
W0 = 1e-2
Z_R = math.pi * W0**2 / WAVELENGTH


def _gaussian_source(n=256, dx=4e-4, curvature=0.0, dtype=complex, w0=W0):
    g = Grid(n, dx)
    return Field(gaussian_beam(g, 0.0, WAVELENGTH, w0).astype(dtype), g, WAVELENGTH, curvature)


def _error_vs_gaussian(field, z, curvature=0.0, w0=W0):
    ref = gaussian_beam(field.grid, z, WAVELENGTH, w0, curvature)
    return relative_l2(field.data, against_reference_sphere(ref, field))


@pytest.mark.parametrize("z_over_zr", [0.1, 1.0, 10.0, 100.0])
def test_gaussian_beam_through_planner_matches_siegman(z_over_zr):
    """Field (w, R, Gouy) at 0.1–100 Rayleigh ranges (Siegman, *Lasers*, §17.1)."""
    z = z_over_zr * Z_R
    w, radius, gouy = gaussian_w_R_gouy(z, WAVELENGTH, W0)
    src = _gaussian_source()
    result = execute(plan_for_field(src, z, window=8 * w), src)
    out = result.field
    assert _error_vs_gaussian(out, z) < 1e-3
    # second moment of the irradiance: <r²> = w²/2
    w_num = math.sqrt(2 * (out.intensity * out.grid.r2()).sum() / out.intensity.sum())
    assert w_num == pytest.approx(w, rel=1e-6)
    # Gouy phase: on-axis phase relative to e^{ikz} is −ψ(z)
    centre = out.grid.n // 2
    on_axis = out.data[centre, centre] * np.exp(-2j * np.pi * math.fmod(z, WAVELENGTH) / WAVELENGTH)
    assert np.angle(on_axis) == pytest.approx(-gouy, abs=1e-6)
    # wavefront curvature: reference sphere + the residual quadratic phase near the axis
    x = out.grid.x[centre:centre + 4]
    phase = np.unwrap(np.angle(out.data[centre, centre:centre + 4] / out.data[centre, centre]))
    c_resid = np.polyfit(x**2, phase, 1)[0] * 2 / out.k
    assert out.curvature + c_resid == pytest.approx(1 / radius, rel=1e-5)
    assert result.lost_fraction < 1e-6  # 8 w window holds 1 − exp(−32) of the power


@pytest.mark.parametrize("name", ["angular_spectrum", "fresnel_tf", "fresnel_ir", "zoom_fresnel",
                                  "scaled_fresnel"])
def test_each_propagator_matches_gaussian_beam(name):
    """Each propagator alone on the case it is built for (Siegman §17.1)."""
    src = _gaussian_source()
    if name in ("angular_spectrum", "fresnel_tf"):
        z, out = 0.05 * Z_R, globals()[name](src, 0.05 * Z_R)
    elif name == "fresnel_ir":
        z = 0.3 * Z_R
        out = fresnel_ir(src, z)
    elif name == "zoom_fresnel":
        z = 3 * Z_R
        out = zoom_fresnel(src, z, Grid(96, 0.01 * 3.2))
    else:
        z = 0.3 * Z_R
        out = scaled_fresnel(src, z, 1.5 * src.grid.dx)
        assert out.grid.dx == pytest.approx(1.5 * src.grid.dx)
    assert _error_vs_gaussian(out, z) < 1e-8


@pytest.mark.parametrize("z", [4.0, 8.0, 12.5, 20.0, 30.0])
def test_focused_gaussian_grid_follows_the_beam(z):
    """A beam focused at f = 10 m, carried as curvature −1/f, propagated by the Fresnel
    transfer function: the grid rescales by M = 1 − z/f and the field matches the
    Gaussian-beam solution before and past the focus (Siegman §20.3 scaling). The
    distances keep the flat-equivalent distance |z/M| <= 50 m, below the 100 m at which
    the TF's local frequency λ z_e f reaches half the window at the beam's 1e-8
    spectral edge f = 4.3/(π w0) (so the sampled TF does not alias)."""
    w0, f = 5e-3, 10.0
    g = Grid(256, 6 * w0 / 128)
    src = Field(gaussian_beam(g, 0.0, WAVELENGTH, w0), g, WAVELENGTH, curvature=-1 / f)
    out = fresnel_tf(src, z)
    assert out.grid.dx == pytest.approx(abs(1 - z / f) * g.dx)
    assert out.power == pytest.approx(src.power, rel=1e-12)
    assert _error_vs_gaussian(out, z, curvature=-1 / f, w0=w0) < 1e-8


def test_planner_reaches_the_focus_of_a_converging_beam():
    """At the focus M = 0; the planner must switch to the zoom transform."""
    w0, f = 5e-3, 50.0
    g = Grid(256, 6 * w0 / 128)
    src = Field(gaussian_beam(g, 0.0, WAVELENGTH, w0), g, WAVELENGTH, curvature=-1 / f)
    plan = plan_for_field(src, f, window=2e-3)
    assert plan.steps[0].kind == "zoom-fresnel"
    out = execute(plan, src).field
    assert _error_vs_gaussian(out, f, curvature=-1 / f, w0=w0) < 1e-8


def _focused_disk(n, diameter=4000.0, z=1.9e8, wavelength=1.06e-6):
    g = Grid(n, diameter * 1.05 / n)
    t = circular(g, diameter)
    return Field(t, g, wavelength, curvature=-1 / z), t.sum() * g.dx**2


@pytest.mark.parametrize("n", [256, 512])
def test_focused_uniform_aperture_matches_airy(n):
    """4 km aperture focused at 1.9e8 m: irradiance vs the Airy pattern
    I0 (2 J1(v)/v)², I0 = A²/(λz)², and encircled energy vs 1 − J0²(v) − J1²(v),
    v = k a ρ / z (Born & Wolf, *Principles of Optics*, §8.5.2, eqs. 8.5.14, 8.5.24).

    The area-weighted disk has exact area and a second-order edge-placement error,
    so the far field converges as (dx/D)²: measured EE error 4.0e-5 (N=256) and
    9.7e-6 (N=512) at ρ = 3.66 λz/D. Normalisation is by the geometric power through
    the aperture, A·|U0|² (the sampled Σ|t|²dx² is smaller by ~(2/3)dx/D at the edge).
    """
    z, wavelength, diameter = 1.9e8, 1.06e-6, 4000.0
    src, area = _focused_disk(n, diameter, z, wavelength)
    k = 2 * np.pi / wavelength
    for rho_units in (1.22, 3.66, 12.2):
        rho = rho_units * wavelength * z / diameter
        out_grid = Grid(512, 2.1 * rho / 512)
        out = zoom_fresnel(src, z, out_grid)
        ee = (out.intensity * circular(out_grid, 2 * rho)).sum() * out_grid.dx**2 / area
        v = k * diameter / 2 * rho / z
        assert ee == pytest.approx(1 - special.j0(v) ** 2 - special.j1(v) ** 2, abs=1e-4 * (256 / n) ** 2 * 2)
    r = out_grid.radius()
    v = np.where(r == 0, 1e-30, k * diameter / 2 * r / z)
    airy = (area / (wavelength * z)) ** 2 * (2 * special.j1(v) / v) ** 2
    assert np.abs(out.intensity - airy).max() / airy.max() < 2e-4 * (256 / n) ** 2


def test_airy_encircled_energy_converges_at_second_order():
    """Error ratio for N → 2N near 4 for a second-order (area-weighted) edge."""
    z, wavelength, diameter = 1.9e8, 1.06e-6, 4000.0
    k = 2 * np.pi / wavelength
    rho = 3.66 * wavelength * z / diameter
    v = k * diameter / 2 * rho / z
    ref = 1 - special.j0(v) ** 2 - special.j1(v) ** 2
    errors = []
    for n in (64, 128, 256):
        src, area = _focused_disk(n, diameter, z, wavelength)
        g = Grid(256, 2.1 * rho / 256)
        out = zoom_fresnel(src, z, g)
        errors.append(abs((out.intensity * circular(g, 2 * rho)).sum() * g.dx**2 / area - ref))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 1.6), orders


@pytest.mark.parametrize("fresnel_number", [0.75, 1.5, 3.0, 6.0])
def test_circular_aperture_on_axis_intensity_matches_fresnel(fresnel_number):
    """Uniform disk of radius a: on-axis I(z) = 4 I0 sin²(π a²/(2λz)) (Goodman,
    *Introduction to Fourier Optics*, 3rd ed., problem 4-13; PHYSICS.md §7).
    The on-axis field is the midpoint-rule sum of the chirp over the area-weighted
    disk: error O((dx/a)²·N_F) — measured < 2e-3 at a/dx = 200, N_F <= 6."""
    a, n = 5e-3, 512
    g = Grid(n, 2.56 * a / (n / 2) / 1.0)
    src = Field(circular(g, 2 * a), g, WAVELENGTH)
    z = a**2 / (WAVELENGTH * fresnel_number)
    out = execute(plan_for_field(src, z, window=4 * a), src).field
    centre = out.grid.n // 2
    expected = 4 * np.sin(np.pi * a**2 / (2 * WAVELENGTH * z)) ** 2
    assert out.intensity[centre, centre] == pytest.approx(expected, abs=2e-3 * 4)


@pytest.mark.parametrize("n", [256])
def test_rectangular_aperture_is_refused_or_matches_fresnel_integrals_at_second_order(n):
    """Square aperture vs the Fresnel-integral solution (Goodman §4.5.1) from 2 m to 2 km.

    A hard edge has content at every frequency; the waves from the far rim reach the
    window at (D1 + D2)/(2λz), so the grid must carry that frequency (Schmidt 2010 §9.1
    constraint 1; for the far-field methods the window must fit in the alias-free
    period λz/dx). Where it does not, the planner refuses, and the sampling it
    suggests is accepted. Where it plans, the methods are a midpoint rule over the
    exact box: second order in dx. Measured (N = 128/256/512 at 632 m): 1.43e-2,
    3.28e-3, 8.0e-4; bound 2.0e-2 (128/N)² at z >= 632 m, 4.5e-2 (128/N)² nearer,
    where the box's Fresnel number is larger; and err(2N) < err(N)/3.2 (order > 1.68).
    """
    from validation.analytic import square_aperture_error

    for z in np.geomspace(2.0, 2000.0, 13):
        try:
            kind, err = square_aperture_error(n, z)
        except SamplingError as e:
            assert "constraint 1" in str(e) or "alias-free period" in str(e)
            if e.suggestion is not None:
                assert e.suggestion["n"] > n and e.suggestion["dx"] < 1e-3 * 256 / n
            continue
        assert kind in ("zoom-fresnel", "fresnel-ir", "angular-spectrum")
        assert err < (2.0e-2 if z >= 600 else 4.5e-2) * (128 / n) ** 2, (z, kind, err)
        assert square_aperture_error(2 * n, z)[1] < err / 3.2, (z, kind)


@pytest.mark.parametrize("curvature", [0.0, -1 / 30.0])
@pytest.mark.parametrize("propagator", [angular_spectrum, fresnel_tf])
def test_plus_minus_z_round_trip_is_identity(propagator, curvature):
    """Propagating +z then −z returns the input (|H| = 1 in band; M·M' = 1)."""
    src = _gaussian_source(curvature=curvature)
    back = propagator(propagator(src, 10.0), -10.0)
    assert back.grid.dx == pytest.approx(src.grid.dx, rel=1e-14)
    assert back.curvature == pytest.approx(curvature, abs=1e-15)
    assert relative_l2(back.data, src.data) < 1e-10


def test_lossless_step_conserves_power():
    """Unit-modulus transfer function on a band-limited field: Parseval to 1e-12."""
    src = _gaussian_source()
    for out in (angular_spectrum(src, 100.0), fresnel_tf(src, 100.0), fresnel_tf(src.replace(curvature=0.02), 20.0)):
        assert out.power == pytest.approx(src.power, rel=1e-12)


@pytest.mark.parametrize("w0, z", [(W0, 0.1 * Z_R), (2e-5, 1e-3), (1e-5, 2e-4)])
def test_angular_spectrum_departs_from_fresnel_by_the_next_paraxial_term(w0, z):
    """Exact and paraxial TFs differ by the phase k z (λf)⁴/8, the next term of
    √(1 − λ²f²) (Goodman §3.10, §4.2). For a Gaussian the angular spectrum weight
    |A|² ∝ exp(−2π²w0²f²) makes ρ = f² exponential with rate β = 2π²w0², so the
    relative L2 difference is k z λ⁴/8 · √24/β² to first order: ~1e-11 for the
    1 cm beam (paraxial: the two agree) and 7e-5 / 1e-3 for 20 / 10 µm beams."""
    dx = min(4e-4, w0 / 10)
    src = _gaussian_source(w0=w0, dx=dx, n=256)
    a, b = angular_spectrum(src, z), fresnel_tf(src, z)
    beta = 2 * np.pi**2 * w0**2
    expected = 2 * np.pi / WAVELENGTH * z * WAVELENGTH**4 / 8 * math.sqrt(24) / beta**2
    assert relative_l2(a.data, b.data) == pytest.approx(expected, rel=0.1, abs=1e-12)


def test_fftw_and_scipy_backends_agree():
    src = _gaussian_source()
    a = angular_spectrum(src, 50.0)
    with use_backend(ScipyBackend()):
        b = angular_spectrum(src, 50.0)
    assert relative_l2(a.data, b.data) < 1e-13


def test_complex64_fields_propagate_in_single_precision():
    """Single precision: expected error ~ N_FFT-levels × 6e-8 ≈ 1e-6."""
    src = _gaussian_source(dtype=np.complex64)
    out = angular_spectrum(src, 0.05 * Z_R)
    assert out.data.dtype == np.complex64
    assert _error_vs_gaussian(out, 0.05 * Z_R) < 1e-5


def test_undersampled_chirp_raises_sampling_error_with_the_pitch_needed():
    src = _gaussian_source()
    with pytest.raises(SamplingError, match=r"need dx <= "):
        fresnel_ir(src, 0.5)
    with pytest.raises(SamplingError, match="dx"):
        zoom_fresnel(src, 0.5, Grid(32, 1e-3))


@pytest.mark.parametrize("bad", [0.0, float("nan"), "1 kg"])
def test_bad_distance_is_refused(bad):
    with pytest.raises(ParameterError, match="z"):
        angular_spectrum(_gaussian_source(n=32), bad)


@pytest.mark.parametrize("n", [128, 129])
@pytest.mark.parametrize("z", [5.0, 15.0, 30.0])
def test_off_axis_beam_centroid_follows_the_rescaled_inverted_grid(n, z):
    """An off-axis Gaussian under a converging sphere (f = 10 m): its centroid moves
    linearly (paraxial first-moment theorem) to x0 (1 − z/f) = M x0, which is negative
    past the focus — the output array must be reoriented for M < 0 (even and odd N)."""
    f, w0, x0, y0 = 10.0, 2e-3, 3e-3, -1e-3
    g = Grid(n, 0.5e-3)  # 64 mm window: the flat-equivalent beam (w <= 5.4 mm) stays inside
    x, y = g.coords()
    data = np.exp(-((x - x0) ** 2 + (y - y0) ** 2) / w0**2)
    out = fresnel_tf(Field(data, g, WAVELENGTH, curvature=-1 / f), z)
    ox, oy = out.grid.coords()
    inten = out.intensity
    m = 1 - z / f
    assert (inten * ox).sum() / inten.sum() == pytest.approx(m * x0, rel=1e-6)
    assert (inten * oy).sum() / inten.sum() == pytest.approx(m * y0, rel=1e-6)


@pytest.mark.parametrize("method", ["zoom_fresnel", "fresnel_ir", "angular_spectrum"])
def test_tilted_beam_lands_at_theta_z_for_every_method(method):
    """A linear phase k(θx x + θy y) steers the centroid to (θx z, θy z) (paraxial
    first-moment theorem): checks each method's output orientation and sign convention."""
    g = Grid(256, 4e-4)
    x, y = g.coords()
    tx, ty = 3e-5, -2e-5
    src = Field(np.exp(-g.r2() / W0**2 + 2j * np.pi / WAVELENGTH * (tx * x + ty * y)), g, WAVELENGTH)
    z = {"zoom_fresnel": 3 * Z_R, "fresnel_ir": 0.3 * Z_R, "angular_spectrum": 0.05 * Z_R}[method]
    if method == "zoom_fresnel":
        out = zoom_fresnel(src, z, Grid(128, 0.12 * 8 / 128))
    else:
        out = globals()[method](src, z)
    ox, oy = out.grid.coords()
    inten = out.intensity
    assert (inten * ox).sum() / inten.sum() == pytest.approx(tx * z, rel=1e-6)
    assert (inten * oy).sum() / inten.sum() == pytest.approx(ty * z, rel=1e-6)
