"""Fresnel diffraction of circularly symmetric beams by 1-D Hankel quadrature.

For a source U0(r) = sqrt(I0) g(r/a) exp(i k r^2 c0 / 2) on a <= r <= a (annulus
inner radius eps a), the Fresnel integral (Goodman, *Introduction to Fourier Optics*,
3rd ed., eq. 4-17 in polar form) is

    U(rho) = (2 pi / (i lambda z)) e^{ikz} e^{ik rho^2/2z} a^2 sqrt(I0) F(v),
    F(v)   = int_eps^1 g(u) e^{i beta u^2} J0(v u) u du,

with v = k a rho / z and the residual chirp beta = (k a^2/2)(1/z - 1/f) + 2 pi W
(f: focus distance, W: extra defocus at the rim [waves]; beta = 0 when focused on the
observation plane). The power inside radius rho_s follows without any integration over
v, by Lommel's integral (Watson, *Bessel Functions*, §5.11; Born & Wolf §8.5.2):

    P(rho_s) = 2 pi a^2 I0 int int h(u) h*(u') K_V(u, u') u u' du du',
    K_V(u, u') = int_0^V J0(vu) J0(vu') v dv
               = V (u J1(Vu) J0(Vu') - u' J0(Vu) J1(Vu')) / (u^2 - u'^2),
    K_V(u, u)  = V^2 (J0(Vu)^2 + J1(Vu)^2) / 2,

with h = g e^{i beta u^2} and V = k a rho_s / z. K_V is Slepian's finite-Hankel
concentration kernel (Slepian 1964), so the same quadrature gives the prolate bound
(:mod:`waveoptics.prolate`).

Quadrature. With s = u^2 the chirp becomes linear, e^{i beta s}, and g(sqrt s),
J0(v sqrt s) and K_V are entire functions of s. The s-range is cut into panels whose
u-images each carry at most ``PANEL_PHASE`` of Bessel phase V du (and a fraction of
the Gaussian scale); on every panel the non-oscillatory factor is interpolated at
Gauss-Legendre nodes and integrated against e^{i beta s} exactly (Filon-Legendre
rule: int_{-1}^{1} P_j(x) e^{i w x} dx = 2 i^j j_j(w), Abramowitz & Stegun 10.1.14 /
DLMF 18.17.19). The cost is therefore independent of the chirp: a collimated 4 km beam
at Fresnel number 10^4 costs what a focused one does. Every result carries the
difference between N and 2N nodes per panel as its error estimate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.polynomial.legendre import leggauss, legvander
from scipy.special import j0, j1, spherical_jn

from ._units import positive, to_si
from .errors import ParameterError, SamplingError

__all__ = [
    "PANEL_PHASE",
    "MAX_NODES",
    "RadialBeam",
    "RadialQuadrature",
    "EncircledPower",
    "radial_beam",
    "residual_chirp",
    "bessel_argument",
    "quadrature",
    "lommel_kernel",
    "fresnel_field",
    "fresnel_intensity",
    "encircled_power",
    "encircled_energy_curve",
    "source_power",
]

PANEL_PHASE = np.pi
"""Largest Bessel phase V du [rad] spanned by one quadrature panel."""

MAX_NODES = 20000
"""Largest number of nodes for an encircled-power evaluation (O(n^2) work, ~3 s)."""


@dataclass(frozen=True)
class RadialBeam:
    """A circularly symmetric beam leaving the projector aperture.

    Attributes
    ----------
    wavelength : float
        Vacuum wavelength [m].
    aperture_radius : float
        Outer radius a of the aperture [m].
    inner_fraction : float
        Inner (obscuration) radius / a, 0 for a full disk [dimensionless].
    truncation : float or None
        Gaussian 1/e^2 intensity radius w over a (None: uniform illumination).
    focus : float
        Focus distance f [m] (math.inf: collimated; curvature -1/f).
    defocus_waves : float
        Extra defocus, phase 2 pi W (r/a)^2, at the rim [waves].
    power : float
        Power leaving the aperture [W].
    """

    wavelength: float
    aperture_radius: float
    inner_fraction: float = 0.0
    truncation: float | None = None
    focus: float = math.inf
    defocus_waves: float = 0.0
    power: float = 1.0

    @property
    def k(self) -> float:
        """Wavenumber 2 pi / lambda [rad/m]."""
        return 2 * np.pi / self.wavelength

    def amplitude(self, x):
        """Relative amplitude g(u) at u = r/a (1 at the centre) [dimensionless]."""
        x = np.asarray(x, dtype=float)
        inside = (x >= self.inner_fraction) & (x <= 1.0)
        g = np.ones_like(x) if self.truncation is None else np.exp(-(x / self.truncation) ** 2)
        return np.where(inside, g, 0.0)

    def norm(self) -> float:
        """int_eps^1 |g(u)|^2 u du, analytic [dimensionless]."""
        e2 = self.inner_fraction**2
        if self.truncation is None:
            return 0.5 * (1.0 - e2)
        t2 = self.truncation**2
        return 0.25 * t2 * (np.exp(-2 * e2 / t2) - np.exp(-2 / t2))

    def peak_irradiance(self) -> float:
        """I0 = P / (2 pi a^2 norm), the source irradiance at g = 1 [W/m^2]."""
        return self.power / (2 * np.pi * self.aperture_radius**2 * self.norm())


def radial_beam(wavelength, aperture_diameter, *, truncation=None, inner_diameter=0.0,
                focus=None, defocus_waves=0.0, power=1.0) -> RadialBeam:
    """Build a validated :class:`RadialBeam`.

    Parameters
    ----------
    wavelength : float or Quantity
        Vacuum wavelength [m].
    aperture_diameter : float or Quantity
        Outer aperture diameter D_b [m].
    truncation : float, optional
        Gaussian 1/e^2 intensity radius over the aperture radius, w/a (> 0); None for
        uniform illumination.
    inner_diameter : float or Quantity, optional
        Central obscuration diameter [m] (annular aperture), < aperture_diameter.
    focus : float, Quantity or None
        Focus distance [m]; None or inf for a collimated beam.
    defocus_waves : float
        Extra defocus at the rim [waves] (phase 2 pi W (r/a)^2).
    power : float or Quantity
        Power leaving the aperture [W].

    References
    ----------
    Siegman, *Lasers* (1986), §17.1 (truncated Gaussian, 1/e^2 radius).
    """
    lam = positive(wavelength, "m", "wavelength")
    d = positive(aperture_diameter, "m", "aperture_diameter")
    inner = to_si(inner_diameter, "m", "inner_diameter")
    if not 0.0 <= inner < d:
        raise ParameterError(f"inner_diameter must satisfy 0 <= inner_diameter < aperture_diameter "
                             f"({d} m), got {inner} m")
    if truncation is not None and not (math.isfinite(truncation) and truncation > 0):
        raise ParameterError(f"truncation (w/a) must be > 0 (e.g. 0.89), got {truncation!r}")
    f = math.inf if focus is None else to_si(focus, "m", "focus") if not (
        isinstance(focus, float) and math.isinf(focus)) else math.inf
    if f == 0:
        raise ParameterError("focus must be non-zero (use None for a collimated beam)")
    w = float(defocus_waves)
    if not math.isfinite(w):
        raise ParameterError(f"defocus_waves must be finite, got {defocus_waves!r}")
    return RadialBeam(lam, d / 2, inner / d, None if truncation is None else float(truncation),
                      f, w, positive(power, "W", "power"))


def residual_chirp(beam: RadialBeam, z: float) -> float:
    """beta = (k a^2 / 2)(1/z - 1/f) + 2 pi W, the quadratic phase at the rim [rad].

    Zero for a beam focused on the plane z (Goodman eq. 4-17 with a lens phase, §5.2).
    """
    inv_f = 0.0 if math.isinf(beam.focus) else 1.0 / beam.focus
    return 0.5 * beam.k * beam.aperture_radius**2 * (1.0 / z - inv_f) + 2 * np.pi * beam.defocus_waves


def bessel_argument(beam: RadialBeam, z: float, rho) -> np.ndarray:
    """v = k a rho / z [dimensionless] (Born & Wolf §8.5.2)."""
    return beam.k * beam.aperture_radius * np.asarray(rho, dtype=float) / z


@dataclass(frozen=True)
class RadialQuadrature:
    """Nodes u and complex weights for int_eps^1 f(u) e^{i beta u^2} u du ~ sum w f(u).

    Attributes
    ----------
    u : numpy.ndarray
        Nodes in u = r/a [dimensionless].
    weights : numpy.ndarray
        Complex Filon weights (the chirp and the measure u du are included).
    """

    u: np.ndarray
    weights: np.ndarray


def _n_panels(beam: RadialBeam, v_max: float, scale: float) -> int:
    """Panels so that each spans <= PANEL_PHASE/scale of Bessel phase v_max du and of
    Gaussian phase 4 du / t^2 (so exp(-u^2/t^2) is resolved too)."""
    rate = v_max + (0.0 if beam.truncation is None else 4.0 / beam.truncation**2) + 1.0
    return max(2, int(math.ceil(rate * (1.0 - beam.inner_fraction) * scale / PANEL_PHASE)))


def _panel_edges(beam: RadialBeam, v_max: float, scale: float) -> np.ndarray:
    """Equal panel boundaries in u on [eps, 1] (see :func:`_n_panels`)."""
    return np.linspace(beam.inner_fraction, 1.0, _n_panels(beam, v_max, scale) + 1)


def _filon_legendre(m: int, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nodes x (m,) and weights W (len(omega), m) with
    int_{-1}^{1} p(x) e^{i omega x} dx = sum_k W_k p(x_k) exactly for deg p < m.

    Uses int P_j e^{iwx} dx = 2 i^j j_j(w) (DLMF 18.17.19) and the discrete Legendre
    transform at the Gauss nodes.
    """
    x, w = leggauss(m)
    j = np.arange(m)
    legendre = legvander(x, m - 1)  # (m nodes, m degrees)
    coeff = (2 * j + 1) / 2.0 * w[:, None] * legendre  # p = sum_j c_j P_j, c_j = sum_k coeff[k, j] p_k
    moments = 2.0 * (1j**j) * spherical_jn(j[None, :], np.asarray(omega, dtype=float)[:, None])
    return x, moments @ coeff.T


def quadrature(beam: RadialBeam, beta: float, v_max: float, nodes_per_panel: int = 16,
               scale: float = 1.0) -> RadialQuadrature:
    """Filon-Legendre rule in s = u^2 for the chirped Hankel integrals (module docstring).

    Parameters
    ----------
    beam : RadialBeam
        Gives the annulus and the Gaussian scale.
    beta : float
        Residual chirp [rad].
    v_max : float
        Largest Bessel argument multiplying u in the integrand [dimensionless].
    nodes_per_panel : int
        Gauss-Legendre order per panel.
    scale : float
        Panel refinement factor (> 1: more, smaller panels).
    """
    edges_s = _panel_edges(beam, v_max, scale) ** 2
    centre = 0.5 * (edges_s[1:] + edges_s[:-1])
    half = 0.5 * (edges_s[1:] - edges_s[:-1])
    x, w = _filon_legendre(nodes_per_panel, beta * half)
    s = centre[:, None] + half[:, None] * x[None, :]
    # int f(u) e^{i beta u^2} u du = 1/2 int f(sqrt s) e^{i beta s} ds
    weights = 0.5 * half[:, None] * np.exp(1j * beta * centre)[:, None] * w
    return RadialQuadrature(np.sqrt(s).ravel(), weights.ravel())


def lommel_kernel(x, V: float) -> np.ndarray:
    """K_V(u_i, u_j) = int_0^V J0(v u_i) J0(v u_j) v dv for all node pairs.

    References
    ----------
    Watson, *A Treatise on the Theory of Bessel Functions* (1944), §5.11 (Lommel's
    integrals); Slepian, Bell Syst. Tech. J. 43, 3009 (1964), eq. (7).
    """
    x = np.asarray(x, dtype=float)
    a0, a1 = j0(V * x), j1(V * x)
    num = np.outer(x * a1, a0) - np.outer(a0, x * a1)
    den = np.subtract.outer(x * x, x * x)
    np.fill_diagonal(den, 1.0)
    k = V * num / den
    np.fill_diagonal(k, 0.5 * V * V * (a0 * a0 + a1 * a1))
    return k


def source_power(beam: RadialBeam) -> float:
    """Power leaving the aperture, 2 pi a^2 I0 int |g|^2 u du [W] (= beam.power)."""
    return 2 * np.pi * beam.aperture_radius**2 * beam.peak_irradiance() * beam.norm()


def _positive_z(z) -> float:
    return positive(z, "m", "z")


def _field_factor(beam: RadialBeam, z: float, rho: np.ndarray) -> np.ndarray:
    """(2 pi a^2 / (i lambda z)) sqrt(I0) e^{ikz} e^{ik rho^2/2z}; phase taken mod 2 pi."""
    phase = np.mod(beam.k * z, 2 * np.pi) + np.mod(0.5 * beam.k * rho**2 / z, 2 * np.pi)
    amp = 2 * np.pi * beam.aperture_radius**2 * np.sqrt(beam.peak_irradiance()) / (beam.wavelength * z)
    return -1j * amp * np.exp(1j * phase)


def _hankel_values(beam: RadialBeam, z: float, v: np.ndarray, m: int, scale: float) -> np.ndarray:
    beta = residual_chirp(beam, z)
    q = quadrature(beam, beta, float(np.max(v, initial=0.0)), m, scale)
    g = q.weights * beam.amplitude(q.u)
    step = max(1, 2_000_000 // q.u.size)  # rows per block: bounded memory
    blocks = [j0(np.outer(v[i:i + step], q.u)) for i in range(0, v.size, step)]
    return np.concatenate([b @ g.real + 1j * (b @ g.imag) for b in blocks])  # real mat-vecs


def fresnel_field(beam: RadialBeam, z, rho, *, nodes_per_panel: int = 16) -> np.ndarray:
    """Complex Fresnel field U(rho) at distance z [sqrt(W/m^2)].

    Parameters
    ----------
    beam : RadialBeam
        Source.
    z : float or Quantity
        Propagation distance [m].
    rho : float or array
        Observation radii [m].

    References
    ----------
    Goodman, *Introduction to Fourier Optics*, 3rd ed., eq. (4-17) in polar form
    (Hankel transform, §2.1.5).
    """
    z = _positive_z(z)
    rho = np.atleast_1d(np.asarray(rho, dtype=float))
    v = bessel_argument(beam, z, rho)
    return _field_factor(beam, z, rho) * _hankel_values(beam, z, v, nodes_per_panel, 1.0)


def fresnel_intensity(beam: RadialBeam, z, rho, *, nodes_per_panel: int = 16) -> np.ndarray:
    """Irradiance |U(rho)|^2 at distance z [W/m^2] (see :func:`fresnel_field`)."""
    return np.abs(fresnel_field(beam, z, rho, nodes_per_panel=nodes_per_panel)) ** 2


@dataclass(frozen=True)
class EncircledPower:
    """Power inside a radius at the observation plane.

    Attributes
    ----------
    power : float
        Power inside the radius [W].
    fraction : float
        power / power leaving the aperture [dimensionless].
    error : float
        |fraction(N) - fraction(2N)| (N nodes per panel): error estimate.
    n_nodes : int
        Nodes of the reported (2N) rule.
    """

    power: float
    fraction: float
    error: float
    n_nodes: int


def _quadratic_form(x: np.ndarray, h: np.ndarray, V: float, block: int = 1024) -> float:
    """Re(h^H K_V h), row block by row block (memory O(block n))."""
    a0, a1 = j0(V * x), j1(V * x)
    total = 0.0
    for i in range(0, x.size, block):
        sl = slice(i, i + block)
        num = np.outer(x[sl] * a1[sl], a0) - np.outer(a0[sl], x * a1)
        den = np.subtract.outer(x[sl] ** 2, x * x)
        rows = np.arange(sl.start, min(sl.stop, x.size))
        den[rows - i, rows] = 1.0
        kern = V * num / den
        kern[rows - i, rows] = 0.5 * V * V * (a0[rows] ** 2 + a1[rows] ** 2)
        # K is real: two real mat-vecs (numpy's real @ complex path is ~300x slower)
        total += float(h.real[sl] @ (kern @ h.real) + h.imag[sl] @ (kern @ h.imag))
    return total


def _check_budget(beam: RadialBeam, V: float, m: int, z: float, rho: float) -> None:
    """SamplingError naming V, and the smallest z / largest radius that fit MAX_NODES."""
    n = _n_panels(beam, V, 1.0) * m
    if n > MAX_NODES:
        v_max = MAX_NODES * PANEL_PHASE / m - 1.0 - (0.0 if beam.truncation is None else 4 / beam.truncation**2)
        raise SamplingError(
            f"encircled power needs {n} quadrature nodes (> {MAX_NODES}): the Bessel argument "
            f"V = k a rho/z = {V:.4g} exceeds the 1-D kernel's V <= {v_max:.0f}; at this aperture "
            f"and radius that means z >= {z * V / v_max:.4g} m (or radius <= {rho * v_max / V:.4g} m "
            f"at z = {z:.4g} m)")


def _fraction(beam: RadialBeam, beta: float, V: float, m: int, scale: float) -> tuple[float, int]:
    q = quadrature(beam, beta, V, m, scale)
    h = q.weights * beam.amplitude(q.u)
    return _quadratic_form(q.u, h, V) / beam.norm(), q.u.size


def encircled_power(beam: RadialBeam, z, radius, *, nodes_per_panel: int = 6) -> EncircledPower:
    """Power inside the disk of radius ``radius`` at distance z, by Lommel's kernel.

    Parameters
    ----------
    beam : RadialBeam
        Source (power = beam.power leaves the aperture).
    z : float or Quantity
        Distance [m].
    radius : float or Quantity
        Radius rho_s of the collecting disk [m].
    nodes_per_panel : int
        N; the reported value uses 2N, the error estimate is the N vs 2N difference.

    References
    ----------
    Born & Wolf, *Principles of Optics*, 7th ed., §8.5.2 (encircled energy);
    Watson (1944) §5.11 (Lommel integral); Goodman eq. (4-17).
    """
    z = _positive_z(z)
    rho = positive(radius, "m", "radius")
    V = float(bessel_argument(beam, z, rho))
    _check_budget(beam, V, 2 * nodes_per_panel, z, rho)
    beta = residual_chirp(beam, z)
    coarse, _ = _fraction(beam, beta, V, nodes_per_panel, 1.0)
    fine, n = _fraction(beam, beta, V, 2 * nodes_per_panel, 1.0)
    return EncircledPower(fine * beam.power, fine, abs(fine - coarse), n)


def encircled_energy_curve(beam: RadialBeam, z, radii, *, nodes_per_panel: int = 6) -> np.ndarray:
    """Fraction of the aperture power inside each of ``radii`` [m] at distance z."""
    return np.array([encircled_power(beam, z, r, nodes_per_panel=nodes_per_panel).fraction
                     for r in np.atleast_1d(radii)])
