"""Segment-level turbulence model for segmented apertures far larger than r0.

A km-class projector has D/r0 ~ 1e4: no grid resolves r0 over it. Here the phase is
described on the segment lattice instead. For segment i centred at R_i with the
normalised segment indicator s(r) (∫ s = 1),

    piston  p_i = ∫ φ(r) s(r − R_i) d²r,
    G-tilt  t_i = ∫ ∇φ(r) s(r − R_i) d²r      (mean wavefront gradient),

so (p, t) is the phase filtered by v(f) = Ŝ(f) [1, 2πi fx, 2πi fy] and sampled on the
lattice. Its covariance is the 2-D integral C_ab(d) = ∫ Φ(f) v_a v_b* cos(2π f·d) d²f
(:func:`piston_structure_function` evaluates the piston part by quadrature), and its
spectrum on the lattice's Brillouin zone is the alias sum

    S(q) = Σ_G Φ(|q + G|) v(q + G) v(q + G)^H,     G on the reciprocal lattice,

which :func:`segment_errors` samples by FFT over the lattice. The segment filter Ŝ is
the exact regular-hexagon transform (polygon formula); ``shape="circle"`` gives the
equal-area circle 2J1(x)/x instead. Everything left inside a segment after its piston
and G-tilt (the intra-segment residual) is computed for the hexagon by quadrature, or
taken from Noll's Δ_J for the equal-area circle (:func:`intrasegment_variance`): the
two agree to 0.6 % for piston removal; with tilt removed the hexagon's G-tilt
residual is 12 % above Noll's Δ_3 (Z-tilt on the hexagon is within 1.1 % of Δ_3).

Geometry follows :func:`waveoptics.apertures.hexagonal_segmented`: flat-to-flat width
``segment_size``, nearest neighbours along ±x and ±60° (lattice angle 0), tip =
wavefront angle about x (gradient along y), tilt = about y (gradient along x).

References
----------
Noll, R. J., JOSA 66, 207 (1976) — modal residuals Δ_J.
Chanan, G. et al., "Phasing the mirror segments of the Keck telescopes", Appl. Opt.
37, 140 (1998); Troy, M. & Chanan, G., "Diffraction effects from giant segmented-
mirror telescopes", Appl. Opt. 42, 3745 (2003) — segment piston/tip/tilt statistics.
Lee, S.-W. & Mittra, R., "Fourier transform of a polygonal shape function", IEEE
Trans. Antennas Propag. 31, 99 (1983) — polygon transform.
Born & Wolf, *Principles of Optics*, §8.5 (sampling) / Kittel (reciprocal lattice,
Brillouin zone) — alias sum over the reciprocal lattice.
"""

from dataclasses import dataclass
import math

import numpy as np
from scipy import integrate, special
from scipy.spatial import cKDTree

from . import zernike
from ._units import positive
from .spectra import check_scales, phase_psd

__all__ = [
    "SHAPES",
    "Lattice",
    "hexagon_area",
    "hexagonal_lattice",
    "segment_weights",
    "segment_map",
    "segment_transform",
    "piston_structure_function",
    "alias_spectrum",
    "lattice_structure_function",
    "SegmentErrors",
    "segment_draws",
    "segment_errors",
    "segment_errors_batch",
    "intrasegment_variance",
    "intrasegment_strehl",
    "segment_term_variance",
    "corrected_eta_a",
]

SHAPES = ("hexagon", "circle")
_SQRT3 = math.sqrt(3.0)


def hexagon_area(segment_size: float) -> float:
    """Area (√3/2) s² [m²] of a regular hexagon of flat-to-flat width s [m]."""
    return 0.5 * _SQRT3 * float(segment_size) ** 2


def _equal_area_diameter(segment_size: float) -> float:
    """Diameter [m] of the circle with the hexagon's area: s √(2√3/π) = 1.0501 s."""
    return float(segment_size) * math.sqrt(2.0 * _SQRT3 / math.pi)


@dataclass(frozen=True)
class Lattice:
    """Hexagonal Bravais lattice R = n1 a1 + n2 a2, |a1| = |a2| = pitch, 60° apart.

    Attributes
    ----------
    pitch : float
        Centre-to-centre distance of neighbours [m].
    angle : float
        Direction of a1 [rad] from +x (0 for waveoptics' layout).
    """

    pitch: float
    angle: float = 0.0

    @property
    def vectors(self) -> np.ndarray:
        """Rows a1, a2 [m]."""
        t = self.angle + np.array([0.0, math.pi / 3.0])
        return self.pitch * np.stack([np.cos(t), np.sin(t)], axis=1)

    @property
    def reciprocal(self) -> np.ndarray:
        """Rows b1, b2 [1/m] with a_i · b_j = δ_ij (G = g1 b1 + g2 b2)."""
        return np.linalg.inv(self.vectors).T

    @property
    def cell_area(self) -> float:
        """Area of one lattice cell [m²] (= 1 / Brillouin-zone area)."""
        return abs(float(np.linalg.det(self.vectors)))

    def indices(self, centers) -> np.ndarray:
        """Integer lattice coordinates (K, 2) of ``centers`` (K, 2) [m] relative to centre 0.

        Raises
        ------
        ValueError
            If a centre is off the lattice by more than 1e-6 pitch.
        """
        c = np.asarray(centers, dtype=float)
        n = np.linalg.solve(self.vectors.T, (c - c[0]).T).T
        k = np.rint(n)
        if np.max(np.abs(n - k), initial=0.0) > 1e-6:
            raise ValueError("centers are not on a hexagonal lattice of pitch "
                             f"{self.pitch:.6g} m at angle {self.angle:.6g} rad")
        return k.astype(int)

    @classmethod
    def from_centers(cls, centers) -> "Lattice":
        """The lattice through ``centers`` (K >= 2): pitch = nearest-neighbour distance,
        angle = direction of a nearest neighbour reduced to [0, 60°)."""
        c = np.asarray(centers, dtype=float)
        if c.ndim != 2 or c.shape[1] != 2 or len(c) < 2:
            raise ValueError(f"centers must have shape (K, 2) with K >= 2, got {c.shape}")
        dist, idx = cKDTree(c).query(c, k=2)
        i = int(np.argmin(dist[:, 1]))
        d = c[idx[i, 1]] - c[i]
        ang = float(np.mod(math.atan2(d[1], d[0]), math.pi / 3.0))
        ang = 0.0 if abs(ang - math.pi / 3.0) < 1e-9 else ang
        lat = cls(float(np.hypot(*d)), ang)
        lat.indices(c)
        return lat


def hexagonal_lattice(rings: int, pitch, *, angle: float = 0.0) -> np.ndarray:
    """Centres (K, 2) [m] of a hexagonal patch of ``rings`` rings (K = 3r(r+1) + 1).

    Ordered with the centre first. Same layout as waveoptics' segmented aperture for
    ``angle = 0`` (neighbours along ±x and ±60°).
    """
    pitch = positive(pitch, "m", "pitch")
    r = int(rings)
    if r < 0:
        raise ValueError(f"rings must be >= 0, got {rings!r}")
    q, s = (a.ravel() for a in np.mgrid[-r:r + 1, -r:r + 1])
    keep = np.maximum.reduce([np.abs(q), np.abs(s), np.abs(q + s)]) <= r
    n = np.stack([q[keep], s[keep]], axis=1)
    n = n[np.argsort(np.abs(n).sum(axis=1) + np.abs(n.sum(axis=1)), kind="stable")]
    return n @ Lattice(pitch, angle).vectors


def _normals(angle: float) -> np.ndarray:
    """Unit normals (3, 2) of the three pairs of hexagon flats."""
    t = angle + np.arange(3) * math.pi / 3.0
    return np.stack([np.cos(t), np.sin(t)], axis=1)


def segment_weights(x, y, centers, segment_size, *, angle: float = 0.0, supersample: int = 4):
    """Area fraction of every pixel inside each segment, shape (K,) + grid.

    For r0-resolved sub-arrays and tests (the full-size aperture model is
    :func:`waveoptics.apertures.hexagonal_segmented`): segment piston of a sampled
    phase = Σ w_k φ / Σ w_k.

    Parameters
    ----------
    x, y : array_like
        Pixel-centre coordinates [m] of a uniform grid (``np.meshgrid``, 'xy').
    centers : array_like
        Segment centres (K, 2) [m].
    segment_size : float
        Flat-to-flat width [m].
    angle : float
        Lattice angle [rad] (flats face the neighbours).
    supersample : int
        Sub-samples per pixel side.
    """
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    s = positive(segment_size, "m", "segment_size")
    nrm = _normals(angle)
    dx = abs(x[0, 1] - x[0, 0]) if x.shape[1] > 1 else s
    sub = (np.arange(supersample) - (supersample - 1) / 2.0) * dx / supersample
    out = np.zeros((len(centers),) + x.shape)
    for k, c in enumerate(np.asarray(centers, float)):
        inside = lambda px, py: np.all(np.abs(np.stack([px - c[0], py - c[1]], -1) @ nrm.T) <= 0.5 * s, -1)
        out[k] = sum(inside(x + a, y + b).astype(float) for a in sub for b in sub) / supersample**2
    return out


def segment_map(x, y, centers, segment_size, *, angle: float = 0.0, supersample: int = 4):
    """Segment ids (−1 outside) and transmission in [0, 1] on a pixel grid.

    Each pixel goes to the segment covering most of it; its transmission is the
    area fraction covered by all segments (see :func:`segment_weights`).
    """
    w = segment_weights(x, y, centers, segment_size, angle=angle, supersample=supersample)
    ids = np.where(w.max(axis=0) > 0, np.argmax(w, axis=0), -1)
    return ids, np.clip(w.sum(axis=0), 0.0, 1.0)


def segment_transform(fx, fy, segment_size, *, angle: float = 0.0, shape: str = "hexagon"):
    """Normalised segment transform Ŝ(f) = (1/A) ∫_seg exp(−2πi f·r) d²r (real).

    Hexagon (polygon formula, opposite flats paired, k = 2πf):

        Ŝ = (2L / (A |k|²)) Σ_{pairs} (k·n) sin(k·n s/2) sinc(k·t L/2),

    with flat normal n, tangent t, side L = s/√3, area A = (√3/2) s²; Ŝ(0) = 1 and,
    for a tiling hexagon, Ŝ(G) = 0 on the reciprocal lattice (G ≠ 0).
    ``shape="circle"``: 2 J1(π f d)/(π f d) with the equal-area diameter d = 1.0501 s.

    Parameters
    ----------
    fx, fy : array_like
        Spatial frequency [1/m].
    segment_size : float
        Flat-to-flat width s [m].
    angle : float
        Lattice angle [rad].
    shape : {"hexagon", "circle"}

    References
    ----------
    Lee & Mittra (1983) (polygon transform); Goodman, *Fourier Optics* §4.4 (circle).
    """
    fx, fy = np.broadcast_arrays(np.asarray(fx, float), np.asarray(fy, float))
    s = float(segment_size)
    if shape == "circle":
        x = math.pi * np.hypot(fx, fy) * _equal_area_diameter(s)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(x > 0, 2.0 * special.j1(x) / np.where(x > 0, x, 1.0), 1.0)
    if shape != "hexagon":
        raise ValueError(f"shape must be one of {SHAPES}, got {shape!r}")
    kx, ky = 2.0 * math.pi * fx, 2.0 * math.pi * fy
    k2 = kx**2 + ky**2
    side = s / _SQRT3
    acc = np.zeros_like(k2)
    for n in _normals(angle):
        kn = kx * n[0] + ky * n[1]
        kt = -kx * n[1] + ky * n[0]
        acc += kn * np.sin(0.5 * kn * s) * np.sinc(0.5 * kt * side / math.pi)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = 2.0 * side * acc / (hexagon_area(s) * np.where(k2 > 0, k2, 1.0))
    return np.where(k2 > 0, out, 1.0)


def _radial_nodes(f_lo: float, f_hi: float, h: float, order: int = 8):
    """Gauss–Legendre nodes/weights: t = f^(1/3) on [0, f_lo] (removes the f^(−2/3)
    Kolmogorov singularity), then panels of width ~h on [f_lo, f_hi]."""
    g, w = np.polynomial.legendre.leggauss(order)
    def panels(edges):
        half = 0.5 * np.diff(edges)[:, None]
        return (0.5 * (edges[1:] + edges[:-1])[:, None] + half * g).ravel(), (half * w).ravel()
    t, wt = panels(np.linspace(0.0, f_lo ** (1.0 / 3.0), 9))
    f2, w2 = panels(np.linspace(f_lo, f_hi, max(2, int(math.ceil((f_hi - f_lo) / h)) + 1)))
    return np.concatenate([t**3, f2]), np.concatenate([3.0 * t**2 * wt, w2])


def _angular_coefficients(f, s, angle, shape, kmax=10, nsext=48):
    """|Ŝ(f, θ)|² = c0 + 2 Σ_k c_k cos(6k(θ − angle)), c (nf, kmax + 1), by sampling one
    60° sextor (|Ŝ|² is even about the flat normal and 60°-periodic)."""
    th = (np.arange(nsext) + 0.5) * (math.pi / 3.0) / nsext
    S2 = segment_transform(f[:, None] * np.cos(th + angle), f[:, None] * np.sin(th + angle), s,
                           angle=angle, shape=shape) ** 2
    k = np.arange(kmax + 1)
    return S2 @ np.cos(6.0 * np.outer(th, k)) / nsext


def _one_minus_j0(x):
    """1 − J0(x) without cancellation at small x (series x²/4 − x⁴/64 below 1e-3)."""
    x = np.asarray(x, dtype=float)
    return np.where(x < 1e-3, x**2 / 4.0 - x**4 / 64.0, 1.0 - special.j0(x))


def piston_structure_function(d, segment_size, r0, L0=math.inf, *, angle: float = 0.0,
                              shape: str = "hexagon"):
    """Segment-piston structure function D_p(d) = <(p_i − p_j)²> [rad²] by quadrature.

        D_p(d) = 2 ∫ Φ(f) |Ŝ(f)|² [1 − cos(2π f·d)] d²f
               = 4π ∫ Φ f [c0 (1 − J0(2πfd)) − 2 Σ_k (−1)^k c_k J_6k(2πfd) cos 6k(θ_d − angle)] df

    using the 6-fold angular series of the hexagon's |Ŝ|² (Jacobi–Anger). Radial
    Gauss–Legendre: t = f^(1/3) below 1/(4 max(d, s)), panels of 1/(8 max(d, s)) to
    40/s (the rest is < 1e-5 of D_p).

    Parameters
    ----------
    d : array_like
        Separation vectors (..., 2) [m].
    segment_size : float or Quantity
        Flat-to-flat width [m].
    r0 : float or Quantity
        Fried parameter [m] at the phase wavelength.
    L0 : float or Quantity
        Outer scale [m] (inf: Kolmogorov).
    angle : float
        Lattice angle [rad].
    shape : {"hexagon", "circle"}
        Segment filter.

    References
    ----------
    Chanan et al. (1998); Troy & Chanan (2003) (segment piston statistics); the
    structure-function integral as in Schmidt (2010) §9.2.
    """
    s = positive(segment_size, "m", "segment_size")
    r0, L0, _ = check_scales(r0, L0)
    d = np.asarray(d, dtype=float)
    if d.shape[-1:] != (2,):
        raise ValueError(f"d must hold separation vectors, shape (..., 2), got {d.shape}")
    rho = np.hypot(d[..., 0], d[..., 1]).ravel()
    th = np.arctan2(d[..., 1], d[..., 0]).ravel()
    scale = max(float(rho.max(initial=0.0)), s)
    f, w = _radial_nodes(0.25 / scale, 40.0 / s, 0.125 / scale)
    c = _angular_coefficients(f, s, angle, shape)
    base = 4.0 * math.pi * w * phase_psd(f, r0, L0) * f
    out = np.empty(rho.size)
    for i, (r, t) in enumerate(zip(rho, th)):
        x = 2.0 * math.pi * f * r
        k = np.arange(1, c.shape[1])
        aniso = (c[:, 1:] * ((-1.0) ** k) * special.jv(6 * k, x[:, None]) * np.cos(6 * k * (t - angle))).sum(1)
        out[i] = np.sum(base * (c[:, 0] * _one_minus_j0(x) - 2.0 * aniso))
    return out.reshape(d.shape[:-1])


def _fft_size(n: int) -> int:
    """Smallest 2^a 3^b >= n."""
    best = 1 << max(0, (int(n) - 1).bit_length())
    p3 = 1
    while p3 < best:
        p2 = p3
        while p2 < n:
            p2 *= 2
        best = min(best, p2)
        p3 *= 3
    return best


def alias_spectrum(q, lattice: Lattice, segment_size, r0, L0=math.inf, *, wavelength,
                   aliases: int = 6, segment_shape: str = "hexagon", terms: str = "all"):
    """Aliased spectral matrix S(q) (..., 3, 3) of [piston OPD, tip, tilt] on the lattice.

    S(q) = (λ/2π)² Σ_G Φ(|q+G|) v v^H, v = Ŝ (1, 2πi fy, 2πi fx) at f = q + G, for
    G = g1 b1 + g2 b2 with |g1|, |g2| <= ``aliases``; the covariance of lattice values
    is C(R) = ∫_BZ S(q) exp(2πi q·R) d²q. Units: m⁴ for piston OPD, rad² m² for the
    angles. For Kolmogorov the divergent f = 0 term (mean piston) is dropped.

    Parameters
    ----------
    q : array_like
        Frequencies (..., 2) [1/m].
    lattice : Lattice
    segment_size, r0, L0, wavelength : see :func:`segment_errors`.
    aliases : int
        Alias orders summed; the omitted tail falls as |G|^(−14/3) (1e-4 at 6).
    segment_shape : {"hexagon", "circle"}
    terms : {"all", "zero", "aliases"}
        All G, only G = 0, or only G ≠ 0.

    References
    ----------
    Sampling a filtered random field on a Bravais lattice folds its spectrum over the
    reciprocal lattice (Kittel, *Introduction to Solid State Physics*, ch. 2).
    """
    r0, L0, _ = check_scales(r0, L0)
    lam = positive(wavelength, "m", "wavelength")
    q = np.asarray(q, dtype=float)
    g = np.arange(-aliases, aliases + 1)
    G = (g[:, None, None] * lattice.reciprocal[0] + g[None, :, None] * lattice.reciprocal[1]).reshape(-1, 2)
    if terms == "zero":
        G = np.zeros((1, 2))
    elif terms == "aliases":
        G = G[np.any(G != 0, axis=1)]
    elif terms != "all":
        raise ValueError(f"terms must be 'all', 'zero' or 'aliases', got {terms!r}")
    per = max(1, int(2e5 // max(1, q.size // 2)))  # alias terms per vectorised chunk
    S = np.zeros(q.shape[:-1] + (3, 3), dtype=complex)
    for i in range(0, len(G), per):
        f = q[..., None, :] + G[i:i + per]
        fr = np.hypot(f[..., 0], f[..., 1])
        with np.errstate(divide="ignore"):
            psd = phase_psd(fr, r0, L0)
        psd = np.where(np.isfinite(psd), psd, 0.0)
        sh = segment_transform(f[..., 0], f[..., 1], segment_size, angle=lattice.angle,
                               shape=segment_shape)
        v = sh[..., None] * np.stack([np.ones_like(fr), 2j * math.pi * f[..., 1],
                                      2j * math.pi * f[..., 0]], -1)
        S += np.swapaxes(psd[..., None] * v, -1, -2) @ v.conj()
    return S * (lam / (2.0 * math.pi)) ** 2


def _grid_q(lattice: Lattice, shape) -> np.ndarray:
    """FFT-lattice frequencies (M1, M2, 2) [1/m]: q = (k1/M1) b1 + (k2/M2) b2."""
    M1, M2 = shape
    k1 = np.fft.fftfreq(M1, 1.0 / M1)[:, None, None]
    k2 = np.fft.fftfreq(M2, 1.0 / M2)[None, :, None]
    B = lattice.reciprocal
    return k1 / M1 * B[0] + k2 / M2 * B[1]


def lattice_structure_function(lattice: Lattice, shape, n, segment_size, r0, L0=math.inf, *,
                               aliases: int = 6, segment_shape: str = "hexagon") -> np.ndarray:
    """Piston structure function [rad²] of a *plain* FFT draw on an M1 × M2 lattice patch.

    D(n) = 2 ΔA Σ_q S_00(q) [1 − cos(2π q·R_n)], ΔA = 1/(A_cell M1 M2), for integer
    lattice offsets ``n`` (..., 2): the point-sampled alias spectrum without the
    low-order block of :func:`segment_errors`. Shows what plain FFT sampling misses
    (−25 % at the nearest neighbour for Kolmogorov on a 128² patch; ~0 for L0 well
    inside the patch).
    """
    q = _grid_q(lattice, shape)
    S = alias_spectrum(q, lattice, segment_size, r0, L0, wavelength=2.0 * math.pi, aliases=aliases,
                       segment_shape=segment_shape)[..., 0, 0].real
    R = np.asarray(n, dtype=float).reshape(-1, 2) @ lattice.vectors
    ph = 2.0 * math.pi * np.tensordot(q, R, axes=(-1, -1))
    dA = 1.0 / (lattice.cell_area * shape[0] * shape[1])
    return (2.0 * dA * np.einsum("ab,abk->k", S, 1.0 - np.cos(ph))).reshape(np.shape(n)[:-1])


@dataclass(frozen=True)
class SegmentErrors:
    """Per-segment turbulence errors and what an AO correction leaves.

    Attributes
    ----------
    piston, tip, tilt : ndarray (K,)
        Turbulent segment piston OPD [m] (array mean removed), tip (about x, gradient
        along y) and tilt (about y, gradient along x) [rad], G-tilt definition.
    residual_piston, residual_tip, residual_tilt : ndarray (K,)
        After the AO: corrected terms are replaced by their measurement error, the
        others are left as they are.
    intra_variance : float
        Mean-square phase inside a segment beyond piston and tilt [rad²] at
        ``wavelength`` (:func:`intrasegment_variance`).
    wavelength : float
        Wavelength [m] for the phase statements.
    segment_size : float
        Flat-to-flat width [m].
    """

    piston: np.ndarray
    tip: np.ndarray
    tilt: np.ndarray
    residual_piston: np.ndarray
    residual_tip: np.ndarray
    residual_tilt: np.ndarray
    intra_variance: float
    wavelength: float
    segment_size: float

    @property
    def segment_phase_variance(self) -> float:
        """Aperture-averaged residual phase variance from the per-segment terms [rad²]:
        k² [var(piston) + <x²> mean(tip² + tilt²)], <x²> = 5 s²/72 for a hexagon.

        Exact when tip/tilt are corrected (independent noise); for uncorrected G-tilt
        the small cross-term with the intra-segment residual is neglected."""
        p = self.residual_piston - self.residual_piston.mean()
        return segment_term_variance(self.wavelength, self.segment_size, float(np.mean(p**2)),
                                     float(np.mean(self.residual_tip**2 + self.residual_tilt**2)))

    @property
    def eta_a(self) -> float:
        """Coherent-fraction estimate of η_a: exp(−σ²_intra) exp(−σ²_segments).

        The power in the diffraction-limited core relative to the unaberrated case
        (extended Maréchal approximation, valid for σ² ≲ 1); power scattered into the
        halo counts as lost, so for a sail larger than the core this is a lower bound.
        The exact composition with the segmented aperture and propagation is done in
        :mod:`validation`.
        """
        return float(math.exp(-self.intra_variance - self.segment_phase_variance))


def segment_term_variance(wavelength: float, segment_size: float, piston_var: float,
                          tip_tilt_var: float) -> float:
    """Phase variance [rad²] over a hexagonal segment from a piston OPD variance [m²]
    and the summed tip² + tilt² [rad²]: k² (σ_p² + <x²> σ_tt²), <x²> = 5 s²/72 (second
    moment of a regular hexagon of flat-to-flat width s about a diameter)."""
    k = 2.0 * math.pi / wavelength
    return k**2 * (piston_var + 5.0 * segment_size**2 / 72.0 * tip_tilt_var)


def corrected_eta_a(segment_size, r0, *, wavelength, L0=math.inf, piston_noise=0.0, tilt_noise=0.0,
                    intra_shape: str = "hexagon") -> float:
    """η_a of a segmented projector whose AO corrects every segment's piston, tip and tilt
    down to white measurement noise: exp(−σ²_intra) exp(−k²(σ_p² + <x²> 2σ_t²)).

    The mean over the noise of what :attr:`SegmentErrors.eta_a` gives for one draw
    (extended Maréchal, coherent fraction; a lower bound when the sail is larger than
    the diffraction core). Needs no lattice, so it serves any segment count (a 4 km
    projector with 10 cm segments has ~1e9).

    Parameters
    ----------
    segment_size : float or Quantity
        Flat-to-flat width [m].
    r0 : float or Quantity
        Fried parameter [m] at ``wavelength``.
    wavelength : float or Quantity
        Wavelength [m].
    L0 : float
        Outer scale [m].
    piston_noise, tilt_noise : float
        Residual piston OPD rms [m] and per-axis tip/tilt rms [rad].
    intra_shape : {"hexagon", "circle"}
        As in :func:`segment_errors`.

    References
    ----------
    Noll (1976); Mahajan, JOSA 73, 860 (1983) (extended Maréchal); Troy & Chanan (2003).
    """
    s = positive(segment_size, "m", "segment_size")
    lam = positive(wavelength, "m", "wavelength")
    for name, v in (("piston_noise", piston_noise), ("tilt_noise", tilt_noise)):
        if not (math.isfinite(v) and v >= 0):
            raise ValueError(f"{name} must be a finite rms >= 0, got {v!r}")
    intra = intrasegment_variance(s, r0, 3, L0=L0, shape=intra_shape)
    return math.exp(-intra - segment_term_variance(lam, s, float(piston_noise) ** 2, 2 * float(tilt_noise) ** 2))


def _check_correct(correct) -> tuple:
    correct = (correct,) if isinstance(correct, str) else tuple(correct)
    bad = [c for c in correct if c not in ("piston", "tip", "tilt")]
    if bad:
        raise ValueError(f"correct must name terms among 'piston', 'tip', 'tilt', got {bad}")
    return correct


def segment_draws(centers, segment_size, r0, L0, rng, *, wavelength, count: int = 1,
                  pad: int = 2, aliases: int = 6, segment_shape: str = "hexagon") -> np.ndarray:
    """Turbulent per-segment [piston OPD [m], tip [rad], tilt [rad]], shape (count, K, 3).

    Draws on the segment lattice with the aliased spectrum :func:`alias_spectrum` on a
    periodic patch of ``pad`` times the array extent: FFT over the lattice for all
    but the lowest frequencies, which (a block of 13×13 cells and nested 3×3
    subharmonic cells down to 1/(30 L0), or to 1e-6 of the patch frequency for
    Kolmogorov) are drawn at random in-cell frequencies, so that the expected
    statistics are those of the spectrum (a plain FFT misses 25–40 % of the
    Kolmogorov D_p, :func:`lattice_structure_function`). Tip and tilt are G-tilts
    (mean wavefront gradient over the segment). Parameters as in :func:`segment_errors`.

    References
    ----------
    Paulson, Wu & Davis, JOSA B 36, 3249 (2019) (randomised spectral sampling);
    Lane et al. (1992) (subharmonics); Troy & Chanan (2003).
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError("rng must be a numpy.random.Generator (np.random.default_rng(seed))")
    s = positive(segment_size, "m", "segment_size")
    r0s, L0s, _ = check_scales(r0, L0)
    lam = positive(wavelength, "m", "wavelength")
    lat = Lattice.from_centers(centers)
    if s > lat.pitch * (1 + 1e-9):
        raise ValueError(f"segment_size {s:.6g} m exceeds the lattice pitch {lat.pitch:.6g} m; "
                         "use segment_size <= pitch (pitch = segment_size + gap)")
    n = lat.indices(centers)
    n = n - n.min(axis=0)
    shape = tuple(_fft_size(max(8, int(pad) * (int(m) + 1))) for m in n.max(axis=0))
    spec = lambda q, terms="all": alias_spectrum(q, lat, s, r0s, L0s, wavelength=lam, aliases=aliases,
                                                 segment_shape=segment_shape, terms=terms)
    levels = _nest_levels(L0s, min(shape) * lat.pitch)
    return _draw_fields(spec, lat, shape, n, rng, levels, int(count))


def segment_errors(centers, segment_size, r0, L0, rng, *, wavelength,
                   correct=("piston", "tip", "tilt"), piston_noise=0.0, tilt_noise=0.0,
                   pad: int = 2, aliases: int = 6, segment_shape: str = "hexagon",
                   intra_shape: str = "hexagon") -> SegmentErrors:
    """Correlated per-segment piston/tip/tilt (one draw) and what the AO leaves.

    The turbulent terms come from :func:`segment_draws`; the AO replaces each
    corrected term by an independent Gaussian measurement error of rms
    ``piston_noise`` [m] or ``tilt_noise`` [rad] (perfect actuators, white noise:
    deliberately simple). The intra-segment residual is what is left after piston and
    G-tilt (:func:`intrasegment_variance`): by default the hexagon value, which is
    what the lattice model leaves exactly (11 % above Noll's Δ_3 for the equal-area
    circle, ``intra_shape="circle"``, because G-tilt is not the least-squares tilt).

    Parameters
    ----------
    centers : array_like
        Segment centres (K, 2) [m] on a hexagonal lattice (e.g.
        ``SegmentedAperture.centers``).
    segment_size : float or Quantity
        Flat-to-flat width [m] (<= pitch).
    r0 : float or Quantity
        Fried parameter [m] at ``wavelength``.
    L0 : float or Quantity
        Outer scale [m] (inf: Kolmogorov).
    rng : numpy.random.Generator
        Source of all draws.
    wavelength : float or Quantity
        Wavelength [m] at which r0 is given (OPD does not depend on it).
    correct : iterable of {"piston", "tip", "tilt"}
        Terms the AO corrects per segment.
    piston_noise, tilt_noise : float
        Measurement-error rms of the corrected piston OPD [m] and angles [rad].
    pad, aliases : int
        Patch size factor; reciprocal-lattice alias orders summed (±aliases).
    segment_shape : {"hexagon", "circle"}
        Segment filter.
    intra_shape : {"hexagon", "circle"}
        Intra-segment residual: hexagon with G-tilt removed, or Noll Δ_3 (equal-area
        circle, Z-tilt).

    Returns
    -------
    SegmentErrors

    References
    ----------
    Troy & Chanan (2003); Noll (1976) (intra-segment Δ_3).
    """
    return segment_errors_batch(centers, segment_size, r0, L0, rng, wavelength=wavelength, count=1,
                                correct=correct, piston_noise=piston_noise, tilt_noise=tilt_noise, pad=pad,
                                aliases=aliases, segment_shape=segment_shape, intra_shape=intra_shape)[0]


def segment_errors_batch(centers, segment_size, r0, L0, rng, *, wavelength, count: int,
                         correct=("piston", "tip", "tilt"), piston_noise=0.0, tilt_noise=0.0,
                         pad: int = 2, aliases: int = 6, segment_shape: str = "hexagon",
                         intra_shape: str = "hexagon") -> list:
    """``count`` independent :func:`segment_errors` draws from one lattice spectrum.

    The alias-folded spectrum is built once and the turbulence drawn for all
    realisations together (:func:`segment_draws` with ``count``), then each draw gets
    its own AO measurement noise, so ``count=1`` consumes the generator exactly as
    :func:`segment_errors` does. Parameters as there.

    Returns
    -------
    list of SegmentErrors
    """
    correct = _check_correct(correct)
    draws = segment_draws(centers, segment_size, r0, L0, rng, wavelength=wavelength, pad=pad,
                          aliases=aliases, segment_shape=segment_shape, count=count)
    s, lam = positive(segment_size, "m", "segment_size"), positive(wavelength, "m", "wavelength")
    intra = intrasegment_variance(s, r0, 3, L0=L0, shape=intra_shape)
    return [_corrected(X, correct, piston_noise, tilt_noise, rng, intra, lam, s) for X in draws]


def _corrected(X, correct, piston_noise, tilt_noise, rng, intra, lam, s) -> SegmentErrors:
    """One draw's turbulent terms and the AO residuals (corrected terms → noise)."""
    p, tp, tl = X.T
    p = p - p.mean()
    noise = lambda on, rms: rng.normal(0.0, float(rms), len(p)) if on else None
    res = [noise("piston" in correct, piston_noise), noise("tip" in correct, tilt_noise),
           noise("tilt" in correct, tilt_noise)]
    res = [v if r is None else r for v, r in zip((p, tp, tl), res)]
    return SegmentErrors(p, tp, tl, res[0], res[1], res[2], intra, lam, s)


_BLOCK = 6  # low-order block half-width [FFT cells] drawn at random in-cell frequencies


def _nest_levels(L0: float, width: float) -> int:
    """3×3 subharmonic levels inside the central cell: down to cells < 1/(30 L0), or
    for Kolmogorov to 1e-6 of the patch frequency (the rest adds < 0.1 % to D_p)."""
    target = 30.0 * L0 / width if math.isfinite(L0) else 1e6
    return int(min(14, max(1, math.ceil(math.log(max(target, 1.0), 3.0)))))


def _low_cells(levels: int, shape):
    """Centres and sizes [FFT-cell units] of the block cells (but the central one; only
    cells of the M1 × M2 FFT lattice, k in [−M/2, M/2)) and of the nested 3×3
    subharmonic cells inside the central cell."""
    b1, b2 = (np.arange(max(-_BLOCK, -(m // 2)), min(_BLOCK, (m - 1) // 2) + 1) for m in shape)
    k = np.stack(np.meshgrid(b1, b2, indexing="ij"), -1).reshape(-1, 2).astype(float)
    k = k[np.any(k != 0, axis=1)]
    ring = np.array([(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1) if (i, j) != (0, 0)], float)
    nest = [ring * 3.0**-p for p in range(1, levels + 1)]
    sizes = [np.ones(len(k))] + [np.full(8, 3.0**-p) for p in range(1, levels + 1)]
    return np.concatenate([k] + nest), np.concatenate(sizes)


def _factor(S) -> np.ndarray:
    """L with L L^H = S for stacked Hermitian PSD 3×3 matrices (clipped eigenvalues)."""
    vals, vecs = np.linalg.eigh(S)
    return vecs * np.sqrt(np.clip(vals, 0.0, None))[..., None, :]


def _draw_fields(spec, lat: Lattice, shape, n, rng, levels: int, count: int) -> np.ndarray:
    """One real draw (K, 3) of [piston, tip, tilt] at lattice offsets ``n`` (K, 2) >= 0.

    Cells outside the low-order block: FFT at the cell-centre frequency, weight
    S(q) ΔA (the real part of the transform of L z, L L^H = S ΔA, E|z|² = 2). Block
    and nested cells: one component each at a frequency uniform in the cell, weight
    S(q) ΔA size² (the G = 0 term at that frequency, the smooth alias terms at the
    cell centre), so that on average each cell contributes its exact G = 0 integral
    (randomised spectral sampling, as :mod:`atmosphere.screens` does for screens).
    """
    M1, M2 = shape
    dA = 1.0 / (lat.cell_area * M1 * M2)
    k1 = np.fft.fftfreq(M1, 1.0 / M1)[:, None]
    k2 = np.fft.fftfreq(M2, 1.0 / M2)[None, :]
    S = spec(_grid_q(lat, shape))
    S[(np.abs(k1) <= _BLOCK) & (np.abs(k2) <= _BLOCK)] = 0.0
    L = _factor(S * dA)
    normal = lambda *sh: rng.standard_normal(sh) + 1j * rng.standard_normal(sh)
    centres, sizes = _low_cells(levels, shape)
    B = lat.reciprocal
    to_q = lambda k: k[..., :1] / M1 * B[0] + k[..., 1:] / M2 * B[1]
    alias = spec(to_q(centres), "aliases")  # smooth across a cell: taken at its centre
    out = np.empty((count, len(n), 3))
    chunk = max(1, int(4e6 // (M1 * M2 * 3 + 20 * len(sizes) * (len(n) + 9))))
    for i in range(0, count, chunk):
        m = min(chunk, count - i)
        c = np.einsum("abij,kabj->kabi", L, normal(m, M1, M2, 3))
        X = (np.fft.ifft2(c, axes=(1, 2)) * (M1 * M2)).real[:, n[:, 0], n[:, 1]]
        kq = centres + sizes[:, None] * (rng.random((m,) + centres.shape) - 0.5)
        Sq = spec(to_q(kq), "zero") + alias
        amp = np.einsum("kcij,kcj->kci", _factor(Sq * (dA * sizes**2)[:, None, None]),
                        normal(m, len(sizes), 3))
        ph = np.exp(2j * math.pi * (n[None, :, None, 0] * kq[:, None, :, 0] / M1
                                    + n[None, :, None, 1] * kq[:, None, :, 1] / M2))
        out[i:i + m] = X + np.einsum("knc,kci->kni", ph, amp).real
    return out


def intrasegment_variance(segment_size, r0, modes_removed: int = 3, *, L0=math.inf,
                          shape: str = "circle") -> float:
    """Mean-square phase inside one segment after removing its low-order modes [rad²].

    ``shape="circle"`` (default, the model's intra-segment term): Noll's Δ_J for the
    circle of equal area, d = 1.0501 s, i.e. Δ_J (d/r0)^(5/3) with exact constants
    (von Kármán by quadrature for finite L0), any J (3 = piston and Z-tilt).
    ``shape="hexagon"``: the regular hexagon itself by quadrature, J = 1 (piston,
    ∫Φ(1 − Ŝ²)) or J = 3 with the model's G-tilt removed,

        ∫ Φ [1 − Ŝ² + 4π² f² <x²> Ŝ² + 2 Ŝ f ∂Ŝ/∂f] d²f,   <x²> = 5 s²/72,

    which is what the lattice model leaves exactly (G-tilt is not the least-squares
    tilt, so it leaves a little more than Z-tilt).

    References
    ----------
    Noll (1976) Table IV / eq. (A2) (exact constants: :func:`atmosphere.zernike.noll_residual`);
    the G-tilt residual follows from the mean gradient over the segment.
    """
    s = positive(segment_size, "m", "segment_size")
    r0, L0, _ = check_scales(r0, L0)
    J = int(modes_removed)
    if shape == "circle":
        return zernike.residual_variance(J, _equal_area_diameter(s), r0, L0)
    if shape != "hexagon" or J not in (1, 3):
        raise ValueError(f"shape='hexagon' supports modes_removed 1 or 3 (got shape={shape!r}, J={J}); "
                         "use shape='circle' for other J")
    return _hexagon_residual(s, r0, L0, J)


def _hexagon_residual(s, r0, L0, J):
    """Quadrature of the hexagon intra-segment residual (see :func:`intrasegment_variance`)."""
    f, w = _radial_nodes(0.25 / s, 100.0 / s, 0.1 / s)
    th = (np.arange(32) + 0.5) * (math.pi / 3.0) / 32
    cx, cy = np.cos(th), np.sin(th)
    S = lambda ff: segment_transform(ff[:, None] * cx, ff[:, None] * cy, s)
    S0 = S(f)
    E = 1.0 - S0**2
    if J == 3:
        dS = (S(f * (1 + 1e-5)) - S(f * (1 - 1e-5))) / 2e-5  # f ∂Ŝ/∂f
        E = E + 4.0 * math.pi**2 * f[:, None] ** 2 * (5.0 * s**2 / 72.0) * S0**2 + 2.0 * S0 * dS
    # Below f s = 1e-2 use the leading small-f terms (avoids cancellation): piston-removed
    # 1 − Ŝ² = (5π²/18)(fs)² + O(f⁴); tilt-removed E = O(f⁴), negligible there.
    small = (5.0 * math.pi**2 / 18.0) * (f[:, None] * s) ** 2 if J == 1 else 0.0
    E = np.where(f[:, None] * s < 1e-2, small, E).mean(axis=1)
    tail = integrate.quad(lambda ff: phase_psd(ff, r0, L0) * 2.0 * math.pi * ff, 100.0 / s, np.inf)[0]
    return float(np.sum(w * phase_psd(f, r0, L0) * E * 2.0 * math.pi * f) + tail)


def intrasegment_strehl(segment_size, r0, modes_removed: int = 3, *, L0=math.inf,
                        shape: str = "circle") -> float:
    """Extended Maréchal factor exp(−σ²) of the intra-segment residual
    (:func:`intrasegment_variance`; default Noll's Δ_J (d/r0)^(5/3), equal-area circle).

    References
    ----------
    Noll (1976); Mahajan, JOSA 73, 860 (1983).
    """
    return math.exp(-intrasegment_variance(segment_size, r0, modes_removed, L0=L0, shape=shape))
