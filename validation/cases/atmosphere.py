"""Atmosphere: phase-screen structure functions vs von Kármán theory and each method's
exact expectation (error bars from the standard error over seeded screens), extruded
screens over many widths, exact frozen-flow shifts, and HV5/7 integral parameters vs
the formulas and their defining values."""

import math

import numpy as np
from scipy import integrate, special

from atmosphere import cn2, screens, spectra
from atmosphere.plotting import structure_function_figure
from validation.framework import CaseResult, Figure, check_bound, check_close, sweep

AREA = "Atmosphere"
TITLE = "Phase screens and turbulence profiles against theory"
__all__ = ["AREA", "TITLE", "run"]

DX, R0, Z = 0.01, 0.1, 4.0
VK = "von Kármán D(r) with K_{5/6} (Schmidt 2010 ch. 9; Conan et al. 2000)"
EXPECT = "exact mean of the method: 2 Σ W [1 − cos 2π f·r] over the frequencies it samples"
SE_WHY = "4 standard errors of the mean over the seeded screens (two-sided, false-alarm 6e-5)"


def _measure(method, L0, n, count, rng):
    model = screens.screen_model(n, DX, R0, L0=L0, method=method)
    lags = np.unique(np.r_[2, np.geomspace(2, n // 2, 12).astype(int), n // 4, n // 2])
    s = screens.screens_from_model(model, rng, count)
    d = 0.5 * (screens.structure_function_estimate(s, lags, -1) + screens.structure_function_estimate(s, lags, -2))
    mean, se = d.mean(0), d.std(0, ddof=1) / math.sqrt(count)
    return lags, mean, se, screens.expected_structure_function(model, lags * DX), \
        spectra.structure_function(lags * DX, R0, L0)


def _screens_section(result, out_dir, quick):
    n, count = (128, 200) if quick else (256, 1000)
    rows = []
    for i, L0 in enumerate((100.0, 1e4)):
        curves = {}
        for j, method in enumerate(screens.METHODS):
            rng = np.random.default_rng([5, i, j, int(quick)])
            lags, mean, se, expected, theory = _measure(method, L0, n, count, rng)
            curves[method] = (mean, se, expected)
            pick = [int(np.flatnonzero(lags == k)[0]) for k in (2, n // 4, n // 2)]
            lag_px = [2, n // 4, n // 2]
            rows.append([method, f"{L0:g}"] + [f"{mean[k] / theory[k]:.3f} ± {se[k] / theory[k]:.3f} "
                                               f"(exp. {expected[k] / theory[k]:.3f})" for k in pick])
            result.checks += sweep(f"{method} screens, L0 = {L0:g} m, N = {n}: mean D vs its exact expectation",
                                   "lag [px]", [(px, check_close(
                                       f"{method} screens, L0 = {L0:g} m, N = {n}: mean D at {label} vs its "
                                       "expectation", mean[k], expected[k], Z * se[k], source=EXPECT, why=SE_WHY,
                                       unit="rad²")) for px, k, label in zip(lag_px, pick, ("2 px", "N/4", "N/2"))])
            if method == "sampled":
                exact_pts, measured_pts = [], []
                for px, k, label in zip(lag_px, pick, ("2 px", "N/4", "N/2")):
                    band = 0.03 if label == "2 px" else 1e-3
                    exact_pts.append((px, check_close(
                        f"sampled screens, L0 = {L0:g} m: expected D / theory at {label}",
                        expected[k] / theory[k], 1.0, band, source=VK,
                        why="exact expectation, no sampling error: the grid holds no frequency above Nyquist "
                            "1/(2 dx), which lowers D at 2 px by 1.9-2.0 % (tolerance 3 %); at N/4 and N/2 the "
                            "method samples the low frequencies exactly (measured < 2e-4, tolerance 1e-3)")))
                    measured_pts.append((px, check_close(
                        f"sampled screens, L0 = {L0:g} m: measured mean D / theory at {label}",
                        mean[k] / theory[k], 1.0, band + Z * se[k] / theory[k], source=VK,
                        why="the expectation's tolerance above plus " + SE_WHY)))
                result.checks += sweep(f"sampled screens, L0 = {L0:g} m: exact expected D / von Kármán", "lag [px]",
                                       exact_pts)
                result.checks += sweep(f"sampled screens, L0 = {L0:g} m: measured mean D / von Kármán", "lag [px]",
                                       measured_pts)
        path = out_dir / f"structure_function_L0_{L0:g}.png"
        fig = structure_function_figure(lags * DX, curves, theory,
                                        title=f"{count} screens, N = {n}, dx = 1 cm, r0 = 10 cm, L0 = {L0:g} m")
        fig.savefig(path, dpi=150)
        result.figures.append(Figure(str(path), (
            f"Mean structure function over {count} seeded screens per method (points ± standard error), "
            f"each method's exact expectation (dashed) and von Kármán theory (black), L0 = {L0:g} m. "
            "Look at the lower panel: FFT and Lane subharmonic screens fall away from 1 at large r, the "
            "sampled method's expectation stays on von Kármán to N/2 (2 % low at 2 px: no power above Nyquist).")))
    result.tables.append(("Mean D / theory ± SE (expected / theory) at 2 px, N/4, N/2",
                          ["method", "L0 [m]", "2 px", "N/4", "N/2"], rows))
    result.notes.append("For comparison, peer libraries measured at N = 256, 1000 screens: aotools subharmonic "
                        "D(N/2)/theory = 0.84 (L0 = 100 m) and 0.66 (L0 = 10 km), hcipy 0.49.")
    result.meta["screens"] = {"n": n, "count": count, "dx_m": DX, "r0_m": R0}


def _extrusion_section(result, quick):
    n, count = (16, 200) if quick else (16, 800)
    rows = []
    for L0 in (100.0, 1e4):
        rng = np.random.default_rng([9, int(L0), int(quick)])
        ext = screens.extruder(n, DX, R0, L0=L0)
        ribbon = screens.extrude(ext, screens.start_strip(ext, rng, count=count), rng, rows=12 * n,
                                 keep_all=True)[:, -10 * n:]
        lags = np.array([1, n, 2 * n, 4 * n, 8 * n])
        d = screens.structure_function_estimate(ribbon, lags, axis=-2)
        mean, se = d.mean(0), d.std(0, ddof=1) / math.sqrt(count)
        exact = screens.extruded_structure_function(ext, lags, rows=12 * n, keep=10 * n)
        theory = spectra.structure_function(lags * DX, R0, L0)
        pts = []
        for k, w in enumerate(("1 px", "1 width", "2 widths", "4 widths", "8 widths")):
            pts.append((lags[k], check_close(
                f"extruded screen ({n} px wide), L0 = {L0:g} m: along-flow D at {w} vs its exact expectation",
                mean[k], exact[k], Z * se[k],
                source="covariance of X = A Z + B ξ propagated from the start strip's exact covariance "
                       "(Assémat et al. 2006; screens.extruded_structure_function)",
                why=f"{SE_WHY} ({count} ribbons of 10 widths, all rows extruded)", unit="rad²")))
            rows.append([f"{L0:g}", w, f"{exact[k] / theory[k]:.4f}",
                         f"{mean[k] / theory[k]:.3f} ± {se[k] / theory[k]:.3f}"])
        result.checks += sweep(f"extruded screen ({n} px wide), L0 = {L0:g} m: along-flow D vs its exact "
                               "expectation", "lag [px]", pts)
    result.tables.append(("Extruded ribbons: exact expectation / von Kármán and measured / von Kármán ± SE",
                          ["L0 [m]", "lag", "exact / theory", "measured / theory"], rows))
    result.notes.append("Extrusion: the exact expectation is von Kármán to < 0.1 % up to the stencil's history "
                        "(4 widths) and 2-3 % low at 8 widths, where only the sparse Fried & Clark rows remember. "
                        "At 8 widths a 10-width ribbon gives one ribbon's estimate a relative spread ~1.3 (SE 9-13 % "
                        "for 100-200 ribbons), so a comparison with theory at 4 SE would accept readings as low as "
                        "573 vs 864 rad²; the checks compare with the exact expectation instead.")


def _shift_section(result):
    a = np.random.default_rng(11).standard_normal((64, 64))
    err = np.max(np.abs(screens.fourier_shift(a, 7, -3) - np.roll(a, (-3, 7), axis=(0, 1))))
    result.checks.append(check_bound("Fourier phase-ramp shift by whole pixels vs np.roll (max error)", err,
                                     1e-12, source="shift theorem", why="exact up to rounding"))
    f = screens.frozen_flow(32, DX, R0, np.random.default_rng(12), L0=100.0, wind_speed=10.0, dt=1e-3,
                            steps=3, wind_direction=math.pi / 2)
    err = np.max(np.abs(f[2][2:] - f[0][:-2]))
    result.checks.append(check_bound("frozen flow, 2 px along +y: frame 2 vs frame 0 translated (max error)", err,
                                     1e-12, source="frozen flow φ_t(x) = φ_0(x − v t)",
                                     why="whole-pixel motion of an extruded screen is exact"))


def _quad(fun):
    pieces = [(0, 100), (100, 1000), (1000, 5000), (5000, 20000), (20000, 40000), (40000, np.inf)]
    return sum(integrate.quad(fun, a, b, limit=400, epsrel=1e-12)[0] for a, b in pieces)


def _hv57(h: float) -> float:
    """HV5/7 Cn²(h) [m^(−2/3)] written out here (Valley 1980; Hardy 1998 eq. 3.63):
    0.00594 (21/27)² (1e-5 h)^10 e^(−h/1000) + 2.7e-16 e^(−h/1500) + 1.7e-14 e^(−h/100)."""
    return (0.00594 * (21.0 / 27.0) ** 2 * (1e-5 * h) ** 10 * math.exp(-h / 1000.0)
            + 2.7e-16 * math.exp(-h / 1500.0) + 1.7e-14 * math.exp(-h / 100.0))


def _bufton(h: float) -> float:
    """Bufton wind v(h) = 5 + 30 exp(−((h − 9400)/4800)²) [m/s] (Bufton 1973)."""
    return 5.0 + 30.0 * math.exp(-(((h - 9400.0) / 4800.0) ** 2))


#: Plane-wave phase structure-function coefficient, D = C k² r^(5/3) ∫Cn² (Fried 1966):
#: 8π² · 0.033 · Γ(1/6)/(2^(8/3)(5/6)Γ(11/6)) with 0.033 = Γ(8/3) sin(π/3)/(4π²), = 2.91438.
_C_PW = (8 * math.pi**2 * special.gamma(8 / 3) * math.sin(math.pi / 3) / (4 * math.pi**2)
         * special.gamma(1 / 6) / (2 ** (8 / 3) * (5 / 6) * special.gamma(11 / 6)))
#: r0 = (0.4234 k² sec ζ ∫Cn²)^(−3/5): C / 6.8839 with 6.8839 = 2 (24/5 Γ(6/5))^(5/6).
_C_R0 = _C_PW / (2 * (24 / 5 * special.gamma(1.2)) ** (5 / 6))


def _profile_section(result):
    p = cn2.hv57()
    src = "Fried 1966/1982, Roddier 1981 integrals of HV5/7 (Valley 1980) and Bufton wind, by scipy.quad here"
    why = ("the library's Gauss–Legendre layers vs adaptive quadrature of the profile written out here: "
           "measured 1e-10 to 5e-8")
    k5 = 2 * math.pi / 5e-7
    result.checks.append(check_close("HV5/7 r0 at 500 nm, zenith", cn2.fried_parameter(p, 5e-7),
                                     (_C_R0 * k5**2 * _quad(_hv57)) ** -0.6, 2e-7, kind="rel",
                                     source=src, why=why, unit="m"))
    result.checks.append(check_close("HV5/7 θ0 at 500 nm, zenith", cn2.isoplanatic_angle(p, 5e-7),
                                     (_C_PW * k5**2 * _quad(lambda h: _hv57(h) * h ** (5 / 3))) ** -0.6, 2e-7,
                                     kind="rel", source=src, why=why, unit="rad"))
    result.notes.append(f"HV5/7 is named for r0 ≈ 5 cm and θ0 ≈ 7 µrad at 0.5 µm, zenith (Valley 1980; Hardy "
                        f"1998 §3.3): the integrals give {cn2.fried_parameter(p, 5e-7) * 100:.3f} cm and "
                        f"{cn2.isoplanatic_angle(p, 5e-7) * 1e6:.3f} µrad.")
    hv, v = _hv57, _bufton
    k, sec = 2 * math.pi / 1.064e-6, 1 / math.cos(math.radians(30))
    c = _C_PW
    refs = {"r0_m": (_C_R0 * k**2 * sec * _quad(hv)) ** -0.6,
            "theta0_rad": (c * k**2 * sec ** (8 / 3) * _quad(lambda h: hv(h) * h ** (5 / 3))) ** -0.6,
            "tau0_s": (c * k**2 * sec * _quad(lambda h: hv(h) * v(h) ** (5 / 3))) ** -0.6}
    got = cn2.summary(p, 1.064e-6, math.radians(30))
    for key, ref in refs.items():
        result.checks.append(check_close(f"HV5/7 + Bufton at 1064 nm, 30° zenith: {key}", got[key], ref, 2e-7,
                                         kind="rel", source=src, why=why))
    result.tables.append(("HV5/7 + Bufton wind at 1064 nm, 30° zenith", ["quantity", "value"],
                          [[key, f"{val:.5g}"] for key, val in got.items()]))


def run(out_dir, quick: bool) -> CaseResult:
    result = CaseResult(AREA, TITLE)
    _screens_section(result, out_dir, quick)
    _extrusion_section(result, quick)
    _shift_section(result)
    _profile_section(result)
    return result
