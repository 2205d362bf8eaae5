"""Propagation vs analytic results: Gaussian beam through the planner, Airy pattern and
encircled energy, on-axis Fresnel intensity of a disk, a square aperture vs Fresnel
integrals across the planner's regime switches, power conservation, ±z round trip,
and convergence as N doubles."""

import math

import numpy as np
from scipy import special

from validation.analytic import (against_reference_sphere, gaussian_beam, gaussian_w_R_gouy,
                                 relative_l2, square_aperture_error)
from validation.framework import CaseResult, Figure, check_bound, check_close, sweep
from waveoptics import Field, Grid
from waveoptics.apertures import circular
from waveoptics.plan import execute, plan_for_field
from waveoptics.propagators import angular_spectrum, fresnel_tf, zoom_fresnel

AREA = "Propagation"
TITLE = "Propagation against analytic diffraction results"
__all__ = ["AREA", "TITLE", "run"]

WAVELENGTH, W0 = 1.064e-6, 1e-2
SIEGMAN = "Siegman, Lasers (1986) §17.1: Gaussian beam by the complex beam parameter q = q0 + z"
BORN_WOLF = "Born & Wolf, Principles of Optics §8.5.2: Airy pattern, EE = 1 − J0²(v) − J1²(v)"


def _gaussian(result: CaseResult, quick: bool):
    zr = math.pi * W0**2 / WAVELENGTH
    g = Grid(256, 4e-4)
    src = Field(gaussian_beam(g, 0.0, WAVELENGTH, W0), g, WAVELENGTH)
    rows, curve, fields, widths = [], [], [], []
    for zz in (0.1, 1.0, 10.0, 100.0):
        z = zz * zr
        w = gaussian_w_R_gouy(z, WAVELENGTH, W0)[0]
        plan = plan_for_field(src, z, window=8 * w)
        prop = execute(plan, src)
        out = prop.field
        err = relative_l2(out.data, against_reference_sphere(gaussian_beam(out.grid, z, WAVELENGTH, W0), out))
        w_num = math.sqrt(2 * (out.intensity * out.grid.r2()).sum() / out.intensity.sum())
        fields.append((zz, check_close(f"Gaussian field at {zz:g} z_R (relative L2, w, R, Gouy)", err, 0.0, 1e-10,
                                       source=SIEGMAN, why="the 10.24 cm source window truncates the waist-1 cm "
                                       "Gaussian at exp(−(5.12 cm / w0)²) = 4e-12 of its amplitude and steps exact "
                                       "in Fresnel add FFT rounding ~1e-13: measured 1e-12 to 3.5e-11")))
        widths.append((zz, check_close(f"Gaussian w(z) at {zz:g} z_R", w_num, w, 1e-10, kind="rel", source=SIEGMAN,
                                       why="the second moment of a Gaussian sampled at 25 px per waist is exact "
                                           "to its aliasing exp(−π² w0²/(2 dx²)) ≈ 0 and the 4e-12 window "
                                           "truncation: measured 5e-14 to 6e-12", unit="m")))
        rows.append([f"{zz:g}", " → ".join(s.kind for s in plan.steps), f"{err:.2e}", f"{w_num / w - 1:.1e}",
                     f"{prop.lost_fraction:.1e}"])
        curve.append((zz, w, w_num))
    result.checks += sweep("Gaussian field through the planner (relative L2 vs Siegman's q-parameter beam)",
                           "z / z_R", fields)
    result.checks += sweep("Gaussian beam radius w(z) through the planner", "z / z_R", widths)
    result.tables.append(("Gaussian beam through the planner", ["z / z_R", "plan", "field error", "w error",
                                                                "lost fraction"], rows))
    result.meta["gaussian_plan_100zR"] = plan.as_dict()
    return curve


def _airy(result: CaseResult, out_dir, quick: bool):
    diameter, z, wl = 4000.0, 1.9e8, 1.06e-6
    k = 2 * np.pi / wl
    n = 512  # the zoom transform is cheap: quick and full runs use the same N
    g = Grid(n, diameter * 1.05 / n)
    t = circular(g, diameter)
    area = t.sum() * g.dx**2
    src = Field(t, g, wl, curvature=-1 / z)
    rho_max = 12.2 * wl * z / diameter
    og = Grid(512, 2.1 * rho_max / 512)
    out = zoom_fresnel(src, z, og)
    r = og.radius()
    v = np.where(r == 0, 1e-30, k * diameter / 2 * r / z)
    airy = (area / (wl * z)) ** 2 * (2 * special.j1(v) / v) ** 2
    edge = (g.dx / diameter) ** 2  # second-order error scale of the area-weighted disk
    points = []
    for units in (1.22, 3.66, 12.2):
        rho = units * wl * z / diameter
        ee = (out.intensity * circular(og, 2 * rho)).sum() * og.dx**2 / area
        vv = k * diameter / 2 * rho / z
        points.append((units, check_close(f"encircled energy at ρ = {units} λz/D (4 km aperture at 1.9e8 m, N={n})",
                                          ee, 1 - special.j0(vv) ** 2 - special.j1(vv) ** 2, 10 * edge,
                                          source=BORN_WOLF,
                                          why=f"the area-weighted disk converges as (dx/D)² = {edge:.2g} (order "
                                              "checked below); the output disk adds its own pixel edge at large ρ: "
                                              "measured 1.1-8 (dx/D)², tolerance 10 (dx/D)²")))
    result.checks += sweep("encircled energy of the focused 4 km disk vs 1 − J0² − J1²", "ρ [λz/D]", points)
    result.checks.append(check_close("Airy irradiance, max |I − I_Airy| / I0", np.abs(out.intensity - airy).max()
                                     / airy.max(), 0.0, edge, source=BORN_WOLF,
                                     why=f"second-order edge error of the area-weighted disk, (dx/D)² = {edge:.2g} "
                                         "at N = 512: measured 0.45 (dx/D)²"))
    path = out_dir / "airy.png"
    _plot_airy(path, og, out.intensity, airy, wl * z / diameter)
    result.figures.append(Figure(str(path), "Focused 4 km aperture at 1.9e8 m: radial irradiance from the zoom "
                                 "transform (dots) on the Airy pattern (line); look at the zeros and side lobes "
                                 "down to 1e-6 of the peak."))


def _plot_airy(path, grid, intensity, airy, unit):
    from matplotlib.figure import Figure as MplFigure

    c = grid.n // 2
    x = grid.x[c:] / unit
    fig = MplFigure(figsize=(6, 4), layout="constrained")
    ax = fig.add_subplot()
    ax.semilogy(x, airy[c, c:] / airy.max(), "-", label="Airy (Born & Wolf 8.5.14)")
    ax.semilogy(x[::4], intensity[c, c::4] / airy.max(), ".", label="zoom transform, N = 512")
    ax.set_ylim(1e-8, 2)
    ax.set_xlabel("radius [λz/D]")
    ax.set_ylabel("irradiance / peak")
    ax.legend()
    fig.savefig(path, dpi=150)


def _on_axis(result: CaseResult):
    a = 5e-3
    g = Grid(512, 2.56 * a / 256)
    src = Field(circular(g, 2 * a), g, WAVELENGTH)
    points = []
    for nf in (0.75, 1.5, 3.0, 6.0):
        z = a**2 / (WAVELENGTH * nf)
        out = execute(plan_for_field(src, z, window=4 * a), src).field
        c = out.grid.n // 2
        points.append((nf, check_close(f"on-axis irradiance of a disk, Fresnel number {nf}", out.intensity[c, c],
                                       4 * math.sin(math.pi * nf / 2) ** 2, 8e-3,
                                       source="Goodman, Intro. Fourier Optics, 4 I0 sin²(π a²/(2λz))",
                                       why="the axis sees the plane wave plus the rim wave; a relative error ε of "
                                           "the rim wave changes I by ≤ 2|1 − e^{iψ}| ε ≤ 4ε, with ε ~ 1.5e-3 for "
                                           "a rim sampled at a/dx = 200: measured 4e-5 to 6.2e-3")))
    result.checks += sweep("on-axis irradiance of a collimated disk vs 4 I0 sin²(π N_F / 2)", "Fresnel number N_F",
                           points)


def _square_or_refusal(n: int, z: float):
    """(method, error) of the planner's square aperture, or ("refused", nan)."""
    from waveoptics import SamplingError

    try:
        return square_aperture_error(n, z)
    except SamplingError:
        return "refused", math.nan


def _rim_waves_out_of_reach(n: int, z: float, wavelength: float = 1e-6) -> bool:
    """Independent of the planner: for the square of :func:`square_aperture_error`, no
    method can carry the rim waves — dx > λz/(D1 + D2) (Schmidt 2010 §9.1 constraint 1)
    and the window exceeds the alias-free period, r/(λz) + W/(2λz) > 1/(2dx)."""
    dx = 1e-3 * 256 / n
    half = (n // 8 + 0.5) * dx
    d1 = 2 * (math.sqrt(2) * half + dx)  # corner radius plus the support's one-pixel margin
    window = 4 * half + 2 * wavelength * z / half
    near = dx > wavelength * z / (d1 + window)
    far = (d1 / 2 + window / 2) / (wavelength * z) > 0.5 / dx
    return near and far


def _rectangle(result: CaseResult, out_dir, quick: bool):
    zs = np.geomspace(2.0, 2000.0, 7 if quick else 13)
    data = {n: [_square_or_refusal(n, z) for z in zs] for n in ((128, 256) if quick else (128, 256, 512))}
    decisions, errors = [], []
    for i, z in enumerate(zs):
        kind, err = data[256][i]
        expect = _rim_waves_out_of_reach(256, z)
        decisions.append((z, check_close(f"square aperture, z = {z:.3g} m (N=256): refused exactly when no "
                                         "method carries the rim waves", float(kind == "refused"), float(expect), 0.0,
                                         source="Schmidt 2010 §9.1 constraint 1; alias-free period λz/dx",
                                         why="the decision is computed independently from the geometry")))
        if kind != "refused":
            bound = (2.0e-2 if z >= 600 else 4.5e-2) * (128 / 256) ** 2
            errors.append((z, check_bound(f"square aperture vs Fresnel integrals, z = {z:.3g} m ({kind}, N=256)",
                                             err, bound, source="Goodman §4.5.1, Fresnel integrals",
                                             why="midpoint rule over the exact box, O(dx²): measured 3.3e-3 at "
                                                 "632 m, bound 1.5-2x the measured error")))
    result.checks += sweep("square aperture (N = 256): refused exactly when no method carries the rim waves",
                           "z [m]", decisions)
    result.checks += sweep("square aperture vs Fresnel integrals where accepted (N = 256)", "z [m]", errors)
    path = out_dir / "rectangle.png"
    _plot_rectangle(path, zs, data)
    result.figures.append(Figure(str(path), "Square aperture (W = 64 px at N = 256): relative L2 error against "
                                 "the Fresnel-integral solution vs distance; markers show the method the planner "
                                 "chose. Nearer than a few hundred metres the rim waves reaching the window lie "
                                 "beyond the grid's band and the planner refuses (no marker)."))
    return data, zs


def _plot_rectangle(path, zs, data):
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(6, 4), layout="constrained")
    ax = fig.add_subplot()
    markers = {"angular-spectrum": "o", "zoom-fresnel": "s", "fresnel-ir": "^"}
    for n, rows in data.items():
        errs = [e for _, e in rows]
        line, = ax.loglog(zs, errs, "-", label=f"N = {n}")
        for z, (kind, e) in zip(zs, rows):
            ax.loglog(z, e, markers.get(kind, "x"), color=line.get_color())
    for kind, m in markers.items():
        ax.plot([], [], m, color="k", label=kind)
    ax.set_xlabel("distance z [m]")
    ax.set_ylabel("relative L2 field error")
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=150)


def _conservation(result: CaseResult):
    g = Grid(256, 4e-4)
    src = Field(gaussian_beam(g, 0.0, WAVELENGTH, W0), g, WAVELENGTH)
    out = angular_spectrum(src, 100.0)
    result.checks.append(check_close("lossless angular-spectrum step conserves power", out.power / src.power, 1.0,
                                     1e-13, source="Parseval with |H| = 1 inside the band, the Gaussian's "
                                     "spectrum far inside it", why="rounding of two 256² FFTs ~ 1e-15: measured "
                                     "2e-16"))
    # Both directions against the closed-form beam at ±z (an independent reference each way;
    # a round trip z then −z would hold for any transfer function exp(i z g(f)))
    cases = (("angular spectrum", angular_spectrum, 0.0, 5e-11,
              "the exact angular spectrum differs from the paraxial beam by the phase k z (λf)⁴/8 ≈ 1e-11 at "
              "f = 1/(π w0), z = 10 m: measured 1.2e-11"),
             ("Fresnel TF, focused at 30 m (rescaled grid M = 1 + z c)", fresnel_tf, -1 / 30.0, 1e-11,
              "the paraxial transfer function is exact for the paraxial beam; what remains is the source "
              "window's truncation (4e-12 of the amplitude) and FFT rounding: measured 1.7e-12 to 2.6e-12"))
    for name, prop, c, tol, why in cases:
        f = src.replace(curvature=c)
        for z in (10.0, -10.0):
            out = prop(f, z)
            ref = against_reference_sphere(gaussian_beam(out.grid, z, WAVELENGTH, W0, curvature=c), out)
            result.checks.append(check_close(f"{name} to z = {z:+g} m vs the Gaussian beam there (relative L2)",
                                             relative_l2(out.data, ref), 0.0, tol,
                                             source=SIEGMAN + " (q = q0 + z for either sign of z)", why=why))


def _convergence(result: CaseResult, out_dir, rect, zs):
    diameter, z, wl = 4000.0, 1.9e8, 1.06e-6
    k = 2 * np.pi / wl
    rho = 3.66 * wl * z / diameter
    vv = k * diameter / 2 * rho / z
    ref = 1 - special.j0(vv) ** 2 - special.j1(vv) ** 2
    ns, errs = (64, 128, 256), []
    for n in ns:
        g = Grid(n, diameter * 1.05 / n)
        t = circular(g, diameter)
        og = Grid(256, 2.1 * rho / 256)
        out = zoom_fresnel(Field(t, g, wl, curvature=-1 / z), z, og)
        errs.append(abs((out.intensity * circular(og, 2 * rho)).sum() * og.dx**2 / (t.sum() * g.dx**2) - ref))
    order = float(np.polyfit(np.log(ns), -np.log(errs), 1)[0])
    result.checks.append(check_close("Airy EE convergence order in N", order, 2.0, 0.3,
                                     source="area-weighted (box-filtered) edge: second order",
                                     why="fit over N = 64–256; ±0.3 covers the pre-asymptotic range"))
    # The order is measured wherever N = 128 and 256 ran the same method (any method): if the
    # planner's choices change so that no distance qualifies, the check fails instead of vanishing.
    same = [i for i, (kind, _) in enumerate(rect[128]) if kind != "refused" and rect[256][i][0] == kind]
    i = same[-1] if same else None
    o = math.log2(rect[128][i][1] / rect[256][i][1]) if i is not None else math.nan
    where = f"z = {zs[i]:.3g} m, {rect[256][i][0]}" if i is not None else "no distance where N = 128 and 256 agree"
    result.checks.append(check_close(f"square aperture convergence order, N = 128 → 256 ({where})", o, 2.0,
                                     0.5, source="midpoint rule over the exact box: second order",
                                     why="two-point estimate log2(e128/e256); ±0.5 covers the pre-asymptotic "
                                         "remainder of a two-point fit"))
    path = out_dir / "convergence.png"
    _plot_convergence(path, ns, errs)
    result.figures.append(Figure(str(path), "Encircled-energy error at ρ = 3.66 λz/D against N (log-log) with "
                                 "the second-order slope: the area-weighted aperture converges smoothly, no "
                                 "staircase jitter."))


def _plot_convergence(path, ns, errs):
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(6, 4), layout="constrained")
    ax = fig.add_subplot()
    ax.loglog(ns, errs, "o-", label="|EE − (1 − J0² − J1²)|")
    ax.loglog(ns, errs[0] * (ns[0] / np.array(ns)) ** 2, "--", label="slope −2")
    ax.set_xlabel("samples across the grid N")
    ax.set_ylabel("absolute encircled-energy error")
    ax.legend()
    fig.savefig(path, dpi=150)


def _plot_gaussian(path, curve):
    from matplotlib.figure import Figure as MplFigure

    zz, w, w_num = (np.array(c) for c in zip(*curve))
    fig = MplFigure(figsize=(6, 4), layout="constrained")
    ax = fig.add_subplot()
    zline = np.geomspace(0.05, 200, 200)
    ax.loglog(zline, W0 * np.hypot(1, zline) * 1e3, "-", label="w(z) = w0 √(1 + (z/z_R)²)")
    ax.loglog(zz, w_num * 1e3, "o", label="planner (second moment)")
    ax.set_xlabel("z / z_R")
    ax.set_ylabel("beam radius w [mm]")
    ax.legend()
    fig.savefig(path, dpi=150)


def run(out_dir, quick: bool) -> CaseResult:
    """Run every propagation check; figures go to ``out_dir``."""
    from pathlib import Path

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    result = CaseResult(AREA, TITLE)
    curve = _gaussian(result, quick)
    path = out_dir / "gaussian.png"
    _plot_gaussian(path, curve)
    result.figures.append(Figure(str(path), "Gaussian beam radius through the planner from 0.1 to 100 Rayleigh "
                                 "ranges; the dots must sit on the line (errors in the table, ~1e-11)."))
    _airy(result, out_dir, quick)
    _on_axis(result)
    rect, zs = _rectangle(result, out_dir, quick)
    _conservation(result)
    _convergence(result, out_dir, rect, zs)
    result.notes.append("Sampling is chosen by the planner at every distance (no hand-placed resampling planes); "
                        "the plans used are recorded in the results' metadata.")
    return result
