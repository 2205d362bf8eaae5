"""Return-light radiometry: the drive light reflected by the receding sail, Doppler
shifted, as a wave-front-sensing beacon at the projector.

Frames and bookkeeping
----------------------
The sail recedes from the projector at β = v/c (lab frame = projector frame). Write
D = √((1+β)/(1−β)) for the one-way Doppler factor.

*Wavelengths.* The sail receives λ_s = λ0 D (receding observer); the mirror at rest in
its own frame re-emits λ_s, which the projector receives from a receding source as
λ_r = λ_s D = λ0 D² = λ0 (1+β)/(1−β); Δλ = λ_r − λ0 = 2β λ0/(1−β).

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

*Wave optics of the return.* The sail-plane field of the projector beam (any
aperture, from :func:`waveoptics.plan.execute`) is multiplied by the amplitude
reflectance √(R_spec) inside the sail disk (and by a figure-error phase 2 k_s h);
reflection from the receding mirror keeps the transverse wave vector (boost and
mirror are both longitudinal), so the physical phase pattern is kept and the
wavelength becomes λ_r: the Field's reference curvature c (carried as
exp(i k c r²/2)) becomes c λ_r/λ0 (a receding mirror opens the reflected angles by
D², Einstein 1905 §8). Unfolding the mirror, the reflected field is propagated over z
back to the projector plane with the planner, and the power inside the projector
aperture, each hexagonal segment and each wave-front-sensor sub-aperture is summed.
Early in the launch (Airy spot ≪ sail) the focused beam is imaged back onto the
aperture (inverted, magnification −D² relative to the source): the collected
fraction → 1/D⁴ ≈ 1 (near-field limit). Late (spot ≫ sail) the uniformly lit sail
radiates an Airy pattern of angular scale λ_r/D_s and a projector of radius a
collects 1 − J0²(v) − J1²(v), v = π D_s a/(λ_r z) → A_s A_b/(λ_r z)² (far-field
limit). The diffuse part of the reflectance (fraction ``diffuse_fraction`` of R) is
added incoherently with an analytic lobe: Lambertian (radiant intensity ∝ cos θ) or
Gaussian in angle.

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

from scipy import constants as const
import numpy as np

from ._units import positive, si_array, to_si
from .errors import ParameterError
from .field import Field
from .grid import Grid

__all__ = [
    "doppler_factor", "sail_wavelength", "return_wavelength", "return_shift", "beta_for_shift",
    "crossing_time", "SailBudget", "sail_frame_budget", "return_photon_fraction", "return_power",
    "photon_rate", "return_photon_rate", "planck_radiance", "planck_photon_radiance",
    "band_photon_radiance", "thermal_photon_rate", "TopHatFilter", "leak_photon_rate",
    "point_ahead_angle", "earth_rotation_velocity", "SailModel", "surface_figure",
    "diffuse_irradiance", "diffuse_collected_fraction", "reflected_field", "collect",
    "ReturnCollection", "airy_encircled", "sail_plane_field", "return_light",
]

_H = const.h  # Planck constant [J s] (CODATA, scipy.constants)
_C = const.c  # speed of light [m/s]
_K = const.k  # Boltzmann constant [J/K]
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


def _fractions(reflectivity, absorptivity) -> tuple:
    r = to_si(reflectivity, "", "reflectivity")
    a = to_si(absorptivity, "", "absorptivity")
    if r < 0 or a < 0 or r + a > 1 + 1e-12:
        raise ParameterError(f"reflectivity R = {r!r} and absorptivity A = {a!r} must be >= 0 with "
                             "R + A <= 1 (transmissivity T = 1 - R - A >= 0)")
    return r, a, max(0.0, 1.0 - r - a)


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


def return_photon_fraction(beta):
    """Photons arriving at the projector per drive photon landing on the sail, per unit
    reflectivity: (1−β)/(1+β) (interception (1−β) × emission spacing 1/(1+β))."""
    b = _beta(beta)
    return _out((1 - b) / (1 + b))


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


# ----------------------------------------------------------------------------- sail, diffuse
@dataclass(frozen=True)
class SailModel:
    """Flat circular sail: reflectance split into specular and diffuse parts.

    Attributes
    ----------
    diameter : float
        D_s [m].
    reflectivity : float
        Hemispherical reflectance R (specular + diffuse).
    absorptivity : float
        A; T = 1 − R − A.
    diffuse_fraction : float
        Fraction of R scattered diffusely (incoherently) [0, 1].
    diffuse : {"lambertian", "gaussian"}
        Angular distribution of the diffuse part.
    diffuse_width : float
        RMS angle of the Gaussian lobe (per axis) [rad].
    figure_rms : float
        RMS surface height error [m] (random, Gaussian correlation).
    figure_correlation : float
        Correlation length ℓ of the figure error, C(r) = σ² exp(−r²/ℓ²) [m].
    emissivity : float or None
        Front-face emissivity; None means the absorptivity (Kirchhoff).
    """

    diameter: float
    reflectivity: float = 0.999
    absorptivity: float = 0.001
    diffuse_fraction: float = 0.0
    diffuse: str = "lambertian"
    diffuse_width: float = 0.0
    figure_rms: float = 0.0
    figure_correlation: float = 0.0
    emissivity: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "diameter", positive(self.diameter, "m", "diameter"))
        _fractions(self.reflectivity, self.absorptivity)
        if not 0 <= self.diffuse_fraction <= 1:
            raise ParameterError(f"diffuse_fraction must be in [0, 1], got {self.diffuse_fraction!r}")
        if self.diffuse not in ("lambertian", "gaussian"):
            raise ParameterError(f"diffuse must be 'lambertian' or 'gaussian', got {self.diffuse!r}")
        if self.diffuse == "gaussian" and self.diffuse_fraction > 0 and not self.diffuse_width > 0:
            raise ParameterError("a gaussian diffuse lobe needs diffuse_width > 0 [rad], e.g. 0.01")
        for key in ("figure_rms", "figure_correlation", "diffuse_width"):
            object.__setattr__(self, key, to_si(getattr(self, key), "m" if "figure" in key else "rad", key))
        if self.figure_rms < 0 or (self.figure_rms > 0 and not self.figure_correlation > 0):
            raise ParameterError("figure_rms must be >= 0 and, when > 0, needs figure_correlation > 0 [m]")

    @property
    def transmissivity(self) -> float:
        """T = 1 − R − A."""
        return _fractions(self.reflectivity, self.absorptivity)[2]

    @property
    def front_emissivity(self) -> float:
        """Emissivity of the face towards the projector (A unless given)."""
        return self.absorptivity if self.emissivity is None else float(self.emissivity)


def surface_figure(grid: Grid, rms, correlation_length, rng: np.random.Generator) -> np.ndarray:
    """Random surface height map [m] with Gaussian autocorrelation σ² exp(−r²/ℓ²).

    White Gaussian noise filtered by H(f) = exp(−π² ℓ² f²/2) (power spectrum ∝
    exp(−π²ℓ²f²), the FT of exp(−r²/ℓ²)), scaled so the ensemble variance on the
    periodic grid is exactly σ² (Var = mean |H|² for unit white noise).

    References
    ----------
    Goodman, *Statistical Optics* (1985), §2.8 (filtered Gaussian noise).
    """
    sigma = to_si(rms, "m", "rms")
    ell = positive(correlation_length, "m", "correlation_length")
    if ell < 2 * grid.dx:
        raise ParameterError(f"correlation_length {ell:.4g} m must be >= 2 pixels ({2 * grid.dx:.4g} m); "
                             "use a finer sail grid")
    if not isinstance(rng, np.random.Generator):
        raise ParameterError("rng must be a numpy.random.Generator (e.g. numpy.random.default_rng(1))")
    fx = np.fft.fftfreq(grid.shape[1], grid.dx)[None, :]
    fy = np.fft.fftfreq(grid.shape[0], grid.dx)[:, None]
    h = np.exp(-0.5 * (math.pi * ell) ** 2 * (fx**2 + fy**2))
    noise = rng.standard_normal(grid.shape)
    surf = np.fft.ifft2(np.fft.fft2(noise) * h).real
    return surf * sigma / math.sqrt(float(np.mean(h**2)))


def diffuse_irradiance(grid: Grid, z, sail: SailModel) -> np.ndarray:
    """Projector-plane irradiance per watt of diffusely reflected power [W/m² per W].

    Lambertian: E = z²/(π d⁴), d² = z² + ρ² (radiant intensity cos θ/π, projected
    onto the plane); Gaussian lobe of rms angle σ: E = exp(−ρ²/(2σ²z²))/(2πσ²z²)
    (paraxial).

    References
    ----------
    McCluney, *Introduction to Radiometry and Photometry* (1994), §2 (Lambertian
    source, inverse-square and cosine laws).
    """
    zz = positive(z, "m", "z")
    rho2 = grid.r2()
    if sail.diffuse == "lambertian":
        return zz**2 / (math.pi * (zz**2 + rho2) ** 2)
    s2 = (sail.diffuse_width * zz) ** 2
    return np.exp(-rho2 / (2 * s2)) / (2 * math.pi * s2)


def diffuse_collected_fraction(aperture_radius, z, sail: SailModel) -> float:
    """Fraction of the diffuse power falling on a centred disk of radius a:
    a²/(a² + z²) (Lambertian, exact), 1 − exp(−a²/(2σ²z²)) (Gaussian, paraxial)."""
    a = positive(aperture_radius, "m", "aperture_radius")
    zz = positive(z, "m", "z")
    if sail.diffuse == "lambertian":
        return a * a / (a * a + zz * zz)
    return -math.expm1(-(a * a) / (2 * (sail.diffuse_width * zz) ** 2))


def airy_encircled(v):
    """Encircled power of an Airy pattern, 1 − J0²(v) − J1²(v), v = π D ρ/(λz).

    References
    ----------
    Born & Wolf, *Principles of Optics*, §8.5.2 (Rayleigh's formula).
    """
    from scipy.special import j0, j1

    vv = _array(v, "", "v")
    small = vv < 1e-3
    series = vv**2 / 4 * (1 - vv**2 / 8)  # cancellation-free for small v
    return _out(np.where(small, series, 1 - j0(vv) ** 2 - j1(vv) ** 2))


# ----------------------------------------------------------------------------- wave optics
def sail_plane_field(z, *, wavelength, aperture_diameter, sail_diameter, n: int = 256,
                     n_sail: int = 256, segment_size=None, gap=0.0, power=1.0):
    """The projector beam focused on the sail, sampled on the sail window.

    A uniform (flat-top) circular aperture, or hexagonal segments when
    ``segment_size`` is given, focused at z (curvature −1/z, carried analytically),
    propagated with :func:`waveoptics.plan.plan_for_field` / :func:`execute` onto a
    window of D_s (1 + 4/n_sail) with ``n_sail`` samples.

    Returns
    -------
    (source, sail_field, aperture) : Field, Field, ndarray or SegmentedAperture
        The source field (``power`` after the aperture), the field at the sail and the
        aperture transmission on the source grid.
    """
    from .apertures import circular, hexagonal_segmented
    from .plan import execute, plan_for_field
    from .sources import from_aperture

    zz = positive(z, "m", "z")
    db = positive(aperture_diameter, "m", "aperture_diameter")
    ds = positive(sail_diameter, "m", "sail_diameter")
    reach = db / 2 + (0.0 if segment_size is None else positive(segment_size, "m", "segment_size") / math.sqrt(3))
    grid = Grid((n, n), 2 * reach * 1.04 / n)
    if segment_size is None:
        aperture = circular(grid, db)
    else:
        aperture = hexagonal_segmented(grid, diameter=db, segment_size=segment_size, gap=gap)
    source = from_aperture(grid, wavelength, aperture, power=power, focus=zz)
    window = ds * (1 + 4.0 / n_sail)
    plan = plan_for_field(source, zz, window=window, window_dx=window / n_sail)
    return source, execute(plan, source).field, aperture


def reflected_field(incident: Field, beta, sail: SailModel, *, rng=None) -> Field:
    """Field leaving the sail towards the projector (unfolded: propagate it forward).

    data × √(R (1 − f_d)) × disk(D_s) × exp(i 2 k_s h) with k_s = 2π/λ_s (figure error
    h, sail frame), wavelength λ_r = λ0 D² and reference curvature c D² (the physical
    phase pattern kept: transverse wave vector invariant, module notes).
    """
    from .apertures import circular

    d2 = float(doppler_factor(beta)) ** 2
    amp = math.sqrt(sail.reflectivity * (1 - sail.diffuse_fraction)) * circular(incident.grid, sail.diameter)
    data = incident.data * amp
    if sail.figure_rms > 0:
        if rng is None:
            raise ParameterError("a sail with figure_rms > 0 needs rng (a numpy.random.Generator)")
        h = surface_figure(incident.grid, sail.figure_rms, sail.figure_correlation, rng)
        lam_s = incident.wavelength * math.sqrt(d2)
        data = data * np.exp(2j * (2 * math.pi / lam_s) * h)
    return Field(data, incident.grid, incident.wavelength * d2, incident.curvature * d2)


@dataclass(frozen=True, eq=False)
class ReturnCollection:
    """Return light at the projector plane for one distance.

    Powers are fractions of the power reflected by the sail (specular + diffuse,
    R × power incident on the sail).

    Attributes
    ----------
    z, beta, wavelength : float
        Distance [m], v/c, return wavelength λ_r [m].
    incident_power : float
        Power incident on the sail, per W leaving the projector aperture (η).
    collected_fraction : float
        Fraction of the reflected power inside the projector aperture.
    specular_fraction, diffuse_fraction : float
        Its specular (wave optics) and diffuse (analytic) parts, each as a fraction of
        the total reflected power.
    segment_fractions : ndarray or None
        Per hexagonal segment (index = segment id).
    subaperture : dict
        Sub-aperture ``size`` [m], ``mean``, ``min``, ``max`` fractions over the
        sub-apertures fully inside the aperture, ``count`` and ``method``.
    irradiance : Field
        Projector-plane specular field scaled to 1 W reflected (|data|² in W/m² per W).
    diffuse_map : ndarray
        Diffuse irradiance per W reflected on the same grid [W/m² per W].
    plan : dict
        The return propagation plan.
    """

    z: float
    beta: float
    wavelength: float
    incident_power: float
    collected_fraction: float
    specular_fraction: float
    diffuse_fraction: float
    segment_fractions: object
    subaperture: dict
    irradiance: Field
    diffuse_map: np.ndarray
    plan: dict

    def irradiance_map(self) -> np.ndarray:
        """Total (specular + diffuse) irradiance per W reflected [W/m² per W]."""
        return self.irradiance.intensity + self.diffuse_map


def _box_overlap(edges_lo: np.ndarray, size: float, x: np.ndarray, dx: float) -> np.ndarray:
    """Matrix of overlap lengths / dx between cells [lo, lo+size] and pixels [x ± dx/2]."""
    lo = np.maximum(edges_lo[:, None], x[None, :] - dx / 2)
    hi = np.minimum(edges_lo[:, None] + size, x[None, :] + dx / 2)
    return np.clip(hi - lo, 0.0, None) / dx


def _subapertures(power_map: np.ndarray, trans: np.ndarray, grid: Grid, size: float) -> dict:
    """Sub-aperture statistics of a per-pixel power map on a square lattice of pitch
    ``size`` centred on the axis; sub-apertures below 2 pixels use the irradiance at
    the pixel centres times size² (the return irradiance varies on scales >= λz/D_s)."""
    glass = trans >= 1 - 1e-9
    if size < 2 * grid.dx:
        vals = (power_map / grid.dx**2 * size**2)[glass]
        method = "irradiance at pixel centres x size^2 (sub-aperture smaller than 2 pixels)"
    else:
        k = int(math.ceil(grid.extent[1] / (2 * size)))
        lo = np.arange(-k, k) * size  # cell j spans [j size, (j + 1) size]: corners on the axis
        oy, ox = _box_overlap(lo, size, grid.y, grid.dx), _box_overlap(lo, size, grid.x, grid.dx)
        p = oy @ power_map @ ox.T
        cover = oy @ trans @ ox.T * grid.dx**2 / size**2
        vals = p[cover >= 1 - 1e-6]
        method = "exact box integration of the pixel map over a square lattice (cell corners on the axis)"
    if vals.size == 0:
        return {"size": size, "mean": math.nan, "min": math.nan, "max": math.nan, "count": 0, "method": method}
    return {"size": size, "mean": float(vals.mean()), "min": float(vals.min()), "max": float(vals.max()),
            "count": int(vals.size), "method": method}


def collect(field_at_projector: Field, diffuse_map, aperture, *, reflected_power: float,
            diffuse_power: float, subaperture_size) -> tuple:
    """Collected fractions of the reflected power: whole aperture, per segment, per
    sub-aperture. ``aperture`` is a transmission map or a SegmentedAperture on the
    field's grid; powers are normalised by ``reflected_power + diffuse_power``."""
    trans = np.asarray(getattr(aperture, "transmission", aperture), dtype=float)
    total = reflected_power + diffuse_power
    dx2 = field_at_projector.grid.dx ** 2
    spec_map = field_at_projector.intensity * dx2 * trans  # area-weighted coverage: power on glass
    diff_map = diffuse_map * diffuse_power * dx2 * trans
    pixel = (spec_map + diff_map) / total
    seg = None
    ids = getattr(aperture, "segment_ids", None)
    if ids is not None:
        seg = np.bincount(ids[ids >= 0], weights=pixel[ids >= 0], minlength=aperture.n_segments)
    sub = _subapertures(pixel, trans, field_at_projector.grid, positive(subaperture_size, "m", "subaperture_size"))
    return float(spec_map.sum() / total), float(diff_map.sum() / total), seg, sub


def return_light(z, beta, *, wavelength, aperture_diameter, sail: SailModel, subaperture_size=0.1,
                 n: int = 256, n_sail: int = 256, segment_size=None, gap=0.0, rng=None) -> ReturnCollection:
    """Return light collected at the projector for the sail at distance z, speed β.

    Forward: :func:`sail_plane_field` (focused projector beam on the sail window);
    reflection: :func:`reflected_field`; return: planned propagation over z onto the
    projector's own grid at λ_r; collection: :func:`collect` (amplitude transmission
    as the glass fraction of each pixel: the aperture as a receiver). The diffuse part adds
    :func:`diffuse_irradiance` incoherently.

    Parameters
    ----------
    z : float or Quantity
        Projector-to-sail distance [m].
    beta : float
        v/c at the reflection.
    wavelength : float or Quantity
        Drive wavelength λ0 [m].
    aperture_diameter : float or Quantity
        Projector diameter D_b [m].
    sail : SailModel
    subaperture_size : float or Quantity
        Side of the square wave-front-sensor sub-apertures [m].
    n, n_sail : int
        Samples across the projector and the sail windows.
    segment_size, gap : optional
        Hexagonal segmentation of the projector (flat-to-flat size, gap) [m].
    rng : numpy.random.Generator, optional
        Needed when the sail has a figure error.

    Returns
    -------
    ReturnCollection

    References
    ----------
    Module notes; Goodman eq. 4-17; Soummer et al., Opt. Express 15, 15935 (2007).
    """
    from .apertures import circular
    from .plan import execute, plan_for_field

    zz = positive(z, "m", "z")
    source, incident, aperture = sail_plane_field(zz, wavelength=wavelength, aperture_diameter=aperture_diameter,
                                                  sail_diameter=sail.diameter, n=n, n_sail=n_sail,
                                                  segment_size=segment_size, gap=gap)
    on_sail = float(np.sum(incident.intensity * circular(incident.grid, sail.diameter))) * incident.grid.dx**2
    refl = reflected_field(incident, beta, sail, rng=rng)
    grid = source.grid
    plan = plan_for_field(refl, zz, window=grid.n * grid.dx, window_dx=grid.dx)
    back = execute(plan, refl).field
    aperture = _on_grid(aperture, back.grid, grid)
    reflected = sail.reflectivity * on_sail
    diffuse_power = reflected * sail.diffuse_fraction
    diff_map = diffuse_irradiance(back.grid, zz, sail)
    spec, diff, seg, sub = collect(back, diff_map, aperture, reflected_power=reflected - diffuse_power,
                                   diffuse_power=diffuse_power, subaperture_size=subaperture_size)
    scale = 1.0 / math.sqrt(reflected)
    irr = Field(back.data * scale, back.grid, back.wavelength, back.curvature)
    return ReturnCollection(zz, float(beta), refl.wavelength, on_sail, spec + diff, spec, diff, seg, sub,
                            irr, diff_map * diffuse_power / reflected, plan.as_dict())


def _on_grid(aperture, out_grid: Grid, src_grid: Grid):
    """The aperture map on the return grid (the planner returns the source grid here)."""
    if out_grid.shape == src_grid.shape and math.isclose(out_grid.dx, src_grid.dx, rel_tol=1e-9):
        return aperture
    raise ParameterError(f"return propagation landed on {out_grid}, not the projector grid {src_grid}; "
                         "choose n so the planner can reach the projector pitch")
