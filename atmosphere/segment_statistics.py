"""Segment statistics: piston structure function and the lattice alias spectrum.

For segment i centred at R_i with the normalised segment indicator s(r), (piston,
G-tilt) is the phase filtered by v(f) = Ŝ(f) [1, 2πi fx, 2πi fy] and sampled on the
lattice. Its covariance is C_ab(d) = ∫ Φ(f) v_a v_b* cos(2π f·d) d²f
(:func:`piston_structure_function`: the piston part by quadrature) and its spectrum on
the lattice's Brillouin zone the alias sum S(q) = Σ_G Φ(|q + G|) v(q + G) v(q + G)^H
over the reciprocal lattice (:func:`alias_spectrum`). Part of the segment model
(:mod:`atmosphere.segments`).

References
----------
Chanan, G. et al., Appl. Opt. 37, 140 (1998); Troy, M. & Chanan, G., Appl. Opt. 42,
3745 (2003) — segment piston/tip/tilt statistics.
Born & Wolf, *Principles of Optics*, §8.5 (sampling) — alias sum over the reciprocal lattice.
"""

import math

import numpy as np
from scipy import special

from ._units import positive
from .segment_geometry import Lattice, segment_transform
from .spectra import check_scales, phase_psd

__all__ = ["piston_structure_function", "alias_spectrum", "lattice_structure_function"]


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

