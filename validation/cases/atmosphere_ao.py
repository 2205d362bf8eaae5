"""Atmosphere / AO: Noll residuals with exact constants (vs Noll's printed table and
seeded screens), numerical Strehl vs Maréchal, and the segment-lattice piston model
vs r0-resolved screens, with the η_a estimate it gives for a segmented projector."""

import math

import numpy as np

from atmosphere import ao, screens, segments, zernike
from atmosphere.spectra import phase_psd
from validation.framework import CaseResult, Figure, check_close, sweep

AREA = "Atmosphere"
TITLE = "AO residuals: Noll modes, Strehl, segment-lattice statistics"
__all__ = ["AREA", "TITLE", "run"]

Z = 4.0
SE_WHY = "4 standard errors of the mean over the seeded draws (two-sided)"
NOLL = "Noll (1976) eq. (A2) with the exact C_Φ = 0.0228956 (K = 2.246065), Δ_1 = 1.032422"
JS = (1, 2, 3, 4, 6, 10, 15, 21)


def _pupil(n):
    """Pixel centres [pupil radii] of an n-pixel pupil and their area fractions."""
    c = (np.arange(n) - (n - 1) / 2) / (n / 2)
    x, y = np.meshgrid(c, c)
    s = (np.arange(8) - 3.5) / 8 * (2 / n)
    w = sum((np.hypot(x + a, y + b) <= 1).astype(float) for a in s for b in s) / 64
    sel = w > 0
    return x[sel], y[sel], w[sel]


def _noll_section(result, quick):
    count, n = (2000, 24) if quick else (8000, 32)
    x, y, w = _pupil(n)
    D, r0 = 1.0, 0.1
    X, Y = x * D / 2, y * D / 2
    phase = ao.point_screens(X, Y, r0, np.random.default_rng([51, int(quick)]), count)
    rows, quads, draws = [], [], []
    for J in JS:
        res = zernike.remove_modes(phase, X, Y, D / 2, J, weights=w)
        v = np.sum(w * res**2, axis=-1) / w.sum() / (D / r0) ** (5 / 3)
        mean, se = v.mean(), v.std(ddof=1) / math.sqrt(count)
        exact, printed = zernike.noll_residual(J), zernike.NOLL_TABLE_IV[J - 1]
        quad = zernike.residual_quadrature(J, D, lambda f: phase_psd(f, r0)) / (D / r0) ** (5 / 3)
        rows.append([J, f"{exact:.5f}", str(printed), f"{100 * (printed / exact - 1):+.2f} %",
                     f"{mean:.5f} ± {se:.5f}", f"{100 * (mean / exact - 1):+.2f} %"])
        quads.append((J, check_close(f"Δ_{J}: Gamma-function closed form vs direct spectral quadrature",
                                     quad, exact, 1e-7, kind="rel", source="Noll (1976) eqs. (8), (13)",
                                     why="quadrature accurate to ~1e-9")))
        draws.append((J, check_close(
            f"Δ_{J}: {count} exact Kolmogorov screens ({n}-px pupil, D/r0 = 10) vs exact", mean, exact,
            Z * se + 0.008 * exact, source=NOLL,
            why=SE_WHY + " + 0.8 % sampled-pupil bias (exact expectation of the estimator: < 0.7 % at 24 px)")))
    result.checks += sweep("Noll residual Δ_J: closed form vs direct spectral quadrature", "modes removed J", quads)
    result.checks += sweep(f"Noll residual Δ_J: {count} seeded Kolmogorov screens vs the closed form",
                           "modes removed J", draws)
    result.tables.append(("Residual variance after J Noll modes, Δ_J / (D/r0)^(5/3): exact vs Noll's Table IV "
                          "vs seeded screens (mean ± SE)",
                          ["J", "exact", "Noll printed", "printed/exact − 1", "measured", "measured/exact − 1"], rows))
    result.notes.append(f"Noll's printed K = {zernike.NOLL_K_PRINTED} is {100 * (zernike.NOLL_K_PRINTED / zernike.NOLL_K_EXACT - 1):.2f} % "
                        f"above the exact K = {zernike.NOLL_K_EXACT:.6f} (C_Φ 2^(−5/3) π^(8/3) Γ(14/3)); his "
                        "Table IV is instead 0.1–0.5 % below the exact Δ_J (Δ_1 = 1.0299 vs 1.032422), consistent "
                        "with neither constant.")
    result.meta["noll"] = {"screens": count, "pupil_px": n, "method": "exact covariance draws (ao.point_screens)"}


def _strehl_section(result, out_dir):
    n = 32
    c = (np.arange(n) - (n - 1) / 2) / n
    xx, yy = np.meshgrid(c, c)
    A = (np.hypot(xx, yy) <= 0.5).astype(float)
    sel = A > 0
    base = np.zeros((n, n))
    base[sel] = ao.point_screens(xx[sel], yy[sel], 0.1, np.random.default_rng(52), 1)[0]
    base = ao.remove_aperture_modes(base, xx, yy, 0.5, "tiptilt", weights=A)
    base /= math.sqrt(ao.weighted_variance(base[sel]))
    sigmas = np.geomspace(0.02, 1.2, 24)
    S = np.array([ao.numerical_strehl(s * base, A, pad=4) for s in sigmas])
    p = base[sel] - base[sel].mean()
    kappa = np.mean(p**4) / np.mean(p**2) ** 2
    points = []
    for s, val in zip(sigmas, S):
        if s <= 0.3:
            points.append((s, check_close(
                f"numerical Strehl vs exp(−σ²), tilt-removed Kolmogorov phase, σ = {s:.3f} rad", val,
                math.exp(-s * s), abs(kappa - 3) * s**4 / 12 + 0.2 * s**6,
                source="Maréchal; Mahajan JOSA 73, 860 (1983): S = e^(−σ²) + (κ−3)σ⁴/12 + O(σ⁶)",
                why=f"4th-order Taylor difference for this phase's kurtosis κ = {kappa:.3f}, plus an O(σ⁶) bound")))
    result.checks += sweep("numerical Strehl vs Maréchal exp(−σ²) with the kurtosis term", "phase rms σ [rad]",
                           points)
    result.tables.append(("Numerical Strehl vs Maréchal (one tilt-removed Kolmogorov phase, 32-px pupil, pad 4)",
                          ["σ [rad]", "numerical S", "exp(−σ²)", "S − exp(−σ²)", "(κ−3)σ⁴/12"],
                          [[f"{s:.3f}", f"{v:.6f}", f"{math.exp(-s * s):.6f}", f"{v - math.exp(-s * s):+.2e}",
                            f"{(kappa - 3) * s**4 / 12:+.2e}"] for s, v in zip(sigmas, S) if 0.05 <= s <= 0.6]))
    fig = _strehl_figure(sigmas, S, kappa)
    path = out_dir / "strehl_vs_marechal.png"
    fig.savefig(path, dpi=150)
    result.figures.append(Figure(str(path), (
        "Numerical Strehl (peak of the 4×-padded FFT far field) of one tilt-removed Kolmogorov phase scaled to "
        "rms σ, against Maréchal exp(−σ²). Lower panel: |S − exp(−σ²)| follows the σ⁴ line (κ−3)σ⁴/12 set "
        "by the phase's kurtosis — the approximation is exact to second order and good to ~1e-3 at σ = 0.3.")))


def _strehl_figure(sigmas, S, kappa):
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(6.4, 6.4))
    ax, bx = fig.subplots(2, 1, sharex=True)
    ax.plot(sigmas, S, "o", label="numerical (FFT peak)")
    ax.plot(sigmas, np.exp(-sigmas**2), "k-", label="Maréchal exp(−σ²)")
    ax.plot(sigmas, 1 - sigmas**2, "k:", label="1 − σ²")
    ax.set_ylabel("Strehl ratio")
    ax.set_ylim(0, 1.05)
    ax.legend()
    bx.loglog(sigmas, np.abs(S - np.exp(-sigmas**2)), "o", label="|S − exp(−σ²)|")
    bx.loglog(sigmas, abs(kappa - 3) * sigmas**4 / 12, "k--", label=f"|κ−3| σ⁴/12, κ = {kappa:.2f}")
    bx.set_xlabel("phase rms σ [rad]")
    bx.set_ylabel("difference")
    bx.legend()
    return fig


def _pairs(c, dist):
    r = np.hypot(*(c[:, None, :] - c[None, :, :]).transpose(2, 0, 1))
    return np.nonzero(np.isclose(r, dist))


def _segment_section(result, out_dir, quick):
    n, dx, s, r0, L0 = 64, 0.01, 0.08, 0.025, 10.0
    count, draws = (200, 600) if quick else (1500, 6000)
    c = segments.hexagonal_lattice(2, s)
    x = (np.arange(n) - n / 2) * dx
    X, Y = np.meshgrid(x, x)
    W = segments.segment_weights(X, Y, c, s)
    W /= W.sum(axis=(1, 2), keepdims=True)
    P = np.einsum("knm,snm->sk", W, screens.phase_screens(n, dx, r0, np.random.default_rng([53, int(quick)]),
                                                         count=count, L0=L0))
    Q = segments.segment_draws(c, s, r0, L0, np.random.default_rng([54, int(quick)]), wavelength=2 * np.pi,
                               count=draws)[..., 0]
    dists = np.array([1.0, math.sqrt(3), 2.0, math.sqrt(7), 3.0, 2 * math.sqrt(3), math.sqrt(13), 4.0]) * s
    dists = np.array([d for d in dists if len(_pairs(c, d)[0])])
    model = segments.piston_structure_function(np.stack([dists, 0 * dists], -1), s, r0, L0)
    C = screens.expected_filtered_covariance(screens.screen_model(n, dx, r0, L0=L0), W)
    screen_exact = np.array([np.mean(C[i, i] + C[j, j] - 2 * C[i, j]) for i, j in (_pairs(c, d) for d in dists)])
    expect = {"r0-resolved screens": (screen_exact, "exact mean of the screens' pixel-weighted pistons, "
                                                    "Σ W_k |ŵ_i − ŵ_j|² over the sampled frequencies"),
              "lattice draws": (model, "D_p = 2∫Φ|Ŝ_hex|²(1 − cos 2πf·d) d²f (the draws' mean by construction)")}
    meas, per_draw = {}, {}
    for label, data in (("r0-resolved screens", P), ("lattice draws", Q)):
        v = np.stack([((data[:, i] - data[:, j]) ** 2).mean(1) for i, j in (_pairs(c, d) for d in dists)], 1)
        per_draw[label] = v
        m, e = v.mean(0), v.std(0, ddof=1) / math.sqrt(len(v))
        meas[label] = (m, e)
        ref_all, src = expect[label]
        result.checks += sweep(f"segment piston D_p, {label} vs its exact expectation", "separation d / pitch", [
            (d / s, check_close(f"segment piston D_p at {d / s:.3f} pitches: {label} vs its exact expectation", mm,
                                ref, Z * ee, source=src + ", von Kármán L0 = 10 m", why=SE_WHY, unit="rad²"))
            for d, mm, ee, ref in zip(dists, m, e, ref_all)])
    result.checks += sweep("exact screen-piston expectation / hexagon quadrature", "separation d / pitch", [
        (d / s, check_close(
            f"exact screen-piston expectation / hexagon quadrature at {d / s:.3f} pitches", ex / ref, 1.0, 5e-3,
            source="expected_filtered_covariance vs piston_structure_function (independent quadratures)",
            why="pixelised hexagons and no power above Nyquist: derived 0.997-0.999; no sampling error"))
        for d, ref, ex in zip(dists, model, screen_exact)])
    (ms, es), (mq, eq) = meas["r0-resolved screens"], meas["lattice draws"]
    result.tables.append(("Segment piston D_p: measured / model ± SE (19 hexagons, von Kármán L0 = 10 m)",
                          ["d / pitch", "model [rad²]", "screens: exact / model", "r0-resolved screens",
                           "lattice draws"],
                          [[f"{d / s:.3f}", f"{ref:.2f}", f"{ex / ref:.4f}", f"{a / ref:.3f} ± {b / ref:.3f}",
                            f"{c2 / ref:.3f} ± {e2 / ref:.3f}"]
                           for d, ref, ex, a, b, c2, e2 in zip(dists, model, screen_exact, ms, es, mq, eq)]))
    rho = np.corrcoef(per_draw["lattice draws"].T)
    result.notes.append(f"The rows of the D_p table are not independent: per-draw D_p at 1 and {dists[-1] / s:.2f} "
                        f"pitches correlate at {rho[0, -1]:.2f} (lattice draws), so a low fluctuation (e.g. 0.94-0.96 "
                        "at 200 screens / 600 draws) shows in every row at once.")
    _plain_lattice_note(result, s, r0)
    fig = _segment_figure(dists / s, model, meas, s, r0, L0)
    path = out_dir / "segment_piston_structure_function.png"
    fig.savefig(path, dpi=150)
    result.figures.append(Figure(str(path), (
        f"Segment-piston structure function for 19 hexagonal segments (s = {s * 100:.0f} cm flat-to-flat, "
        f"r0 = {r0 * 100:.1f} cm, L0 = {L0:g} m): hexagon-filter quadrature (line), pistons averaged from "
        f"{count} r0-resolved screens (atmosphere.screens, 1 cm pixels) and {draws} segment-lattice draws "
        "(points ± standard error). Look for the points on the line: the lattice model reproduces what the "
        "resolved screens give without resolving r0.")))


def _plain_lattice_note(result, s, r0):
    plain = segments.lattice_structure_function(segments.Lattice(s), (16, 16), np.array([[1, 0]]), s, r0)
    kol = float(segments.piston_structure_function(np.array([s, 0.0]), s, r0))
    result.notes.append(f"Kolmogorov, nearest neighbour: a plain FFT lattice draw (16² patch) gives "
                        f"{plain[0] / kol:.3f} of D_p; the randomised low-order cells of segment_draws restore it "
                        "(tests/atmosphere/test_segments.py).")


def _segment_figure(d, model, meas, s, r0, L0):
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(6.4, 4.6))
    ax = fig.subplots()
    ax.plot(d, model, "k-", label="model: 2∫Φ|Ŝ_hex|²(1−cos) d²f")
    for (label, (m, e)), mk, off in zip(meas.items(), ("o", "s"), (-0.03, 0.03)):
        ax.errorbar(d + off, m, yerr=e, fmt=mk, capsize=3, label=label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("segment separation d / pitch")
    ax.set_ylabel("D_p(d) [rad²]")
    ax.set_title(f"s = {s * 100:.0f} cm, r0 = {r0 * 100:.1f} cm, L0 = {L0:g} m")
    ax.legend()
    return fig


def _eta_section(result, quick):
    r0, L0, lam = 0.12, 30.0, 1.064e-6
    rows = []
    for s in (0.05, 0.1, 0.2, 0.5, 1.0):
        v = [segments.intrasegment_variance(s, r0, J, shape=sh) for J, sh in
             ((1, "circle"), (1, "hexagon"), (3, "circle"), (3, "hexagon"))]
        rows.append([f"{s:g}"] + [f"{x:.3f}" for x in v] + [f"{math.exp(-v[3]):.3f}"])
    result.tables.append((f"Intra-segment residual σ² [rad²], r0 = {r0 * 100:.0f} cm at 1064 nm, Kolmogorov: "
                          "Noll (equal-area circle) vs the hexagon by quadrature",
                          ["segment size [m]", "piston removed, Noll Δ_1", "piston removed, hexagon",
                           "piston+tilt, Noll Δ_3 (Z-tilt)", "piston+G-tilt, hexagon", "exp(−σ²) hexagon G-tilt"],
                          rows))
    rings = 8 if quick else 30
    s = 0.1
    c = segments.hexagonal_lattice(rings, s)
    e = segments.segment_errors(c, s, r0, L0, np.random.default_rng(55), wavelength=lam,
                                piston_noise=10e-9, tilt_noise=0.2e-6)
    # η_a against its expectation from the AO noise rms, computed here: piston k²σ_p², tilt per
    # axis k²σ_θ² <x²> with <x²> = 5 s²/72 over a regular hexagon of flat-to-flat s; the one
    # draw's mean over K segments has per-segment variance 2a² + 4b² (Gaussian squares)
    k = 2 * math.pi / lam
    a_p, b_t = (k * 10e-9) ** 2, (k * 0.2e-6) ** 2 * 5 * s * s / 72
    sd = math.sqrt((2 * a_p**2 + 4 * b_t**2) / len(c))
    expect = math.exp(-segments.intrasegment_variance(s, r0, 3, shape="hexagon") - (a_p + 2 * b_t))
    result.checks.append(check_close(
        f"η_a of the example ({len(c)} segments) vs exp(−σ²_intra − k²σ_p² − 2k²σ_θ² 5s²/72)", e.eta_a, expect,
        Z * sd * expect, source="extended Maréchal; AO noise variance from the piston rms and the hexagon's second "
        "moment <x²> = 5 s²/72 (regular hexagon), σ²_intra by hexagon quadrature",
        why=f"4 standard deviations of one draw's mean noise variance over {len(c)} segments "
            "(Gaussian: var p² = 2σ⁴)"))
    result.notes.append(f"Example, {len(c)} segments of {s * 100:.0f} cm (array {2 * rings * s:.1f} m across), "
                        f"r0 = {r0 * 100:.0f} cm, L0 = {L0:g} m, AO piston error 10 nm rms, tilt error 0.2 µrad rms: "
                        f"σ²_intra = {e.intra_variance:.3f} rad², σ²_segments = {e.segment_phase_variance:.3f} rad², "
                        f"η_a ≈ {e.eta_a:.3f} (extended Maréchal coherent fraction; the exact composition with "
                        "the segmented aperture and propagation belongs to the efficiency cases).")


def run(out_dir, quick: bool) -> CaseResult:
    result = CaseResult(AREA, TITLE)
    _noll_section(result, quick)
    _strehl_section(result, out_dir)
    _segment_section(result, out_dir, quick)
    _eta_section(result, quick)
    return result
