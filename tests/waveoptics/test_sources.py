"""Tests of waveoptics.sources: amplitudes and power normalisation, truncated-Gaussian
power vs Siegman, focus/defocus curvature, refusal of unresolved sources, bad input."""

import re
import warnings

import astropy.units as u
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from validation.analytic import gaussian_beam, relative_l2
from waveoptics import Grid, ParameterError, SamplingError
from waveoptics.propagators import fresnel_tf
from waveoptics.apertures import circular, hexagonal_segmented
from waveoptics.sources import (defocus_curvature, flat_top, focus_curvature, from_aperture,
                                gaussian, gaussian_aperture_transmission)

WAVELENGTH = 1.064e-6


def _order(dxs, errors):
    """Least-squares slope of log|error| against log dx."""
    return np.polyfit(np.log(dxs), np.log(np.abs(errors)), 1)[0]


def test_gaussian_amplitude_matches_siegman_formula():
    """U = sqrt(2P/(π w0²)) exp(−r²/w0²) sampled at pixel centres (Siegman eq. 17.5),
    exact to round-off; flat phase, no curvature."""
    grid = Grid(128, 1e-3)
    field = gaussian(grid, 1064e-9, w0=1.5e-2, power=3.0)
    x, y = grid.coords()
    expected = np.sqrt(2 * 3.0 / (np.pi * 0.015**2)) * np.exp(-(x**2 + y**2) / 0.015**2)
    assert np.allclose(field.data, expected, rtol=1e-13, atol=0)
    assert field.curvature == 0 and field.wavelength == pytest.approx(WAVELENGTH)


def test_untruncated_gaussian_power_is_p():
    """Σ|U|² dx² = P: by Poisson summation the sampling error is 2 exp(−π² w0²/(2dx²))
    per axis (~0 at w0 = 10 dx) and the window (±6.4 w0) clips exp(−82); so 1e-12."""
    grid = Grid(128, 1e-3)
    assert gaussian(grid, WAVELENGTH, w0=0.01, power=2.5).power == pytest.approx(2.5, rel=1e-12)


def test_truncated_gaussian_power_matches_aperture_transmission():
    """Power the aperture passes, Σ|A|² T dx², vs P(1 − exp(−2a²/w0²)) (Siegman §17.1).
    Coverage is exact, so what remains is |A|² varying across pixels (midpoint rule inside;
    on edge pixels the covered part's centroid sits inward), both O(dx²): fitted order
    2 ± 0.3 and |error| < 0.05 (dx/w0)² (observed 0.016–0.020 (dx/w0)² at a = 1.5 w0)."""
    w0, d = 0.4, 1.2
    expected = gaussian_aperture_transmission(w0, d)
    assert expected == pytest.approx(1 - np.exp(-2 * 0.6**2 / 0.4**2), rel=1e-15)
    dxs, errors = [], []
    for n in (64, 128, 256, 512):
        grid = Grid(n, 2.0 / n)
        field = gaussian(grid, WAVELENGTH, w0=w0, aperture_diameter=d)
        untruncated = 2 / (np.pi * w0**2) * np.exp(-2 * grid.r2() / w0**2)
        passed = np.sum(untruncated * circular(grid, d)) * grid.dx**2
        assert np.allclose(np.abs(field.data) ** 2, untruncated * circular(grid, d) ** 2, rtol=1e-12)
        dxs.append(grid.dx)
        errors.append(passed / expected - 1)
        assert abs(errors[-1]) < 0.05 * (grid.dx / w0) ** 2
    assert _order(dxs, errors) == pytest.approx(2.0, abs=0.3)


def test_sampled_power_deficit_is_first_order_edge_scatter():
    """Field.power = Σ|A|² T² dx² sits below the transmitted power by Σ|A|²(T − T²) dx²,
    the hard edge's scatter beyond the Nyquist angle: O(dx/a), so halving dx halves it
    (fitted order 1 ± 0.2)."""
    dxs, deficits = [], []
    for n in (128, 256, 512, 1024):
        grid = Grid(n, 2.0 / n)
        field = flat_top(grid, WAVELENGTH, diameter=1.5, power=1.0)
        deficits.append(1.0 - field.power)
        dxs.append(grid.dx)
        assert 0 < deficits[-1] < grid.dx / 0.75  # < dx/a: T − T² <= 1/4 on ~2πa/dx pixels
    assert _order(dxs, deficits) == pytest.approx(1.0, abs=0.2)


def test_flat_top_irradiance_is_4p_over_pi_d2():
    """Uniform irradiance 4P/(πD²) inside (Goodman §4.4.2) and Σ|A|² T dx² = P; with
    normalize='samples', Field.power = P exactly instead."""
    grid = Grid(256, 0.01)
    field = flat_top(grid, WAVELENGTH, diameter=1.7, power=5 * u.W)
    t = circular(grid, 1.7)
    inside = t == 1
    assert np.allclose(field.intensity[inside], 4 * 5.0 / (np.pi * 1.7**2), rtol=1e-13)
    assert np.sum(field.intensity[inside]) * grid.dx**2 < 5.0
    passed = np.sum(np.abs(field.data) ** 2 / np.where(t > 0, t, 1)) * grid.dx**2  # Σ|A|² T dx²
    assert passed == pytest.approx(5.0, rel=1e-12)
    exact = flat_top(grid, WAVELENGTH, diameter=1.7, power=5.0, normalize="samples")
    assert exact.power == pytest.approx(5.0, rel=1e-13)


def test_from_aperture_carries_segment_phase_and_power():
    """A segmented pupil with piston: arg U equals the phase map on glass, |U| ∝ T, and the
    transmitted power Σ c² T dx² equals P."""
    grid = Grid(128, 0.05)
    seg = hexagonal_segmented(grid, diameter=5.0, segment_size=0.8, gap=0.05)
    rng = np.random.default_rng(7)
    phase = seg.phase(WAVELENGTH, piston=rng.uniform(-2e-7, 2e-7, seg.n_segments))
    field = from_aperture(grid, WAVELENGTH, seg.transmission, power=2.0, phase=phase)
    glass = seg.transmission > 1e-6
    assert np.allclose(np.angle(field.data[glass] * np.exp(-1j * phase[glass])), 0, atol=1e-12)
    c = np.sqrt(2.0 / (seg.area))  # analytic area: coverage is exact
    assert np.allclose(np.abs(field.data), c * seg.transmission, rtol=1e-12)
    same = from_aperture(grid, WAVELENGTH, seg, power=2.0, phase=phase)  # the object itself
    assert np.array_equal(same.data, field.data)


def test_focus_sets_converging_curvature():
    """focus f gives curvature −1/f (lens phase −k r²/(2f), Goodman eq. 5-10); it is carried
    analytically, so the sampled data stay real."""
    grid = Grid(64, 0.01)
    field = gaussian(grid, WAVELENGTH, w0=0.1, focus=1e4)
    assert field.curvature == pytest.approx(-1e-4, rel=1e-15)
    assert np.all(field.data.imag == 0)
    assert focus_curvature(-2.0) == 0.5  # virtual focus 2 m behind: diverging


def test_defocus_waves_gives_w_waves_at_the_edge_and_adds_to_focus():
    """c = 2Wλ/a² makes the sphere's phase k c a²/2 equal 2πW at r = a (W020 defocus, Born &
    Wolf §9.2); with focus too the curvatures add."""
    a, w = 0.6, 3.0
    c = defocus_curvature(w, a, WAVELENGTH)
    assert 0.5 * (2 * np.pi / WAVELENGTH) * c * a**2 == pytest.approx(2 * np.pi * w, rel=1e-14)
    grid = Grid(256, 0.01)
    both = flat_top(grid, WAVELENGTH, diameter=2 * a, focus=100.0, defocus_waves=w)
    assert both.curvature == pytest.approx(-0.01 + c, rel=1e-14)
    trunc = gaussian(grid, WAVELENGTH, w0=0.5, aperture_diameter=2 * a, defocus_waves=-w)
    assert trunc.curvature == pytest.approx(-c, rel=1e-14)
    bare = gaussian(grid, WAVELENGTH, w0=0.3, defocus_waves=1.0)  # given at r = w0
    assert bare.curvature == pytest.approx(2 * WAVELENGTH / 0.3**2, rel=1e-14)


def test_clipped_gaussian_warns_and_resolved_one_does_not():
    """A window clipping > 1e-6 of the power warns (never prints); a resolved beam that
    fits is silent."""
    grid = Grid(64, 0.01)
    with pytest.warns(UserWarning, match="clips"):
        gaussian(grid, WAVELENGTH, w0=0.3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gaussian(grid, WAVELENGTH, w0=0.05)


def _suggested_dx(message):
    """The pitch a SamplingError message suggests ("use dx <= X m")."""
    return float(re.search(r"use dx <= ([0-9.eE+-]+) m", message).group(1))


def test_unresolved_gaussian_of_issue_10_is_refused_with_the_pitch_that_resolves_it():
    """w0 = 1 mm on a 1 m grid (issue 10: the field carried 636,620 W of 1 W) is refused,
    naming w0, the constraint w0 >= 2 dx and dx <= 0.5 mm; that dx is accepted and then
    carries the power (Siegman eq. 17.5 normalisation) to 1.1e-8."""
    with pytest.raises(SamplingError, match=r"^w0 = 0.001 m .*w0 >= 2 dx needed.*use dx <= 0.0005 m$") as e:
        gaussian(Grid(64, 1.0), 1064e-9, w0=1e-3, power=1.0)
    field = gaussian(Grid(16, _suggested_dx(str(e.value))), 1064e-9, w0=1e-3, power=1.0)
    assert field.power == pytest.approx(1.0, rel=1.2e-8)


@pytest.mark.parametrize("ratio", [2.0, 2.05])
def test_gaussian_just_above_threshold_propagates_as_siegman_beam(ratio):
    """At w0 = 2 dx (and just above) the sampled power errs by 4 exp(−π² w0²/(2dx²)) <=
    1.1e-8 (Poisson summation) and, after Fresnel transfer-function propagation to 0.3, 1
    and 3 z_R, the field matches the analytic beam (Siegman eq. 17.5, q-parameter) to
    < 5e-5 (measured 3.4e-5 at 3 z_R: the spectrum beyond Nyquist, exp(−π²) of its peak)."""
    dx = 1e-3
    w0 = ratio * dx
    src = gaussian(Grid(128, dx), WAVELENGTH, w0=w0)
    bound = 4 * np.exp(-np.pi**2 * ratio**2 / 2)
    assert abs(src.power - 1.0) <= 1.01 * bound and bound < 1.1e-8
    z_r = np.pi * w0**2 / WAVELENGTH
    for z in (0.3 * z_r, z_r, 3 * z_r):
        out = fresnel_tf(src, z)
        ref = np.sqrt(2 / (np.pi * w0**2)) * gaussian_beam(out.grid, z, WAVELENGTH, w0)
        assert relative_l2(out.data, ref) < 5e-5


def test_gaussian_just_below_threshold_is_refused():
    """w0 = 1.99 dx (field error there would be ~4e-5 rising to 3e-3 at 1.5 dx) is refused;
    so is a truncating aperture under 4 pixels (apertures.MIN_FEATURE_PIXELS)."""
    grid = Grid(64, 1e-3)
    with pytest.raises(SamplingError, match="w0 >= 2 dx"):
        gaussian(grid, WAVELENGTH, w0=1.99e-3)
    with pytest.raises(SamplingError, match=r"aperture_diameter >= 4 dx.*use dx <= 0.00095 m"):
        gaussian(grid, WAVELENGTH, w0=0.01, aperture_diameter=3.8e-3)


def test_unresolved_flat_top_and_aperture_map_are_refused():
    """A disk under 4 pixels is refused by flat_top (naming diameter) and, passed as a map,
    by from_aperture (naming its area-equivalent diameter); just above, it is accepted and
    Field.power = P ΣT²/ΣT lies within the edge-scatter bound (0, 2 dx/D)."""
    grid = Grid(32, 1.0)
    with pytest.raises(SamplingError, match=r"^diameter = 3.9 m .*diameter >= 4 dx.*use dx <= 0.975 m$"):
        flat_top(grid, WAVELENGTH, diameter=3.9)
    with pytest.raises(SamplingError, match=r"^transmission's area-equivalent diameter .*D_eq >= 4 dx"):
        from_aperture(grid, WAVELENGTH, circular(grid, 1e-3))
    field = flat_top(grid, WAVELENGTH, diameter=4.0)
    assert 0 < 1 - field.power < 2 * 1.0 / 4.0


def test_segmented_aperture_with_unresolved_segments_is_refused():
    """A SegmentedAperture may be built on any grid (e.g. to count segments) but as a source
    its segments must span 4 pixels: segment_size 100 m at dx = 60 m is refused."""
    grid = Grid(64, 60.0)
    seg = hexagonal_segmented(grid, diameter=1000.0, segment_size=100.0, gap=0.05)
    with pytest.raises(SamplingError, match=r"^segment_size = 100 m .*use dx <= 25 m$"):
        from_aperture(grid, WAVELENGTH, seg)
    fine = Grid(128, 2.5)
    resolved = hexagonal_segmented(fine, diameter=200.0, segment_size=10.0)
    assert from_aperture(fine, WAVELENGTH, resolved).power > 0


@settings(derandomize=True, max_examples=40, deadline=None)
@given(w0_px=st.floats(0.3, 6.0), d_px=st.floats(0.5, 12.0))
def test_source_is_refused_with_a_working_pitch_or_holds_its_power(w0_px, d_px):
    """Random w0/dx and D/dx: either SamplingError whose suggested dx, applied, is accepted;
    or accepted with the sampled power within the documented error -- Gaussian
    4 exp(−π² w0²/(2dx²)) (Siegman eq. 17.5), flat top 0 < 1 − Field.power < 2 dx/D
    (uniform disk, Goodman §4.4.2; module notes)."""
    dx = 0.01

    def poisson(f, s):  # 4 exp(−π² w0²/(2dx²)), plus round-off
        return 1.01 * 4 * np.exp(-np.pi**2 * (s / f.grid.dx) ** 2 / 2) + 1e-13

    for build, size, ok in (
            (lambda g, s: gaussian(g, WAVELENGTH, w0=s), w0_px * dx,
             lambda f, s: abs(f.power - 1) <= poisson(f, s)),
            (lambda g, s: flat_top(g, WAVELENGTH, diameter=s), d_px * dx,
             lambda f, s: 0 < 1 - f.power < 2 * f.grid.dx / s)):
        try:
            field = build(Grid(64, dx), size)
        except SamplingError as e:
            fit = _suggested_dx(str(e))
            field = build(Grid(int(np.ceil(12 * size / fit)) + 4, fit), size)
        assert ok(field, size)


@pytest.mark.parametrize("call, words", [
    (lambda g: gaussian(g, WAVELENGTH, w0=0.0), "w0 must be > 0"),
    (lambda g: gaussian(g, WAVELENGTH, w0=float("nan")), "w0 must be finite"),
    (lambda g: gaussian(g, -1.0, w0=0.1), "wavelength"),
    (lambda g: gaussian(g, WAVELENGTH, w0=0.1, power=0), "power"),
    (lambda g: gaussian(g, WAVELENGTH, w0=0.1, aperture_diameter=3.0), "aperture_diameter.*N >= 301"),
    (lambda g: gaussian(g, WAVELENGTH, w0=0.1, focus=0.0), "focus must be a nonzero"),
    (lambda g: flat_top(g, WAVELENGTH, diameter=-1.0), "diameter must be > 0"),
    (lambda g: flat_top(g, WAVELENGTH, diameter=3.0), "diameter.*dx >="),
    (lambda g: flat_top(g, WAVELENGTH, diameter=1.0, normalize="peak"), "normalize"),
    (lambda g: from_aperture(g, WAVELENGTH, np.ones((4, 4))), "shape"),
    (lambda g: from_aperture(g, WAVELENGTH, np.zeros(g.shape)), "zero everywhere"),
    (lambda g: from_aperture(g, WAVELENGTH, 2 * np.ones(g.shape)), r"\[0, 1\]"),
    (lambda g: from_aperture(g, WAVELENGTH, np.full(g.shape, np.nan)), "finite"),
    (lambda g: from_aperture(g, WAVELENGTH, np.ones(g.shape), defocus_waves=1), "aperture_radius"),
    (lambda g: from_aperture(g, WAVELENGTH, np.ones(g.shape), phase=np.ones((2, 2))), "phase shape"),
    (lambda g: defocus_curvature(1.0, 0.0, WAVELENGTH), "aperture_radius"),
    (lambda g: gaussian_aperture_transmission(0.1, -1.0), "diameter"),
])
def test_bad_input_raises_parameter_error_naming_it(call, words):
    """Non-physical input raises ParameterError naming the parameter and the fix."""
    with pytest.raises(ParameterError, match=words):
        call(Grid(256, 0.01))
