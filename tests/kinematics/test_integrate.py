"""Launch integration against analytic results and independent methods.

References: seed paper eqs. 7-15; the constant-η closed form derived in
``kinematics.analytic`` (PHYSICS.md §4).
"""

import math

import astropy.units as u
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from kinematics import (C, IntegrationError, Scenario, constant_eta_distance, constant_eta_rapidity,
                        constant_eta_time, integrate_fixed_step, integrate_launch)

# The seed's Table 3 with D_b = 4 km, in SI (lightsail/scenarios/table3.toml reads to these,
# tests/lightsail/test_scenario.py).
TABLE3 = Scenario(name="Seed Table 3", r0=190e6, v0=6e3, v_f=60e6, t_end=600.0, dt=1e-6, laser_power=35e9,
                  eta_a=1.0, aperture_diameter=4000.0, wavelength=1060e-9, sail_diameter=2.0, mass=1e-3,
                  reflectivity=0.999, absorptivity=0.001, sail_temperature=100.0)


def constant(value):
    return lambda z: np.full(np.shape(z), value)


def kinked(z, z1=2e9):
    """η = 1 inside z1, (z1/z)^2 beyond: a far-field-like fall with a kink at z1 (test-local)."""
    return np.minimum(1.0, (z1 / np.asarray(z, dtype=float)) ** 2)


def smooth(z, z1=3e9):
    return 1.0 / (1.0 + (np.asarray(z, dtype=float) / z1) ** 2)


def test_solver_matches_constant_eta_closed_form_time_and_distance():
    """t(β) and z(β) from eqs. (A1)-(A2) of kinematics.analytic, to 1e-10 relative.

    rtol = 1e-13 makes the solver's global error ~1e-12, well inside 1e-10."""
    eta = 0.7
    tr = integrate_launch(TABLE3, constant(eta), stop_at_vf=False, rtol=1e-13, dt_out=5.0)
    kw = dict(beta0=TABLE3.v0 / C, eta=eta, accel_scale=TABLE3.accel_scale)
    t, beta, dz = tr.t[1:], tr.beta[1:], tr.r[1:] - TABLE3.r0
    np.testing.assert_allclose(constant_eta_time(beta, **kw), t, rtol=1e-10)
    np.testing.assert_allclose(constant_eta_distance(beta, **kw), dz, rtol=1e-10)
    np.testing.assert_allclose(constant_eta_rapidity(t, **kw), np.arctanh(beta), rtol=1e-10)


def test_closed_form_inverse_round_trips():
    """Eq. (A3) inverts eq. (A1): t -> φ -> t, exact to rounding."""
    kw = dict(beta0=2e-5, eta=1.0, accel_scale=TABLE3.accel_scale)
    t = np.array([1e-3, 1.0, 600.0, 1e6])
    np.testing.assert_allclose(constant_eta_time(np.tanh(constant_eta_rapidity(t, **kw)), **kw), t, rtol=1e-9)


def test_beta_stays_below_one_at_huge_power():
    """β = tanh φ < 1 even at P_l = 1e24 W (γ → 2e4, 1 − β ≈ 1e-9); still on the closed form."""
    s = TABLE3.replace(laser_power=1e24, v_f=C * (1 - 1e-15))
    tr = integrate_launch(s, constant(1.0), stop_at_vf=False, rtol=1e-12)
    assert np.all(tr.beta < 1.0) and np.all(np.isfinite(tr.gamma)) and tr.beta[-1] > 1 - 1e-8
    assert np.all(tr.v < C)
    kw = dict(beta0=s.v0 / C, eta=1.0, accel_scale=s.accel_scale)
    np.testing.assert_allclose(np.log(tr.gamma[1:]), np.log(np.cosh(constant_eta_rapidity(tr.t[1:], **kw))),
                               rtol=1e-9)


def test_fixed_step_stays_below_c_or_raises_at_huge_power():
    """The seed's scheme with a step too large for the power raises instead of returning β >= 1."""
    s = TABLE3.replace(laser_power=1e24, v_f=C * (1 - 1e-15))
    with pytest.raises(IntegrationError, match="dt"):
        integrate_fixed_step(s, constant(1.0), dt=1.0, t_end=10.0, stop_at_vf=False)


def test_newtonian_limit_for_small_beta():
    """From rest, dβ/dt = k(1 - 2β + O(β²)) gives v/(a_s t) = 1 - kt + O((kt)²) and
    (z - z0)/(a_s t²/2) = 1 - (2/3)kt + O((kt)²); kt = 7.8e-4 at t = 1 s, so the
    residual is bounded by 3 (kt)² ≈ 2e-6 (two-sided, and far below kt itself)."""
    s = TABLE3.replace(v0=0.0, t_end=1.0)
    tr = integrate_launch(s, constant(1.0), dt_out=0.1, rtol=1e-13)
    t, a_s = tr.t[1:], s.accel_scale
    kt = a_s * t / C
    assert np.all(np.abs(tr.v[1:] / (a_s * t) - (1 - kt)) < 3 * kt**2)
    assert np.all(np.abs((tr.r[1:] - s.r0) / (0.5 * a_s * t**2) - (1 - 2 * kt / 3)) < 3 * kt**2)
    assert tr.a[0] == pytest.approx(a_s, rel=1e-15)


def test_adaptive_matches_tight_tolerance_reference():
    """Default tolerances against rtol = 1e-13 with a kinked η and its breakpoint:
    the global error stays within 100 × rtol = 1e-9 relative."""
    kw = dict(breakpoints=[2e9], stop_at_vf=False, dt_out=10.0)
    tr = integrate_launch(TABLE3, kinked, **kw)
    ref = integrate_launch(TABLE3, kinked, rtol=1e-13, **kw)
    np.testing.assert_allclose(tr.r, ref.r, rtol=1e-9)
    np.testing.assert_allclose(tr.v, ref.v, rtol=1e-9)


def test_breakpoint_time_matches_closed_form():
    """With constant η the time the sail crosses z_b follows from eqs. (A1)-(A2)."""
    z_b = 3e9
    tr = integrate_launch(TABLE3, constant(1.0), breakpoints=[z_b], stop_at_vf=False, rtol=1e-13)
    kw = dict(beta0=TABLE3.v0 / C, eta=1.0, accel_scale=TABLE3.accel_scale)
    beta_b = brentq(lambda b: constant_eta_distance(b, **kw) - (z_b - TABLE3.r0), TABLE3.v0 / C, 0.9,
                    xtol=1e-16, rtol=1e-15)
    assert tr.events.breakpoints[0][1] == pytest.approx(constant_eta_time(beta_b, **kw), rel=1e-10)


def test_vf_event_matches_closed_form_and_stops_there():
    """v_f = 60e6 m/s is reached at constant η = 1 at the time given by eq. (A1)."""
    tr = integrate_launch(TABLE3, constant(1.0), rtol=1e-13)
    kw = dict(beta0=TABLE3.v0 / C, eta=1.0, accel_scale=TABLE3.accel_scale)
    t_vf = constant_eta_time(TABLE3.v_f / C, **kw)
    assert tr.events.t_vf == pytest.approx(t_vf, rel=1e-10)
    assert tr.events.stopped_by == "v_f" and tr.t[-1] == pytest.approx(t_vf, rel=1e-12)
    assert tr.v[-1] == pytest.approx(TABLE3.v_f, rel=1e-10)


def test_eta_level_event_is_where_eta_crosses_the_level():
    tr = integrate_launch(TABLE3, smooth, eta_levels=[0.9, 0.5], stop_at_vf=False)
    for level, t in tr.events.eta_levels:
        at = integrate_launch(TABLE3, smooth, stop_at_vf=False, output_times=[t])
        assert at.eta_b[0] == pytest.approx(level, rel=1e-9)


def test_results_independent_of_output_interval():
    """Dense output: the steps are chosen by error control alone, so values at common
    times agree to rounding whatever the output interval."""
    a = integrate_launch(TABLE3, kinked, breakpoints=[2e9], stop_at_vf=False, dt_out=1.0)
    b = integrate_launch(TABLE3, kinked, breakpoints=[2e9], stop_at_vf=False, dt_out=0.25)
    c = integrate_launch(TABLE3, kinked, breakpoints=[2e9], stop_at_vf=False, output_times=[0, 123.0, 600])
    np.testing.assert_allclose(b.r[::4], a.r, rtol=1e-14)
    np.testing.assert_allclose(b.v[::4], a.v, rtol=1e-14)
    np.testing.assert_allclose(c.r, a.r[[0, 123, 600]], rtol=1e-14)
    assert a.n_eval == b.n_eval


def _sequential_seed_loop(s, eta, dt, n):
    """Seed eqs. 12-15 as a plain loop, one step at a time (the MATLAB flow chart)."""
    z, v = s.r0, s.v0
    for _ in range(n):
        beta = v / C
        a = (s.eta_a * float(eta(z)) * s.laser_power * (1 - beta) / (1 + beta)
             * (s.absorptivity + 2 * s.reflectivity) * (1 - beta * beta) ** 1.5 / (s.mass * C))
        v = v + a * dt
        z = z + (v * dt + 0.5 * a * dt * dt)
    return z, v


def test_chunked_fixed_step_equals_sequential_loop():
    """The vectorised fixed-point sweep reproduces the sequential recurrence to rounding."""
    dt, n = 0.05, 4000
    z, v = _sequential_seed_loop(TABLE3, kinked, dt, n)
    tr = integrate_fixed_step(TABLE3, kinked, dt=dt, t_end=n * dt, stop_at_vf=False)
    assert tr.r[-1] == pytest.approx(z, rel=1e-13) and tr.v[-1] == pytest.approx(v, rel=1e-12)


def test_fixed_step_converges_at_first_order():
    """Error of the seed's scheme at 600 s against the adaptive reference ~ dt¹ (fitted
    log-log slope within 0.9-1.1 over dt = 0.4 ... 0.025 s)."""
    ref = integrate_launch(TABLE3, smooth, stop_at_vf=False, rtol=1e-13, output_times=[600.0])
    dts = np.array([0.4, 0.2, 0.1, 0.05, 0.025])
    err = [abs(integrate_fixed_step(TABLE3, smooth, dt=dt, stop_at_vf=False).r[-1] - ref.r[0]) for dt in dts]
    slope = np.polyfit(np.log(dts), np.log(err), 1)[0]
    assert 0.9 < slope < 1.1


def test_sail_wavelength_matches_astropy_relativistic_doppler():
    """λ_sail = λ0 √((1+β)/(1−β)): the velocity astropy's doppler_relativistic assigns
    to the received wavelength is the sail's velocity (independent implementation)."""
    tr = integrate_launch(TABLE3, constant(1.0), stop_at_vf=False, dt_out=60.0)
    v = (tr.lambda_sail * u.m).to_value(u.m / u.s, equivalencies=u.doppler_relativistic(TABLE3.wavelength * u.m))
    np.testing.assert_allclose(v, tr.v, rtol=1e-9, atol=1e-6)


def test_columns_follow_seed_equations_as_printed():
    """a, F_s, P'_s, γ at the output times agree with seed eqs. 7-13 written out."""
    tr = integrate_launch(TABLE3, smooth, stop_at_vf=False, dt_out=50.0)
    s, b = TABLE3, tr.beta
    p_b = s.eta_a * smooth(tr.r) * s.laser_power
    np.testing.assert_allclose(tr.P_b, p_b, rtol=1e-14)
    np.testing.assert_allclose(tr.P_s, (1 - b) / (1 + b) * p_b, rtol=1e-13)
    np.testing.assert_allclose(tr.F_s, tr.P_s / C * (s.absorptivity + 2 * s.reflectivity), rtol=1e-13)
    np.testing.assert_allclose(tr.gamma, 1 / np.sqrt(1 - b**2), rtol=1e-13)
    beta_dot = p_b / (tr.gamma**3 * s.mass * C**2) * (1 - b) / (1 + b) * (s.absorptivity + 2 * s.reflectivity)
    np.testing.assert_allclose(tr.a, beta_dot * C, rtol=1e-13)
    assert np.all(np.isnan(tr.alpha))


def test_eta_extras_are_recorded():
    class Eta:
        def __call__(self, z):
            return smooth(z)

        def extras(self, z):
            return {"alpha": np.sqrt(z) * 0 + 2.0, "other": z * 0 + 3.0}

    tr = integrate_launch(TABLE3, Eta(), stop_at_vf=False, dt_out=100.0)
    assert np.all(tr.alpha == 2.0) and np.all(tr.extras["other"] == 3.0)


def test_eta_out_of_range_raises():
    with pytest.raises(IntegrationError, match="eta_b must be a finite number in"):
        integrate_launch(TABLE3, constant(1.5), stop_at_vf=False)


def test_trajectory_arrays_are_read_only():
    tr = integrate_launch(TABLE3, constant(1.0), stop_at_vf=False, dt_out=100.0)
    with pytest.raises(ValueError):
        tr.r[0] = 0.0


@pytest.mark.parametrize("bad", [math.nan, 2.0, -0.1])
def test_bad_eta_inside_the_launch_raises_instead_of_stalling(bad):
    """A NaN η would make DOP853's step size NaN and loop forever; it must raise."""
    def eta(z):
        return np.where(np.asarray(z) < 1e9, 1.0, bad)

    with pytest.raises(IntegrationError, match="eta_b must be a finite number in"):
        integrate_launch(TABLE3, eta, stop_at_vf=False)
    with pytest.raises(IntegrationError, match="eta_b must be finite and in"):
        integrate_fixed_step(TABLE3, eta, dt=0.05, stop_at_vf=False)


def test_fixed_step_stops_at_vf_near_closed_form_time():
    """Constant η = 1: the seed's loop stops at the first step with v >= v_f; its time is
    the closed-form time to within the first-order error (a few dt)."""
    dt = 0.01
    tr = integrate_fixed_step(TABLE3, constant(1.0), dt=dt)
    t_vf = constant_eta_time(TABLE3.v_f / C, beta0=TABLE3.v0 / C, eta=1.0, accel_scale=TABLE3.accel_scale)
    assert tr.events.stopped_by == "v_f" and tr.t[-1] == tr.events.t_vf
    assert abs(tr.events.t_vf - t_vf) < 3 * dt
    assert tr.v[-1] >= TABLE3.v_f > tr.v[-2]


@settings(max_examples=15, deadline=None)
@given(power=st.floats(1e6, 1e13), mass=st.floats(1e-4, 1e-1), eta=st.floats(0.05, 1.0),
       beta0=st.floats(0.0, 0.5))
def test_solver_matches_closed_form_for_any_constant_eta_scenario(power, mass, eta, beta0):
    """Property: eq. (A3) rapidity φ(t) matches the solver to 1e-9 over a wide range of
    powers, masses, η and initial speeds (rtol 1e-12)."""
    s = TABLE3.replace(laser_power=power, mass=mass, v0=beta0 * C, v_f=C * (1 - 1e-15))
    tr = integrate_launch(s, constant(eta), stop_at_vf=False, rtol=1e-12, dt_out=60.0)
    phi = constant_eta_rapidity(tr.t, beta0=beta0, eta=eta, accel_scale=s.accel_scale)
    np.testing.assert_allclose(np.arctanh(tr.beta), phi, rtol=1e-9, atol=1e-15)


def test_energy_delivered_is_power_times_time_at_constant_eta():
    """∫P_b dt = η η_a P_l t for constant η (Gauss-Legendre is exact on a constant)."""
    tr = integrate_launch(TABLE3, constant(0.4), stop_at_vf=False)
    assert tr.energy_delivered == pytest.approx(0.4 * TABLE3.laser_power * 600.0, rel=1e-13)


@pytest.mark.parametrize("eta", [kinked, smooth])
def test_sail_frame_energy_equals_rapidity_identity(eta):
    """P'_s/γ = m c²/(A+2R) dφ/dt for any η (seed eqs. 9, 12), so ∫P'_s dτ =
    m c² (φ − φ0)/(A + 2R): an exact identity the quadrature must meet (the
    tolerance covers the 16-point rule on 10-s pieces of a C¹ integrand)."""
    s = TABLE3
    tr = integrate_launch(s, eta, breakpoints=[2e9], stop_at_vf=False, dt_out=7.0)
    dphi = np.arctanh(tr.beta[-1]) - np.arctanh(tr.beta[0])
    expected = s.mass * C**2 * dphi / (s.absorptivity + 2 * s.reflectivity)
    assert tr.energy_sail_frame == pytest.approx(expected, rel=1e-9)


def test_energies_do_not_depend_on_output_interval():
    a = integrate_launch(TABLE3, smooth, stop_at_vf=False, dt_out=1.0)
    b = integrate_launch(TABLE3, smooth, stop_at_vf=False, dt_out=37.5)
    assert a.energy_delivered == b.energy_delivered and a.energy_sail_frame == b.energy_sail_frame
