"""Cn² profiles and integral turbulence parameters vs the formulas by independent
quadrature and vs the published HV5/7 values."""

import math

import numpy as np
import pytest
from scipy import integrate

from atmosphere import cn2


def _quad(fun):
    """∫₀^∞ fun(h) dh by scipy.quad on pieces (independent of the module's Gauss–Legendre)."""
    pieces = [(0, 100), (100, 1000), (1000, 5000), (5000, 20000), (20000, 40000), (40000, np.inf)]
    return sum(integrate.quad(fun, a, b, limit=400, epsrel=1e-12)[0] for a, b in pieces)


def _hv(h):
    # Hufnagel–Valley 5/7 written out from Valley (1980) / Andrews & Phillips ch. 12
    return (0.00594 * (21 / 27) ** 2 * (1e-5 * h) ** 10 * math.exp(-h / 1000)
            + 2.7e-16 * math.exp(-h / 1500) + 1.7e-14 * math.exp(-h / 100))


def _bufton(h):
    return 5 + 30 * math.exp(-(((h - 9400) / 4800) ** 2))


def test_exact_coefficients_round_to_textbook_values():
    """2.914 (Fried 1966), 0.423 (r0), 0.314 (θ0, τ0: (1/6.88)^(3/5)), f_G τ0 = 0.134."""
    assert round(cn2.PLANE_WAVE_COEFFICIENT, 3) == 2.914
    assert round(cn2.R0_COEFFICIENT, 3) == 0.423
    assert round((cn2.R0_COEFFICIENT / cn2.PLANE_WAVE_COEFFICIENT) ** 0.6, 3) == 0.314
    assert round((cn2.GREENWOOD_COEFFICIENT / cn2.PLANE_WAVE_COEFFICIENT) ** 0.6, 3) == 0.134


@pytest.mark.parametrize("wavelength, zenith", [(0.5e-6, 0.0), (1.064e-6, math.radians(30))])
def test_hv57_parameters_match_independent_quadrature(wavelength, zenith):
    """r0, θ0, τ0, f_G and σ_R² of HV5/7 + Bufton wind vs the same formulas (Fried 1966,
    1982; Roddier 1981; Greenwood 1977; Andrews & Phillips 2005 ch. 12) integrated by
    scipy.quad; the module's 8-point Gauss–Legendre panels agree to < 1e-7."""
    p = cn2.hv57()
    k, sec = 2 * math.pi / wavelength, 1 / math.cos(zenith)
    i0 = _quad(_hv)
    i53 = _quad(lambda h: _hv(h) * h ** (5 / 3))
    iv = _quad(lambda h: _hv(h) * _bufton(h) ** (5 / 3))
    i56 = _quad(lambda h: _hv(h) * h ** (5 / 6))
    c = cn2.PLANE_WAVE_COEFFICIENT
    ref = {
        "r0_m": (cn2.R0_COEFFICIENT * k**2 * sec * i0) ** -0.6,
        "theta0_rad": (c * k**2 * sec ** (8 / 3) * i53) ** -0.6,
        "tau0_s": (c * k**2 * sec * iv) ** -0.6,
        "greenwood_hz": (0.1022 * k**2 * sec * iv) ** 0.6,
        "rytov_variance": 2.25 * k ** (7 / 6) * sec ** (11 / 6) * i56,
    }
    got = cn2.summary(p, wavelength, zenith)
    for key, value in ref.items():
        assert got[key] == pytest.approx(value, rel=1e-7), key


def test_hv57_reproduces_its_defining_values():
    """HV5/7 is named for r0 = 5 cm and θ0 = 7 µrad at 0.5 µm, zenith (Valley 1980;
    Hardy 1998 §3.3). The names carry one significant figure, so agreement within half
    a unit of it (±0.5 cm, ±0.5 µrad) is what the definition implies."""
    p = cn2.hv57()
    assert abs(cn2.fried_parameter(p, 500e-9) - 0.05) < 0.005
    assert abs(cn2.isoplanatic_angle(p, 500e-9) - 7e-6) < 0.5e-6


def test_r0_scales_as_wavelength_6_5_and_cos_zenith_3_5():
    """r0 ∝ λ^(6/5) (cos ζ)^(3/5) (Fried 1966), θ0 ∝ λ^(6/5) (cos ζ)^(8/5) (Fried 1982)."""
    p = cn2.hv57()
    r = cn2.fried_parameter(p, 1064e-9, math.radians(30)) / cn2.fried_parameter(p, 500e-9)
    assert r == pytest.approx((1064 / 500) ** 1.2 * math.cos(math.radians(30)) ** 0.6, rel=1e-12)
    t = cn2.isoplanatic_angle(p, 1064e-9, math.radians(30)) / cn2.isoplanatic_angle(p, 500e-9)
    assert t == pytest.approx((1064 / 500) ** 1.2 * math.cos(math.radians(30)) ** 1.6, rel=1e-12)


def test_r0_from_cn2_round_trip_and_single_layer_by_hand():
    """cn2_from_r0 inverts r0_from_cn2; a single layer of 1e-12 m^(1/3) at 0.5 µm gives
    r0 = (0.42337 (2π/0.5e-6)² 1e-12)^(-3/5) written out."""
    assert cn2.r0_from_cn2(cn2.cn2_from_r0(0.1, 1e-6, 0.3), 1e-6, 0.3) == pytest.approx(0.1, rel=1e-13)
    layer = cn2.layered([1000.0], [1e-12], [10.0])
    hand = (0.4233632733833844 * (2 * math.pi / 0.5e-6) ** 2 * 1e-12) ** -0.6
    assert cn2.fried_parameter(layer, 0.5e-6) == pytest.approx(hand, rel=1e-12)
    # θ0 of one layer at height h: (6.88388)^(-3/5) r0 / h = 0.31427 r0 / h (Fried 1982)
    theta = cn2.isoplanatic_angle(layer, 0.5e-6)
    assert theta == pytest.approx(6.883877182293812 ** -0.6 * hand / 1000.0, rel=1e-12)


def test_equivalent_layers_preserve_r0_theta0_tau0_exactly():
    """The reduction keeps ∫Cn², ∫Cn² h^(5/3) and ∫Cn² v^(5/3) (by construction), so r0,
    θ0, τ0 and f_G are unchanged to rounding; the Rytov 5/6 moment is not kept (> 1 %)."""
    p = cn2.hv57()
    for n in (1, 3, 7):
        e = cn2.equivalent_layers(p, n)
        assert len(e.heights) == n
        a, b = cn2.summary(p, 1e-6, 0.2), cn2.summary(e, 1e-6, 0.2)
        for key in ("r0_m", "theta0_rad", "tau0_s", "greenwood_hz"):
            assert b[key] == pytest.approx(a[key], rel=1e-12), (n, key)
    e = cn2.equivalent_layers(p, 3)
    assert abs(cn2.rytov_variance(e, 1e-6) / cn2.rytov_variance(p, 1e-6) - 1) > 0.01


def test_gaussian_uplink_scintillation_has_plane_and_spherical_limits():
    """Andrews & Phillips (2005) ch. 12 uplink μ3u: a very wide collimated beam (Λ0 → 0)
    gives the plane-wave Rytov variance 2.25 k^(7/6) sec^(11/6) ∫Cn² (H − h)^(5/6) dh, a
    point source (Λ0 → ∞) the spherical one 2.25 k^(7/6) ∫Cn² h^(5/6)(1 − h/H)^(5/6) dh.
    8.70 cos(5π/12) = 2.2517 (vs 2.25): tolerance 0.2 %."""
    p = cn2.hv57()
    k, H = 2 * math.pi / 1e-6, 5e5
    plane = 2.25 * k ** (7 / 6) * np.sum(p.cn2_dh * (H - p.heights) ** (5 / 6))
    sph = 2.25 * k ** (7 / 6) * np.sum(p.cn2_dh * p.heights ** (5 / 6) * (1 - p.heights / H) ** (5 / 6))
    assert cn2.rytov_variance_gaussian_uplink(p, 1e-6, w0=1e3, target_range=H) == pytest.approx(plane, rel=2e-3)
    assert cn2.rytov_variance_gaussian_uplink(p, 1e-6, w0=1e-5, target_range=H) == pytest.approx(sph, rel=2e-3)
    # far target: the spherical value tends to rytov_variance (ground point source)
    assert cn2.rytov_variance_gaussian_uplink(p, 1e-6, w0=1e-6, target_range=1e9) == pytest.approx(
        cn2.rytov_variance(p, 1e-6), rel=3e-3)


def test_user_profile_accepts_quantities_and_validates():
    import astropy.units as u
    p = cn2.layered([0, 5] * u.km, [1e-12, 2e-13], [5, 20] * u.m / u.s, wind_direction=[0, 90] * u.deg)
    assert p.heights[1] == 5000.0 and p.wind_direction[1] == pytest.approx(math.pi / 2)
    with pytest.raises(ValueError, match="cn2_dh"):
        cn2.layered([0.0], [-1e-12], [5.0])
    with pytest.raises(ValueError, match="one value per layer"):
        cn2.Profile([0.0, 1.0], [1e-12], [1.0], 0.0)


@pytest.mark.parametrize("zenith", [math.radians(120), -0.1, math.pi / 2])
def test_zenith_at_or_beyond_90_degrees_is_refused(zenith):
    with pytest.raises(ValueError, match="zenith"):
        cn2.fried_parameter(cn2.hv57(), 1e-6, zenith)


def test_cli_profile_json_reports_the_library_numbers(capsys):
    """`lightsail atmosphere profile --json` prints r0, θ0, τ0, f_G, σ_R² and the layers."""
    import json

    from lightsail.cli import main
    assert main(["atmosphere", "profile", "--model", "hv57", "--wavelength", "1064nm", "--zenith", "30deg",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    ref = cn2.summary(cn2.hv57(), 1.064e-6, math.radians(30))
    for key in ("r0_m", "theta0_rad", "tau0_s", "greenwood_hz", "rytov_variance"):
        assert out[key] == pytest.approx(ref[key], rel=1e-12)
    assert len(out["layers"]) == 5 and "provenance" in out


@pytest.mark.parametrize("argv, word", [
    (["--zenith", "90deg"], "zenith"), (["--wavelength=-1um"], "wavelength"),
    (["--model", "layered"], "--layer"),
])
def test_cli_profile_bad_input_exits_2_with_one_line(argv, word, capsys):
    from lightsail.cli import main
    assert main(["atmosphere", "profile", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and word in err[0]


def test_equivalent_layers_by_height_spread_over_the_atmosphere_and_keep_moments():
    """split="height" (equal log-height bins) also keeps r0/θ0/τ0 exactly, and puts layers
    from near the ground to the tropopause (HV5/7: one above 5 km)."""
    p = cn2.hv57()
    e = cn2.equivalent_layers(p, 5, split="height")
    assert 3 <= len(e.heights) <= 5 and e.heights.max() > 5e3 and e.heights.min() < 100
    a, b = cn2.summary(p, 1e-6), cn2.summary(e, 1e-6)
    for key in ("r0_m", "theta0_rad", "tau0_s"):
        assert b[key] == pytest.approx(a[key], rel=1e-12)
