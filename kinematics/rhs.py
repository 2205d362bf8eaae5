"""The seed's launch equations (eqs. 7–12) as a pure right-hand side in (z, rapidity).

The seed writes, for a sail of rest mass m driven by a beam of power P_l,

    P_b = η_a η_b(z) P_l                                   (7)
    β = v / c                                              (8)
    P'_s = P_b (1 − β)/(1 + β)                             (9)
    F_s = P'_s (A + 2R) / c                                (10)
    γ = (1 − β²)^(−1/2)                                    (11)
    dβ/dt = P_b (1 − β)/(1 + β) (A + 2R) / (γ³ m c²)       (12)

State: distance z [m] and rapidity φ = artanh β [dimensionless]. Why φ rather than
v or γβ:

* β = tanh φ is < 1 for every finite φ, so no step of any solver can carry the sail
  to or past c (with v as the state an overshooting trial step gives γ = NaN).
* With γ = cosh φ and (1 − β)/(1 + β) = e^(−2φ), eq. 12 becomes
  dφ/dt = γ² dβ/dt = k η_b(z) e^(−2φ)/cosh φ with k = η_a P_l (A + 2R)/(m c²):
  smooth, bounded and free of the 1 − β cancellation that eq. 12 suffers near c.
* Near β = 0, φ = β(1 + β²/3 + …) keeps full relative precision (the Doppler factor
  u = e^φ = 1 + β + … would lose the digits of β below 1e-16 absolute).
* The Doppler factor needed for the received wavelength and the constant-η closed
  form is simply u = √((1+β)/(1−β)) = e^φ.

β = tanh φ rounds to exactly 1.0 in float64 only beyond φ ≈ 18.7 (1 − β < 1.1e−16),
i.e. 6kt > 2e24 (u = e^φ ≈ (6kt)^(1/3), see :mod:`kinematics.analytic`): far beyond any
beamed launch.

References
----------
Seed paper eqs. 7–12; rapidity form of relativistic rectilinear motion, e.g.
W. Rindler, *Relativity: Special, General, and Cosmological* (2006), §3.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import constants

__all__ = ["C", "launch_rhs", "rapidity_rate", "state_from_velocity", "velocity_from_state"]

C = float(constants.c)
"""Speed of light [m/s]."""


def rapidity_rate(eta_b, phi, accel_scale: float):
    """dφ/dt = (a_s/c) η_b e^(−2φ)/cosh φ [1/s] (seed eq. 12 times γ²).

    Parameters
    ----------
    eta_b : float or array
        Beam transfer efficiency η_b at the sail [dimensionless].
    phi : float or array
        Rapidity φ = artanh β [dimensionless].
    accel_scale : float
        a_s = η_a P_l (A + 2R)/(m c), the acceleration at η_b = 1, β = 0 [m/s²].

    References
    ----------
    Seed paper eq. 12 with γ = cosh φ, (1 − β)/(1 + β) = e^(−2φ).
    """
    with np.errstate(over="ignore"):  # trial stages may probe huge φ: the rate is then 0
        return (accel_scale / C) * eta_b * 2.0 / (np.exp(3.0 * phi) + np.exp(phi))


def launch_rhs(t: float, y, eta, accel_scale: float) -> np.ndarray:
    """Right-hand side d(z, φ)/dt of the seed's eqs. 7–12 (pure; for ``solve_ivp``).

    Parameters
    ----------
    t : float
        Time [s] (unused: the system is autonomous).
    y : sequence of 2 floats
        State (z [m], φ [dimensionless]).
    eta : callable
        η_b(z): beam transfer efficiency at distance z [m], in [0, 1].
    accel_scale : float
        η_a P_l (A + 2R)/(m c) [m/s²].

    Returns
    -------
    numpy.ndarray
        (dz/dt [m/s], dφ/dt [1/s]).

    Raises
    ------
    ValueError
        If η(z) is not a finite number in [0, 1] (a NaN would stall the solver).

    References
    ----------
    Seed paper eqs. 7–12.
    """
    z, phi = y
    eta_b = float(eta(z))
    if not 0.0 <= eta_b <= 1.0 + 1e-12:
        raise ValueError(f"eta_b must be a finite number in [0, 1], got {eta_b!r} at z = {float(z)!r} m")
    return np.array([C * math.tanh(phi), rapidity_rate(eta_b, phi, accel_scale)])


def state_from_velocity(z, v) -> np.ndarray:
    """State (z [m], φ) from distance z [m] and velocity v [m/s], |v| < c."""
    if not abs(v) < C:
        raise ValueError(f"velocity must satisfy |v| < c = {C} m/s, got {v!r} m/s")
    return np.array([float(z), math.atanh(v / C)])


def velocity_from_state(y) -> float:
    """Velocity v = c tanh φ [m/s] from a state (z, φ)."""
    return C * math.tanh(y[1])
