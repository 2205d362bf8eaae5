"""Phase power spectra of atmospheric turbulence and their structure functions.

All spectra are two-sided 2-D phase power spectral densities Φ(f) [rad² m²] in
spatial frequency f [1/m] (cycles per metre, not radians per metre), normalised so
that the phase variance is ∫∫ Φ(fx, fy) dfx dfy and the structure function is

    D(r) = 2 ∫∫ Φ(f) [1 − cos(2π f·r)] d²f = 4π ∫₀^∞ Φ(f) [1 − J0(2π f r)] f df.

Coefficients are the exact ones (not the rounded 0.023 and 6.88):

    Φ_K(f) = C_Φ r0^(−5/3) f^(−11/3),
    C_Φ = [24/5 Γ(6/5)]^(5/6) Γ(11/6)² / (2 π^(11/3)) = 0.0228955871...,
    D_K(r) = C_D (r/r0)^(5/3),  C_D = 2 [24/5 Γ(6/5)]^(5/6) = 6.8838771823...

(The two are linked by the Hankel integral above; the test suite checks it by
quadrature.) The printed "0.023" is C_Φ rounded; "0.0229" is also seen.

References
----------
Fried, D. L., "Statistics of a geometric representation of wavefront distortion",
JOSA 55, 1427 (1965) — D(r) = 6.88 (r/r0)^(5/3).
Noll, R. J., "Zernike polynomials and atmospheric turbulence", JOSA 66, 207 (1976),
— Φ(κ) = 0.023 r0^(−5/3) κ^(−11/3) with κ in cycles/m.
Schmidt, J. D., *Numerical Simulation of Optical Wave Propagation* (SPIE 2010),
ch. 9 — von Kármán and modified von Kármán spectra, κm = 5.92/l0 [rad/m].
Conan, R. et al., "Wave-front outer scale deduced from interferometric dispersion
estimation", JOSA A 17 (2000); Sasiela, R. J., *Electromagnetic Wave Propagation in
Turbulence* (Springer 1994) — closed-form von Kármán covariance with K_{5/6}.
"""

import math

import numpy as np
from scipy import integrate, special

from ._units import length_or_inf, nonnegative, positive

__all__ = [
    "PSD_COEFFICIENT",
    "STRUCTURE_COEFFICIENT",
    "phase_psd",
    "structure_function",
    "covariance",
    "phase_variance",
    "check_scales",
]

_C = (24.0 / 5.0 * special.gamma(6.0 / 5.0)) ** (5.0 / 6.0)

#: Exact Kolmogorov phase-PSD coefficient C_Φ = 0.0228955871... (the rounded "0.023").
PSD_COEFFICIENT = _C * special.gamma(11.0 / 6.0) ** 2 / (2.0 * math.pi ** (11.0 / 3.0))

#: Exact Kolmogorov structure-function coefficient C_D = 6.8838771823... ("6.88").
STRUCTURE_COEFFICIENT = 2.0 * _C


def check_scales(r0, L0=math.inf, l0=0.0) -> tuple:
    """Validate and convert ``(r0, L0, l0)`` to SI floats [m].

    Raises
    ------
    ValueError
        If r0 <= 0, L0 <= 0, l0 < 0 or L0 <= l0 (the inertial range would be empty).
    """
    r0 = positive(r0, "m", "r0")
    L0 = length_or_inf(L0, "L0")
    l0 = nonnegative(l0, "m", "l0")
    if L0 <= l0:
        raise ValueError(f"L0 (outer scale, {L0:g} m) must exceed l0 (inner scale, {l0:g} m); "
                         "use L0 > l0, or L0=inf for Kolmogorov")
    return r0, L0, l0


def phase_psd(f, r0, L0=math.inf, l0=0.0):
    """Two-sided 2-D phase power spectral density Φ(f) [rad² m²].

    Kolmogorov (``L0=inf, l0=0``), von Kármán (finite ``L0``) or modified von
    Kármán (``l0 > 0``):  Φ(f) = C_Φ r0^(−5/3) (f² + 1/L0²)^(−11/6) exp(−(f/fm)²),
    fm = 5.92 / (2π l0).

    Parameters
    ----------
    f : array_like
        Spatial frequency magnitude [1/m] (cycles per metre).
    r0 : float or Quantity
        Fried parameter [m] at the wavelength of the phase.
    L0 : float or Quantity, optional
        Outer scale [m]; ``inf`` for Kolmogorov.
    l0 : float or Quantity, optional
        Inner scale [m]; 0 for none.

    Returns
    -------
    ndarray
        Φ(f) [rad² m²]; ``inf`` at f = 0 for Kolmogorov.

    References
    ----------
    Noll (1976); Schmidt (2010) ch. 9 with κ = 2π f.
    """
    r0, L0, l0 = check_scales(r0, L0, l0)
    f2 = np.asarray(f, dtype=float) ** 2
    with np.errstate(divide="ignore"):
        out = PSD_COEFFICIENT * r0 ** (-5.0 / 3.0) * (f2 + L0 ** -2.0) ** (-11.0 / 6.0)
    if l0 > 0:
        fm = 5.92 / (2.0 * math.pi * l0)
        out = out * np.exp(-f2 / fm**2)
    return out


def structure_function(r, r0, L0=math.inf, l0=0.0):
    """Phase structure function D(r) = <[φ(x) − φ(x + r)]²> [rad²].

    Kolmogorov: D = C_D (r/r0)^(5/3). Von Kármán, closed form (x = 2π r/L0):

        D = (L0/r0)^(5/3) 2^(1/6) Γ(11/6) C^(5/6) π^(−8/3)
            [Γ(5/6)/2^(1/6) − x^(5/6) K_{5/6}(x)],   C = 24/5 Γ(6/5).

    With an inner scale (``l0 > 0``) D is the Hankel integral of :func:`phase_psd`
    evaluated by adaptive quadrature (relative accuracy ~1e-8).

    Parameters
    ----------
    r : array_like
        Separation [m] (>= 0).
    r0, L0, l0 : see :func:`phase_psd`.

    References
    ----------
    Fried (1965); Schmidt (2010) ch. 9 (von Kármán D with K_{5/6}).
    """
    r0, L0, l0 = check_scales(r0, L0, l0)
    r = np.abs(np.asarray(r, dtype=float))
    if l0 > 0:
        return _structure_function_quad(r, r0, L0, l0)
    if math.isinf(L0):
        return STRUCTURE_COEFFICIENT * (r / r0) ** (5.0 / 3.0)
    return 2.0 * _COV_PREFACTOR * (L0 / r0) ** (5.0 / 3.0) * _saturation_deficit(2 * math.pi * r / L0)


_COV_PREFACTOR = special.gamma(11.0 / 6.0) * _C / (2.0 ** (5.0 / 6.0) * math.pi ** (8.0 / 3.0))


def _saturation_deficit(x):
    """G(x) = 2^(ν−1) Γ(ν) − x^ν K_ν(x), ν = 5/6, without cancellation at small x.

    For x < 2 the ascending series of K_ν = π (I_−ν − I_ν) / (2 sin νπ) with its
    constant term removed (Abramowitz & Stegun 9.6.2, 9.6.10); above, K_ν directly.
    """
    nu = 5.0 / 6.0
    x = np.asarray(x, dtype=float)
    small = np.minimum(x, 2.0).ravel()
    k = np.arange(25)[:, None]
    q = (small / 2.0) ** (2 * k) / special.gamma(k + 1.0)
    a = 2.0 ** -nu * small ** (2 * nu) * np.sum(q / special.gamma(k + 1 + nu), axis=0)
    b = 2.0 ** nu * np.sum(q[1:] / special.gamma(k[1:] + 1 - nu), axis=0)
    series = math.pi / (2.0 * math.sin(nu * math.pi)) * (a - b)
    with np.errstate(invalid="ignore", divide="ignore"):
        direct = 2.0 ** (nu - 1) * special.gamma(nu) - x ** nu * special.kv(nu, np.maximum(x, 2.0))
    return np.where(x < 2.0, series.reshape(x.shape), direct)


def phase_variance(r0, L0) -> float:
    """Von Kármán phase variance B(0) = Γ(11/6) Γ(5/6) C^(5/6) / (2 π^(8/3)) (L0/r0)^(5/3) [rad²].

    References
    ----------
    Sasiela (1994); Conan et al. (2000) — B(0) of the von Kármán spectrum.
    """
    r0 = positive(r0, "m", "r0")
    L0 = positive(L0, "m", "L0")
    pref = special.gamma(11.0 / 6.0) * special.gamma(5.0 / 6.0) * _C / (2.0 * math.pi ** (8.0 / 3.0))
    return pref * (L0 / r0) ** (5.0 / 3.0)


def covariance(r, r0, L0):
    """Von Kármán phase covariance B(r) = <φ(x) φ(x + r)> [rad²].

        B(r) = (L0/r0)^(5/3) Γ(11/6) C^(5/6) / (2^(5/6) π^(8/3)) x^(5/6) K_{5/6}(x),
        x = 2π r / L0.

    Parameters
    ----------
    r : array_like
        Separation [m].
    r0 : float or Quantity
        Fried parameter [m].
    L0 : float or Quantity
        Outer scale [m] (finite: the Kolmogorov covariance does not exist).

    References
    ----------
    Sasiela (1994); Conan et al. (2000); Schmidt (2010) ch. 9.
    """
    r0 = positive(r0, "m", "r0")
    L0 = positive(L0, "m", "L0")
    x = 2.0 * math.pi * np.abs(np.asarray(r, dtype=float)) / L0
    with np.errstate(invalid="ignore", divide="ignore"):
        xk = np.where(x > 0, x ** (5.0 / 6.0) * special.kv(5.0 / 6.0, x),
                      2.0 ** (-1.0 / 6.0) * special.gamma(5.0 / 6.0))
    pref = special.gamma(11.0 / 6.0) * _C / (2.0 ** (5.0 / 6.0) * math.pi ** (8.0 / 3.0))
    return pref * (L0 / r0) ** (5.0 / 3.0) * np.nan_to_num(xk, nan=0.0)


def _structure_function_quad(r, r0, L0, l0):
    """D(r) = 4π ∫ Φ(f) [1 − J0(2π f r)] f df by quadrature (any spectrum here).

    [0, 10/r]: adaptive quadrature of the full integrand. Beyond: the smooth part
    ∫ Φ f df adaptively, minus the oscillating ∫ Φ f J0 f df by 16-point
    Gauss–Legendre on panels of half a period, up to 6 fm (Φ down by e^-36) or
    2000/r (the rest, by integration by parts, is < 1e-10 of D).
    """
    fm = 5.92 / (2.0 * math.pi * l0)
    psd = lambda f: phase_psd(f, r0, L0, l0)

    def one(ri):
        if ri == 0:
            return 0.0
        f1 = 10.0 / ri
        f2 = min(max(6.0 * fm, 20.0 / ri), 2000.0 / ri)  # beyond: < 1e-10 relative
        g = lambda f: psd(f) * _one_minus_j0(2 * math.pi * f * ri) * f
        knots = sorted({0.0, min(1.0 / L0, f1), 1.0 / ri, f1})
        head = sum(integrate.quad(g, a, b, limit=200, epsrel=1e-9, epsabs=0)[0]
                   for a, b in zip(knots[:-1], knots[1:]))
        smooth = integrate.quad(lambda f: psd(f) * f, f1, np.inf, limit=200, epsrel=1e-9)[0]
        edges = np.arange(f1, f2 + 0.5 / ri, 0.5 / ri)
        x, w = np.polynomial.legendre.leggauss(16)
        half = 0.5 * np.diff(edges)[:, None]
        f = 0.5 * (edges[1:] + edges[:-1])[:, None] + half * x
        osc = np.sum(w * half * psd(f) * f * special.j0(2 * math.pi * f * ri))
        return 4.0 * math.pi * (head + smooth - osc)

    return np.vectorize(one, otypes=[float])(r)


def _one_minus_j0(x):
    """1 − J0(x) without cancellation: x²/4 − x⁴/64 + x⁶/2304 below x = 1e-2."""
    x = np.asarray(x, dtype=float)
    x2 = x * x
    return np.where(x < 1e-2, x2 / 4 - x2**2 / 64 + x2**3 / 2304, 1.0 - special.j0(x))
