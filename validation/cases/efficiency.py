"""Transfer efficiency: wave-optics eta(z) against Parkin's closed form (seed eqs. 1-6),
the far-field limit of a focused uniform aperture and Slepian's prolate bound, over
alpha = sqrt(2 pi / tau) from 0.3 to 6.

Nothing is tuned. The numerical side (1-D Hankel quadrature, waveoptics.hankel) is
first checked against the Airy encircled energy; then the closed form as printed is
compared with it, with the far-field limit A_s A_b/(lambda z)^2 = alpha^4 and with the
best any illumination can do, lambda_0(c) at c = k a b / z = 2 alpha^2.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from validation.framework import CaseResult, Figure, check_bound, check_close

__all__ = ["AREA", "TITLE", "run"]

AREA = "Transfer efficiency"
TITLE = "Beam transfer efficiency: Hankel wave optics vs Parkin's closed form, far field and Slepian's bound"

GEOM = dict(wavelength=1060e-9, sail_diameter=2.0, aperture_diameter=4000.0)  # seed Table 3, D_b = 4 km
TRUNCATION = 0.89
_SEED = "seed paper eqs. (1)-(6) (Parkin 2018, arXiv:1805.01306)"


def _z_of_alpha(alpha):
    """Invert seed eqs. (1)-(2): z = pi D_s D_b / (4 lambda alpha^2) [m]."""
    return np.pi * GEOM["sail_diameter"] * GEOM["aperture_diameter"] / (4 * GEOM["wavelength"] * alpha**2)


def _best_gaussian(z: float) -> tuple[float, float]:
    """Largest eta over the truncation w/a of a focused Gaussian (bounded scalar search)."""
    from scipy.optimize import minimize_scalar
    from waveoptics.efficiency import transfer_efficiency

    f = lambda t: -transfer_efficiency(z, beam="gaussian", truncation=t, **GEOM).eta
    res = minimize_scalar(f, bounds=(0.2, 3.0), method="bounded", options={"xatol": 1e-4})
    return -float(res.fun), float(res.x)


def _rows(alphas: np.ndarray) -> dict:
    """Every quantity on the alpha grid."""
    from scipy.special import j0, j1
    from waveoptics.closed_form import parkin_efficiency_corrected, parkin_efficiency_from_alpha
    from waveoptics.efficiency import transfer_efficiency
    from waveoptics.prolate import prolate_concentration

    out = {k: [] for k in ("alpha", "z", "printed", "corrected", "uniform", "uniform_err", "airy",
                           "gauss", "best_gauss", "best_t", "prolate", "far")}
    for a in alphas:
        z = float(_z_of_alpha(a))
        uni = transfer_efficiency(z, **GEOM)
        best, t = _best_gaussian(z)
        vals = dict(alpha=a, z=z, printed=parkin_efficiency_from_alpha(a),
                    corrected=parkin_efficiency_corrected(z, **GEOM), uniform=uni.eta,
                    uniform_err=uni.eta_error, airy=1 - j0(2 * a * a) ** 2 - j1(2 * a * a) ** 2,
                    gauss=transfer_efficiency(z, beam="gaussian", truncation=TRUNCATION, **GEOM).eta,
                    best_gauss=best, best_t=t, prolate=prolate_concentration(2 * a * a).eigenvalue,
                    far=a**4)
        for k, v in vals.items():
            out[k].append(float(v))
    return {k: np.array(v) for k, v in out.items()}


def _agreement(alpha, a, b, tol=0.01) -> str:
    """alpha ranges where |a/b - 1| <= tol, as text."""
    ok = np.abs(a / b - 1) <= tol
    if not ok.any():
        return "nowhere"
    runs, start = [], None
    for i, flag in enumerate(ok):
        if flag and start is None:
            start = i
        if (not flag or i == ok.size - 1) and start is not None:
            end = i if flag else i - 1
            runs.append(f"{alpha[start]:.3g}-{alpha[end]:.3g}")
            start = None
    return ", ".join(runs)


def _checks(r: dict) -> list:
    airy = float(np.max(np.abs(r["uniform"] - r["airy"])))
    bound_excess = float(np.max(np.concatenate([r["uniform"], r["gauss"], r["best_gauss"]])
                                - np.tile(r["prolate"], 3)))
    small = 0.05
    from waveoptics.closed_form import parkin_efficiency_from_alpha, parkin_efficiency_corrected
    from waveoptics.efficiency import transfer_efficiency
    from waveoptics.prolate import prolate_concentration
    z_small = float(_z_of_alpha(small))
    num_small = transfer_efficiency(z_small, **GEOM).eta
    corr_dev = float(np.max(np.abs(r["corrected"] / r["prolate"] - 1)))
    return [
        check_close("numerical eta (uniform, focused) vs Airy encircled energy, max |diff| over alpha",
                    airy, 0.0, 1e-9, source="Born & Wolf §8.5.2: 1 - J0^2(v) - J1^2(v), v = 2 alpha^2",
                    why="Filon-Legendre quadrature converged to rounding (N vs 2N < 1e-14)"),
        check_close("numerical eta / far-field limit A_s A_b/(lambda z)^2 at alpha = 0.05",
                    num_small / small**4, 1.0, 1e-5, kind="rel",
                    source="Goodman §4.4: focused peak irradiance P A_b/(lambda z)^2 over A_s",
                    why="relative correction -v^2/8 = -1.25e-6 at v = 2 alpha^2 = 0.005"),
        check_close("printed closed form / far-field limit at alpha = 0.05 (eta2 -> alpha^4/4)",
                    parkin_efficiency_from_alpha(small) / small**4, 0.25, 1e-5, kind="rel",
                    source="Taylor of seed eq. (5): eta2 = alpha^4/4 - alpha^8/32 + ...",
                    why="documents the factor-4 deficit: next term alpha^4/8 = 8e-7 relative"),
        check_close("printed eq. (5) vs Slepian lambda_0(c) at c = alpha^2 (not 2 alpha^2), alpha = 0.5",
                    parkin_efficiency_from_alpha(0.5), prolate_concentration(0.25).eigenvalue, 1e-5,
                    kind="rel", source="Slepian 1964 eigenvalue computed by waveoptics.prolate",
                    why="eq. (5) is the series of sqrt(lambda_0) to c^5: remainder O(c^6) ~ 1e-6 rel"),
        check_bound("no illumination beats Slepian's bound: max(eta - lambda_0(2 alpha^2))",
                    bound_excess, 1e-12, source="Slepian, BSTJ 43, 3009 (1964); Goubau & Schwering 1961",
                    why="lambda_0 is the maximum of the concentration quotient; 1e-12 = rounding"),
        check_close("corrected closed form (tau/2) vs lambda_0(2 alpha^2), max relative deviation",
                    corr_dev, 0.0, 0.025, source="waveoptics.closed_form.parkin_efficiency_corrected",
                    why="measured: eta1 is an approximation of lambda_0 (worst near alpha ~ 1.4); "
                        "the bound documents how close it is, it is not a fit"),
        check_close("corrected closed form / far field at alpha = 0.05", parkin_efficiency_corrected(
                    z_small, **GEOM) / small**4, 1.0, 1e-5, kind="rel",
                    source="Goodman §4.4 far-field limit", why="O(alpha^4) = 6e-6 correction"),
    ]


def _slepian_svd(c: float, n: int = 96) -> float:
    """lambda_0(c) computed apart from waveoptics.prolate: the square of the largest
    singular value of the order-0 finite Hankel transform (F g)(u) = c int_0^1 J0(c u u') g(u') u' du'
    on Gauss-Legendre nodes (Slepian 1964: the concentration kernel is F^2)."""
    from numpy.polynomial.legendre import leggauss
    from scipy.special import j0

    x, w = leggauss(n)
    u, w = (x + 1) / 2, w / 2
    s = np.sqrt(w * u)
    return float(np.linalg.svd(s[:, None] * c * j0(c * np.outer(u, u)) * s[None, :], compute_uv=False)[0] ** 2)


def _parkin_as_printed(alpha: float) -> float:
    """Seed eqs. (3)-(6) transcribed as printed (b = e^{alpha^2}, no rearrangement), apart
    from waveoptics.closed_form: eta1 = ((alpha^4/2 + sqrt(alpha^8/4 - alpha^4 b + (b - 1)^2))/b)^2
    above the branch switch 1.21748051194181, eta2 = (alpha^2/2 - alpha^6/32 + 7 alpha^10/4608)^2 below."""
    x = alpha * alpha
    if alpha > 1.21748051194181:
        b = math.exp(x)
        return ((x * x / 2 + math.sqrt(x**4 / 4 - x * x * b + (b - 1) ** 2)) / b) ** 2
    return (x / 2 - x**3 / 32 + 7 * x**5 / 4608) ** 2


def _headline_checks() -> list:
    """eta at 4e9 m, the distances the README quotes, each against a reference computed here."""
    from scipy.special import j0, j1
    from waveoptics.closed_form import parkin_efficiency
    from waveoptics.efficiency import transfer_efficiency
    from waveoptics.prolate import prolate_concentration

    z = 4e9
    alpha = math.sqrt(math.pi * GEOM["sail_diameter"] * GEOM["aperture_diameter"] / (4 * GEOM["wavelength"] * z))
    v = 2 * alpha * alpha  # k a b / z
    uni = transfer_efficiency(z, **GEOM)
    return [
        check_close("eta at 4e9 m, focused uniform beam (Hankel quadrature) vs Airy encircled energy", uni.eta,
                    1 - j0(v) ** 2 - j1(v) ** 2, 1e-12, source="Born & Wolf §8.5.2: 1 - J0^2(v) - J1^2(v), "
                    f"v = k a b/z = {v:.4f}", why="the quadrature converges to rounding (N vs 2N < 1e-14)",
                    headline="η_b(4e9 m), uniform focused beam (README 0.81)"),
        check_close("eta at 4e9 m, Parkin's closed form as printed vs seed eqs. (3)-(6) transcribed here",
                    parkin_efficiency(z, GEOM["wavelength"], GEOM["sail_diameter"], GEOM["aperture_diameter"]),
                    _parkin_as_printed(alpha), 1e-12, source=_SEED + f"; alpha = {alpha:.5f} (eta2 branch)",
                    why="the same polynomial evaluated two ways: rounding only",
                    headline="η_b(4e9 m), Parkin's closed form as printed (README 0.42)"),
        check_close("Slepian bound lambda_0(2 alpha^2) at 4e9 m: waveoptics.prolate vs SVD of the finite "
                    "Hankel transform", prolate_concentration(v).eigenvalue, _slepian_svd(v), 1e-12,
                    source="Slepian, BSTJ 43, 3009 (1964): lambda_0 = largest eigenvalue of F^2",
                    why="both quadratures converge exponentially (entire kernel): 96 vs 192 nodes agree to 1e-14",
                    headline="best possible η_b(4e9 m), Slepian bound (README 0.88)"),
    ]


def _cross_check_2d(quick: bool) -> tuple:
    """2-D engine (sampled aperture through waveoptics.plan) vs the Hankel path."""
    from waveoptics.efficiency import transfer_efficiency, transfer_efficiency_2d

    zs = [4e9] if quick else [1.9e8, 1e9, 4e9, 2e10]
    n, n_out = 1024, 256
    beams = (("uniform", {}), ("Gaussian 0.89", {"beam": "gaussian", "truncation": TRUNCATION}),
             ("annular 1 km", {"aperture": "annular", "inner_diameter": 1000.0}))
    rows, worst = [], 0.0
    for z in zs:
        for label, kw in beams:
            one = transfer_efficiency(z, **kw, **GEOM)
            two = transfer_efficiency_2d(z, n=n, n_out=n_out, **kw, **GEOM)
            worst = max(worst, abs(two.eta - one.eta))
            rows.append([f"{z:.3g}", label, f"{one.eta:.8f}", f"{two.eta:.8f}", f"{two.eta - one.eta:+.2e}",
                         f"{two.eta_error:.1e}", "+".join(s["kind"] for s in two.plan["steps"])])
    check = check_close(f"2-D engine ({n}^2, Richardson from {n // 2}^2) vs 1-D Hankel, max |eta diff|",
                        worst, 0.0, 2e-6, source="independent methods: waveoptics.plan + apertures vs "
                        "waveoptics.hankel", why="the sampled aperture's rim converges as (dx/D)² = 1e-6 at "
                        "n = 1024 and Richardson from 512² removes the leading term: measured 5.5e-7")
    table = ("2-D engine vs Hankel path (focused on the sail)",
             ["z [m]", "beam", "eta Hankel", "eta 2-D", "2-D - Hankel", "2-D error est.", "plan"], rows)
    return check, table


def _plot(r: dict, path: Path) -> Path:
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(7, 7.5), layout="constrained")
    ax, bx = fig.subplots(2, 1, sharex=True)
    a = r["alpha"]
    for key, label, style in (("printed", "Parkin closed form as printed (eqs. 1-6)", "k-"),
                              ("corrected", "closed form with tau/2 (corrected)", "k--"),
                              ("uniform", "numerical: uniform, focused", "C0-"),
                              ("gauss", f"numerical: Gaussian w/a = {TRUNCATION}, focused", "C1-"),
                              ("best_gauss", "numerical: best Gaussian truncation", "C2:"),
                              ("prolate", "Slepian bound lambda_0(2 alpha^2)", "C3-."),
                              ("far", "far field alpha^4 = A_s A_b/(lambda z)^2", "0.6")):
        ax.loglog(a, np.minimum(r[key], 1.2) if key == "far" else r[key], style, label=label)
    ax.set_ylim(1e-3, 1.5)
    ax.set_ylabel("eta (power on sail / power leaving aperture)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    for key, label, style in (("uniform", "printed / uniform", "C0-"), ("gauss", "printed / Gaussian 0.89", "C1-"),
                              ("prolate", "printed / Slepian bound", "C3-.")):
        bx.semilogx(a, r["printed"] / r[key], style, label=label)
    bx.axhspan(0.99, 1.01, color="0.85", label="±1 %")
    bx.axvline(1.21748051194181, color="0.5", ls=":", label="eq. 6 branch switch")
    from matplotlib.ticker import NullFormatter, ScalarFormatter
    bx.set_xticks([0.3, 0.5, 1, 2, 3, 6])
    bx.xaxis.set_major_formatter(ScalarFormatter())
    bx.xaxis.set_minor_formatter(NullFormatter())
    bx.set_xlabel("Parkin's alpha = sqrt(2 pi / tau) (z = pi D_s D_b / (4 lambda alpha^2))")
    bx.set_ylabel("closed form / numerical")
    bx.legend(fontsize=7)
    bx.grid(alpha=0.3, which="both")
    fig.savefig(path, dpi=150)
    return path


def _table(r: dict, step: int) -> tuple:
    header = ["alpha", "z [m]", "printed", "corrected", "uniform", "Gauss 0.89", "best Gauss (w/a)",
              "Slepian", "printed/uniform", "printed/Gauss"]
    rows = [[f"{r['alpha'][i]:.3f}", f"{r['z'][i]:.4g}", f"{r['printed'][i]:.6f}", f"{r['corrected'][i]:.6f}",
             f"{r['uniform'][i]:.6f}", f"{r['gauss'][i]:.6f}", f"{r['best_gauss'][i]:.6f} ({r['best_t'][i]:.3f})",
             f"{r['prolate'][i]:.6f}", f"{r['printed'][i] / r['uniform'][i]:.4f}",
             f"{r['printed'][i] / r['gauss'][i]:.4f}"] for i in range(0, r["alpha"].size, step)]
    return ("eta over alpha (seed Table 3 geometry, D_b = 4 km, D_s = 2 m, 1060 nm; all beams focused "
            "on the sail)", header, rows)


def _crossing() -> float:
    """alpha where the printed closed form equals the focused uniform beam (brentq)."""
    from scipy.optimize import brentq
    from waveoptics.closed_form import parkin_efficiency_from_alpha
    from waveoptics.efficiency import transfer_efficiency

    f = lambda a: parkin_efficiency_from_alpha(a) - transfer_efficiency(float(_z_of_alpha(a)), **GEOM).eta
    return float(brentq(f, 1.5, 2.2, xtol=1e-10))


def _notes(r: dict) -> list:
    a = r["alpha"]
    i_switch = int(np.argmin(np.abs(a - 1.2175)))
    return [
        "Agreement within 1 % of the printed closed form with the uniform focused beam: alpha in "
        f"{_agreement(a, r['printed'], r['uniform'])}; with the Gaussian w/a = {TRUNCATION}: "
        f"{_agreement(a, r['printed'], r['gauss'])}; with the best Gaussian: "
        f"{_agreement(a, r['printed'], r['best_gauss'])}; with Slepian's bound: "
        f"{_agreement(a, r['printed'], r['prolate'])}. The printed form crosses the uniform beam at "
        f"alpha = {_crossing():.4f} (agreement there is a crossing, not a match).",
        f"Largest departures: printed/uniform ranges {np.min(r['printed'] / r['uniform']):.3f}-"
        f"{np.max(r['printed'] / r['uniform']):.3f}; at the branch switch alpha = 1.2175 (z = "
        f"{r['z'][i_switch]:.3g} m, near the Table 3 launch's 4e9 m) the closed form gives "
        f"{r['printed'][i_switch]:.3f} where a focused uniform beam gives {r['uniform'][i_switch]:.3f}.",
        "Why: eq. (5) is term by term the Taylor series of Slepian's eigenvalue, sqrt(lambda_0(c)) = "
        "c/2 - c^3/32 + 7c^5/4608, taken at c = alpha^2; the physical parameter for apertures of radii "
        "a, b is c = k a b/z = 2 alpha^2 with tau as printed. So the printed form is lambda_0 at half "
        "the right c: at small alpha it gives alpha^4/4, a quarter of the far-field limit A_s A_b/"
        "(lambda z)^2 = alpha^4 that a plain focused uniform beam reaches (factor-4 deficit, checked "
        "above); eq. (1) should read tau = 4 lambda z/(D_s D_b) (equivalently 2 pi lambda z/"
        "(2 sqrt(A_s A_b))). The corrected form (parkin_efficiency_corrected) is offered separately.",
        "Large alpha: the printed form tends to 1 like an ideal (prolate) illumination; a uniform beam "
        "cannot (its Airy rings leave 1 - eta ~ 2/(pi v) = 1/(pi alpha^2) outside), so the printed form "
        "exceeds the uniform beam there; a Gaussian near the best truncation approaches the bound.",
        "Even corrected, eq. (4) (eta1) is only an approximation of lambda_0(c): within "
        f"{100 * np.max(np.abs(r['corrected'] / r['prolate'] - 1)):.2f} % over this range, and it "
        f"exceeds the bound (impossible for any beam) by up to "
        f"{100 * max(0.0, float(np.max(r['corrected'] / r['prolate'] - 1))):.2f} % "
        f"(at alpha = {r['alpha'][int(np.argmax(r['corrected'] / r['prolate']))]:.3g}).",
    ]


def run(out_dir: Path, quick: bool) -> CaseResult:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    alphas = np.geomspace(0.3, 6.0, 16 if quick else 60)
    r = _rows(alphas)
    res = CaseResult(AREA, TITLE)
    res.checks += _checks(r) + _headline_checks()
    png = _plot(r, out_dir / "efficiency_vs_alpha.png")
    res.figures.append(Figure(str(png), "eta vs Parkin's alpha: the printed closed form (black) sits a "
                              "factor 4 below every focused beam at small alpha and meets the numerical "
                              "curves only where they cross; the dashed corrected form tracks the Slepian "
                              "bound (red). Lower panel: ratio printed/numerical with the ±1 % band."))
    res.tables.append(_table(r, 1 if quick else 3))
    check2, table2 = _cross_check_2d(quick)
    res.checks.append(check2)
    res.tables.append(table2)
    res.notes += _notes(r)
    res.meta.update({"geometry": GEOM, "truncation": TRUNCATION, "n_alpha": int(alphas.size),
                     "max_quadrature_error": float(np.max(r["uniform_err"]))})
    return res
