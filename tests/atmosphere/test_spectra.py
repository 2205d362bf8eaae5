"""Phase spectra and structure functions vs closed forms and independent quadrature."""

import math
import warnings

import numpy as np
import pytest
from scipy import integrate, special

from atmosphere import spectra


def _hankel_d(r, psd):
    """4π ∫ Φ(f) [1 − J0(2π f r)] f df by plain adaptive quadrature on decades (independent)."""
    edges = np.concatenate([[0.0], np.geomspace(1e-6 / r, 1e4 / r, 60)])
    # 1 − J0(x) = x²/4 − x⁴/64 + ... near 0 (written out here, not taken from the module)
    omj0 = lambda x: x * x / 4 - x**4 / 64 + x**6 / 2304 if x < 1e-2 else 1.0 - special.j0(x)
    g = lambda f: psd(f) * omj0(2 * math.pi * f * r) * f
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", integrate.IntegrationWarning)
        head = sum(integrate.quad(g, a, b, limit=200, epsabs=0, epsrel=1e-11)[0]
                   for a, b in zip(edges[:-1], edges[1:]))
    tail = integrate.quad(lambda f: psd(f) * f, edges[-1], np.inf, epsrel=1e-10)[0]
    return 4 * math.pi * (head + tail)


def test_psd_coefficient_matches_gamma_expression_and_rounded_value():
    """C_Φ = (24/5 Γ(6/5))^(5/6) Γ(11/6)² / (2π^(11/3)) (Noll 1976's 0.023)."""
    c = (24 / 5 * math.gamma(6 / 5)) ** (5 / 6) * math.gamma(11 / 6) ** 2 / (2 * math.pi ** (11 / 3))
    assert spectra.PSD_COEFFICIENT == pytest.approx(c, rel=1e-15)
    assert round(spectra.PSD_COEFFICIENT, 3) == 0.023
    assert round(spectra.STRUCTURE_COEFFICIENT, 2) == 6.88   # Fried (1965)


def test_kolmogorov_psd_and_structure_function_are_hankel_pairs():
    """D_K(r) = 6.8839 (r/r0)^(5/3) is 4π∫Φ_K(1 − J0) f df (Fried 1965; Noll 1976): checks
    C_D against C_Φ by quadrature to 1e-7 (quadrature tolerance 1e-10)."""
    r0 = 0.1
    for r in (0.01, 0.37, 2.0):
        d = _hankel_d(r, lambda f: spectra.phase_psd(f, r0))
        assert d == pytest.approx(float(spectra.structure_function(r, r0)), rel=1e-7)


@pytest.mark.parametrize("L0", [1.0, 100.0, 1e4])
def test_von_karman_closed_form_matches_hankel_quadrature(L0):
    """Closed-form von Kármán D with K_{5/6} (Schmidt 2010 ch. 9; Conan et al. 2000)
    vs quadrature of the spectrum, r from 1e-3 L0 to 10 L0."""
    r0 = 0.1
    for r in L0 * np.array([1e-3, 0.1, 1.0, 10.0]):
        d = _hankel_d(r, lambda f: spectra.phase_psd(f, r0, L0))
        assert float(spectra.structure_function(r, r0, L0)) == pytest.approx(d, rel=1e-7)


def test_von_karman_variance_is_psd_integral_and_d_saturates_at_twice_it():
    """B(0) = 2π ∫Φ f df = C_Φ (3/5) 2π (L0/r0)^(5/3) analytically, and D(∞) = 2 B(0)."""
    r0, L0 = 0.1, 30.0
    analytic = spectra.PSD_COEFFICIENT * 0.6 * 2 * math.pi * (L0 / r0) ** (5 / 3)
    assert spectra.phase_variance(r0, L0) == pytest.approx(analytic, rel=1e-13)
    assert float(spectra.covariance(0.0, r0, L0)) == pytest.approx(analytic, rel=1e-13)
    assert float(spectra.structure_function(1e3 * L0, r0, L0)) == pytest.approx(2 * analytic, rel=1e-9)


@pytest.mark.parametrize("s", [1e-12, 1e-9, 1e-6])
def test_von_karman_small_separation_expansion(s):
    """D_vK/D_K = 1 − c s^(1/3) + O(s²) with s = r/L0, c = 2^(−1/3) Γ(11/6)/Γ(7/6) (2π)^(1/3)
    = 1.48501 (next term of the ascending series of K_{5/6}, Abramowitz & Stegun
    9.6.2/9.6.10; Sasiela 1994's 1.485). The remainder is < 1e-10 here. Also catches the
    cancellation in 2[B(0) − B(r)] (which gives a ratio of 2e3 at s = 1e-12)."""
    c = 2 ** (-1 / 3) * math.gamma(11 / 6) / math.gamma(7 / 6) * (2 * math.pi) ** (1 / 3)
    ratio = float(spectra.structure_function(s, 0.1, 1.0) / spectra.structure_function(s, 0.1))
    assert ratio == pytest.approx(1 - c * s ** (1 / 3), abs=1e-8)


def test_inner_scale_quadrature_reduces_to_closed_form_when_l0_is_tiny():
    """The modified-von-Kármán path (quadrature) with l0 = 1e-9 m equals the closed form
    (the exp(−(f/fm)²) factor changes D by < 1e-8 relative for r >= 1 cm)."""
    r = np.array([0.01, 0.5, 30.0])
    assert np.allclose(spectra.structure_function(r, 0.1, 10.0, 1e-9),
                       spectra.structure_function(r, 0.1, 10.0), rtol=1e-7)


def test_inner_scale_lowers_small_scale_structure_function():
    """With l0 = 1 cm, D at r = 1 mm is reduced well below Kolmogorov (quadratic regime,
    Andrews & Phillips 2005 §3.3), and unchanged at r ≫ l0 (to 0.1 %)."""
    assert float(spectra.structure_function(1e-3, 0.1, 10.0, 0.01)) < 0.5 * float(
        spectra.structure_function(1e-3, 0.1, 10.0))
    assert float(spectra.structure_function(2.0, 0.1, 10.0, 0.01)) == pytest.approx(
        float(spectra.structure_function(2.0, 0.1, 10.0)), rel=1e-3)


def test_quantities_are_converted_by_their_own_methods():
    import astropy.units as u
    a = spectra.phase_psd(2.0, 10 * u.cm, 100 * u.m)
    assert float(a) == pytest.approx(float(spectra.phase_psd(2.0, 0.1, 100.0)), rel=1e-14)


@pytest.mark.parametrize("kwargs, word", [
    (dict(r0=0.0), "r0"), (dict(r0=-1.0), "r0"), (dict(r0=0.1, L0=1.0, l0=2.0), "l0"),
    (dict(r0=0.1, L0=-5.0), "L0"), (dict(r0="10 cm"), "r0"),
])
def test_bad_scales_raise_value_error_naming_the_parameter(kwargs, word):
    with pytest.raises(ValueError, match=word):
        spectra.phase_psd(1.0, **kwargs)
