"""Sail shapes and their mass properties: flat disk, spherical cap, cone (SI floats).

Body frame: the beam travels along +z (from the projector toward the sail); the sail's
axis is z, its vertex (the centre, ρ = 0) at the origin, and its surface is the graph
z = h(ρ) over the projected radius ρ ∈ [0, D/2]:

* ``flat``: h = 0.
* ``spherical`` (radius of curvature R_c): h = −sign(R_c) (|R_c| − √(R_c² − ρ²)).
  R_c > 0 is concave toward the projector (the rim is nearer the projector than the
  vertex, the centre of curvature at z = −R_c, upstream); R_c < 0 is convex.
* ``conical`` (half-angle α between the axis and the surface, α = π/2 is flat):
  h = ±ρ cot α; apex ``"toward"`` the projector (convex, +) or ``"away"`` (concave, −).

The illuminated-side unit normal is n̂ = (h' cos φ, h' sin φ, −1)/√(1 + h'²)
(n̂·ẑ < 0). The membrane has uniform areal density; a point payload of mass
``payload_mass`` sits on the axis at z = ``payload_offset`` (positive: downstream,
behind the sail). Mass properties are closed forms (surface integrals of the zone,
Archimedes' hat-box theorem for the cap) and are tested against the mesh quadrature.

References
----------
Manchester & Loeb, ApJL 837, L20 (2017) (spherical and conical sails on a Gaussian
beam); Archimedes, *On the Sphere and Cylinder* I.42 (zone area 2π R_c × height).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["SHAPES", "Sail", "MassProperties", "SurfaceMesh", "check_finite"]

SHAPES = ("flat", "spherical", "conical")


def check_finite(value, name: str, *, low=None, high=None, low_open=False, high_open=False) -> float:
    """``value`` as a finite float within [low, high] (open ends as asked), else a
    ValueError naming the parameter and the constraint."""
    try:
        x = float(value)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name} must be a number, got {value!r}") from e
    bad = not math.isfinite(x)
    if low is not None:
        bad |= x <= low if low_open else x < low
    if high is not None:
        bad |= x >= high if high_open else x > high
    if bad:
        lo = "" if low is None else f"{low} {'<' if low_open else '<='} "
        hi = "" if high is None else f" {'<' if high_open else '<='} {high}"
        raise ValueError(f"{name} must be finite{' with ' + lo + name + hi if lo or hi else ''}, got {value!r}")
    return x


@dataclass(frozen=True)
class MassProperties:
    """Mass, centre of mass and principal moments of inertia of a sail with payload.

    Attributes
    ----------
    mass : float
        Total mass (membrane + payload) [kg].
    z_cm : float
        Centre of mass on the axis, body frame (vertex at 0, +z downstream) [m].
    inertia : tuple of float
        (I_xx, I_yy, I_zz) about the centre of mass [kg m²].
    area : float
        Membrane surface area [m²].
    """

    mass: float
    z_cm: float
    inertia: tuple
    area: float


@dataclass(frozen=True, eq=False)
class SurfaceMesh:
    """Quadrature nodes of the sail surface (body frame, midpoint rule in ρ, uniform φ).

    Attributes
    ----------
    points : numpy.ndarray, shape (N, 3)
        Node positions (x, y, h(ρ)) [m].
    normals : numpy.ndarray, shape (N, 3)
        Illuminated-side unit normals (n̂·ẑ < 0).
    area : numpy.ndarray, shape (N,)
        Surface area per node dS = ρ Δρ Δφ / cos θ_n [m²] (ρ Δρ is exact for ring areas).
    """

    points: np.ndarray
    normals: np.ndarray
    area: np.ndarray


@dataclass(frozen=True)
class Sail:
    """A rigid, axisymmetric sail (module notes for the geometry).

    Parameters
    ----------
    shape : {"flat", "spherical", "conical"}
    diameter : float
        Projected (rim) diameter D_s [m], > 0.
    reflectivity : float
        Total reflectivity R in [0, 1]; R + A <= 1, the rest is transmitted (T = 1 − R − A,
        carrying its momentum through: a thin sheet displaces a ray, it does not bend it).
    absorptivity : float
        Absorptivity A in [0, 1] at the drive wavelength.
    mass : float
        Membrane mass [kg], > 0.
    diffuse_fraction : float
        Fraction of the reflected light that is Lambertian, in [0, 1] (the rest specular).
    radius_of_curvature : float
        Spherical cap: R_c [m], |R_c| > D_s/2; positive = concave toward the projector.
    cone_half_angle : float
        Conical: α [rad] in (0, π/2] between the axis and the surface.
    cone_apex : {"toward", "away"}
        Conical: apex toward the projector (convex) or away from it (concave).
    payload_mass : float
        Point payload on the axis [kg], >= 0.
    payload_offset : float
        Payload position on the axis from the vertex [m] (positive: downstream).
    emissivity_front, emissivity_back : float
        Hemispherical thermal emissivities of the illuminated and the far face, in
        (0, 1]; default 1 (black: the coolest any sail can run). Unequal emissivities
        give a thermal recoil (2/3)(ε_f − ε_b)/(ε_f + ε_b) A I/c along −n̂.
    """

    shape: str
    diameter: float
    reflectivity: float
    absorptivity: float
    mass: float
    diffuse_fraction: float = 0.0
    radius_of_curvature: float = math.inf
    cone_half_angle: float = math.pi / 2
    cone_apex: str = "away"
    payload_mass: float = 0.0
    payload_offset: float = 0.0
    emissivity_front: float = 1.0
    emissivity_back: float = 1.0

    def __post_init__(self):
        if self.shape not in SHAPES:
            raise ValueError(f"shape must be one of {', '.join(SHAPES)}, got {self.shape!r}")
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731 - frozen dataclass
        set_("diameter", check_finite(self.diameter, "diameter", low=0.0, low_open=True))
        set_("reflectivity", check_finite(self.reflectivity, "reflectivity", low=0.0, high=1.0))
        set_("absorptivity", check_finite(self.absorptivity, "absorptivity", low=0.0, high=1.0))
        if self.reflectivity + self.absorptivity > 1.0 + 1e-12:
            raise ValueError(f"reflectivity + absorptivity must be <= 1 (T = 1 - R - A >= 0), got "
                             f"R + A = {self.reflectivity + self.absorptivity!r}")
        set_("mass", check_finite(self.mass, "mass", low=0.0, low_open=True))
        set_("diffuse_fraction", check_finite(self.diffuse_fraction, "diffuse_fraction", low=0.0, high=1.0))
        set_("payload_mass", check_finite(self.payload_mass, "payload_mass", low=0.0))
        set_("payload_offset", check_finite(self.payload_offset, "payload_offset"))
        for k in ("emissivity_front", "emissivity_back"):
            set_(k, check_finite(getattr(self, k), k, low=0.0, high=1.0, low_open=True))
        self._check_shape()

    def _check_shape(self) -> None:
        if self.shape == "spherical":
            rc = float(self.radius_of_curvature)
            if not (math.isfinite(rc) and abs(rc) > self.diameter / 2):
                raise ValueError(f"radius_of_curvature must be finite with |R_c| > diameter/2 = "
                                 f"{self.diameter / 2!r} m for a spherical cap, got {self.radius_of_curvature!r}")
            object.__setattr__(self, "radius_of_curvature", rc)
        if self.shape == "conical":
            object.__setattr__(self, "cone_half_angle", check_finite(
                self.cone_half_angle, "cone_half_angle", low=0.0, high=math.pi / 2, low_open=True))
            if self.cone_apex not in ("toward", "away"):
                raise ValueError(f"cone_apex must be 'toward' or 'away', got {self.cone_apex!r}")

    @property
    def radius(self) -> float:
        """Rim radius a = D_s/2 [m]."""
        return self.diameter / 2

    @property
    def transmissivity(self) -> float:
        """T = 1 − R − A."""
        return max(0.0, 1.0 - self.reflectivity - self.absorptivity)

    def sag(self, rho):
        """h(ρ) [m] (module notes)."""
        rho = np.asarray(rho, dtype=float)
        if self.shape == "spherical":
            rc = self.radius_of_curvature
            return -math.copysign(1.0, rc) * rho**2 / (abs(rc) + np.sqrt(rc * rc - rho**2))  # no cancellation
        if self.shape == "conical":
            return self._cone_sign() * rho / math.tan(self.cone_half_angle)
        return np.zeros_like(rho)

    def slope(self, rho):
        """dh/dρ [dimensionless]."""
        rho = np.asarray(rho, dtype=float)
        if self.shape == "spherical":
            rc = self.radius_of_curvature
            return -math.copysign(1.0, rc) * rho / np.sqrt(rc * rc - rho**2)
        if self.shape == "conical":
            return np.full_like(rho, self._cone_sign() / math.tan(self.cone_half_angle))
        return np.zeros_like(rho)

    def _cone_sign(self) -> float:
        return 1.0 if self.cone_apex == "toward" else -1.0

    def mesh(self, n_radial: int = 64, n_azimuth: int | None = None) -> SurfaceMesh:
        """Midpoint-rule surface nodes (``n_azimuth`` default 4 n_radial, a multiple of 8
        so the mesh has the mirror symmetries of both axes)."""
        n_radial = int(n_radial)
        n_az = int(n_azimuth or 4 * n_radial)
        if n_radial < 1 or n_az < 8 or n_az % 8:
            raise ValueError(f"mesh needs n_radial >= 1 and n_azimuth a multiple of 8, got {n_radial}, {n_az}")
        d_rho, d_phi = self.radius / n_radial, 2 * math.pi / n_az
        rho = (np.arange(n_radial) + 0.5) * d_rho
        phi = (np.arange(n_az) + 0.5) * d_phi
        rr, pp = np.meshgrid(rho, phi, indexing="ij")
        s = self.slope(rr)
        cos_n = 1.0 / np.sqrt(1.0 + s * s)
        pts = np.stack([rr * np.cos(pp), rr * np.sin(pp), self.sag(rr)], axis=-1).reshape(-1, 3)
        nrm = np.stack([s * np.cos(pp) * cos_n, s * np.sin(pp) * cos_n, -cos_n], axis=-1).reshape(-1, 3)
        area = (rr * d_rho * d_phi / cos_n).ravel()
        for a in (pts, nrm, area):
            a.setflags(write=False)
        return SurfaceMesh(pts, nrm, area)

    def mass_properties(self) -> MassProperties:
        """Closed-form mass properties (module notes), payload included."""
        area, h_mean, i_zz_a, i_perp_a = self._membrane_moments()
        m, mp, zp = self.mass, self.payload_mass, self.payload_offset
        total = m + mp
        z_cm = (m * h_mean + mp * zp) / total
        i_perp = m * i_perp_a + mp * zp * zp - total * z_cm * z_cm  # parallel-axis shift to the CM
        return MassProperties(total, z_cm, (i_perp, i_perp, m * i_zz_a), area)

    def _membrane_moments(self) -> tuple:
        """(area, ⟨h⟩, ⟨ρ²⟩, ⟨ρ²/2 + h²⟩) over the membrane surface (per unit mass)."""
        a = self.radius
        if self.shape == "spherical":
            rc = abs(self.radius_of_curvature)
            sag = rc - math.sqrt(rc * rc - a * a)  # depth H of the cap
            sign = -math.copysign(1.0, self.radius_of_curvature)
            # zone of depth u in [0, H]: dS = 2π R_c du, ρ² = 2 R_c u − u² (Archimedes)
            rho2 = rc * sag - sag**2 / 3
            return 2 * math.pi * rc * sag, sign * sag / 2, rho2, rho2 / 2 + sag**2 / 3
        if self.shape == "conical":
            alpha = self.cone_half_angle
            slant = a / math.sin(alpha)
            cot = 1.0 / math.tan(alpha)
            return (math.pi * a * slant, self._cone_sign() * 2 * a * cot / 3, a * a / 2,
                    a * a / 4 + a * a * cot * cot / 2)
        return math.pi * a * a, 0.0, a * a / 2, a * a / 4
