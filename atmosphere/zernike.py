"""Noll-ordered Zernike polynomials, modal fits and Kolmogorov modal residuals.

Normalisation (Noll 1976, eq. 3): over the unit disc, (1/π) ∫ Z_j Z_j' d²ρ = δ_jj',

    Z_j = √(n+1) R_n^0(ρ)                     (m = 0),
    Z_j = √(2(n+1)) R_n^m(ρ) cos(m θ)         (m ≠ 0, j even),
    Z_j = √(2(n+1)) R_n^m(ρ) sin(m θ)         (m ≠ 0, j odd).

Kolmogorov statistics use the exact spectrum constant C_Φ = 0.0228955871
(:data:`atmosphere.spectra.PSD_COEFFICIENT`), which gives the exact coefficient of
Noll's eq. (25)/(A2),

    K = C_Φ 2^(−5/3) π^(8/3) Γ(14/3) = 2.246065,

whereas Noll printed K = 2.2698 (1.06 % high; even with his rounded 0.023 the value
would be 2.2563). His Table IV residuals Δ_J are instead 0.1–0.5 % *low* (Δ_1 = 1.0299
vs exact 1.032422): they are consistent with neither constant. :func:`noll_residual`
gives the exact values.

References
----------
Noll, R. J., "Zernike polynomials and atmospheric turbulence", JOSA 66, 207 (1976):
eqs. (1)–(3) (polynomials, Noll index), (25)–(26) and (A2) (covariance), Table IV.
Wang, J. Y. and Markey, J. K., "Modal compensation of atmospheric turbulence phase
distortion", JOSA 68, 78 (1978) — the same covariance in Gamma functions.
Fried, D. L., JOSA 55, 1427 (1965) — piston-removed variance Δ_1 ("1.0299").
"""

import math

import numpy as np
from scipy import integrate, special

from .spectra import PSD_COEFFICIENT

__all__ = [
    "NOLL_K_EXACT",
    "NOLL_K_PRINTED",
    "NOLL_TABLE_IV",
    "noll_to_nm",
    "zernike",
    "zernike_basis",
    "fit_modes",
    "remove_modes",
    "zernike_covariance",
    "noll_residual",
    "residual_variance",
    "residual_quadrature",
]

#: Exact coefficient K of Noll (1976) eq. (25): C_Φ 2^(−5/3) π^(8/3) Γ(14/3) = 2.246065.
NOLL_K_EXACT = PSD_COEFFICIENT * 2.0 ** (-5.0 / 3.0) * math.pi ** (8.0 / 3.0) * special.gamma(14.0 / 3.0)

#: K as printed by Noll (1976) eq. (26) (1.06 % above :data:`NOLL_K_EXACT`).
NOLL_K_PRINTED = 2.2698

#: Δ_J / (D/r0)^(5/3) for J = 1..21 as printed in Noll (1976) Table IV.
NOLL_TABLE_IV = (1.0299, 0.582, 0.134, 0.111, 0.0880, 0.0648, 0.0587, 0.0525, 0.0463,
                 0.0401, 0.0377, 0.0352, 0.0328, 0.0304, 0.0279, 0.0267, 0.0255, 0.0243,
                 0.0232, 0.0220, 0.0208)


def noll_to_nm(j: int) -> tuple:
    """Radial order n and signed azimuthal order m of Noll index j (>= 1).

    m > 0 means cos(mθ) (even j), m < 0 sin(|m|θ) (odd j), m = 0 rotationally
    symmetric.

    References
    ----------
    Noll (1976) Table I and eq. (3).
    """
    j = int(j)
    if j < 1:
        raise ValueError(f"Noll index j must be >= 1, got {j}")
    n = int((math.isqrt(8 * (j - 1) + 1) - 1) // 2)
    p = j - n * (n + 1) // 2 - 1
    m = 2 * ((p + 1) // 2) if n % 2 == 0 else 2 * (p // 2) + 1
    return n, (m if (m == 0 or j % 2 == 0) else -m)


def _radial(n: int, m: int, rho):
    """Zernike radial polynomial R_n^|m|(ρ) (Noll 1976 eq. 2)."""
    m = abs(m)
    out = np.zeros_like(rho)
    for k in range((n - m) // 2 + 1):
        c = (-1) ** k * math.factorial(n - k) / (
            math.factorial(k) * math.factorial((n + m) // 2 - k) * math.factorial((n - m) // 2 - k))
        out = out + c * rho ** (n - 2 * k)
    return out


def _polar(x, y, radius, center):
    radius = float(radius)
    if not radius > 0:
        raise ValueError(f"radius must be > 0 [m], got {radius!r}")
    dx = np.asarray(x, dtype=float) - center[0]
    dy = np.asarray(y, dtype=float) - center[1]
    return np.hypot(dx, dy) / radius, np.arctan2(dy, dx)


def zernike(j: int, x, y, radius, *, center=(0.0, 0.0)):
    """Noll-normalised Zernike polynomial Z_j at points (x, y).

    Parameters
    ----------
    j : int
        Noll index (>= 1).
    x, y : array_like
        Coordinates [m] (broadcastable, e.g. from ``np.meshgrid``).
    radius : float
        Pupil radius [m] (ρ = r / radius).
    center : (float, float)
        Pupil centre [m].

    Returns
    -------
    ndarray
        Z_j [dimensionless]; the polynomial is evaluated everywhere (also at ρ > 1);
        mask it with the aperture.

    References
    ----------
    Noll (1976) eq. (3).
    """
    n, m = noll_to_nm(j)
    rho, theta = _polar(x, y, radius, center)
    if m == 0:
        return math.sqrt(n + 1) * _radial(n, 0, rho)
    ang = np.cos(m * theta) if m > 0 else np.sin(-m * theta)
    return math.sqrt(2 * (n + 1)) * _radial(n, m, rho) * ang


def zernike_basis(J: int, x, y, radius, *, center=(0.0, 0.0)):
    """Stack of Z_1 .. Z_J at (x, y), shape ``(J,) + broadcast(x, y).shape``."""
    if int(J) < 1:
        raise ValueError(f"J (number of modes) must be >= 1, got {J}")
    return np.stack([zernike(j, x, y, radius, center=center) for j in range(1, int(J) + 1)])


def _design(J, x, y, radius, center, weights, shape):
    """Weighted design matrix (npix, J) on the points with weight > 0."""
    w = np.broadcast_to(np.ones(shape) if weights is None else np.asarray(weights, float), shape)
    if np.any(w < 0):
        raise ValueError("weights must be >= 0 (aperture transmission or area fraction)")
    sel = w > 0
    if np.count_nonzero(sel) < J:
        raise ValueError(f"need at least J={J} points with weight > 0, got {np.count_nonzero(sel)}")
    xb, yb = np.broadcast_to(x, shape)[sel], np.broadcast_to(y, shape)[sel]
    Z = zernike_basis(J, xb, yb, radius, center=center).T
    return Z, np.sqrt(w[sel]), sel


def fit_modes(phase, x, y, radius, J: int, *, weights=None, center=(0.0, 0.0)):
    """Weighted least-squares Zernike coefficients a_1..a_J of a phase map.

    Minimises Σ w (φ − Σ_j a_j Z_j)² over the sampled pupil; with ``weights`` the
    area-weighted (anti-aliased) aperture transmission, this is the discrete form of
    Noll's projection (exact when the sampled modes are orthogonal).

    Parameters
    ----------
    phase : array_like
        Phase [rad] (or OPD [m]) of shape ``grid`` or ``(batch,) + grid``.
    x, y : array_like
        Coordinates [m] broadcastable to the grid shape.
    radius : float
        Zernike normalisation radius [m].
    J : int
        Number of Noll modes (1 = piston, 3 = piston + tip/tilt, ...).
    weights : array_like, optional
        Aperture weights >= 0 on the grid (default: all points, weight 1).
    center : (float, float)
        Pupil centre [m].

    Returns
    -------
    ndarray
        Coefficients, shape ``(J,)`` or ``(batch, J)``, in the units of ``phase``.

    References
    ----------
    Noll (1976) eq. (4) (projection); Wang & Markey (1978) (modal fit).
    """
    phase = np.asarray(phase, dtype=float)
    shape = np.broadcast_shapes(np.shape(x), np.shape(y))
    if phase.shape[-len(shape):] != shape:
        raise ValueError(f"phase shape {phase.shape} does not end with the grid shape {shape}")
    Z, sw, sel = _design(int(J), x, y, radius, center, weights, shape)
    b = phase[..., sel].reshape(-1, Z.shape[0]).T * sw[:, None]
    a = np.linalg.lstsq(Z * sw[:, None], b, rcond=None)[0].T
    return a.reshape(phase.shape[:-len(shape)] + (int(J),))


def remove_modes(phase, x, y, radius, J: int, *, weights=None, center=(0.0, 0.0)):
    """Phase minus its least-squares fit of the first J Noll modes (see :func:`fit_modes`).

    Returns the residual on the whole grid (the fit is evaluated everywhere; mask it
    with the aperture).
    """
    a = fit_modes(phase, x, y, radius, J, weights=weights, center=center)
    Z = zernike_basis(int(J), x, y, radius, center=center)
    return np.asarray(phase, dtype=float) - np.tensordot(a, Z, axes=(-1, 0))


def _noll_gamma(n: int, n2: int) -> float:
    """Γ-function part of Noll (1976) eq. (A2) for radial orders n, n2."""
    g = special.gamma
    return g((n + n2 - 5.0 / 3.0) / 2.0) / (
        g((n - n2 + 17.0 / 3.0) / 2.0) * g((n2 - n + 17.0 / 3.0) / 2.0) * g((n + n2 + 23.0 / 3.0) / 2.0))


def zernike_covariance(j: int, j2: int, *, K: float = NOLL_K_EXACT) -> float:
    """<a_j a_j2> / (D/r0)^(5/3) for Kolmogorov turbulence [rad²].

    Non-zero only for equal m (same parity of j for m ≠ 0). Piston (j = 1) has
    infinite variance and raises.

    Parameters
    ----------
    j, j2 : int
        Noll indices (>= 2).
    K : float
        Coefficient of eq. (25); default the exact one (pass
        :data:`NOLL_K_PRINTED` to reproduce Noll's printed constant).

    References
    ----------
    Noll (1976) eqs. (25)–(26), (A2); Wang & Markey (1978) eq. (21).
    """
    (n, m), (n2, m2) = noll_to_nm(j), noll_to_nm(j2)
    if min(j, j2) < 2:
        raise ValueError("piston (j=1) has infinite Kolmogorov variance; use j, j2 >= 2")
    if m != m2:
        return 0.0
    sign = (-1) ** ((n + n2 - 2 * abs(m)) // 2)
    return K * sign * math.sqrt((n + 1) * (n2 + 1)) * _noll_gamma(n, n2)


def noll_residual(J: int, *, K: float = NOLL_K_EXACT) -> float:
    """Noll's Δ_J / (D/r0)^(5/3): mean-square phase after removing modes 1..J [rad²].

    Δ_1 = −K Γ(−5/6) / [Γ(17/6)² Γ(23/6)] = 1.032422 (the n = n' = 0 term of eq. A2
    continued analytically; equals the piston-removed variance ½<D(|r−r'|)> over the
    pupil) and Δ_J = Δ_1 − Σ_{j=2}^{J} <a_j²>.

    References
    ----------
    Noll (1976) eq. (A2) and Table IV; Fried (1965).
    """
    J = int(J)
    if J < 1:
        raise ValueError(f"J (number of modes removed) must be >= 1, got {J}")
    d = -K * _noll_gamma(0, 0)
    return d - sum(zernike_covariance(j, j, K=K) for j in range(2, J + 1))


def residual_variance(J: int, D, r0, L0=math.inf) -> float:
    """Mean-square phase over a circular pupil after removing Noll modes 1..J [rad²].

    Kolmogorov (``L0=inf``): Δ_J (D/r0)^(5/3) from :func:`noll_residual`. Finite L0:
    :func:`residual_quadrature` of the von Kármán spectrum.

    Parameters
    ----------
    J : int
        Modes removed (1 = piston, 3 = piston and tip/tilt, ...).
    D : float
        Pupil diameter [m].
    r0 : float or Quantity
        Fried parameter [m] at the phase's wavelength.
    L0 : float or Quantity
        Outer scale [m].

    References
    ----------
    Noll (1976); Winker, JOSA A 8, 1568 (1991) (von Kármán modal variances).
    """
    from .spectra import check_scales, phase_psd
    from ._units import positive
    
    D = positive(D, "m", "D")
    r0, L0, _ = check_scales(r0, L0)
    if math.isinf(L0):
        return noll_residual(J) * (D / r0) ** (5.0 / 3.0)
    return residual_quadrature(J, D, lambda f: phase_psd(f, r0, L0))


def _residual_filter(J: int, x):
    """Angle-averaged 1 − Σ_{j<=J} |Q_j|² at x = π f D (Noll 1976 eq. 8).

    For small x the complement Σ_{j>J} (n+1)(2J_{n+1}(x)/x)² is summed directly (the
    set of all modes is complete: Σ_k k² J_k(x)² = x²/4), avoiding cancellation.
    """
    x = np.asarray(x, dtype=float)
    n_of = [noll_to_nm(j)[0] for j in range(1, J + 1)]
    amp = lambda n, xx: (n + 1) * (2.0 * special.jv(n + 1, xx) / xx) ** 2
    out = np.empty_like(x)
    lo, hi = x < 8.0, x >= 8.0
    out[hi] = 1.0 - sum(amp(n, x[hi]) for n in n_of)
    nJ, xs = n_of[-1], x[lo]
    rest = (nJ + 1) - n_of.count(nJ)  # modes of order nJ not removed
    out[lo] = rest * amp(nJ, xs) + sum((n + 1) * amp(n, xs) for n in range(nJ + 1, nJ + 40))
    return out


def residual_quadrature(J: int, D: float, psd) -> float:
    """Residual after J modes by quadrature: ∫ Φ(f) [1 − Σ_{j<=J}|Q_j(f)|²] d²f [rad²].

    Independent of the Gamma-function closed form; works for any isotropic ``psd``
    (callable of f [1/m] returning Φ [rad² m²]). Gauss–Legendre in t = x^(1/3) on
    x = π f D ∈ [0, 2] (removes the Kolmogorov x^(−2/3) singularity), in x on unit
    panels to x = 3000, then ∫ Φ 2π f df beyond (|Q_j|² < 1e-10 there).

    References
    ----------
    Noll (1976) eqs. (8), (13).
    """
    J, D = int(J), float(D)
    def panels(edges, k):
        g, wg = np.polynomial.legendre.leggauss(k)
        h = 0.5 * np.diff(edges)[:, None]
        return ((0.5 * (edges[1:] + edges[:-1])[:, None] + h * g).ravel(), (h * wg).ravel())
    t, wt = panels(np.linspace(0.0, 2.0 ** (1.0 / 3.0), 9), 24)
    x2, wx = panels(np.arange(2.0, 3000.0 + 1.0, 1.0), 8)
    x = np.concatenate([t ** 3, x2])
    w = np.concatenate([wt * 3.0 * t ** 2, wx])
    f = x / (math.pi * D)
    integrand = psd(f) * _residual_filter(J, x) * 2.0 * math.pi * f / (math.pi * D)
    tail = integrate.quad(lambda ff: psd(ff) * 2.0 * math.pi * ff, 3000.0 / (math.pi * D), np.inf,
                          limit=200)[0]
    return float(np.sum(w * integrand) + tail)
