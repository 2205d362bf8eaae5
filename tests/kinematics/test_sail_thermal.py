"""Thermal balance (kinematics.thermal), the constant-force closed form, and the
transverse simulation with seeded jitter (kinematics.stability)."""

import math

import numpy as np
import pytest
from scipy.constants import Stefan_Boltzmann as SIGMA
from scipy.constants import c as C
from scipy.integrate import solve_ivp

from kinematics.sail import MassProperties
from kinematics.stability import linear_loads, ou_process, simulate_transverse
from kinematics.thermal import (constant_force_motion, equilibrium_temperature, irradiance_limit,
                                throttled_power)


def test_equilibrium_temperature_is_stefan_boltzmann():
    """A I = σ(ε_f + ε_b) T⁴: a black sheet absorbing 2σ(300 K)⁴ sits at 300 K."""
    t = equilibrium_temperature(2 * SIGMA * 300.0**4, 1.0)
    assert t == pytest.approx(300.0, rel=1e-14)
    assert equilibrium_temperature(1e9, 1e-3, 0.5, 0.5) == pytest.approx((1e6 / SIGMA) ** 0.25, rel=1e-14)
    # sail frame: I (1 − β)/(1 + β)
    assert equilibrium_temperature(1e9, 1e-3, beta=0.6) == pytest.approx((1e6 * 0.25 / (2 * SIGMA)) ** 0.25)


def test_irradiance_limit_inverts_the_temperature():
    lim = irradiance_limit(1500.0, 1e-3, 0.3, 0.8)
    assert equilibrium_temperature(lim, 1e-3, 0.3, 0.8) == pytest.approx(1500.0, rel=1e-14)


def test_table3_sail_cannot_be_at_100_kelvin():
    """35 GW spread evenly over the 2 m sail with A = 0.001 and black faces (the coolest
    possible emitter) is (A P/(π a²)/(2σ))^{1/4} ≈ 3.15e3 K, not the table's 100 K."""
    t = equilibrium_temperature(35e9 / math.pi, 1e-3)
    assert t == pytest.approx((1e-3 * 35e9 / math.pi / (2 * SIGMA)) ** 0.25, rel=1e-14)
    assert 3100 < t < 3200


def test_throttled_power_caps_the_sail_frame_peak():
    lim = irradiance_limit(1000.0, 1e-3)
    p = throttled_power(35e9, 1 / math.pi, 0.1, lim)
    assert p * (1 / math.pi) * 0.9 / 1.1 == pytest.approx(lim, rel=1e-14)
    assert throttled_power(1.0, 1 / math.pi, 0.0, lim) == 1.0


def test_constant_force_closed_form_matches_integration():
    """d(γβ)/dt = F/(m c), dz/dt = cβ integrated by DOP853 at rtol 1e-12."""
    f, m, b0 = 200.0, 1e-3, 2e-5
    sol = solve_ivp(lambda t, y: [f / (m * C), C * y[0] / math.sqrt(1 + y[0] ** 2)], (0, 100.0),
                    [b0 / math.sqrt(1 - b0 * b0), 0.0], method="DOP853", rtol=1e-12, atol=[1e-18, 1e-6],
                    dense_output=True)
    t = np.linspace(1, 100, 7)
    beta, z = constant_force_motion(f, m, b0, t)
    p, zz = sol.sol(t)
    assert np.allclose(beta, p / np.sqrt(1 + p * p), rtol=1e-10)
    assert np.allclose(z, zz, rtol=1e-9)


def test_ou_process_is_unit_variance_with_the_right_correlation():
    """Stationary unit variance: 2 × 20000 samples at Δt = τ/2 (effective sample size
    ~ N (1 − ρ)/(1 + ρ) ≈ 9800 per axis) give a standard error ≈ √(2/9800) ≈ 0.014 of
    the variance: two-sided 5σ bounds. Lag-1 correlation e^{−1/2} within 5 × 0.01."""
    times = np.arange(20000) * 0.5
    x = ou_process(times, 1.0, np.random.default_rng(3))
    var = x.var(axis=0)
    assert np.all(np.abs(var - 1) < 5 * 0.014)
    lag1 = np.mean(x[1:] * x[:-1], axis=0) / var
    assert np.all(np.abs(lag1 - math.exp(-0.5)) < 0.05)


MP = MassProperties(1e-3, 0.0, (2.5e-4, 2.5e-4, 5e-4), math.pi)


def test_transverse_simulation_matches_harmonic_oscillator():
    """K = diag(k, k, kθ, kθ) > 0: x(t) = x0 cos(√(k/m) t); RK4 at ω Δt = 0.05 has a phase
    error (ωΔt)⁵/120 per step, (ωΔt)⁴ ω t/120 = 3.3e-6 rad over 10 periods (x0 × that
    = 3.3e-8 m; tolerance 1.5× it)."""
    k = np.diag([10.0, 10.0, 1e-2, 1e-2])
    omega = math.sqrt(10.0 / 1e-3)
    times = np.linspace(0, 20 * math.pi / omega, int(20 * math.pi / 0.05) + 1)
    run = simulate_transverse(linear_loads(k), MP, 1.0, times, q0=(0.01, 0, 0, 0))
    bound = 1.5 * 0.01 * 0.05**4 * omega * times[-1] / 120
    assert np.max(np.abs(run.q[:, 0] - 0.01 * np.cos(omega * times))) < bound
    assert run.t_leave is None


def test_unstable_sail_leaves_the_beam_near_the_growth_time():
    """K = −k: x = x0 cosh(s t), s = √(k/m): leaves the rim a when x0 cosh(s t) = a."""
    k = np.diag([-10.0, -10.0, 1e-2, 1e-2])
    s = math.sqrt(10.0 / 1e-3)
    times = np.linspace(0, 0.2, 4001)
    run = simulate_transverse(linear_loads(k), MP, 1.0, times, q0=(1e-3, 0, 0, 0))
    assert run.t_leave == pytest.approx(math.acosh(1e3) / s, abs=2 * (times[1] - times[0]))


def test_jitter_is_reproducible_from_the_generator():
    k = np.diag([10.0, 10.0, 1e-2, 1e-2])
    times = np.linspace(0, 0.5, 501)
    runs = [simulate_transverse(linear_loads(k), MP, 1.0, times,
                                beam_center=1e-3 * ou_process(times, 0.05, np.random.default_rng(7)))
            for _ in range(2)]
    assert np.array_equal(runs[0].q, runs[1].q) and np.max(np.abs(runs[0].q[:, 0])) > 0
