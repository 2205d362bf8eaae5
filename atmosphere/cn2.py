"""Refractive-index structure-constant profiles Cn²(h) and the integral turbulence
parameters of a slant path: Fried parameter r0, isoplanatic angle θ0, Greenwood
frequency, coherence time τ0 and the Rytov variance of the uplink.

A profile is a :class:`Profile` of thin layers (heights [m] above the site, integrated
strengths cn2_dh = ∫Cn² dh [m^(1/3)], wind speed [m/s] and direction [rad]). Continuous
models (Hufnagel–Valley) are turned into layers by Gauss–Legendre quadrature, so every
moment below is a sum over layers and is accurate to the quadrature (~1e-9 relative).

Coefficients are exact rather than the rounded textbook ones:

* ``PLANE_WAVE_COEFFICIENT`` = 8π² · 0.033005 · Γ(1/6)/(2^(5/3)·(5/6)·Γ(11/6))
  = 2.91438... so that D_φ(r) = 2.914 k² r^(5/3) sec ζ ∫Cn² dh (Fried 1966);
  with C_D = 6.88388: r0 = (0.42337 k² sec ζ ∫Cn² dh)^(−3/5).
* θ0 = (2.91438 k² sec^(8/3) ζ ∫Cn² h^(5/3) dh)^(−3/5)  (Fried 1982): the angle at
  which the anisoplanatic structure function is 1 rad².
* τ0 = (2.91438 k² sec ζ ∫Cn² v^(5/3) dh)^(−3/5) = 0.31427 r0 / v_5/3 (Roddier 1981;
  frozen flow, D(v τ0) = 1 rad²).
* f_G = (0.1022 k² sec ζ ∫Cn² v^(5/3) dh)^(3/5) = 2.31 λ^(−6/5) (...)^(3/5)
  (Greenwood 1977; Tyler 1994; Hardy 1998 ch. 9); f_G τ0 = 0.134.

References
----------
Fried, D. L., JOSA 56, 1372 (1966); Fried, D. L., JOSA 72, 52 (1982) — θ0.
Roddier, F., Progress in Optics XIX (1981) — τ0 = 0.314 r0 / v.
Greenwood, D. P., JOSA 67, 390 (1977); Tyler, G. A., JOSA A 11, 358 (1994).
Valley, G. C., Appl. Opt. 19, 574 (1980) — Hufnagel–Valley profile, HV5/7.
Bufton, J. L., Appl. Opt. 12, 1785 (1973) — wind profile.
Andrews, L. C. & Phillips, R. L., *Laser Beam Propagation through Random Media*,
2nd ed. (SPIE 2005), ch. 12 — Rytov variance and Gaussian-beam scintillation on
uplinks (μ3u integral, beam parameters Θ, Λ).
Hardy, J. W., *Adaptive Optics for Astronomical Telescopes* (OUP 1998), ch. 3, 9.
"""

from dataclasses import dataclass
import math

import numpy as np
from scipy import special

from ._units import angle, nonnegative, positive

__all__ = [
    "PLANE_WAVE_COEFFICIENT",
    "R0_COEFFICIENT",
    "GREENWOOD_COEFFICIENT",
    "Profile",
    "hufnagel_valley",
    "bufton_wind",
    "hv57",
    "layered",
    "r0_from_cn2",
    "cn2_from_r0",
    "fried_parameter",
    "isoplanatic_angle",
    "coherence_time",
    "greenwood_frequency",
    "rytov_variance",
    "rytov_variance_gaussian_uplink",
    "equivalent_layers",
    "summary",
]

_CN = special.gamma(8.0 / 3.0) * math.sin(math.pi / 3.0) / (4.0 * math.pi**2)  # 0.033005
_HANKEL = special.gamma(1.0 / 6.0) / (2.0 ** (8.0 / 3.0) * (5.0 / 6.0) * special.gamma(11.0 / 6.0))

#: 2.91438...: D_φ(r) = PLANE_WAVE_COEFFICIENT k² r^(5/3) ∫Cn² dz for a plane wave.
PLANE_WAVE_COEFFICIENT = 8.0 * math.pi**2 * _CN * _HANKEL

#: 0.42337...: r0 = (R0_COEFFICIENT k² sec ζ ∫Cn² dh)^(−3/5).
R0_COEFFICIENT = PLANE_WAVE_COEFFICIENT / (2.0 * (24.0 / 5.0 * special.gamma(1.2)) ** (5.0 / 6.0))

#: 0.1022: Greenwood frequency coefficient (Greenwood 1977; Tyler 1994).
GREENWOOD_COEFFICIENT = 0.1022


@dataclass(frozen=True)
class Profile:
    """A turbulence profile as thin layers.

    Attributes
    ----------
    heights : ndarray
        Layer heights above the site [m] (vertical, not along the slant path).
    cn2_dh : ndarray
        Integrated layer strength ∫Cn² dh [m^(1/3)].
    wind_speed : ndarray
        Layer wind speed [m/s].
    wind_direction : ndarray
        Direction the wind blows towards, from the screen x axis [rad].
    name : str
        Label.
    """

    heights: np.ndarray
    cn2_dh: np.ndarray
    wind_speed: np.ndarray
    wind_direction: np.ndarray
    name: str = "layered"

    def __post_init__(self):
        arrays = [np.array(getattr(self, k), dtype=float, ndmin=1)
                  for k in ("heights", "cn2_dh", "wind_speed", "wind_direction")]
        arrays[3] = np.broadcast_to(arrays[3], arrays[0].shape).copy()
        for key, arr in zip(("heights", "cn2_dh", "wind_speed", "wind_direction"), arrays):
            if arr.shape != arrays[0].shape or not np.all(np.isfinite(arr)):
                raise ValueError(f"Profile.{key} must be finite with one value per layer "
                                 f"({arrays[0].size} layers), got shape {arr.shape}")
            arr.setflags(write=False)
            object.__setattr__(self, key, arr)
        for key in ("heights", "cn2_dh", "wind_speed"):
            if np.any(getattr(self, key) < 0):
                raise ValueError(f"Profile.{key} must be >= 0 in every layer")
        if not np.sum(self.cn2_dh) > 0:
            raise ValueError("Profile.cn2_dh must have a positive sum (some turbulence)")

    def moment(self, p: float, weight=None) -> float:
        """∫Cn² h^p dh [m^(1/3 + p)] (times ``weight`` per layer if given)."""
        w = 1.0 if weight is None else weight
        with np.errstate(divide="ignore"):
            hp = np.where(self.heights > 0, self.heights, 0.0) ** p if p else 1.0
        return float(np.sum(self.cn2_dh * hp * w))

    def as_table(self) -> list:
        """List of per-layer dicts (height_m, cn2_dh_m13, wind_speed_mps, wind_direction_rad)."""
        return [{"height_m": float(h), "cn2_dh_m13": float(c), "wind_speed_mps": float(v),
                 "wind_direction_rad": float(d)}
                for h, c, v, d in zip(self.heights, self.cn2_dh, self.wind_speed, self.wind_direction)]


def hufnagel_valley(h, A=1.7e-14, v_rms=21.0, high=2.7e-16):
    """Hufnagel–Valley Cn²(h) [m^(−2/3)].

        Cn² = 0.00594 (v/27)² (1e-5 h)^10 e^(−h/1000) + high·e^(−h/1500) + A e^(−h/100)

    Defaults (A = 1.7e-14 m^(−2/3), v = 21 m/s) are HV5/7: r0 ≈ 5 cm and
    θ0 ≈ 7 µrad at 0.5 µm, zenith.

    Parameters
    ----------
    h : array_like
        Height above the site [m].
    A : float
        Ground-layer strength [m^(−2/3)].
    v_rms : float
        RMS high-altitude wind speed [m/s] (pseudo-wind of the tropopause term).
    high : float
        Strength of the 1.5 km-scale-height term [m^(−2/3)].

    References
    ----------
    Valley (1980); Andrews & Phillips (2005) ch. 12; Hardy (1998) ch. 3.
    """
    h = np.asarray(h, dtype=float)
    return (0.00594 * (v_rms / 27.0) ** 2 * (1e-5 * h) ** 10 * np.exp(-h / 1000.0)
            + high * np.exp(-h / 1500.0) + A * np.exp(-h / 100.0))


def bufton_wind(h, v_ground=5.0, v_tropo=30.0, h_tropo=9400.0, l_tropo=4800.0):
    """Bufton wind-speed profile v(h) = v_g + v_T exp(−((h − H_T)/L_T)²) [m/s].

    References
    ----------
    Bufton (1973); Andrews & Phillips (2005) ch. 12 (without the slew term).
    """
    h = np.asarray(h, dtype=float)
    return v_ground + v_tropo * np.exp(-(((h - h_tropo) / l_tropo) ** 2))


def _quadrature_heights(h_max: float, panels: int, order: int = 8) -> tuple:
    """Gauss–Legendre nodes and weights on [0, h_max], panels refined near the ground."""
    edges = np.concatenate([[0.0], np.geomspace(5.0, h_max, panels)])
    x, w = np.polynomial.legendre.leggauss(order)
    half = 0.5 * np.diff(edges)[:, None]
    nodes = (0.5 * (edges[1:] + edges[:-1])[:, None] + half * x).ravel()
    return nodes, (half * w).ravel()


def hv57(A=1.7e-14, v_rms=21.0, high=2.7e-16, v_ground=5.0, wind_direction=0.0,
         h_max=40e3, panels=48) -> Profile:
    """Hufnagel–Valley profile (HV5/7 by default) with a Bufton wind, as quadrature layers.

    The layers are Gauss–Legendre nodes (8 per panel, ``panels`` geometric panels
    from 5 m to ``h_max``), so ∑ cn2_dh f(h) is the quadrature of ∫ Cn²(h) f(h) dh.
    Above 40 km the model's Cn² is below 1e-27 m^(−2/3) and is dropped.

    References
    ----------
    Valley (1980); Bufton (1973).
    """
    h, w = _quadrature_heights(h_max, panels)
    cn2 = hufnagel_valley(h, A=A, v_rms=v_rms, high=high)
    name = "HV5/7" if (A, v_rms, high) == (1.7e-14, 21.0, 2.7e-16) else "Hufnagel-Valley"
    return Profile(h, cn2 * w, bufton_wind(h, v_ground=v_ground), wind_direction, name=name)


def layered(heights, cn2_dh, wind_speed, wind_direction=0.0, name="layered") -> Profile:
    """A user-given profile: heights [m], ∫Cn² dh per layer [m^(1/3)], wind [m/s], direction [rad]."""
    to = lambda v, unit, key: np.array([positive(x, unit, key) if key == "cn2_dh" else
                                        nonnegative(x, unit, key) for x in np.ravel(v)])
    dirs = np.array([angle(x, "wind_direction") for x in np.ravel(wind_direction)])
    return Profile(to(heights, "m", "heights"), to(cn2_dh, "m(1/3)", "cn2_dh"),
                   to(wind_speed, "m/s", "wind_speed"), dirs, name=name)


def _path(wavelength, zenith) -> tuple:
    """(k [rad/m], sec ζ) with validation: wavelength > 0, 0 <= zenith < 90°."""
    wavelength = positive(wavelength, "m", "wavelength")
    z = angle(zenith, "zenith")
    if not 0.0 <= z < math.pi / 2:
        raise ValueError(f"zenith must be in [0, 90) deg, got {math.degrees(z):.6g} deg "
                         "(the slant path through the atmosphere is infinite at 90 deg)")
    return 2.0 * math.pi / wavelength, 1.0 / math.cos(z)


def r0_from_cn2(cn2_integral, wavelength, zenith=0.0) -> float:
    """Fried parameter r0 = (0.42337 k² sec ζ ∫Cn² dh)^(−3/5) [m].

    Parameters
    ----------
    cn2_integral : float
        ∫Cn² dh along the vertical [m^(1/3)].
    wavelength : float or Quantity
        Wavelength [m].
    zenith : float or Quantity
        Zenith angle [rad] (a Quantity in any angle unit).

    References
    ----------
    Fried (1966); Hardy (1998) ch. 3.
    """
    k, sec = _path(wavelength, zenith)
    return (R0_COEFFICIENT * k**2 * sec * positive(cn2_integral, "m(1/3)", "cn2_integral")) ** -0.6


def cn2_from_r0(r0, wavelength, zenith=0.0) -> float:
    """∫Cn² dh [m^(1/3)] giving Fried parameter ``r0`` [m]; inverse of :func:`r0_from_cn2`."""
    k, sec = _path(wavelength, zenith)
    return positive(r0, "m", "r0") ** (-5.0 / 3.0) / (R0_COEFFICIENT * k**2 * sec)


def fried_parameter(profile: Profile, wavelength, zenith=0.0) -> float:
    """r0 of ``profile`` [m] at ``wavelength`` and ``zenith`` (see :func:`r0_from_cn2`)."""
    return r0_from_cn2(profile.moment(0), wavelength, zenith)


def isoplanatic_angle(profile: Profile, wavelength, zenith=0.0) -> float:
    """Isoplanatic angle θ0 = (2.91438 k² sec^(8/3) ζ ∫Cn² h^(5/3) dh)^(−3/5) [rad].

    References
    ----------
    Fried (1982); Hardy (1998) ch. 3.
    """
    k, sec = _path(wavelength, zenith)
    return (PLANE_WAVE_COEFFICIENT * k**2 * sec ** (8.0 / 3.0) * profile.moment(5.0 / 3.0)) ** -0.6


def _wind_moment(profile: Profile) -> float:
    return profile.moment(0, weight=profile.wind_speed ** (5.0 / 3.0))


def coherence_time(profile: Profile, wavelength, zenith=0.0) -> float:
    """Coherence time τ0 = (2.91438 k² sec ζ ∫Cn² v^(5/3) dh)^(−3/5) = 0.314 r0/v̄ [s].

    References
    ----------
    Roddier (1981); Hardy (1998) ch. 9.
    """
    k, sec = _path(wavelength, zenith)
    return (PLANE_WAVE_COEFFICIENT * k**2 * sec * _wind_moment(profile)) ** -0.6


def greenwood_frequency(profile: Profile, wavelength, zenith=0.0) -> float:
    """Greenwood frequency f_G = (0.1022 k² sec ζ ∫Cn² v^(5/3) dh)^(3/5) [Hz].

    References
    ----------
    Greenwood (1977); Tyler (1994); Hardy (1998) ch. 9.
    """
    k, sec = _path(wavelength, zenith)
    return (GREENWOOD_COEFFICIENT * k**2 * sec * _wind_moment(profile)) ** 0.6


def rytov_variance(profile: Profile, wavelength, zenith=0.0) -> float:
    """Rytov variance of a point source on the ground seen from far above the atmosphere.

        σ_R² = 2.25 k^(7/6) sec^(11/6) ζ ∫ Cn²(h) h^(5/6) dh

    This is the spherical-wave Rytov variance of the uplink in the limit of a
    target range much larger than the turbulence height (the spherical weighting
    ξ^(5/6)(1 − ξ)^(5/6) → ξ^(5/6)); it is the same number as the plane-wave
    downlink Rytov variance, and is the strength parameter Andrews & Phillips use
    for slant paths. For a Gaussian beam see :func:`rytov_variance_gaussian_uplink`.

    References
    ----------
    Andrews & Phillips (2005), ch. 12 (slant-path Rytov variance).
    """
    k, sec = _path(wavelength, zenith)
    return 2.25 * k ** (7.0 / 6.0) * sec ** (11.0 / 6.0) * profile.moment(5.0 / 6.0)


def rytov_variance_gaussian_uplink(profile: Profile, wavelength, zenith=0.0, *, w0,
                                   target_range, focus=math.inf) -> float:
    """On-axis scintillation index (weak fluctuations) of an uplink Gaussian beam.

        σ_I²(0) = 8.70 k^(7/6) (H − h0)^(5/6) sec^(11/6) ζ
                  Re ∫ Cn²(h) {ξ^(5/6) [Λξ + i(1 − Θ̄ξ)]^(5/6) − Λ^(5/6) ξ^(5/3)} dh,

    ξ = 1 − h/H (H = target range · cos ζ), receiver beam parameters
    Θ = Θ0/(Θ0² + Λ0²), Λ = Λ0/(Θ0² + Λ0²), Θ̄ = 1 − Θ, with Θ0 = 1 − L/F,
    Λ0 = 2L/(k W0²). Limits: Λ0 → 0 gives the plane-wave, Λ0 → ∞ the
    spherical-wave Rytov variance (both tested).

    Parameters
    ----------
    w0 : float or Quantity
        1/e² intensity radius of the transmitted beam [m].
    target_range : float or Quantity
        Slant range to the receiver [m] (above the turbulence).
    focus : float or Quantity
        Radius of curvature of the transmitted phase front [m] (inf: collimated).

    References
    ----------
    Andrews & Phillips (2005), ch. 12, uplink weak-fluctuation scintillation (μ3u).
    """
    k, sec = _path(wavelength, zenith)
    L = positive(target_range, "m", "target_range")
    w0 = positive(w0, "m", "w0")
    inv_focus = 0.0 if focus is None or focus == math.inf else 1.0 / positive(focus, "m", "focus")
    theta0, lambda0 = 1.0 - L * inv_focus, 2.0 * L / (k * w0**2)
    d = theta0**2 + lambda0**2
    theta, lam = theta0 / d, lambda0 / d
    H = L / sec
    xi = np.clip(1.0 - profile.heights / H, 0.0, 1.0)
    core = xi ** (5 / 6) * (lam * xi + 1j * (1.0 - (1.0 - theta) * xi)) ** (5 / 6) - lam ** (5 / 6) * xi ** (5 / 3)
    mu = float(np.sum(profile.cn2_dh * core.real))
    return 8.70 * k ** (7 / 6) * H ** (5 / 6) * sec ** (11 / 6) * mu


def equivalent_layers(profile: Profile, n: int, edges=None, split="cn2") -> Profile:
    """Reduce ``profile`` to ``n`` layers preserving r0, θ0, τ0 and f_G exactly.

    The layers are split into ``n`` height bins holding equal shares of ∫Cn² dh
    (``split="cn2"``), or bins of equal log-height between the lowest non-zero and the
    highest layer (``split="height"``), or at the given ``edges`` [m]. Empty bins are
    dropped. Bin j becomes one layer with
    cn2_dh_j = ∑ cn2_dh (so ∫Cn² and r0 are kept),
    h_j = (∑ cn2_dh h^(5/3) / cn2_dh_j)^(3/5) (so ∫Cn² h^(5/3) and θ0 are kept),
    v_j = (∑ cn2_dh v^(5/3) / cn2_dh_j)^(3/5) (so ∫Cn² v^(5/3), τ0 and f_G are kept),
    direction = Cn²-weighted circular mean. Other moments (the 5/6 moment of the
    Rytov variance) are approximated, not kept.

    References
    ----------
    Fried (1982) (moments); Saxenhuber, D. et al., Appl. Opt. 56, 2621 (2017)
    (comparison of layer-compression methods: "equivalent layers").
    """
    if int(n) != n or n < 1:
        raise ValueError(f"n (number of equivalent layers) must be a positive integer, got {n!r}")
    order = np.argsort(profile.heights)
    h, c = profile.heights[order], profile.cn2_dh[order]
    v, d = profile.wind_speed[order], profile.wind_direction[order]
    if split not in ("cn2", "height"):
        raise ValueError(f"split must be 'cn2' or 'height', got {split!r}")
    if edges is None and split == "height":
        lo = max(np.min(h[h > 0]) if np.any(h > 0) else 1.0, 1.0)
        edges = np.geomspace(lo, max(np.max(h), lo * 1.0001), int(n) + 1)[1:-1]
    if edges is None:
        share = np.cumsum(c) / np.sum(c) - 0.5 * c / np.sum(c)
        bins = np.minimum((share * n).astype(int), int(n) - 1)
    else:
        bins = np.searchsorted(np.sort(np.asarray(edges, dtype=float)), h, side="right")
    groups = [bins == b for b in np.unique(bins)]
    sums = lambda w: np.array([np.sum(c[g] * w[g]) for g in groups])
    cj = sums(np.ones_like(c))
    direction = np.angle(sums(np.exp(1j * d)) + 0j)
    return Profile((sums(h ** (5 / 3)) / cj) ** 0.6, cj,
                   (sums(v ** (5 / 3)) / cj) ** 0.6, direction,
                   name=f"{profile.name} ({len(groups)} equivalent layers)")


def summary(profile: Profile, wavelength, zenith=0.0) -> dict:
    """All integral parameters of ``profile`` at ``wavelength`` and ``zenith`` (SI floats)."""
    return {
        "r0_m": float(fried_parameter(profile, wavelength, zenith)),
        "theta0_rad": float(isoplanatic_angle(profile, wavelength, zenith)),
        "tau0_s": float(coherence_time(profile, wavelength, zenith)),
        "greenwood_hz": greenwood_frequency(profile, wavelength, zenith),
        "rytov_variance": float(rytov_variance(profile, wavelength, zenith)),
        "cn2_integral_m13": profile.moment(0),
    }
