"""Parkin's closed-form beam transfer efficiency, exactly as the seed prints it.

The seed (its eqs. 1-6, citing Parkin 2018, arXiv:1805.01306) gives

    tau   = 2 pi lambda z / sqrt(A_s A_b) = 8 lambda z / (D_s D_b)          (1)
    alpha = sqrt(2 pi / tau)                                               (2)
    b     = exp(alpha^2)                                                   (3)
    eta1  = (alpha^4 + sqrt(alpha^8 - 4 alpha^4 b + 4 b^2 - 8 b + 4))^2 / (4 b^2)   (4)
    eta2  = (alpha^2/2 - alpha^6/32 + 7 alpha^10/4608)^2                   (5)
    eta_b = eta1 if alpha > 1.21748051194181 else eta2                     (6)

Eq. (4) is evaluated here after dividing through by b (``e = exp(-alpha^2)``):

    eta1 = (alpha^4 e/2 + sqrt(alpha^8 e^2/4 - alpha^4 e + (1 - e)^2))^2,

which never overflows, and whose radicand (which cancels from O(alpha^4) down to
alpha^8/3 at small alpha) is taken from its Taylor series below alpha^2 = 1.
Nothing is tuned: whether the printed form is right is examined in
``validation/cases/efficiency.py``; this module only reproduces it faithfully.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from ._units import si_array
from .errors import ParameterError

__all__ = [
    "PARKIN_ALPHA_SWITCH",
    "parkin_tau",
    "parkin_alpha",
    "parkin_branch",
    "parkin_eta1",
    "parkin_eta2",
    "parkin_efficiency",
    "parkin_efficiency_from_alpha",
    "parkin_efficiency_corrected",
]

PARKIN_ALPHA_SWITCH = 1.21748051194181
"""Branch switch of seed eq. (6): eta1 above, eta2 at and below [dimensionless]."""

_SERIES_LIMIT = 1.0  # x = alpha^2 below which the radicand series is used
_N_TERMS = 30  # x^n 2^n/n! < 1e-18 relative for n >= 30 at x <= 1


def _radicand_coefficients(n_terms: int = _N_TERMS) -> tuple[float, ...]:
    """Taylor coefficients c_n of R(x) = x^4 e^{-2x}/4 - x^2 e^{-x} + (1 - e^{-x})^2.

    Computed exactly in rational arithmetic (c_0..c_3 vanish, c_4 = 1/3).
    """
    def exp_coef(s: int, n: int) -> Fraction:  # [x^n] exp(s x)
        return Fraction(s**n, math.factorial(n))

    coefs = []
    for n in range(n_terms):
        c = Fraction(0)
        if n >= 4:
            c += exp_coef(-2, n - 4) / 4
        if n >= 2:
            c -= exp_coef(-1, n - 2)
        # (1 - e^{-x})^2 = 1 - 2 e^{-x} + e^{-2x}
        c += (1 if n == 0 else 0) - 2 * exp_coef(-1, n) + exp_coef(-2, n)
        coefs.append(float(c))
    return tuple(coefs)


_RADICAND = _radicand_coefficients()  # immutable tuple, computed once


def _as_array(value, unit, name: str) -> np.ndarray:
    """Float array in SI ``unit``; every element finite and > 0."""
    return si_array(value, unit, name, positive=True)


def _scalar_or_array(x: np.ndarray):
    return float(x) if np.ndim(x) == 0 else x


def parkin_tau(z, wavelength, sail_diameter, aperture_diameter):
    """Seed eq. (1): tau = 8 lambda z / (D_s D_b) [dimensionless].

    Parameters
    ----------
    z : float, array or Quantity
        Projector-to-sail distance [m].
    wavelength : float or Quantity
        Drive wavelength [m].
    sail_diameter : float or Quantity
        Sail diameter D_s [m].
    aperture_diameter : float or Quantity
        Projector diameter D_b [m].

    References
    ----------
    Seed paper eq. (1); K. L. G. Parkin, "The Breakthrough Starshot system model",
    Acta Astronautica 152 (2018), arXiv:1805.01306.
    """
    zz = _as_array(z, "m", "z")
    lam = _as_array(wavelength, "m", "wavelength")
    ds = _as_array(sail_diameter, "m", "sail_diameter")
    db = _as_array(aperture_diameter, "m", "aperture_diameter")
    return _scalar_or_array(8.0 * lam * zz / (ds * db))


def parkin_alpha(z, wavelength, sail_diameter, aperture_diameter):
    """Seed eq. (2): alpha = sqrt(2 pi / tau) = sqrt(pi D_s D_b / (4 lambda z)) [dimensionless].

    References
    ----------
    Seed paper eqs. (1)-(2); Parkin (2018), arXiv:1805.01306.
    """
    tau = np.asarray(parkin_tau(z, wavelength, sail_diameter, aperture_diameter))
    return _scalar_or_array(np.sqrt(2.0 * np.pi / tau))


def parkin_branch(z, wavelength, sail_diameter, aperture_diameter):
    """Which branch of seed eq. (6) applies: ``"eta1"`` (alpha > switch) or ``"eta2"``.

    Returns a str for scalar input, else an array of str.
    """
    alpha = np.asarray(parkin_alpha(z, wavelength, sail_diameter, aperture_diameter))
    out = np.where(alpha > PARKIN_ALPHA_SWITCH, "eta1", "eta2")
    return str(out) if out.ndim == 0 else out


def _radicand(x: np.ndarray) -> np.ndarray:
    """R(x) = x^4 e^2/4 - x^2 e + (1 - e)^2 with e = exp(-x), accurate for all x >= 0."""
    e = np.exp(-x)
    direct = 0.25 * x**4 * e * e - x * x * e + np.expm1(-x) ** 2
    xs = np.minimum(x, _SERIES_LIMIT)
    series = np.zeros_like(xs)
    for c in reversed(_RADICAND):  # Horner
        series = series * xs + c
    return np.where(x < _SERIES_LIMIT, series, direct)


def parkin_eta1(alpha):
    """Seed eq. (4), evaluated in the overflow-free, cancellation-free form.

    eta1 = (alpha^4 e/2 + sqrt(R))^2 with e = exp(-alpha^2) and
    R = alpha^8 e^2/4 - alpha^4 e + (1 - e)^2 (eq. 4 divided through by b = e^{alpha^2}).

    Parameters
    ----------
    alpha : float or array
        Parkin's alpha [dimensionless], >= 0.

    References
    ----------
    Seed paper eqs. (3)-(4); Parkin (2018), arXiv:1805.01306.
    """
    a = np.asarray(alpha, dtype=float)
    x = a * a
    e = np.exp(-x)
    r = np.maximum(_radicand(x), 0.0)
    return _scalar_or_array((0.5 * x * x * e + np.sqrt(r)) ** 2)


def parkin_eta2(alpha):
    """Seed eq. (5): eta2 = (alpha^2/2 - alpha^6/32 + 7 alpha^10/4608)^2.

    References
    ----------
    Seed paper eq. (5); Parkin (2018), arXiv:1805.01306.
    """
    x = np.asarray(alpha, dtype=float) ** 2
    return _scalar_or_array((x / 2 - x**3 / 32 + 7 * x**5 / 4608) ** 2)


def parkin_efficiency_from_alpha(alpha):
    """Seed eq. (6) as a function of alpha: eta1 if alpha > 1.21748051194181 else eta2."""
    a = np.asarray(alpha, dtype=float)
    if np.any(~np.isfinite(a)) or np.any(a < 0):
        raise ParameterError(f"alpha must be finite and >= 0, got {alpha!r}")
    out = np.where(a > PARKIN_ALPHA_SWITCH, parkin_eta1(a), parkin_eta2(a))
    return _scalar_or_array(out)


def parkin_efficiency(z, wavelength, sail_diameter, aperture_diameter):
    """Parkin's closed-form beam transfer efficiency eta_b (seed eqs. 1-6) [dimensionless].

    Vectorised over any argument (broadcasting); SI floats or arrays (a
    Quantity is converted by its own ``to_value``).

    Parameters
    ----------
    z : float, array or Quantity
        Projector-to-sail distance [m].
    wavelength : float or Quantity
        Drive wavelength [m].
    sail_diameter : float or Quantity
        Sail diameter D_s [m].
    aperture_diameter : float or Quantity
        Projector diameter D_b [m].

    Returns
    -------
    float or numpy.ndarray
        eta_b in [0, 1].

    References
    ----------
    Seed paper eqs. (1)-(6); K. L. G. Parkin, "The Breakthrough Starshot system model",
    Acta Astronautica 152 (2018), arXiv:1805.01306.
    """
    alpha = parkin_alpha(z, wavelength, sail_diameter, aperture_diameter)
    return parkin_efficiency_from_alpha(alpha)


def parkin_efficiency_corrected(z, wavelength, sail_diameter, aperture_diameter):
    """Parkin's eqs. (2)-(6) with tau = 4 lambda z / (D_s D_b), i.e. alpha^2 = c = k a b / z.

    NOT the seed's formula (use :func:`parkin_efficiency` for that): a separately named
    correction. Evidence (``validation/cases/efficiency.py``): eq. (5) is term by term
    the Taylor series of Slepian's concentration eigenvalue sqrt(lambda_0(c)) =
    c/2 - c^3/32 + 7 c^5/4608 + ..., in the variable c = alpha^2; but for a circular
    aperture of radius a and sail radius b at distance z the physical Slepian parameter is
    c = k a b / z = pi D_b D_s / (2 lambda z) = 2 alpha^2 with the printed tau. As
    printed, eta -> alpha^4/4 = A_s A_b / (4 (lambda z)^2) at small alpha: a quarter of
    what a plain focused uniform beam delivers (A_s A_b/(lambda z)^2, Goodman §4.4) and of
    the prolate bound. Halving tau (alpha -> sqrt 2 alpha) restores both limits; eta1
    then approximates lambda_0(c) within about 2 % (it is not exact).

    References
    ----------
    Seed eqs. (1)-(6); Parkin (2018), arXiv:1805.01306; D. Slepian, Bell Syst. Tech. J.
    43, 3009 (1964).
    """
    alpha = parkin_alpha(z, wavelength, sail_diameter, aperture_diameter)
    return parkin_efficiency_from_alpha(np.sqrt(2.0) * np.asarray(alpha))
