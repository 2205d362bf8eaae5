"""Atmosphere on the uplink: split-step scintillation against thin-screen Rytov theory,
the Strehl of piston-errored segmented apertures, and η_a of the 4 km projector from
the segment-level turbulence model.

Nothing is tuned. Scintillation: a plane wave through one thin Kolmogorov screen, the
split-step engine (lightsail.uplink → waveoptics.plan) against the first-order
(Rytov) thin-screen index 4 Σ W sin²(πλLf²) on the screen's own lattice, and against
the continuum closed form. Segments: random pistons through the sampled hexagonal
aperture and the focused zoom-Fresnel plan against the exact Gaussian expectations.
η_a: per-segment AO residuals (atmosphere.segments) on the launch aperture.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy import special

from validation.framework import CaseResult, Figure, check_bound, check_close, regression_note, sweep

__all__ = ["AREA", "TITLE", "run"]

AREA = "Atmosphere"
TITLE = "Uplink through turbulence: split-step scintillation, segment piston Strehl and η_a of a segmented projector"

LAM_SCREEN = 1.0e-6
LAUNCH = dict(aperture_diameter=4000.0, wavelength=1060e-9, z=1.9e8, sail_diameter=2.0)  # seed Table 3, D_b = 4 km
_RYTOV = "first-order Rytov thin screen, σ_I² = 4∫Φ_φ sin²(πλLf²) d²f (Andrews & Phillips 2005 §8.3; Schmidt 2010 §9.4)"
_TROY = "Gaussian pistons: <e^{i(φ_j−φ_l)}> = e^{−D_jl/2} (Troy & Chanan, Appl. Opt. 42, 3745 (2003))"


def _continuum_thin_screen(r0: float, wavelength: float, L: float) -> float:
    """4 ∫ 0.022896 r0^(−5/3) f^(−11/3) sin²(πλLf²) 2πf df in closed form:
    = 4π C r0^(−5/3) (πλL)^(5/6) · I,  I = ∫ u^(−11/6) sin²u du = −Γ(−5/6) cos(5π/12) / 2^(1/6)
    (Gradshteyn & Ryzhik 3.823 with μ = −5/6)."""
    from atmosphere.spectra import PSD_COEFFICIENT

    integral = -special.gamma(-5.0 / 6.0) * math.cos(5.0 * math.pi / 12.0) / 2.0 ** (1.0 / 6.0)
    return 4.0 * math.pi * PSD_COEFFICIENT * r0 ** (-5.0 / 3.0) * (math.pi * wavelength * L) ** (5.0 / 6.0) * integral


def _scintillation(L: float, count: int, seed: int, n: int = 256, dx: float = 5e-3, r0: float = 0.4) -> dict:
    """Mean σ_I² over ``count`` realisations behind one screen at 10 m, observed L past it."""
    from atmosphere import cn2, screens
    from lightsail import uplink as U
    from waveoptics import Field, Grid

    f = Field(np.ones((n, n), complex), Grid((n, n), dx), LAM_SCREEN)
    prof = cn2.layered([10.0], [cn2.cn2_from_r0(r0, LAM_SCREEN)], [0.0])
    rng = np.random.default_rng(seed)
    ref = U.uplink(f, prof, rng=rng, top=10.0 + L, method="fft")
    vals = [ref.scintillation_index] + [U.uplink(f, prof, rng=rng, top=10.0 + L, method="fft",
                                                 reference=ref).scintillation_index for _ in range(count - 1)]
    model = screens.screen_model(n, dx, r0, method="fft", wavelength=LAM_SCREEN)
    fx = np.fft.fftfreq(n, dx)
    return dict(L=L, r0=r0, mean=float(np.mean(vals)), se=float(np.std(vals, ddof=1) / math.sqrt(count)),
                grid=U.thin_screen_scintillation(model.lattice_weights, fx[None, :], fx[:, None], LAM_SCREEN, L),
                continuum=_continuum_thin_screen(r0, LAM_SCREEN, L), count=count,
                absorbed=ref.propagation.absorbed_fraction, core=int(ref.core.sum()))


def _extended_path(count: int, seed: int, screens_n: int = 8, L: float = 2000.0, cn2_value: float = 1.7e-16,
                   n: int = 256, dx: float = 5e-3) -> dict:
    """Plane wave through ``screens_n`` equal screens (uniform Cn² over L): split-step
    σ_I² vs the first-order sum over the screens and vs 1.23 Cn² k^(7/6) L^(11/6)."""
    from atmosphere import cn2, screens
    from lightsail import uplink as U
    from waveoptics import Field, Grid

    f = Field(np.ones((n, n), complex), Grid((n, n), dx), LAM_SCREEN)
    z = (np.arange(screens_n) + 0.5) * L / screens_n
    prof = cn2.layered(z, [cn2_value * L / screens_n] * screens_n, [0.0] * screens_n)
    rng = np.random.default_rng(seed)
    ref = U.uplink(f, prof, rng=rng, top=L, method="fft")
    vals = [ref.scintillation_index] + [U.uplink(f, prof, rng=rng, top=L, method="fft", reference=ref)
                                        .scintillation_index for _ in range(count - 1)]
    fx = np.fft.fftfreq(n, dx)
    grid = sum(U.thin_screen_scintillation(
        screens.screen_model(n, dx, layer.r0, method="fft", wavelength=LAM_SCREEN).lattice_weights,
        fx[None, :], fx[:, None], LAM_SCREEN, L - layer.z) for layer in ref.layers)
    k = 2 * math.pi / LAM_SCREEN
    return dict(L=L, screens=screens_n, mean=float(np.mean(vals)), se=float(np.std(vals, ddof=1) / math.sqrt(count)),
                grid=grid, rytov=1.23 * cn2_value * k ** (7 / 6) * L ** (11 / 6), count=count)


def _hv57_uplink(count: int, seed: int) -> dict:
    """HV5/7 (5 equivalent layers, zenith) from a 15 cm Gaussian sub-aperture beam to 20 km:
    ``count`` realisations; core-averaged σ_I² and the ensemble index near the axis."""
    from atmosphere import cn2
    from lightsail import uplink as U
    from waveoptics import Grid, gaussian

    lam, w0 = 1.064e-6, 0.15
    prof = cn2.equivalent_layers(cn2.hv57(), 5)
    f = gaussian(Grid((256, 256), 0.01), lam, w0=w0)
    rng = np.random.default_rng(seed)
    first = U.uplink(f, prof, rng=rng, top=20e3)
    runs = [first] + [U.uplink(f, prof, rng=rng, top=20e3, reference=first) for _ in range(count - 1)]
    near = f.grid.r2() <= (0.1 * w0) ** 2
    ratio = np.array([r.field.intensity[near] / r.vacuum.field.intensity[near] for r in runs])
    core = np.array([r.scintillation_index for r in runs])
    return dict(result=first, count=count, core_mean=float(core.mean()),
                core_se=float(core.std(ddof=1) / math.sqrt(count)),
                on_axis=float(np.mean(ratio**2) / np.mean(ratio) ** 2 - 1),
                theory_on_axis=cn2.rytov_variance_gaussian_uplink(prof, lam, w0=w0, target_range=20e3),
                r0=cn2.fried_parameter(prof, lam))


def _scintillation_checks(rows) -> list:
    out = []
    for r in rows:
        tol = 3 * r["se"] + 0.5 * r["grid"] ** 2
        out.append((r["L"], check_close(f"σ_I² behind a thin screen, L = {r['L']:g} m (plane wave, r0 = {r['r0'] * 100:g} cm, "
                               "N = 256, 5 mm)", r["mean"], r["grid"], tol,
                               source=_RYTOV + ", on the screen's FFT lattice",
                               why=f"3 standard errors over {r['count']} seeded realisations + σ_I⁴/2, the next "
                                   "(log-normal) order exp(σ²) − 1 − σ²")))
    return sweep("σ_I² behind one thin screen vs first-order Rytov on the grid's lattice", "distance L [m]", out)


def _plot_scintillation(rows, path: Path) -> Path:
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(6, 6), layout="constrained")
    ax, ax2 = fig.subplots(2, 1, sharex=True, height_ratios=(2, 1))
    L = np.array([r["L"] for r in rows])
    mean, se, grid = (np.array([r[k] for r in rows]) for k in ("mean", "se", "grid"))
    ax.errorbar(L, mean, yerr=3 * se, fmt="o", capsize=3, label="split-step (mean ± 3 s.e.)")
    ax.plot(L, grid, "k-", label="Rytov thin screen on the grid's lattice")
    ax.plot(L, [r["continuum"] for r in rows], "k--", lw=0.8, label="Rytov continuum (closed form)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylabel("scintillation index σ_I²")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax2.errorbar(L, mean / grid, yerr=3 * se / grid, fmt="o", capsize=3)
    ax2.axhline(1.0, color="k", lw=0.8)
    ax2.set_xlabel("distance L from screen to observation plane [m]")
    ax2.set_ylabel("split-step / theory")
    ax2.grid(alpha=0.3, which="both")
    fig.savefig(path, dpi=150)
    return path


def _piston_strehl(variances, draws: int, seed: int) -> list:
    """Mean on-axis Strehl with independent pistons (K = 19) vs the exact expectation."""
    from lightsail import uplink as U

    fs = U.focused_segments(aperture_diameter=5.0, segment_size=1.0, wavelength=LAM_SCREEN, z=1e4,
                            sail_diameter=0.006, n=96, n_out=64, rings=2)
    K, ids, t = fs.aperture.n_segments, fs.aperture.segment_ids, fs.aperture.transmission
    a = np.array([t[ids == j].sum() for j in range(K)])
    on0 = fs.efficiency()[1]
    rng = np.random.default_rng(seed)
    rows = []
    for v in variances:
        sd = math.sqrt(v) * LAM_SCREEN / (2 * math.pi)
        s = np.array([fs.efficiency(piston=rng.normal(0, sd, K))[1] / on0 for _ in range(draws)])
        rows.append(dict(variance=v, mean=float(s.mean()), se=float(s.std(ddof=1) / math.sqrt(draws)),
                         expect=U.piston_strehl_expectation(v, a),
                         limit=math.exp(-v) + (1 - math.exp(-v)) / K, K=K, draws=draws,
                         area_ratio=float(np.sum(a**2) / np.sum(a) ** 2 * K),
                         area_spread=(float(a.min() / a.mean() - 1), float(a.max() / a.mean() - 1))))
    return rows


def _correlated(draws: int, seed: int) -> dict:
    """Sail power with lattice-model pistons (K = 7, r0 = 2.5 s) vs Σ e^{−D/2} ∫U_j U_l*."""
    from atmosphere.segments import segment_draws
    from lightsail import uplink as U

    fs = U.focused_segments(aperture_diameter=3.0, segment_size=1.0, wavelength=LAM_SCREEN, z=1e4,
                            sail_diameter=0.006, n=96, n_out=64, rings=1)
    D = U.piston_structure_matrix(fs.aperture.centers, 1.0, 2.5)
    expect = U.correlated_piston_expectation(fs.segment_fields(), D, fs.mask, fs.plan.output_grid.dx)
    X = segment_draws(fs.aperture.centers, 1.0, 2.5, math.inf, np.random.default_rng(seed),
                      wavelength=LAM_SCREEN, count=draws)
    eta = np.array([fs.efficiency(piston=x[:, 0])[0] for x in X])
    return dict(mean=float(eta.mean()), se=float(eta.std(ddof=1) / math.sqrt(draws)), expect=expect,
                vacuum=fs.efficiency()[0], d_neighbour=float(D[0, 1]), draws=draws)


def _launch_eta(sizes, draws: int, seed: int) -> list:
    """η_a of the 4 km projector (HV5/7 zenith r0 at 1060 nm), AO on piston/tip/tilt
    leaving λ/20 piston and 0.05 λ/s tilt noise per segment."""
    from atmosphere import cn2
    from lightsail import uplink as U

    lam = LAUNCH["wavelength"]
    r0 = cn2.fried_parameter(cn2.hv57(), lam)
    rng = np.random.default_rng(seed)
    rows = []
    for s, n in sizes:
        res = U.atmospheric_eta_a(segment_size=s, r0=r0, rng=rng, draws=draws, piston_noise=lam / 20,
                                  tilt_noise=0.05 * lam / s, n=n, **LAUNCH)
        rows.append(dict(s=s, n=n, r0=r0, res=res))
    return rows


def _small_segment_eta(r0: float, variance: float, sizes=(0.05, 0.1, 0.2, 0.3, 0.5)) -> list:
    """η_a = intra-segment Strehl × exp(−σ²) where the segment halo misses the sail
    (extended Maréchal, as atmosphere.segments.SegmentErrors.eta_a)."""
    from atmosphere.segments import intrasegment_strehl

    return [(s, intrasegment_strehl(s, r0, 3) * math.exp(-variance)) for s in sizes]


def _launch_piston_check(draws: int, seed: int, n: int) -> dict:
    """4 km aperture, 400 m segments, AO leaving only white piston noise λ/8: the lattice
    ratio from atmospheric_eta_a vs the exact independent-piston expectation."""
    from lightsail import uplink as U

    lam = LAUNCH["wavelength"]
    res = U.atmospheric_eta_a(segment_size=400.0, r0=0.1222, rng=np.random.default_rng(seed), draws=draws,
                              piston_noise=lam / 8, n=n, **LAUNCH)
    fs = U.focused_segments(segment_size=400.0, n=n, **LAUNCH)
    K = fs.aperture.n_segments
    D = 2 * (2 * math.pi / 8) ** 2 * (1 - np.eye(K))
    expect = U.correlated_piston_expectation(fs.segment_fields(), D, fs.mask, fs.plan.output_grid.dx)
    return dict(ratio=res.lattice_ratio, se=res.lattice_ratio_error, expect=expect / res.eta_vacuum, K=K,
                draws=draws)


def _plot_eta(rows, path: Path) -> Path:
    from atmosphere.segments import intrasegment_strehl
    from matplotlib.figure import Figure as MplFigure

    r0 = rows[0]["r0"]
    fig = MplFigure(figsize=(10, 4.2), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    s = np.array([r["s"] for r in rows])
    ratio = np.array([r["res"].lattice_ratio for r in rows])
    err = np.array([r["res"].lattice_ratio_error for r in rows])
    mar = np.array([r["res"].marechal_ratio for r in rows])
    ax1.errorbar(s, ratio, yerr=3 * err, fmt="o", capsize=3, label="<η_atm/η_vac>, 4 km aperture (± 3 s.e.)")
    ax1.plot(s, mar, "k--", label="coherent fraction exp(−σ²_segments)")
    ax1.set_xscale("log")
    ax1.set_xlabel("segment size s (flat to flat) [m]")
    ax1.set_ylabel("lattice factor of η_a")
    ax1.grid(alpha=0.3, which="both")
    ax1.legend(fontsize=8)
    grid = np.geomspace(0.02, 2.0, 200)
    intra = np.array([intrasegment_strehl(x, r0, 3) for x in grid])
    ax2.semilogx(grid, intra, "k-", label="intra-segment Strehl exp(−Δ3 (1.05 s/r0)^(5/3))")
    ax2.semilogx(grid, intra * mar.mean(), "C1-", label="× coherent fraction of the AO noise")
    ax2.axvline(r0, color="0.5", ls=":", label=f"r0 = {r0 * 100:.1f} cm (HV5/7, zenith, 1060 nm)")
    ax2.set_xlabel("segment size s [m]")
    ax2.set_ylabel("η_a")
    ax2.set_ylim(0, 1.02)
    ax2.grid(alpha=0.3, which="both")
    ax2.legend(fontsize=8)
    fig.savefig(path, dpi=150)
    return path


def _plot_piston(rows, path: Path) -> Path:
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(6, 4.2), layout="constrained")
    ax = fig.subplots()
    v = np.array([r["variance"] for r in rows])
    ax.errorbar(v, [r["mean"] for r in rows], yerr=[3 * r["se"] for r in rows], fmt="o", capsize=3,
                label=f"simulated, K = {rows[0]['K']} (± 3 s.e.)")
    vv = np.linspace(0, v.max() * 1.1, 100)
    K = rows[0]["K"]
    ax.plot(vv, np.exp(-vv) + (1 - np.exp(-vv)) / K, "k-", label="e^(−σ²) + (1 − e^(−σ²))/K")
    ax.plot(vv, np.exp(-vv), "k:", label="Maréchal e^(−σ²)")
    ax.set_xlabel("segment piston phase variance σ² [rad²]")
    ax.set_ylabel("mean on-axis Strehl")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=150)
    return path


def _scintillation_section(res: CaseResult, out_dir: Path, quick: bool) -> tuple:
    """Thin-screen and extended-path scintillation against Rytov theory."""
    Ls = (50.0, 200.0, 800.0) if quick else (25.0, 50.0, 100.0, 200.0, 400.0, 800.0, 1600.0)
    scint = [_scintillation(L, 10 if quick else 40, 1000 + i) for i, L in enumerate(Ls)]
    res.checks += _scintillation_checks(scint)
    ext = _extended_path(6 if quick else 30, 3000)
    res.checks.append(check_close(f"σ_I², plane wave through {ext['screens']} screens over {ext['L']:g} m "
                                  "(uniform Cn²)", ext["mean"], ext["grid"], 3 * ext["se"] + 0.5 * ext["grid"] ** 2,
                                  source=_RYTOV + ", summed over independent screens (L − z_i to the end)",
                                  why=f"3 standard errors over {ext['count']} realisations + σ⁴/2 (next order)"))
    res.notes.append(f"Extended path: the {ext['screens']}-screen first-order sum {ext['grid']:.4g} vs the continuum "
                     f"plane-wave Rytov 1.23 Cn² k^(7/6) L^(11/6) = {ext['rytov']:.4g} (ratio "
                     f"{ext['grid'] / ext['rytov']:.3f}): the difference is the discretisation of the path into "
                     "thin screens (Schmidt 2010 §9.5) and the grid's Nyquist cut, not the propagation.")
    return ext, scint


def _hv57_section(res: CaseResult, out_dir: Path, quick: bool, scint) -> dict:
    """The HV5/7 uplink layer table and the strong-scintillation rows (notes)."""
    hv = _hv57_uplink(4 if quick else 40, 5000)
    hvr = hv["result"]
    res.tables.append(("HV5/7 uplink, 5 equivalent layers, zenith, 1064 nm, Gaussian w0 = 15 cm, top 20 km "
                       "(first realisation)", ["height [m]", "z [m]", "r0_i [m]", "OPD rms [m]", "phase rms [rad]",
                                             "lost fraction", "Maréchal exp(−σ²) over beam"],
                       [[x.height, x.z, x.r0, x.opd_rms, x.phase_rms, x.lost_fraction, x.marechal]
                        for x in hvr.layers]))
    res.notes.append(f"HV5/7 uplink (r0 = {hv['r0'] * 100:.2f} cm), {hv['count']} realisations: σ_I² over the "
                     f"beam core at 20 km = {hv['core_mean']:.3g} ± {hv['core_se']:.2g}; ensemble index within "
                     f"0.1 w0 of the axis = {hv['on_axis']:.3g}; Andrews & Phillips' on-axis weak-fluctuation uplink "
                     f"index for the same 5 layers = {hv['theory_on_axis']:.3g} (for scale, not checked: σ_I² near 1 "
                     "is outside the weak-fluctuation theory, and the core average includes the off-axis rise). "
                     f"Absorbed fraction {hvr.propagation.absorbed_fraction:.2g}.")
    strong = [_scintillation(L, 6 if quick else 20, 2000 + i, r0=0.05) for i, L in enumerate((12.5, 100.0))]
    res.figures.append(Figure(str(_plot_scintillation(scint, out_dir / "uplink_scintillation.png")),
                              "Scintillation index behind one thin Kolmogorov screen (plane wave, r0 = 40 cm at 1 µm) "
                              "vs distance: split-step points should sit on the solid curve (Rytov on the grid's "
                              "frequencies); the dashed continuum curve departs where the Fresnel zone √(λL) nears "
                              "the pixel (frequencies above Nyquist are missing from the grid)."))
    res.tables.append(("Thin-screen scintillation", ["L [m]", "σ_I² split-step", "± s.e.", "Rytov (grid)",
                                                     "Rytov (continuum)", "ratio to grid", "absorbed fraction"],
                       [[r["L"], r["mean"], r["se"], r["grid"], r["continuum"], r["mean"] / r["grid"],
                         r["absorbed"]] for r in scint + strong]))
    res.notes.append("Thin-screen table, last two rows (r0 = 5 cm, not checked): there the phase differs by "
                     "0.38 rad rms between neighbouring pixels and at L = 12.5 m the Fresnel zone √(λL) is "
                     f"0.7 pixel; the split-step gives {strong[0]['mean'] / strong[0]['grid']:.3f} × the "
                     "first-order theory (±" f"{strong[0]['se'] / strong[0]['grid']:.3f}) at 12.5 m and "
                     f"{strong[1]['mean'] / strong[1]['grid']:.3f} at 100 m. The first-order expansion "
                     "exp(iφ) ≈ 1 + iφ on the sampled lattice is what fails (the deficit shrinks to < 1 % at "
                     "r0 = 20 cm and is within the standard error at 40 cm).")
    return hvr


def _piston_section(res: CaseResult, out_dir: Path, quick: bool) -> None:
    """Mean on-axis Strehl with independent segment pistons (Troy & Chanan 2003)."""
    pist = _piston_strehl((0.5, 2.0) if quick else (0.1, 0.5, 1.0, 2.0, 4.0), 80 if quick else 400, 77)
    res.checks += sweep(f"mean on-axis Strehl, K = {pist[0]['K']} segments, independent pistons", "piston variance "
                        "σ² [rad²]", [(r["variance"], check_close(
                            f"mean on-axis Strehl, K = {r['K']} segments, independent pistons σ² = "
                            f"{r['variance']:g} rad²", r["mean"], r["expect"], 3 * r["se"],
                            source=_TROY + "; e^(−σ²) + (1 − e^(−σ²)) Σa²/(Σa)²",
                            why=f"3 standard errors over {r['draws']} seeded draws")) for r in pist])
    lo, hi = pist[0]["area_spread"]
    res.checks.append(regression_note(
        f"K Σa²/(Σa)² of the {pist[0]['K']} pixelised segments (1 for equal areas)", pist[0]["area_ratio"],
        reference=1.0, source="sampled segment areas a_j of the 96-px aperture",
        why=f"a property of the sampled geometry, not of a computation: the areas differ by {lo * 100:+.1f} % to "
            f"{hi * 100:+.1f} % from their mean, which enters Σa²/(Σa)² at second order; the expectation above "
            "uses the actual a_j"))
    res.figures.append(Figure(str(_plot_piston(pist, out_dir / "uplink_piston_strehl.png")),
                              "Mean on-axis Strehl of a 19-segment aperture with independent Gaussian segment "
                              "pistons: points on the solid curve; the halo term (1 − e^(−σ²))/K lifts it above "
                              "Maréchal at large σ²."))


def _eta_section(res: CaseResult, out_dir: Path, quick: bool) -> tuple:
    """Correlated pistons, the launch η_a lattice factor and the small-segment η_a."""
    cor = _correlated(100 if quick else 400, 91)
    res.checks.append(check_close("power on the sail with lattice-model pistons (K = 7, r0 = 2.5 s)",
                                  cor["mean"], cor["expect"], 3 * cor["se"],
                                  source=_TROY + " with D_jl from piston_structure_function (independent quadrature)",
                                  why=f"3 standard errors over {cor['draws']} seeded draws", unit="W/W"))
    eta_rows = _launch_eta(((400.0, 256), (200.0, 256)) if quick else ((400.0, 256), (200.0, 256), (100.0, 512)),
                           3 if quick else 8, 4242)
    res.checks += sweep("η_a lattice factor ≥ coherent fraction e^(−σ²)", "segment size s [m]", [
        (r["s"], check_bound(f"η_a lattice factor ≥ coherent fraction, s = {r['s']:g} m "
                             f"({r['res'].n_segments} segments)", r["res"].lattice_ratio + 3 * r["res"].lattice_ratio_error,
                             r["res"].marechal_ratio, upper=False,
                             source="the halo of uncorrelated residuals adds power: <η>/η_vac >= e^(−σ²) "
                                    "(Troy & Chanan 2003)",
                             why="3 standard errors of the mean ratio")) for r in eta_rows])
    lp = _launch_piston_check(6 if quick else 20, 4343, 128 if quick else 256)
    res.checks.append(check_close(f"η_atm/η_vac, 4 km aperture, {lp['K']} segments of 400 m, white piston noise λ/8",
                                  lp["ratio"], lp["expect"], 3 * lp["se"],
                                  source=_TROY + ": e^(−σ²)|ΣU_j|² + (1 − e^(−σ²)) Σ|U_j|² over the sail, "
                                                 "segment fields propagated one by one",
                                  why=f"3 standard errors over {lp['draws']} seeded draws"))
    res.figures.append(Figure(str(_plot_eta(eta_rows, out_dir / "uplink_eta_a.png")),
                              "Left: lattice factor of η_a for the 4 km projector at the 1.9e8 m start (AO leaves "
                              "λ/20 piston and 0.05 λ/s tilt noise per segment): above the coherent fraction by the "
                              "halo each segment puts on the 2 m sail (λz/s). Right: the intra-segment residual "
                              "dominates: η_a is near 0 for s ≫ r0 and reaches ~0.5 only for s ≈ 2.5 r0 ≈ 0.3 m."))
    small = _small_segment_eta(eta_rows[0]["r0"], eta_rows[-1]["res"].segment_variance)
    res.notes.append("η_a with segments near r0 (not griddable on 4 km: K ≈ 1e8–1e9): the halo λz/s of each segment is "
                     "then ≫ the 2 m sail, so the lattice factor is the coherent fraction exp(−σ²) "
                     f"(σ² = {eta_rows[-1]['res'].segment_variance:.3f} rad² from the AO noise above) and "
                     "η_a = exp(−Δ3 (1.05 s/r0)^(5/3)) exp(−σ²): " +
                     ", ".join(f"s = {x * 100:g} cm: {v:.3f}" for x, v in small) + ".")
    res.meta["small_segment_eta_a"] = small
    res.tables.append(("η_a of the 4 km projector (HV5/7 zenith, 1060 nm)",
                       ["segment size [m]", "segments", "η_vac", "lattice ratio", "± s.e.", "exp(−σ²)",
                        "intra Strehl", "η_a"],
                       [[r["s"], r["res"].n_segments, r["res"].eta_vacuum, r["res"].lattice_ratio,
                         r["res"].lattice_ratio_error, r["res"].marechal_ratio, r["res"].intra_strehl,
                         r["res"].eta_a] for r in eta_rows]))
    res.notes.append(f"HV5/7 zenith r0 at 1060 nm = {eta_rows[0]['r0'] * 100:.2f} cm; D/r0 = "
                     f"{LAUNCH['aperture_diameter'] / eta_rows[0]['r0']:.3g}. Segments that the 2-D grid resolves "
                     "on a 4 km aperture (≥ 100 m) are ~1000 r0 wide, so their intra-segment Strehl is 0: a "
                     "piston/tip/tilt AO per segment only helps when segments are ~r0.")
    return cor, eta_rows


def run(out_dir: Path, quick: bool) -> CaseResult:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    res = CaseResult(AREA, TITLE)
    ext, scint = _scintillation_section(res, out_dir, quick)
    hvr = _hv57_section(res, out_dir, quick, scint)
    _piston_section(res, out_dir, quick)
    cor, eta_rows = _eta_section(res, out_dir, quick)
    res.meta.update(dict(quick=quick, launch=LAUNCH, correlated=cor, extended_path=ext,
                         hv57_plan=hvr.plan.table(), hv57_layers=[l.as_dict() for l in hvr.layers],
                         eta=[dict(r["res"].as_dict(), segment_size_m=r["s"]) for r in eta_rows]))
    return res
