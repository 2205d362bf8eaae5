"""Trust at the edges: each way a plan used to be silently wrong, shown refused where it
must be and right within its reported error where the planner now accepts it.

Failure modes (one section each): far-field aliasing of the matrix-Fourier and
single-FFT methods; rim diffraction dropped by angular-spectrum steps; an unresolved
source; a default window that lost half the beam; a 2-D η error estimate that missed
per-segment piston; the band limit applied to a periodic field.
"""

import math

import numpy as np
from scipy import special

from validation.analytic import gaussian_beam, segmented_eta_reference
from validation.framework import CaseResult, check_bound, check_close
from waveoptics import Field, Grid, SamplingError, sources
from waveoptics.apertures import circular, hexagonal_segmented
from waveoptics.efficiency import transfer_efficiency, transfer_efficiency_2d
from waveoptics.plan import execute, plan_for_field, plan_propagation
from waveoptics.propagators import angular_spectrum

AREA = "Propagation"
TITLE = "Trust at the edges: refused where wrong, within the reported error where accepted"
__all__ = ["AREA", "TITLE", "run"]

LAM = 1.06e-6
BORN_WOLF = "Born & Wolf, Principles of Optics §8.5.2: EE = 1 − J0²(v) − J1²(v)"
D = "a refusal is a yes/no decision (no tolerance); "


def _refused(call) -> SamplingError | None:
    try:
        call()
    except SamplingError as e:
        return e
    return None


def _aliasing(result: CaseResult):
    """4 km disk focused at 1e8 m, N = 34 (dx = 127.5 m): the 2.03 m window exceeds the
    alias-free period λz/dx = 0.83 m (η came out 4.90); the suggested sampling is right."""
    d, z = 4000.0, 1e8

    def eta(n, dx):
        g = Grid(n, dx)
        f = sources.from_aperture(g, LAM, circular(g, d), focus=z)
        out = execute(plan_for_field(f, z, window=2.03, window_dx=2.03 / 256), f).field
        return float(np.sum(out.intensity * circular(out.grid, 2.0)) * out.grid.dx**2)  # of the 1 W leaving

    err = _refused(lambda: eta(34, 127.5))
    result.checks.append(check_close("focused 4 km disk, N = 34, 2.03 m window: refused (alias-free period "
                                     "λz/dx = 0.83 m)", float(err is not None), 1.0, 0.0,
                                     source="Poisson summation of the sampled Fresnel sum: period λz/dx",
                                     why=D + "a window wider than the period folds neighbouring orders into it, "
                                         "which here would give η = 4.90 > 1"))
    n = 4 * math.ceil(2 * (err.suggestion["n"] if err is not None else 84) / 4)  # n/2 holds the suggestion
    v = 2 * math.pi / LAM * (d / 2) * 1.0 / z
    ref = 1 - special.j0(v) ** 2 - special.j1(v) ** 2
    res = transfer_efficiency_2d(z, wavelength=LAM, sail_diameter=2.0, aperture_diameter=d, n=n)
    result.checks.append(check_close(f"same disk by the 2-D η at n = {n} (n/2 = the suggested sampling): η vs "
                                     "Airy encircled energy, within its reported error", res.eta, ref, res.eta_error,
                                     source=BORN_WOLF, why="reported error |Δn| + |Δn_out| bounds any order >= 1"))


def _rim(result: CaseResult):
    """Collimated disk, Fresnel number 20: the on-axis irradiance is |1 − e^{iψ}|² I0 with
    ψ = π a²/(λz) (Goodman §4.5.1), carried only by the waves from the rim."""
    a, nf = 5e-3, 20.25
    z = a * a / (LAM * nf)
    err = _refused(lambda: plan_propagation(n=512, dx=8.0, z=1.9e8, wavelength=LAM, source_diameter=4000.0,
                                            window=2.0))
    result.checks.append(check_close("collimated 4 km disk at 1.9e8 m on an 8 m grid: refused (rim waves need "
                                     "dx <= λz/(D1 + D2) = 0.050 m)", float(err is not None), 1.0, 0.0,
                                     source="Schmidt 2010 §9.1 constraint 1",
                                     why=D + "at dx = 8 m the rim waves alias away and the axis would carry "
                                         "1.000 I0 instead of 3.993 I0"))
    g = Grid(256, 2.2 * a / 256)
    src = Field(circular(g, 2 * a), g, LAM)
    plan = plan_for_field(src, z, window=2e-3)
    out = execute(plan, src).field
    c = out.grid.n // 2
    edge = abs(1 - np.exp(1j * math.pi * nf))
    result.checks.append(check_close(f"collimated disk, Fresnel number {nf}: on-axis irradiance / I0 within the "
                                     f"plan's reported edge error ({plan.edge_error:.3g})", out.intensity[c, c],
                                     edge**2, 2 * edge * plan.edge_error,
                                     source="Goodman, Intro. Fourier Optics §4.5.1: I(0) = |1 − e^{iψ}|² I0",
                                     why="a rim-wave amplitude error ε changes |1 − (1 − ε) e^{iψ}|² by at most "
                                         "2 |1 − e^{iψ}| ε"))
    two_d = _refused(lambda: transfer_efficiency_2d(1e10, wavelength=LAM, sail_diameter=2.0,
                                                    aperture_diameter=4000.0, focus="none"))
    result.checks.append(check_close("2-D η, collimated 4 km beam at 1e10 m, n = 1024: refused with the n that "
                                     "carries the rim waves", float(two_d is not None), 1.0, 0.0,
                                     source="Schmidt 2010 §9.1 constraint 1",
                                     why=D + "without the rim waves η comes out 2.49e-7 against the Hankel "
                                         "path's 6.06e-7"))


def _unresolved(result: CaseResult):
    g = Grid(64, 1.0)
    err = None
    try:
        sources.gaussian(g, 1.064e-6, w0=1e-3)
    except SamplingError as e:
        err = e
    result.checks.append(check_close("Gaussian w0 = 1 mm on a 1 m grid: refused", float(err is not None), 1.0, 0.0,
                                     source="Poisson summation: sampled power error 4 exp(−π² w0²/(2 dx²))",
                                     why=D + "w0 = dx/1000 puts the whole Gaussian in one sample: "
                                         "636,620 W instead of 1 W"))
    f = sources.gaussian(Grid(64, 0.5e-3), 1.064e-6, w0=1e-3)
    result.checks.append(check_close("the same beam at the suggested dx = w0/2: power [W]", f.power, 1.0, 2e-8,
                                     kind="rel", source="Siegman, Lasers §17.1 (TEM00 normalised to P)",
                                     why="4 exp(−2π²) = 1.1e-8 at w0 = 2 dx", unit="W"))


def _default_window(result: CaseResult):
    w0, lam = 1e-3, 1.064e-6
    zr = math.pi * w0**2 / lam
    g = Grid(256, 0.1e-3)
    src = Field(gaussian_beam(g, 0.0, lam, w0), g, lam)
    prop = execute(plan_for_field(src, 10 * zr), src)
    result.checks.append(check_bound("Gaussian at 10 z_R, default window: lost fraction", prop.lost_fraction, 1e-9,
                                     source="window |M| D1 + 2λz f_max holds 1 − 1e-12 of a Gaussian",
                                     why="the window |M| D1 + 2λz f_max holds the Gaussian to 1e-12 of its "
                                         "power; the source-sized window would lose 0.521 of it at 10 z_R"))


def _piston(result: CaseResult):
    lam, z, s = LAM, 1e9, 400.0
    centers = hexagonal_segmented(Grid(64, 80.0), diameter=4000.0, segment_size=s, gap=1.0).centers
    piston = np.random.default_rng(3).normal(0.0, 80e-9, len(centers))
    ref = segmented_eta_reference(centers, s, piston, wavelength=lam, z=z, sail_diameter=2.0)
    res = transfer_efficiency_2d(z, wavelength=lam, sail_diameter=2.0, aperture_diameter=4000.0,
                                 aperture="hexagonal", segment_size=s, gap=1.0, piston=piston, n=256)
    result.checks.append(check_bound("85 segments, 80 nm rms piston, n = 256: |η − reference| / reported error",
                                     abs(res.eta - ref) / res.eta_error, 1.0,
                                     source="Fraunhofer sum of analytic hexagon transforms (Lee & Mittra 1983)",
                                     why="the 2-D η must lie within its own reported error: shared pixels "
                                         "hold both pistons by coverage, so the O(dx) piston-boundary error is in "
                                         "the n vs n/2 estimate"))
    err = _refused(lambda: transfer_efficiency_2d(1e7, wavelength=lam, sail_diameter=2.0, aperture_diameter=4000.0,
                                                  n=64, n_out=3120))
    ok = err is not None and err.suggestion is not None
    if ok:
        res = transfer_efficiency_2d(1e7, wavelength=lam, sail_diameter=2.0, aperture_diameter=4000.0,
                                     n=err.suggestion["n"], n_out=3120)
        hankel = transfer_efficiency(1e7, wavelength=lam, sail_diameter=2.0, aperture_diameter=4000.0, method="hankel")
        ok = abs(res.eta - hankel.eta) <= res.eta_error
    result.checks.append(check_close("n = 64 at 1e7 m: refused naming an n whose η (and n/2) is accepted and "
                                     "within its error of the Hankel path", float(ok), 1.0, 0.0,
                                     source="Hankel path, Goodman eq. 4-17",
                                     why=D + "the suggested n must itself pass, including the n/2 run behind its "
                                         "error estimate"))


def _periodic(result: CaseResult):
    p, samples, periods = 2e-4, 32, 16
    n = samples * periods
    g = Grid(n, p / samples)
    t = ((np.arange(n) % samples) < samples // 2).astype(float)
    src = Field(np.broadcast_to(t, (n, n)), g, 1.064e-6)
    z = 2 * p * p / 1.064e-6
    plan = plan_propagation(n=n, dx=g.dx, z=z, wavelength=1.064e-6, periodic=True)
    out = execute(plan, src).field
    c = np.fft.fft2(src.data)
    f = np.fft.fftfreq(n, g.dx)
    s2 = (1.064e-6 * f[:, None]) ** 2 + (1.064e-6 * f[None, :]) ** 2
    ref = np.fft.ifft2(c * np.where(s2 < 1, np.exp(2j * np.pi / 1.064e-6 * z * np.sqrt(np.maximum(1 - s2, 0))), 0))
    result.checks.append(check_bound("16-period grating at the Talbot distance, periodic plan: max |ΔU| vs the "
                                     "sum of diffraction orders", np.abs(out.data - ref).max(), 1e-10,
                                     source="Goodman §4.2.3 (angular spectrum of a periodic field)",
                                     why="rounding of two FFTs at N = 512"))
    banded = np.abs(angular_spectrum(src, z).data - ref).max()
    result.notes.append(f"The default band-limited angular spectrum (right for an isolated source) deletes true "
                        f"orders of the same grating: max |ΔU| = {banded:.2f}; the planner's periodic=True "
                        "plan propagates it without band limit.")


def run(out_dir, quick: bool) -> CaseResult:
    """Run every trust check (quick and full runs are the same: each check is small)."""
    result = CaseResult(AREA, TITLE)
    for section in (_aliasing, _rim, _unresolved, _default_window, _piston, _periodic):
        section(result)
    result.notes.append("Each check reproduces a plan that used to exit 0 with a wrong number and a tiny error; "
                        "the property test tests/waveoptics/test_trust_property.py draws random geometries "
                        "(0.5–10 km apertures, 0.5–5 m sails, Fresnel number 1e4 to 1e11 m, any focus, N = 32–2048).")
    return result
