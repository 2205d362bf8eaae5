"""Kinematics: the relativistic launch (seed eqs. 7–15) against its closed form, the
seed's fixed-step scheme, and the paper's own statements about the Table 3 launch.

Checks: the adaptive solver against the constant-η closed form t(β), z(β) (derived in
:mod:`kinematics.analytic`); default against tight tolerances with Parkin's η;
first-order convergence of the seed's eqs. 13–15; independence of the output
interval; β < 1 at absurd power. Then the Table 3 launch with Parkin's closed form and
with the numerical (wave-optics) η, reported beside the paper's "knee near 3 min" and
"approaching approximately 20 % c".
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from validation.framework import CaseResult, Figure, check_close, regression_note

__all__ = ["AREA", "TITLE", "run"]

AREA = "Kinematics"
TITLE = "Relativistic launch: closed form, fixed-step convergence, Table 3 against the paper"

_SEED = "seed paper §2.2 (Fig. 3 discussion)"


def _closed_form_checks(s) -> list:
    from kinematics import C, constant_eta_distance, constant_eta_time, integrate_launch
    from lightsail.eta import ConstantEta

    eta = 0.6
    tr = integrate_launch(s, ConstantEta(eta), stop_at_vf=False, rtol=1e-13, dt_out=2.0)
    kw = dict(beta0=s.v0 / C, eta=eta, accel_scale=s.accel_scale)
    t_err = np.max(np.abs(constant_eta_time(tr.beta[1:], **kw) / tr.t[1:] - 1))
    z_err = np.max(np.abs(constant_eta_distance(tr.beta[1:], **kw) / (tr.r[1:] - s.r0) - 1))
    src = "closed form t(β), z(β) for constant η via u = √((1+β)/(1−β)) (kinematics.analytic eqs. A1–A2)"
    why = ("solver at rtol = 1e-13 over ~200 steps: global error ≲ 10 × rtol per unit of the solution, "
           "measured 3e-15 in t and 1e-13 in z")
    return [check_close("DOP853 t(β) vs closed form, constant η = 0.6, 600 s", t_err, 0, 1e-12, source=src, why=why),
            check_close("DOP853 z(β) − r0 vs closed form, constant η = 0.6", z_err, 0, 1e-12, source=src, why=why)]


def _tolerance_and_output_checks(s, eta, z_sw) -> list:
    from kinematics import C, integrate_launch

    kw = dict(breakpoints=[z_sw], stop_at_vf=False)
    a = integrate_launch(s, eta, dt_out=1.0, **kw)
    ref = integrate_launch(s, eta, dt_out=1.0, rtol=1e-13, **kw)
    b = integrate_launch(s, eta, dt_out=0.25, **kw)
    rel = float(np.max(np.abs(a.r / ref.r - 1)))
    out = float(np.max(np.abs(b.r[::4] / a.r - 1)))
    huge = integrate_launch(s.replace(laser_power=1e24, v_f=C * (1 - 1e-15)), eta, **kw)
    return [
        check_close("default rtol 1e-11 vs rtol 1e-13 reference, Parkin η, max |Δr/r|", rel, 0, 1e-9,
                    source="same solver at 100× tighter tolerance (independent step sequence)",
                    why="global error ≲ 100 × rtol over ~200 steps"),
        regression_note("dense output at dt_out = 1 s vs 0.25 s, max |Δr/r|", out, reference=0.0,
                        source="steps are chosen by error control alone, outputs by interpolation",
                        why="both runs take the same steps, so only rounding can differ; the interpolant's "
                            "accuracy is checked against the closed form t(β), z(β) above (2 s outputs)"),
        regression_note("1 − max β at P_l = 1e24 W (rapidity state)", 1.0 - float(np.max(huge.beta)),
                        source="kinematics.rhs: β = tanh φ",
                        why="β < 1 holds by construction of the rapidity state (tanh φ < 1 for φ < 18.7); "
                            "recorded to show the margin"),
    ]


def _convergence(s, eta, z_sw, quick: bool, out_dir: Path):
    from kinematics import integrate_fixed_step, integrate_launch

    ref = integrate_launch(s, eta, breakpoints=[z_sw], stop_at_vf=False, rtol=1e-13, output_times=[s.t_end])
    dts = 0.8 / 2.0 ** np.arange(5 if quick else 10)
    err = np.array([abs(integrate_fixed_step(s, eta, dt=dt, stop_at_vf=False).r[-1] - ref.r[0]) for dt in dts])
    slope = float(np.polyfit(np.log(dts), np.log(err), 1)[0])
    coef = float(np.median(err / dts))  # error ≈ coef · dt in the first-order regime
    fig_path = _plot_convergence(dts, err, coef, s, out_dir / "fixed_step_convergence.png")
    check = check_close("seed fixed-step (eqs. 13–15) error order in dt (fitted log-log slope)", slope, 1.0, 0.1,
                        source="eqs. 14–15 are explicit Euler plus an O(dt²) per-step position term: first order",
                        why="fit over a factor 16–500 in dt; ±0.1 allows the higher-order remainder")
    fig = Figure(str(fig_path), "Error of the seed's fixed-step scheme in r at t = 600 s against a tight DOP853 "
                 "reference, Parkin η. Look for a straight line of slope 1 (first order); the seed's "
                 f"dt = 1e-6 s extrapolates to ≈ {coef * 1e-6:.2g} m.")
    return check, fig, coef


def _plot_convergence(dts, err, coef, s, path: Path) -> Path:
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(6, 4.2), layout="constrained")
    ax = fig.subplots()
    ax.loglog(dts, err, "o-", label="seed eqs. 13–15 vs DOP853 (rtol 1e-13)")
    grid = np.geomspace(1e-6, dts.max(), 50)
    ax.loglog(grid, coef * grid, "k--", lw=0.8, label=f"slope 1: {coef:.3g} m/s × dt")
    ax.axvline(s.dt, color="0.5", ls=":", label="seed's dt = 1e-6 s")
    ax.set_xlabel("time step dt [s]")
    ax.set_ylabel("|r_fixed − r_ref| at 600 s [m]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=150)
    return path


def _paper_runs(s, quick: bool) -> list:
    import lightsail

    result = lightsail.launch(s, eta="closed-form", compare=("numerical",),
                              numerical=lightsail.NumericalOptions(tolerance=1e-4 if quick else None))
    return list(result.runs)


def _paper_table(runs) -> tuple:
    from lightsail.launch import launch_summary

    header = ["quantity", "paper (seed §2.2)"] + [f"η: {r.label}" for r in runs]
    sums = [launch_summary(r) for r in runs]
    fmt = lambda x, f: "not reached" if x is None else format(x, f)  # noqa: E731
    rows = [
        ["time the sail passes Parkin's α switch [s]", "knee 'around the 3 minute mark'"]
        + [fmt(x["t_alpha_switch_s"], ".1f") for x in sums],
        ["steepest fall of a(t) [s]", "knee near 180"] + [fmt(x["t_accel_steepest_fall_s"], ".0f") for x in sums],
        ["first time η_b < 0.9 [s]", "η_b ≈ 1 before the knee"] + [fmt(x["t_eta_below_s"]["0.9"], ".1f") for x in sums],
        ["β at 600 s", "'approaching approximately 20 % c'"] + [fmt(x["beta_end"], ".4f") for x in sums],
        ["t at v_f = 60e6 m/s [s]", "v_f is the stated goal"] + [fmt(x["t_vf_s"], ".1f") for x in sums],
        ["a at start [m/s²] (g)", "not printed"] + [f"{x['accel_start_m_s2']:.4g} ({x['accel_start_g']:.0f} g)" for x in sums],
        ["distance at 600 s [m]", "not printed"] + [fmt(x["distance_end_m"], ".4g") for x in sums],
        ["energy on sail ∫P_b dt [J]", "not printed"] + [fmt(x["energy_delivered_j"], ".4g") for x in sums],
    ]
    return ("Table 3 launch (D_b = 4 km), 600 s (the seed's loop would stop at v_f; it is not reached)",
            header, rows), sums


def _variants_table(s) -> tuple:
    """The closed-form launch for the paper's other stated parameters."""
    import lightsail
    from lightsail.scenario import with_overrides

    variants = [("Table 3, D_b = 4 km (default)", s),
                ("abstract: 100 GW, 1064 nm", with_overrides(s, {"laser_power": "100 GW", "wavelength": "1064 nm"})),
                ("D_b = 4000 km as printed", with_overrides(s, {"aperture_diameter": "4000 km"}))]
    rows = []
    for name, v in variants:
        x = lightsail.launch(v, eta="closed-form", compare=()).summary
        rows.append([name, f"{x['beta_end']:.4f}", f"{x['t_end_s']:.1f}",
                     "not reached" if x["t_vf_s"] is None else f"{x['t_vf_s']:.1f}",
                     "not crossed" if x["t_alpha_switch_s"] is None else f"{x['t_alpha_switch_s']:.1f}"])
    header = ["scenario (closed-form η, stop at v_f as the seed's loop)", "β at end", "end [s]", "t at v_f [s]",
              "α switch [s]"]
    return ("The paper's other stated parameters", header, rows)


def run(out_dir: Path, quick: bool) -> CaseResult:
    """Run the case; see the module docstring."""
    from lightsail.eta import ParkinEta, alpha_switch_distance
    from lightsail.figures import launch_figure, save_figure
    from lightsail.scenario import default_scenario

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    s = default_scenario()
    eta, z_sw = ParkinEta(s.wavelength, s.sail_diameter, s.aperture_diameter), alpha_switch_distance(s)
    res = CaseResult(AREA, TITLE)
    res.checks += _closed_form_checks(s) + _tolerance_and_output_checks(s, eta, z_sw)
    conv_check, conv_fig, coef = _convergence(s, eta, z_sw, quick, out_dir)
    res.checks.append(conv_check)
    res.figures.append(conv_fig)
    runs = _paper_runs(s, quick)
    table, sums = _paper_table(runs)
    res.tables += [table, _variants_table(s)]
    t_sw = sums[0]["t_alpha_switch_s"]
    res.checks.append(check_close("closed-form η: time of the α switch (the knee)", t_sw, 180.0, 30.0, unit="s",
                                  source=f"{_SEED}: knee 'around the 3 minute mark'",
                                  why="the paper gives only 'around 3 minutes'; ±30 s is that reading"))
    res.checks += _headline_checks(s, runs, sums, z_sw)
    png = save_figure(launch_figure(runs, title="Seed Fig. 3 panels, Table 3 with D_b = 4 km"),
                      out_dir / "launch_fig3.png", dpi=150)
    res.figures.append(Figure(str(png), "Fig.-3-style panels for Table 3 (D_b = 4 km): Parkin's closed-form η "
                              "and the numerical wave-optics η overlaid; the dotted line is the time the sail "
                              "passes Parkin's α switch. Compare the knee with the paper's ~3 min and β(600 s) "
                              "with its ~20 % c."))
    res.notes += _paper_notes(sums, coef)
    res.notes.append("Second table: with the abstract's 100 GW / 1064 nm, or with D_b = 4000 km as printed, the "
                     "closed-form launch does reach v_f ≈ 20 % c (and the seed's loop would stop there); only the "
                     "Table 3 values with D_b = 4 km show both the ~3-min knee and the shortfall below 20 % c. "
                     "No single reading of the paper's parameters gives both of its statements.")
    res.meta.update({"scenario": s.as_dict(), "alpha_switch_distance_m": z_sw, "quick": quick})
    return res


def _headline_checks(s, runs, sums, z_sw) -> list:
    """β(600 s) with both η sources and the knee time against the seed's equations
    integrated independently (validation.cases._reference: (z, β), Radau, η_b transcribed)."""
    from validation.cases._reference import airy_eta, parkin_eta, seed_launch

    geo = (s.wavelength, s.sail_diameter, s.aperture_diameter)
    end_cf, hits = seed_launch(s, lambda z: parkin_eta(z, *geo), s.t_end, events=[lambda t, y: y[0] - z_sw])
    end_num, _ = seed_launch(s, lambda z: airy_eta(z, *geo), s.t_end)
    src = ("seed eqs. 7–12 integrated in (z, β) by scipy Radau at rtol 1e-12 (validation.cases._reference), "
           "with η_b {} transcribed there")
    why_solver = ("two solvers in different variables: the library's global error ≲ 100 × its rtol 1e-11 "
                  "(checked above against rtol 1e-13); measured ~1e-13")
    out = [check_close("β at 600 s, Parkin's closed-form η (DOP853 in rapidity)", sums[0]["beta_end"], end_cf[1],
                       1e-9, kind="rel", source=src.format("as printed (seed eqs. 1–6)"), why=why_solver,
                       headline="β(600 s), closed-form η (README 0.140)"),
           check_close("time of Parkin's α switch, closed-form η (solver event)", sums[0]["t_alpha_switch_s"],
                       hits[0][1] if hits else float("nan"), 1e-9, kind="rel", unit="s",
                       source=src.format("as printed; event z = π D_s D_b/(4 λ α_s²)"), why=why_solver,
                       headline="knee: α-switch time (README ~193 s)")]
    if len(runs) > 1:
        out.append(check_close("β at 600 s, numerical (wave-optics) η, uniform focused beam", sums[1]["beta_end"],
                               end_num[1], 1e-4, kind="rel",
                               source=src.format("= 1 − J0²(v) − J1²(v), the Airy encircled energy"),
                               why="the library interpolates its η table to a relative tolerance 1e-4 (quick) or "
                                   "tighter; a relative error ε in η changes β(600 s) by less than ε: measured 2.5e-6",
                               headline="β(600 s), wave-optics η (README 0.182)"))
    return out


def _paper_notes(sums, coef) -> list:
    cf = sums[0]
    notes = [
        f"With Parkin's closed form the Table 3 launch reaches β = {cf['beta_end']:.4f} at 600 s, not the "
        f"paper's 'approximately 20 % c'; v_f = 60e6 m/s is {'not reached' if cf['t_vf_s'] is None else 'reached at %.0f s' % cf['t_vf_s']}. "
        f"The sail passes the α switch at {cf['t_alpha_switch_s']:.1f} s, consistent with the paper's knee near 3 min "
        "(only with D_b = 4 km; with the printed 4000 km η_b stays 1 and there is no knee).",
        f"η_b already falls below 0.9 at {cf['t_eta_below_s']['0.9']:.0f} s in the closed form: the knee is a "
        "gradual roll-off, steepest before the branch switch, not a discontinuity.",
        f"The seed's fixed step dt = 1e-6 s has a first-order error of ≈ {coef * 1e-6:.2g} m in r at 600 s "
        "(extrapolated from the convergence fit): its integrator does not limit its results, but it needs "
        "6e8 steps where DOP853 needs a few hundred.",
    ]
    if len(sums) > 1:
        nu = sums[1]
        notes.append(f"With the numerical (wave-optics) η the launch reaches β = {nu['beta_end']:.4f} at 600 s "
                     f"(v_f {'not reached' if nu['t_vf_s'] is None else 'reached at %.0f s' % nu['t_vf_s']}): "
                     "the closed form and the wave-optics η differ enough to change the final speed by "
                     f"{(nu['beta_end'] / cf['beta_end'] - 1) * 100:+.0f} %.")
    return notes
