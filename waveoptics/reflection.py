"""The sail as a reflector: reflectance split into specular and diffuse parts, the
figure error, the field leaving the receding mirror and the diffuse lobe.

Reflection from the receding mirror keeps the transverse wave vector (boost and
mirror are both longitudinal), so the physical phase pattern is kept and the
wavelength becomes λ_r: the Field's reference curvature c (carried as
exp(i k c r²/2)) becomes c λ_r/λ0 (a receding mirror opens the reflected angles by
D², Einstein 1905 §8). The specular field is multiplied by the amplitude reflectance
√(R_spec) inside the sail disk and by a figure-error phase 2 k_s h; the diffuse part
(fraction ``diffuse_fraction`` of R) is added incoherently with an analytic lobe:
Lambertian (radiant intensity ∝ cos θ) or Gaussian in angle.

References
----------
Einstein, A., Ann. Phys. 17, 891 (1905), §8 (reflection from a moving mirror);
Goodman, *Statistical Optics* (1985), §2.8; McCluney, *Introduction to Radiometry
and Photometry* (1994), §2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _fft
from ._units import positive, to_si
from .errors import ParameterError
from .field import Field
from .grid import Grid
from .relativity import doppler_factor

__all__ = ["SailModel", "surface_figure", "diffuse_irradiance", "diffuse_collected_fraction", "reflected_field"]


def _fractions(reflectivity, absorptivity) -> tuple:
    r = to_si(reflectivity, "", "reflectivity")
    a = to_si(absorptivity, "", "absorptivity")
    if r < 0 or a < 0 or r + a > 1 + 1e-12:
        raise ParameterError(f"reflectivity R = {r!r} and absorptivity A = {a!r} must be >= 0 with "
                             "R + A <= 1 (transmissivity T = 1 - R - A >= 0)")
    return r, a, max(0.0, 1.0 - r - a)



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
    be = _fft.get_backend("scipy")  # a one-off analysis transform: no planning cost
    surf = be.ifft2(be.fft2(noise.astype(complex)) * h).real / noise.size  # unnormalised inverse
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
