"""Thermal balance of a thin sail, the temperature-limited (throttled) power, and the
constant-force closed form the throttled launch starts with (SI floats).

Conduction along a sub-micrometre sheet is negligible against the radiation from its
two faces, and its heat capacity per area is tiny (equilibrium within milliseconds), so
every point sits at its local radiative equilibrium: absorbed flux per surface area
A I_s cos Θ = σ (ε_f + ε_b) T⁴ (both faces radiate to cold space), I_s the sail-frame
irradiance I (1 − β)/(1 + β). The hottest point follows the peak irradiance.

References
----------
PHYSICS.md "The sail in the beam"; Atwater et al., Nat. Mater. 17, 861 (2018) (A ≲ 1e-5
needed at GW beams); Parkin, Acta Astronaut. 152, 370 (2018), arXiv:1805.01306
(power throttled early to cap the temperature: a constant-acceleration opening);
Rindler, *Relativity* (2006) §3 (hyperbolic motion under a constant proper force).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.constants import Stefan_Boltzmann as SIGMA
from scipy.constants import c as C

from .sail import check_finite

__all__ = ["SIGMA", "equilibrium_temperature", "irradiance_limit", "doppler_power_factor",
           "throttled_power", "constant_force_motion"]


def _emissivities(emissivity_front, emissivity_back) -> float:
    ef = check_finite(emissivity_front, "emissivity_front", low=0.0, high=1.0, low_open=True)
    eb = check_finite(emissivity_back, "emissivity_back", low=0.0, high=1.0, low_open=True)
    return ef + eb


def equilibrium_temperature(irradiance, absorptivity: float, emissivity_front: float = 1.0,
                            emissivity_back: float = 1.0, *, beta: float = 0.0, cos_incidence=1.0):
    """T = (A I_s cos Θ / (σ (ε_f + ε_b)))^{1/4} [K].

    Parameters
    ----------
    irradiance : float or array
        Lab-frame irradiance per area normal to the beam [W/m²], >= 0.
    absorptivity : float
        A in [0, 1].
    emissivity_front, emissivity_back : float
        Hemispherical emissivities in (0, 1].
    beta : float
        v/c in [0, 1): I_s = I (1 − β)/(1 + β).
    cos_incidence : float or array
        cos Θ of the local surface (1 at normal incidence).
    """
    a = check_finite(absorptivity, "absorptivity", low=0.0, high=1.0)
    i = np.asarray(irradiance, dtype=float)
    if not np.all(np.isfinite(i)) or np.any(i < 0):
        raise ValueError("irradiance must be finite and >= 0 [W/m^2]")
    q = a * i * doppler_power_factor(beta) * np.asarray(cos_incidence, dtype=float)
    t = (q / (SIGMA * _emissivities(emissivity_front, emissivity_back))) ** 0.25
    return float(t) if np.ndim(t) == 0 else t


def irradiance_limit(max_temperature: float, absorptivity: float, emissivity_front: float = 1.0,
                     emissivity_back: float = 1.0) -> float:
    """Largest sail-frame irradiance [W/m²] keeping T <= ``max_temperature`` [K]:
    σ (ε_f + ε_b) T⁴ / A (inf for A = 0)."""
    t = check_finite(max_temperature, "max_temperature", low=0.0, low_open=True)
    a = check_finite(absorptivity, "absorptivity", low=0.0, high=1.0)
    return math.inf if a == 0 else SIGMA * _emissivities(emissivity_front, emissivity_back) * t**4 / a


def doppler_power_factor(beta):
    """(1 − β)/(1 + β): sail-frame over lab power of a receding sail (seed eq. 9)."""
    b = np.asarray(beta, dtype=float)
    if not np.all(np.isfinite(b)) or np.any(b < 0) or np.any(b >= 1):
        raise ValueError(f"beta must be finite with 0 <= beta < 1, got {beta!r}")
    out = (1 - b) / (1 + b)
    return float(out) if np.ndim(out) == 0 else out


def throttled_power(laser_power: float, peak_per_watt: float, beta: float, limit: float) -> float:
    """Lab power [W] that keeps the sail-frame peak irradiance at or below ``limit``:
    min(P_l, limit / (peak_per_watt (1 − β)/(1 + β))).

    Parameters
    ----------
    laser_power : float
        Unthrottled power P_l [W].
    peak_per_watt : float
        Lab peak irradiance on the sail per watt of laser power [1/m²] (η_a included).
    beta : float
        v/c.
    limit : float
        Sail-frame irradiance limit [W/m²] (:func:`irradiance_limit`).
    """
    if peak_per_watt <= 0 or not math.isfinite(limit):
        return laser_power
    return min(laser_power, limit / (peak_per_watt * doppler_power_factor(beta)))


def constant_force_motion(force: float, mass: float, beta0: float, t):
    """β(t) and z(t) − z0 [m] under a constant axial force F [N] on rest mass m [kg]:
    γβ = γ0β0 + F t/(m c), z − z0 = (m c²/F)(γ − γ0) (hyperbolic motion; F is the same
    in the lab and the instantaneous rest frame for a force along the motion)."""
    f = check_finite(force, "force", low=0.0, low_open=True)
    m = check_finite(mass, "mass", low=0.0, low_open=True)
    b0 = check_finite(beta0, "beta0", low=0.0, high=1.0, high_open=True)
    g0 = 1 / math.sqrt(1 - b0 * b0)
    p = g0 * b0 + f * np.asarray(t, dtype=float) / (m * C)
    gamma = np.sqrt(1 + p * p)
    return p / gamma, m * C * C / f * (gamma - g0)
