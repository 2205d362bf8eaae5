"""Return-light radiometry: photon and power bookkeeping of the drive light reflected
by the receding sail, Planck radiometry of the sail, and the backgrounds a
wave-front sensor at the projector sees. Doppler factors come from
:mod:`waveoptics.relativity`, the reflector from :mod:`waveoptics.reflection`, the
wave-optics collection from :mod:`waveoptics.collection` (their names are also
re-exported here, as before the split).

*Photons.* Let Ṅ0 = P_b λ0/(hc) be the lab-time rate of drive photons, emitted at
the projector, that land on the sail (P_b: power coupled to the sail, counted at the
projector as in seed eq. 7). Photons emitted during dt_e reach the receding sail
during dt = dt_e/(1−β): the lab-time interception rate is Ṅ0 (1−β). In the sail
frame (dτ = dt/γ) the rate is Ṅ0 (1−β) γ = Ṅ0/D, each photon carrying
E_s = E0/D, so the sail-frame incident power is P'_s = P_b/D² = P_b (1−β)/(1+β)
(seed eq. 9). There photon number is conserved: R Ṅ0/D are reflected, A Ṅ0/D
absorbed and T Ṅ0/D transmitted, R + A + T = 1. The reflected photons leave at the
lab-time rate R Ṅ0 (1−β) (divide by γ again) and, being emitted by a source that
recedes during the emission, arrive at the projector spread over dt(1+β): the arrival
rate is R Ṅ0 (1−β)/(1+β) = R Ṅ0/D². Each carries E_r = E0/D² (two Doppler
shifts). Hence

    Ṅ_return = R Ṅ0 (1−β)/(1+β),   P_return = Ṅ_return E_r = R P_b ((1−β)/(1+β))²,

one factor (1−β)/(1+β) for the photon rate (interception (1−β) × emission spacing
1/(1+β)) and one for the photon energy (D⁻¹ at each of the two Doppler shifts).
P_return λ_r/(hc) = Ṅ_return closes the bookkeeping. Lab energy check for a perfect
mirror: intercepted minus reflected lab power, P_b(1−β) − R P_b (1−β)²/(1+β), equals
the work rate F v with F = 2R P'_s/c (the longitudinal force is frame invariant).

*Backgrounds.* Sail thermal emission (Planck, emissivity = A unless given; only the
face towards the projector is seen, though both faces radiate for the thermal
balance), observed at the projector with the photon-flux Doppler factor D⁻³, in the
sensing band; and unshifted drive light scattered back into the sensor, through a
top-hat filter centred on λ_r.

References
----------
Einstein, A., Ann. Phys. 17, 891 (1905), §7–8 (Doppler shift and reflection from a
moving mirror); Rybicki & Lightman, *Radiative Processes in Astrophysics* (1979),
§4.9 (I_ν/ν³ invariant: photon flux ∝ Doppler factor³); Goodman, *Introduction to
Fourier Optics*, 3rd ed., eqs. 4-17 and 4-26 (Fresnel integral, Airy pattern);
Born & Wolf, *Principles of Optics*, §8.5.2 (encircled energy); Widger & Woodall,
Bull. Am. Meteorol. Soc. 57, 1217 (1976) (series for the Planck integral).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import constants as const

from ._units import positive, to_si
from .collection import ReturnCollection, airy_encircled, collect, return_light, sail_plane_field
from .errors import ParameterError
from .reflection import (SailModel, _fractions, diffuse_collected_fraction, diffuse_irradiance, reflected_field,
                         surface_figure)
from .relativity import (_array, _out, beta_for_shift, crossing_time, doppler_factor, earth_rotation_velocity,
                         point_ahead_angle, return_photon_fraction, return_shift, return_wavelength,
                         sail_wavelength)

__all__ = [
    "doppler_factor", "sail_wavelength", "return_wavelength", "return_shift", "beta_for_shift",
    "crossing_time", "SailBudget", "sail_frame_budget", "return_photon_fraction", "return_power",
    "photon_rate", "return_photon_rate", "planck_radiance", "planck_photon_radiance",
    "band_photon_radiance", "thermal_photon_rate", "TopHatFilter", "leak_photon_rate",
    "point_ahead_angle", "earth_rotation_velocity", "SailModel", "surface_figure",
    "diffuse_irradiance", "diffuse_collected_fraction", "reflected_field", "collect",
    "ReturnCollection", "airy_encircled", "sail_plane_field", "return_light",
]

_H = const.h  # Planck constant [J s] (exact, scipy.constants)
_C = const.c  # speed of light [m/s]
_K = const.k  # Boltzmann constant [J/K]


# ----------------------------------------------------------------------------- photons
@dataclass(frozen=True)
class SailBudget:
    """Photon and power budget of the sail in its own frame (rates per proper second).

    Attributes
    ----------
    incident_rate, reflected_rate, absorbed_rate, transmitted_rate : float or ndarray
        Photon rates [1/s] (proper time of the sail).
    incident_power, reflected_power, absorbed_power, transmitted_power : float or ndarray
        Powers [W] in the sail frame.
    photon_energy : float or ndarray
        Energy of one drive photon in the sail frame, hc/λ_s [J].
    """

    incident_rate: object
    reflected_rate: object
    absorbed_rate: object
    transmitted_rate: object
    incident_power: object
    reflected_power: object
    absorbed_power: object
    transmitted_power: object
    photon_energy: object


def sail_frame_budget(power, wavelength, beta, *, reflectivity, absorptivity) -> SailBudget:
    """Sail-frame photon budget for drive power ``power`` landing on the sail.

    Incident photon rate Ṅ' = (P_b λ0/hc)/D (proper time), photon energy E0/D, so
    P'_s = P_b/D²; reflected, absorbed and transmitted rates are R, A and T = 1 − R − A
    times Ṅ' (photon number conserved; the mirror re-emits at λ_s in its frame).

    Parameters
    ----------
    power : float, array or Quantity
        P_b, power coupled to the sail counted at the projector (seed eq. 7) [W].
    wavelength : float or Quantity
        Drive wavelength λ0 [m].
    beta : float or array
        v/c.
    reflectivity, absorptivity : float
        R and A of the sail (T = 1 − R − A).

    References
    ----------
    Module notes; seed eq. 9 (P'_s = P_b (1−β)/(1+β)).
    """
    p = _array(power, "W", "power")
    r, a, t = _fractions(reflectivity, absorptivity)
    d = np.asarray(doppler_factor(beta))
    e_s = _H * _C / (positive(wavelength, "m", "wavelength") * d)
    n_inc = p * positive(wavelength, "m", "wavelength") / (_H * _C) / d
    rates = [n_inc, r * n_inc, a * n_inc, t * n_inc]
    return SailBudget(*(_out(x) for x in rates), *(_out(x * e_s) for x in rates), _out(e_s))


def return_power(power, beta, *, reflectivity, collected_fraction=1.0):
    """Reflected power arriving at the projector, R P_b ((1−β)/(1+β))² f_c [W].

    Parameters
    ----------
    power : float, array or Quantity
        P_b, drive power landing on the sail (projector count) [W].
    beta : float or array
        v/c at the reflection.
    reflectivity : float
        R (hemispherical: specular + diffuse).
    collected_fraction : float or array
        Fraction of the reflected power that the receiver collects (1: all of it).

    References
    ----------
    Module notes (one (1−β)/(1+β) for the photon rate, one for the photon energy).
    """
    p = _array(power, "W", "power")
    r, _, _ = _fractions(reflectivity, 0.0)
    f = np.asarray(return_photon_fraction(beta))
    return _out(r * p * f * f * _array(collected_fraction, "", "collected_fraction"))


def photon_rate(power, wavelength):
    """Photon rate of monochromatic power, P λ/(hc) [1/s]."""
    return _out(_array(power, "W", "power") * _array(wavelength, "m", "wavelength") / (_H * _C))


def return_photon_rate(power, wavelength, beta, *, reflectivity, collected_fraction=1.0):
    """Reflected photons per second arriving at the projector,
    R (P_b λ0/hc) (1−β)/(1+β) f_c = P_return λ_r/(hc) [1/s]."""
    p_ret = return_power(power, beta, reflectivity=reflectivity, collected_fraction=collected_fraction)
    return photon_rate(p_ret, return_wavelength(wavelength, beta))


# ----------------------------------------------------------------------------- thermal
def planck_radiance(wavelength, temperature):
    """Planck spectral radiance B_λ = 2hc²/λ⁵ / (e^{hc/λkT} − 1) [W m⁻² sr⁻¹ m⁻¹].

    References
    ----------
    Planck (1901); Rybicki & Lightman (1979) eq. 1.52.
    """
    lam = _array(wavelength, "m", "wavelength")
    x = _H * _C / (lam * positive(temperature, "K", "temperature") * _K)
    return _out(2 * _H * _C**2 / lam**5 * np.exp(-x) / -np.expm1(-x))


def planck_photon_radiance(wavelength, temperature):
    """Photon spectral radiance N_λ = B_λ λ/(hc) = 2c/λ⁴ / (e^{hc/λkT} − 1) [s⁻¹ m⁻² sr⁻¹ m⁻¹]."""
    lam = _array(wavelength, "m", "wavelength")
    return _out(np.asarray(planck_radiance(lam, temperature)) * lam / (_H * _C))


def _photon_tail(x: np.ndarray) -> np.ndarray:
    """∫_x^∞ t²/(e^t − 1) dt = Σ_n e^{−nx} (x²/n + 2x/n² + 2/n³) (Widger & Woodall 1976);
    terms are summed until e^{−nx} < 1e-18 (x >= 0.02 needs <= 2100 terms)."""
    x = np.asarray(x, dtype=float)
    if np.any(x < 0.02):
        raise ParameterError("band_photon_radiance: hc/(λkT) < 0.02 (far Rayleigh-Jeans tail) is not "
                             "supported; use a shorter wavelength or a lower temperature")
    n_max = int(math.ceil(42.0 / float(np.min(x)))) + 1
    n = np.arange(1, n_max + 1, dtype=float)
    xx = x[..., None]
    return np.sum(np.exp(-n * xx) * (xx**2 / n + 2 * xx / n**2 + 2 / n**3), axis=-1)


def band_photon_radiance(wavelength_min, wavelength_max, temperature):
    """Photon radiance of a blackbody in the band [λ1, λ2]: ∫ N_λ dλ [s⁻¹ m⁻² sr⁻¹].

    = 2 (kT)³/(h³c²) [G(x2) − G(x1)], x = hc/(λkT), G(x) = ∫_x^∞ t²/(e^t−1) dt by the
    exponential series (exact, no quadrature; the whole spectrum gives 2 ζ(3) Γ(3)... =
    4ζ(3)(kT)³/(h³c²)). Vectorised over the band edges.

    References
    ----------
    Widger & Woodall (1976); Rybicki & Lightman (1979) §1.5.
    """
    t = positive(temperature, "K", "temperature")
    lo = _array(wavelength_min, "m", "wavelength_min")
    hi = _array(wavelength_max, "m", "wavelength_max")
    if np.any(lo <= 0) or np.any(hi < lo):
        raise ParameterError("band edges must satisfy 0 < wavelength_min <= wavelength_max")
    scale = 2 * (_K * t) ** 3 / (_H**3 * _C**2)
    x_short, x_long = _H * _C / (lo * _K * t), _H * _C / (hi * _K * t)
    return _out(scale * (_photon_tail(x_long) - _photon_tail(x_short)))


def thermal_photon_rate(beta, z, *, wavelength_min, wavelength_max, temperature, sail_diameter,
                        collecting_area, emissivity):
    """Sail thermal photons per second collected at the projector in [λ1, λ2] [1/s].

    Ṅ = ε A_s (A_c/z²) D⁻³ ∫_{λ1/D}^{λ2/D} N_λ(λ', T_s) dλ', D = √((1+β)/(1−β)):
    the sail-frame photon radiance of the face towards the projector (emissivity ε,
    normal emission) over the sail-frame band, times the sail's solid angle seen from
    the projector, with the photon-flux Doppler factor D⁻³ (n_ν/ν² invariant: D⁻² from
    the spectral density and solid-angle aberration, D⁻¹ from the band width; or:
    aberration D⁻², proper-time rate 1/γ and emission spacing 1/(1+β) give D⁻³).

    Parameters
    ----------
    beta, z : float or array
        v/c and distance [m] at emission.
    wavelength_min, wavelength_max : float or array
        Sensing band at the projector [m].
    temperature : float or Quantity
        Sail temperature T_s [K].
    sail_diameter : float
        D_s [m].
    collecting_area : float
        Projector collecting area A_c [m²].
    emissivity : float
        ε of the front face (default in callers: the absorptivity A, Kirchhoff).

    References
    ----------
    Rybicki & Lightman (1979) §4.9 (I_ν/ν³ invariant).
    """
    d = np.asarray(doppler_factor(beta))
    zz = _array(z, "m", "z")
    lo = _array(wavelength_min, "m", "wavelength_min") / d
    hi = _array(wavelength_max, "m", "wavelength_max") / d
    a_s = math.pi * positive(sail_diameter, "m", "sail_diameter") ** 2 / 4
    a_c = positive(collecting_area, "m2", "collecting_area")
    eps = to_si(emissivity, "", "emissivity")
    if not 0 <= eps <= 1:
        raise ParameterError(f"emissivity must be in [0, 1], got {eps!r}")
    n_band = np.asarray(band_photon_radiance(lo, hi, temperature))
    return _out(eps * a_s * a_c / zz**2 * n_band / d**3)


# ----------------------------------------------------------------------------- filter, leak
@dataclass(frozen=True)
class TopHatFilter:
    """Top-hat band-pass filter.

    Attributes
    ----------
    bandwidth : float
        Full width of the pass band [m].
    peak_transmission : float
        Transmission inside the band.
    optical_density : float
        Out-of-band rejection OD: transmission 10^(−OD) outside the band.
    """

    bandwidth: float
    peak_transmission: float = 1.0
    optical_density: float = 6.0

    def __post_init__(self):
        object.__setattr__(self, "bandwidth", positive(self.bandwidth, "m", "bandwidth"))
        if not 0 < self.peak_transmission <= 1:
            raise ParameterError(f"peak_transmission must be in (0, 1], got {self.peak_transmission!r}")
        if not self.optical_density >= 0:
            raise ParameterError(f"optical_density must be >= 0 (e.g. 6), got {self.optical_density!r}")

    def transmission(self, wavelength, centre):
        """Transmission at ``wavelength`` of the filter centred on ``centre`` [dimensionless]."""
        lam = _array(wavelength, "m", "wavelength")
        c = _array(centre, "m", "centre")
        inside = np.abs(lam - c) <= 0.5 * self.bandwidth
        return _out(np.where(inside, self.peak_transmission, 10.0 ** -self.optical_density))

    def band(self, centre) -> tuple:
        """Pass-band edges (λ1, λ2) [m] for the filter centred on ``centre``."""
        c = _array(centre, "m", "centre")
        return _out(c - 0.5 * self.bandwidth), _out(c + 0.5 * self.bandwidth)


def leak_photon_rate(drive_power, wavelength, centre, *, filter: TopHatFilter, backscatter_fraction):
    """Unshifted drive photons reaching the sensor through the filter [1/s].

    Ṅ_leak = f_bs P_l (λ0/hc) T_filter(λ0; centred on λ_r). ``backscatter_fraction``
    f_bs is the fraction of the transmitted drive power that is scattered back into the
    wave-front sensor's field at λ0 (atmospheric and optics backscatter); the seed gives
    no value, so callers must choose one and say so.
    """
    f = to_si(backscatter_fraction, "", "backscatter_fraction")
    if not 0 <= f <= 1:
        raise ParameterError(f"backscatter_fraction must be in [0, 1], got {f!r}")
    lam0 = positive(wavelength, "m", "wavelength")
    t = np.asarray(filter.transmission(lam0, centre))
    return _out(f * np.asarray(photon_rate(drive_power, lam0)) * t)
