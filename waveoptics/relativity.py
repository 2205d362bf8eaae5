"""Relativistic kinematics of the light between the projector and the receding sail:
Doppler factors, the reflected wavelength, the point-ahead angle. The one source of
truth for these formulas in :mod:`waveoptics` (the radiometry, reflection and
collection modules import them).

The sail recedes from the projector at β = v/c (lab frame = projector frame). Write
D = √((1+β)/(1−β)) for the one-way Doppler factor. The sail receives λ_s = λ0 D
(receding observer); the mirror at rest in its own frame re-emits λ_s, which the
projector receives from a receding source as λ_r = λ_s D = λ0 D² = λ0 (1+β)/(1−β);
Δλ = λ_r − λ0 = 2β λ0/(1−β).

``kinematics`` (whose time-series columns need D as well) must not import
``waveoptics`` (the physics packages are independent, tests/test_architecture.py), so it
keeps its own two-line copy of D with a comment naming that rule; ``lightsail``
composes the two where a result needs both.

References
----------
Einstein, A., Ann. Phys. 17, 891 (1905), §7–8 (Doppler shift and reflection from a
moving mirror); Hardy, *Adaptive Optics for Astronomical Telescopes* (1998), §7.4
(point-ahead angle).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import constants as const

from ._units import positive, si_array, to_si
from .errors import ParameterError

__all__ = ["doppler_factor", "sail_wavelength", "return_wavelength", "return_shift", "beta_for_shift",
           "return_photon_fraction", "crossing_time", "earth_rotation_velocity", "point_ahead_angle"]

_C = const.c  # speed of light [m/s] (exact, scipy.constants)
_OMEGA_EARTH = 7.2921150e-5  # sidereal rotation rate [rad/s] (IERS Conventions 2010)
_R_EARTH = 6378137.0  # equatorial radius [m] (WGS 84)


def _array(value, unit, name: str) -> np.ndarray:
    """``value`` (number, array or Quantity) as a finite float array in SI ``unit``."""
    return si_array(value, unit, name)


def _beta(beta) -> np.ndarray:
    b = _array(beta, "", "beta")
    if np.any(np.abs(b) >= 1):
        raise ParameterError("beta = v/c must satisfy |beta| < 1 (a sail slower than light)")
    return b


def _out(x: np.ndarray):
    return float(x) if np.ndim(x) == 0 else x


# ----------------------------------------------------------------------------- Doppler
def doppler_factor(beta):
    """One-way Doppler factor D = √((1+β)/(1−β)) for a receding sail [dimensionless].

    References
    ----------
    Einstein (1905) §7 (longitudinal relativistic Doppler effect).
    """
    b = _beta(beta)
    return _out(np.sqrt((1 + b) / (1 - b)))


def sail_wavelength(wavelength, beta):
    """Drive wavelength received at the receding sail, λ_s = λ0 √((1+β)/(1−β)) [m]."""
    lam = _array(wavelength, "m", "wavelength")
    return _out(lam * np.asarray(doppler_factor(beta)))


def return_wavelength(wavelength, beta):
    """Reflected wavelength received back at the projector, λ_r = λ0 (1+β)/(1−β) [m].

    Two Doppler shifts: reception by the receding sail and re-emission by it.
    """
    lam = _array(wavelength, "m", "wavelength")
    b = _beta(beta)
    return _out(lam * (1 + b) / (1 - b))


def return_shift(wavelength, beta):
    """Δλ = λ_r − λ0 = 2β λ0/(1−β) [m] (no cancellation at small β)."""
    lam = _array(wavelength, "m", "wavelength")
    b = _beta(beta)
    return _out(2 * b * lam / (1 - b))


def beta_for_shift(wavelength, separation) -> float:
    """β at which Δλ equals ``separation``: β = Δ/(2λ0 + Δ) [dimensionless]."""
    lam = positive(wavelength, "m", "wavelength")
    sep = positive(separation, "m", "separation")
    return sep / (2 * lam + sep)


def crossing_time(t, y, level) -> float | None:
    """First time at which the sampled y(t) reaches ``level`` (linear interpolation
    between the bracketing samples) [s]; None when y stays below it, t[0] if y[0] is
    already at or above it."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    above = np.nonzero(y >= level)[0]
    if above.size == 0:
        return None
    i = int(above[0])
    if i == 0:
        return float(t[0])
    f = (level - y[i - 1]) / (y[i] - y[i - 1])
    return float(t[i - 1] + f * (t[i] - t[i - 1]))


def return_photon_fraction(beta):
    """Photons arriving at the projector per drive photon landing on the sail, per unit
    reflectivity: (1−β)/(1+β) (interception (1−β) × emission spacing 1/(1+β))."""
    b = _beta(beta)
    return _out((1 - b) / (1 + b))



# ----------------------------------------------------------------------------- point-ahead
def earth_rotation_velocity(latitude, launch_angle) -> float:
    """Transverse velocity of the projector from Earth's rotation, v_⊥ = Ω_E R_E cos φ sin ψ [m/s].

    ``launch_angle`` ψ is the angle between the line of sight and the local eastward
    rotation velocity (90° for a line of sight in the meridian plane, e.g. the zenith).
    Simple model: spherical Earth of equatorial radius, the sail's own transverse
    velocity neglected.

    References
    ----------
    IERS Conventions (2010) (Ω_E = 7.292115e-5 rad/s); WGS 84 (R_E = 6378137 m).
    """
    phi = to_si(latitude, "rad", "latitude")
    psi = to_si(launch_angle, "rad", "launch_angle")
    return abs(_OMEGA_EARTH * _R_EARTH * math.cos(phi) * math.sin(psi))


def point_ahead_angle(transverse_velocity):
    """Point-ahead angle 2 v_⊥/c [rad] between the direction the return comes from and
    the direction the beam must be sent (the sail moves transversely, relative to the
    projector, during the round trip).

    References
    ----------
    Hardy, *Adaptive Optics for Astronomical Telescopes* (1998), §7.4 (point-ahead
    angle 2v/c for laser communication and beam projection).
    """
    return _out(2 * np.abs(_array(transverse_velocity, "m/s", "transverse_velocity")) / _C)
