"""Tests for waveoptics.closed_form (seed eqs. 1-6, Parkin 2018, arXiv:1805.01306)."""

from decimal import Decimal, getcontext

import astropy.units as u
import numpy as np
import pytest

from waveoptics import ParameterError
from waveoptics.closed_form import (
    PARKIN_ALPHA_SWITCH,
    parkin_alpha,
    parkin_branch,
    parkin_efficiency,
    parkin_efficiency_corrected,
    parkin_efficiency_from_alpha,
    parkin_eta1,
    parkin_eta2,
    parkin_tau,
)


def _eta1_printed_decimal(alpha: float, digits: int = 80) -> float:
    """Seed eq. (4) exactly as printed, evaluated with `digits` significant decimal digits.

    This is an independent reference: it uses b = e^{alpha^2} (no division by b, no
    series) so its only error is the decimal rounding, ~10^-(digits - 2 log10 b).
    """
    getcontext().prec = digits
    a = Decimal(repr(alpha))
    b = (a * a).exp()
    a4 = a**4
    rad = a4 * a4 - 4 * a4 * b + 4 * b * b - 8 * b + 4
    return float((a4 + rad.sqrt()) ** 2 / (4 * b * b))


@pytest.mark.parametrize("alpha", [1e-3, 0.01, 0.1, 0.3, 0.7, 0.99, 1.0, 1.01, 1.2, 2.0, 3.5, 6.0])
def test_eta1_matches_high_precision_printed_formula(alpha):
    """Stable eta1 equals the printed eq. (4) evaluated at 80 digits (seed eq. 4).

    Tolerance 1e-14 relative: the stable form has a few ulp of rounding; the direct
    double-precision evaluation would lose ~alpha^-4 ulp to cancellation (1e-4 at
    alpha = 1e-3, where it returns garbage).
    """
    ref = _eta1_printed_decimal(alpha)
    assert parkin_eta1(alpha) == pytest.approx(ref, rel=1e-14)


def test_eta1_does_not_overflow_at_large_alpha():
    """At alpha = 30 (b = e^900 overflows a double) eta1 -> 1 (seed eq. 4, b -> inf)."""
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        vals = parkin_eta1(np.array([5.0, 30.0, 1e3]))
    assert np.all(np.isfinite(vals))
    ref = _eta1_printed_decimal(5.0, digits=60)
    assert vals[0] == pytest.approx(ref, rel=1e-14)
    assert vals[2] == 1.0


def test_eta1_small_alpha_limit_is_derived_series():
    """Radicand -> alpha^8/3, so eta1 -> alpha^8 (1/2 + 1/sqrt 3)^2 (Taylor of eq. 4).

    Next term is O(alpha^2) relative, so 1e-5 relative at alpha = 1e-3.
    """
    alpha = 1e-3
    assert parkin_eta1(alpha) == pytest.approx(alpha**8 * (0.5 + 3**-0.5) ** 2, rel=1e-5)


def test_eta2_matches_printed_polynomial_exactly():
    """eq. (5) at alpha = 1 is (1/2 - 1/32 + 7/4608)^2 = (2167/4608)^2 (exact rational)."""
    assert parkin_eta2(1.0) == pytest.approx((2167 / 4608) ** 2, rel=1e-15)


def test_branches_are_continuous_at_switch():
    """eta1 and eta2 cross at the printed switch alpha = 1.21748051194181 (seed eq. 6).

    The 14-digit switch value leaves |d eta/d alpha| * 1e-14 ~ 1e-14 mismatch; we allow
    1e-12 absolute. Either side of the switch the branch selection must follow eq. (6).
    """
    a = PARKIN_ALPHA_SWITCH
    assert abs(parkin_eta1(a) - parkin_eta2(a)) < 1e-12
    lo, hi = np.nextafter(a, 0), np.nextafter(a, 2)
    assert parkin_efficiency_from_alpha(a) == parkin_eta2(a)
    assert parkin_efficiency_from_alpha(hi) == parkin_eta1(hi)
    assert abs(parkin_efficiency_from_alpha(hi) - parkin_efficiency_from_alpha(lo)) < 1e-12


def test_tau_alpha_and_branch_follow_eqs_1_2():
    """tau = 8 lambda z/(D_s D_b), alpha = sqrt(2 pi/tau) (seed eqs. 1-2), Quantities accepted."""
    tau = parkin_tau(4e9 * u.m, 1060 * u.nm, 2.0, 4 * u.km)
    assert tau == pytest.approx(8 * 1060e-9 * 4e9 / (2 * 4000), rel=1e-15)
    alpha = parkin_alpha(4e9, 1060e-9, 2.0, 4000.0)
    assert alpha == pytest.approx(np.sqrt(2 * np.pi / tau), rel=1e-15)
    assert parkin_branch(1e9, 1060e-9, 2.0, 4000.0) == "eta1"
    assert parkin_branch(4e10, 1060e-9, 2.0, 4000.0) == "eta2"


def test_efficiency_is_vectorised_and_monotone_in_distance():
    """eta_b(z) is a smooth decreasing function of z on both branches (seed eqs. 1-6)."""
    z = np.geomspace(1e8, 1e11, 400)
    eta = parkin_efficiency(z, 1060e-9, 2.0, 4000.0)
    assert eta.shape == z.shape
    assert np.all(np.diff(eta) <= 4e-16)  # rounding noise of a few ulp near eta = 1
    assert np.all(np.diff(eta[eta < 0.999]) < 0)
    assert np.all((eta > 0) & (eta <= 1))


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, "3 kg"])
def test_bad_inputs_raise_parameter_error(bad):
    """Non-physical sizes raise a ParameterError naming the parameter."""
    with pytest.raises(ParameterError, match="sail_diameter"):
        parkin_efficiency(4e9, 1060e-9, bad, 4000.0)


def test_eta2_is_taylor_series_of_slepian_eigenvalue_in_alpha_squared():
    """sqrt(lambda_0(c)) = c/2 - c^3/32 + 7c^5/4608 + O(c^7) (Slepian 1964, N = 0)
    evaluated at c = alpha^2: eta2(alpha) = lambda_0(alpha^2) to O(alpha^14) relative
    O(alpha^12); at alpha = 0.5 that is ~1e-6 relative (we allow 1e-5)."""
    from waveoptics.prolate import prolate_concentration
    alpha = 0.5
    assert parkin_eta2(alpha) == pytest.approx(prolate_concentration(alpha**2).eigenvalue, rel=1e-5)


def test_printed_form_is_a_quarter_of_far_field_limit_and_corrected_form_is_not():
    """Far field of a focused uniform aperture: A_s A_b/(lambda z)^2 (Goodman §4.4).
    Printed eqs. 1-6 give 1/4 of it at small alpha; the corrected form (tau/2) gives it.
    At z = 1e13 m alpha^2 = 3e-4, relative corrections O(alpha^4) ~ 1e-7: rel 1e-5."""
    z, lam, ds, db = 1e13, 1060e-9, 2.0, 4000.0
    far = (np.pi * ds**2 / 4) * (np.pi * db**2 / 4) / (lam * z) ** 2
    assert parkin_efficiency(z, lam, ds, db) == pytest.approx(far / 4, rel=1e-5)
    assert parkin_efficiency_corrected(z, lam, ds, db) == pytest.approx(far, rel=1e-5)
