"""Propagation vs analytic results: Gaussian beam through the planner, Airy pattern and
encircled energy, on-axis Fresnel intensity of a disk, a square aperture vs Fresnel
integrals across the planner's regime switches, power conservation, ±z round trip,
and convergence as N doubles."""

import math

import numpy as np
from scipy import special

from validation.analytic import (against_reference_sphere, gaussian_beam, gaussian_w_R_gouy,
                                 relative_l2, square_aperture_error)
from validation.framework import CaseResult, Figure, check_bound, check_close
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
    rows, curve = [], []
    for zz in (0.1, 1.0, 10.0, 100.0):
        z = zz * zr
        w = gaussian_w_R_gouy(z, WAVELENGTH, W0)[0]
        plan = plan_for_field(src, z, window=8 * w)
        prop = execute(plan, src)
        out = prop.field
        err = relative_l2(out.data, against_reference_sphere(gaussian_beam(out.grid, z, WAVELENGTH, W0), out))
        w_num = math.sqrt(2 * (out.intensity * out.grid.r2()).sum() / out.intensity.sum())
        result.checks.append(check_close(f"Gaussian field at {zz:g} z_R (relative L2, w, R, Gouy)", err, 0.0, 1e-3,
                                         source=SIEGMAN, why="issue 2 item 8 bound; a band-limited Gaussian "
                                         "sampled at 25 px/waist is reproduced to ~1e-11 by exact-in-Fresnel steps"))
        result.checks.append(check_close(f"Gaussian w(z) at {zz:g} z_R", w_num, w, 1e-6, kind="rel", source=SIEGMAN,
                                         why="second moment of a sampled Gaussian is spectrally accurate", unit="m"))
        rows.append([f"{zz:g}", " → ".join(s.kind for s in plan.steps), f"{err:.2e}", f"{w_num / w - 1:.1e}",
                     f"{prop.lost_fraction:.1e}"])
        curve.append((zz, w, w_num))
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
    for units in (1.22, 3.66, 12.2):
        rho = units * wl * z / diameter
        ee = (out.intensity * circular(og, 2 * rho)).sum() * og.dx**2 / area
        vv = k * diameter / 2 * rho / z
        result.checks.append(check_close(f"encircled energy at ρ = {units} λz/D (4 km aperture at 1.9e8 m, N={n})",
                                         ee, 1 - special.j0(vv) ** 2 - special.j1(vv) ** 2, 1e-4, source=BORN_WOLF,
                                         why="issue 2 bound; area-weighted disk converges at (dx/D)²: measured "
                                             "1e-5 at N=512"))
    result.checks.append(check_close("Airy irradiance, max |I − I_Airy| / I0", np.abs(out.intensity - airy).max()
                                     / airy.max(), 0.0, 1e-3, source=BORN_WOLF,
                                     why="second-order edge error ~(dx/D)² × 40 measured"))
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
    fig.savefig(path, dpi=110)


def _on_axis(result: CaseResult):
    a = 5e-3
    g = Grid(512, 2.56 * a / 256)
    src = Field(circular(g, 2 * a), g, WAVELENGTH)
    for nf in (0.75, 1.5, 3.0, 6.0):
        z = a**2 / (WAVELENGTH * nf)
        out = execute(plan_for_field(src, z, window=4 * a), src).field
        c = out.grid.n // 2
        result.checks.append(check_close(f"on-axis irradiance of a disk, Fresnel number {nf}", out.intensity[c, c],
                                         4 * math.sin(math.pi * nf / 2) ** 2, 8e-3,
                                         source="Goodman, Intro. Fourier Optics, 4 I0 sin²(π a²/(2λz))",
                                         why="midpoint-rule error O((dx/a)² N_F) of the sampled disk, a/dx = 200"))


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
    for i, z in enumerate(zs):
        kind, err = data[256][i]
        expect = _rim_waves_out_of_reach(256, z)
        result.checks.append(check_close(f"square aperture, z = {z:.3g} m (N=256): refused exactly when no "
                                         "method carries the rim waves", float(kind == "refused"), float(expect), 0.0,
                                         source="Schmidt 2010 §9.1 constraint 1; alias-free period λz/dx",
                                         why="the decision is computed independently from the geometry"))
        if kind != "refused":
            bound = (2.0e-2 if z >= 600 else 4.5e-2) * (128 / 256) ** 2
            result.checks.append(check_bound(f"square aperture vs Fresnel integrals, z = {z:.3g} m ({kind}, N=256)",
                                             err, bound, source="Goodman §4.5.1, Fresnel integrals",
                                             why="midpoint rule over the exact box, O(dx²): measured 3.3e-3 at "
                                                 "632 m, bound 1.5-2x the measured error"))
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
    fig.savefig(path, dpi=110)


def _conservation(result: CaseResult):
    g = Grid(256, 4e-4)
    src = Field(gaussian_beam(g, 0.0, WAVELENGTH, W0), g, WAVELENGTH)
    out = angular_spectrum(src, 100.0)
    result.checks.append(check_close("lossless angular-spectrum step conserves power", out.power / src.power, 1.0,
                                     1e-12, source="Parseval with |H| = 1", why="rounding of two FFTs"))
    for name, prop, c in (("angular spectrum", angular_spectrum, 0.0), ("Fresnel TF, focused (rescaled grid)",
                                                                       fresnel_tf, -1 / 30.0)):
        f = src.replace(curvature=c)
        back = prop(prop(f, 10.0), -10.0)
        result.checks.append(check_close(f"±z round trip, {name}", relative_l2(back.data, f.data), 0.0, 1e-10,
                                         source="H(z) H(−z) = 1 in band; M(z) M'(−z) = 1",
                                         why="rounding of four FFTs"))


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
    far = [i for i, (kind, _) in enumerate(rect[128]) if kind not in ("angular-spectrum", "refused")
           and rect[256][i][0] == kind]
    if far:
        i = far[-1]
        o = math.log2(rect[128][i][1] / rect[256][i][1])
        result.checks.append(check_close(f"square aperture far-field convergence order (z = {zs[i]:.3g} m)", o, 2.0,
                                         0.5, source="midpoint rule over the exact box", why="two-point estimate"))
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
    fig.savefig(path, dpi=110)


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
    fig.savefig(path, dpi=110)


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
