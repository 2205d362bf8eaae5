"""The sail in the beam (issue 13): radiation force and torque on an irradiance array,
stiffness and stability against analytic references, thermal balance, the throttled
launch, and the wave-optics irradiance map.

Checks: flat-sail axial force (2R + A)P/c (uniform beam: exact; Gaussian: within the
sampling bound) and zero lateral force in an axisymmetric beam; the 4×4 stiffness of a
spherical cap and of a cone on a Gaussian beam from the 2-D map against the 1-D radial
integrals (derived in kinematics.stability, independent quadrature) and against the
Gaussian closed forms (paraxial cap, exact cone); the sign of each instability
(Manchester & Loeb, ApJL 837 L20, 2017: conical sails are unstable; a curved shell can
ride the beam); Stefan–Boltzmann equilibrium; the throttled launch against hyperbolic
motion under constant force; the focused uniform beam's sail-plane map against the
Airy pattern. A note records the Table 3 sail temperature against the seed's T_s.
"""

from __future__ import annotations

import math

import numpy as np

from validation.framework import CaseResult, Figure, check_bound, check_close, regression_note

__all__ = ["AREA", "TITLE", "run"]

AREA = "Sail in the beam"
TITLE = "Radiation force, torque, stiffness, stability verdicts, temperature and the throttled launch"

_ML = "Manchester & Loeb, ApJL 837, L20 (2017)"


def _gaussian(n):
    from kinematics.radiation import IrradianceMap

    p, w = 35e9, 1.0
    i0 = 2 * p / (math.pi * w * w)
    prof = lambda r: i0 * math.exp(-2 * r * r / w / w)  # noqa: E731
    return IrradianceMap.gaussian(p, w, n, 4.0 / n), prof, (lambda r: -4 * r / w / w * prof(r)), p, w


def _force_checks(gauss, p, w) -> list:
    from scipy.constants import c

    from kinematics.radiation import IrradianceMap, radiation_loads
    from kinematics.sail import Sail

    flat = Sail("flat", 2.0, 0.999, 0.001, 1e-3)
    uni = radiation_loads(flat, IrradianceMap.uniform(1e10, 64, 0.05))
    lg = radiation_loads(flat, gauss)
    bound = gauss.interpolation_error_bound() * math.pi / lg.power_on_sail + 1e-4
    cap = Sail("spherical", 2.0, 0.9, 0.05, 1e-3, radius_of_curvature=5.0, diffuse_fraction=0.3)
    lc = radiation_loads(cap, gauss)
    return [
        check_close("flat sail, uniform beam: F_z vs (2R + A) I π a²/c", uni.force[2], 1.999e10 * math.pi / c,
                    1e-12, kind="rel", source="PHYSICS.md: F = (2R + A) P_on/c; exact ring areas",
                    why="midpoint ring areas and bilinear interpolation of a constant are exact: rounding", unit="N"),
        check_close("flat sail, Gaussian beam: P_on vs P(1 − e^{−2a²/w²})", lg.power_on_sail,
                    p * (1 - math.exp(-2)), bound, kind="rel", source="Gaussian encircled power (Siegman §17.1)",
                    why="bilinear bound (dx²/8) max|∇²I| × area / P_on + midpoint rule (Δρ²) ~1e-4", unit="W"),
        check_close("flat sail, Gaussian: F_z / ((2R + A) P_on/c) − 1", lg.force[2] / (1.999 * lg.power_on_sail / c) - 1,
                    0, 1e-13, source="identity of the momentum balance at normal incidence",
                    why="same quadrature for force and power: rounding"),
        check_bound("curved diffuse sail centred in a Gaussian: |F_⊥| / F_z", math.hypot(*lc.force[:2]) / lc.force[2],
                    1e-12, source="axisymmetry", why="mesh and grid share the mirror symmetries: rounding"),
    ]


def _stiffness_checks(gauss, prof, dprof, p, w) -> tuple:
    from kinematics.sail import Sail
    from kinematics.stability import (axisymmetric_stiffness, gaussian_cone_lateral_stiffness,
                                      gaussian_sphere_lateral_stiffness, linear_modes, map_stiffness)

    sphere = Sail("spherical", 2.0, 1.0, 0.0, 1e-3, radius_of_curvature=10.0)
    toward = Sail("conical", 2.0, 1.0, 0.0, 1e-3, cone_half_angle=math.radians(80), cone_apex="toward")
    away = Sail("conical", 2.0, 1.0, 0.0, 1e-3, cone_half_angle=math.radians(80), cone_apex="away")
    checks, rows = [], []
    for name, s in (("spherical cap R_c = 10 m", sphere), ("cone 80°, apex toward", toward),
                    ("cone 80°, apex away", away)):
        k_map, k_ref = map_stiffness(s, gauss), axisymmetric_stiffness(s, prof, dprof)
        err = float(np.max(np.abs(k_map - k_ref)) / np.max(np.abs(k_ref)))
        tol_k = 4 * (2 * gauss.dx / w) ** 2
        checks.append(check_close(f"{name}: 2-D map stiffness vs 1-D radial integrals (max |ΔK| / max|K|)", err, 0,
                                  tol_k, source="kinematics.stability radial integrals (adaptive quadrature)",
                                  why="central differences at h = 2 dx: truncation ~ (h/w)² (measured 0.2 of it at "
                                      "h/w = 1/32); bilinear bias (dx/w)²/2; tolerance 4 (h/w)²"))
        closed = (gaussian_sphere_lateral_stiffness(p, w, s) if s.shape == "spherical"
                  else gaussian_cone_lateral_stiffness(p, w, s))
        tol = 2 * (s.radius / 10.0) ** 2 if s.shape == "spherical" else 1e-10
        checks.append(check_close(f"{name}: k_xx vs Gaussian closed form", k_ref[0, 0], closed, tol, kind="rel",
                                  source="closed form derived in kinematics.stability (paraxial cap / exact cone)",
                                  why="cap: O(a²/R_c²) paraxial; cone: quadrature rtol 1e-12", unit="N/m"))
        modes = linear_modes(k_map, s.mass_properties())
        rows.append([name, f"{k_map[0, 0]:.4g}", f"{k_map[0, 3]:.4g}", f"{k_map[3, 3]:.4g}", modes.verdict,
                     f"{modes.growth_time:.3g}" if modes.growth_time else "-"])
    kt = axisymmetric_stiffness(toward, prof, dprof)
    checks.append(check_bound("cone apex toward the projector: k_xx (pushed out, < 0)", kt[0, 0], 0.0,
                              source=f"{_ML}: conical sail unstable", why="sign", unit="N/m"))
    checks.append(check_bound("cone apex toward: linear modes unstable (max Re s > 0)",
                              -float(np.max(linear_modes(kt, toward.mass_properties()).eigenvalues.real)), 0.0,
                              source=_ML, why="sign of the growth rate", unit="1/s"))
    checks.append(check_bound("concave cap: k_xx (pulled back, > 0)", axisymmetric_stiffness(sphere, prof, dprof)[0, 0],
                              0.0, upper=False, source=f"{_ML}: a curved shell can ride the beam", why="sign",
                              unit="N/m"))
    towed = Sail("spherical", 2.0, 1.0, 0.0, 1e-3, radius_of_curvature=10.0, payload_mass=1e-2, payload_offset=-20.0)
    mt = linear_modes(axisymmetric_stiffness(towed, prof, dprof), towed.mass_properties())
    checks.append(check_bound("concave cap, CM 18 m upstream (beyond the centre of curvature): max Re s / max |s|",
                              float(np.max(mt.eigenvalues.real) / np.max(np.abs(mt.eigenvalues))), 1e-6,
                              source=f"{_ML} (passively stable shell); forces normal to a sphere pass through its "
                                     "centre, so a CM upstream of it is towed", why="eigenvalue rounding"))
    rows.append(["spherical cap, CM −18.2 m", "", "", "", mt.verdict, "-"])
    return checks, rows


def _thermal_checks() -> list:
    from scipy.constants import Stefan_Boltzmann as sigma
    from scipy.constants import c

    from kinematics.thermal import constant_force_motion, equilibrium_temperature, irradiance_limit
    from kinematics.throttle import integrate_throttled
    from lightsail.scenario import default_scenario

    checks = [check_close("equilibrium T of a black sheet absorbing 2σ(300 K)⁴", equilibrium_temperature(
        2 * sigma * 300.0**4, 1.0), 300.0, 1e-12, kind="rel", source="Stefan–Boltzmann law, both faces",
        why="closed form: rounding", unit="K")]
    s = default_scenario()
    area = math.pi * (s.sail_diameter / 2) ** 2
    lim = irradiance_limit(3000.0, s.absorptivity)
    run = integrate_throttled(s, lambda z: 1.0, lambda z: 1.0 / area, lim, t_end=300.0)
    sel = (run.t > 0) & (run.t < run.t_release)
    force = lim * area * (s.absorptivity + 2 * s.reflectivity) / c
    beta, dz = constant_force_motion(force, s.mass, s.v0 / c, run.t[sel])
    checks += [
        check_close("throttled launch (T ≤ 3000 K, η_b = 1, filled sail): max |β/β_cf − 1| before release",
                    float(np.max(np.abs(run.beta[sel] / beta - 1))), 0, 1e-9,
                    source="hyperbolic motion γβ = γ0β0 + Ft/(mc) (Rindler §3)", why="DOP853 rtol 1e-11"),
        check_close("throttled launch: max |Δz/(z − r0)| before release",
                    float(np.max(np.abs((run.r[sel] - s.r0) / dz - 1))), 0, 1e-8,
                    source="z − z0 = (mc²/F)(γ − γ0)", why="rtol 1e-11 on z ~ 2e9 m over a displacement ≥ 1e6 m"),
        check_bound("throttled launch: hottest-point T / T_max", float(equilibrium_temperature(
            run.peak_irradiance_sail_frame.max(), s.absorptivity) / 3000.0), 1 + 1e-12,
            source="the throttle's definition", why="rounding"),
    ]
    return checks


def _airy_check(quick: bool) -> tuple:
    from scipy.special import j1

    from lightsail.sail import projector_irradiance

    z, lam, a = 4e9, 1.06e-6, 2000.0
    irr, plan = projector_irradiance(z, wavelength=lam, aperture_diameter=2 * a, sail_diameter=2.0, power=35e9,
                                     n=256 if quick else 512, n_out=128 if quick else 256)
    x, y = irr.coords()
    v = 2 * math.pi / lam * a * np.hypot(x[None, :], y[:, None]) / z
    v = np.where(v == 0, 1e-30, v)
    airy = 35e9 * math.pi * a * a / (lam * z) ** 2 * (2 * j1(v) / v) ** 2
    err = float(np.max(np.abs(irr.data - airy)) / airy.max())
    return check_close("focused uniform 4 km beam at 4e9 m: sail-plane map vs Airy, max |ΔI| / I_peak", err, 0, 1e-3,
                       source="Airy pattern (Born & Wolf §8.5.2)",
                       why="planner's aperture sampling O((dx/D)²) and edge scatter ≲ 1e-4; 1e-3 of the peak"), irr


def _table3_note(quick: bool) -> tuple:
    from kinematics.radiation import irradiance_statistics
    from kinematics.thermal import equilibrium_temperature
    from lightsail.sail import projector_irradiance

    irr, _ = projector_irradiance(1.9e8, wavelength=1060e-9, aperture_diameter=4000.0, sail_diameter=2.0,
                                  power=35e9, focus="schedule", n=256 if quick else 512, n_out=128)
    st = irradiance_statistics(irr, 2.0, reflectivity=0.999, absorptivity=0.001)
    t_mean = equilibrium_temperature(35e9 / math.pi, 1e-3)
    t_peak = equilibrium_temperature(st.peak, 1e-3)
    note = regression_note("Table 3 (A = 0.001, 35 GW, 2 m, black faces): hottest point at r0 with the §3.2 "
                           "defocus-to-fill beam", t_peak, reference=100.0, unit="K",
                           why=f"a model number, not a check: the evenly filled sail gives {t_mean:.0f} K, the "
                               f"wave-optics map (peak/mean {st.peak_to_mean:.3g}) {t_peak:.0f} K; emissivity < 1 "
                               "only raises it: the seed's T_s = 100 K is inconsistent with its own A and P_l",
                           source="A I = σ(ε_f + ε_b) T⁴ with ε = 1")
    return note, st


def _figure(out_dir, irr) -> Figure:
    from matplotlib.figure import Figure as MplFigure
    from matplotlib.patches import Circle

    fig = MplFigure(figsize=(5.5, 4.5), layout="constrained")
    ax = fig.subplots()
    x, y = irr.coords()
    im = ax.imshow(irr.data, extent=[x[0], x[-1], y[0], y[-1]], origin="lower", cmap="inferno")
    ax.add_patch(Circle((0, 0), 1.0, fill=False, color="c"))
    ax.set(xlabel="x [m]", ylabel="y [m]", title="sail-plane irradiance, focused 4 km beam at 4e9 m")
    fig.colorbar(im, label="irradiance [W/m²]")
    path = out_dir / "sail_airy_map.png"
    fig.savefig(path, dpi=100)
    return Figure(str(path), "Sail-plane irradiance of the focused uniform 4 km projector at 4e9 m (2 m sail "
                             "outlined): the window holds the sail and the spill-over beyond its rim.")


def run(out_dir, quick: bool) -> CaseResult:
    """All checks of the module notes."""
    res = CaseResult(AREA, TITLE)
    gauss, prof, dprof, p, w = _gaussian(128 if quick else 256)
    res.checks += _force_checks(gauss, p, w)
    checks, rows = _stiffness_checks(gauss, prof, dprof, p, w)
    res.checks += checks
    res.checks += _thermal_checks()
    airy, irr = _airy_check(quick)
    res.checks.append(airy)
    note, st = _table3_note(quick)
    res.checks.append(note)
    res.tables.append(("Stiffness on a Gaussian beam (P = 35 GW, w = 1 m, D_s = 2 m) and verdicts",
                       ["sail", "K_xx [N/m]", "K_x,θy [N/rad]", "K_θyθy [N m/rad]", "verdict", "growth time [s]"],
                       rows))
    res.figures.append(_figure(out_dir, irr))
    res.meta["map"] = {"n": int(gauss.data.shape[0]), "dx_m": gauss.dx}
    return res
