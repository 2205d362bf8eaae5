"""Benchmark: the 600 s Table 3 launch (issue 4).

Rows, all measured in one run on this machine:

* the adaptive DOP853 launch with Parkin's closed-form η (goal < 0.2 s), best of 5;
* the same with constant η (the solver's own cost, no η evaluation);
* the seed's fixed-step scheme (eqs. 13–15) at dt = 1e-4 s (6e6 steps; quick: 1e-3 s),
  with its ratio to the adaptive launch and its distance error at 600 s;
* full mode only: the whole default ``lightsail launch`` (numerical η table + closed
  form, files written), goal < 60 s on 2 cores.

Rows print as they are measured. Run: ``python -m validation.benchmarks.bench_kinematics
[--quick]`` (quick ~3 s, full ~10 s at load ~1).
"""

import sys
import tempfile
import time

from validation.benchmarks._timing import goal_row, report, run_main, timed

__all__ = ["run", "main"]


def _default_launch_seconds() -> float:
    """The default launch as ``lightsail launch`` runs it (numerical η table, closed form
    overlaid, the folder written), through the library API."""
    import lightsail

    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        lightsail.launch().write(tmp)
        return time.perf_counter() - start


def run(quick: bool) -> list:
    """Rows: name, seconds, ratios and accuracy numbers."""
    from kinematics import integrate_fixed_step, integrate_launch
    from lightsail.scenario import default_scenario
    from lightsail.eta import ConstantEta, ParkinEta, alpha_switch_distance

    s = default_scenario()
    eta = ParkinEta(s.wavelength, s.sail_diameter, s.aperture_diameter)
    z_sw = alpha_switch_distance(s)
    adaptive_s, tr = timed(lambda: integrate_launch(s, eta, breakpoints=[z_sw], stop_at_vf=False), 5)
    const_s, _ = timed(lambda: integrate_launch(s, ConstantEta(0.5), stop_at_vf=False), 5)
    dt = 1e-3 if quick else 1e-4
    fixed_s, fs = timed(lambda: integrate_fixed_step(s, eta, dt=dt, stop_at_vf=False), 1)
    rows = [
        report(goal_row("launch 600 s, closed-form η, DOP853 (rtol 1e-11) [s]", adaptive_s, adaptive_s, 0.2, "s",
                        n_eval=tr.n_eval, beta_end=float(tr.beta[-1]))),
        report({"name": "launch 600 s, constant η, DOP853", "seconds": const_s,
                "ratio_to_adaptive": const_s / adaptive_s}),
        report({"name": f"seed fixed-step eqs. 13-15, dt = {dt:g} s ({round(600 / dt):.0e} steps), closed-form η",
                "seconds": fixed_s, "ratio_to_adaptive": fixed_s / adaptive_s,
                "r_error_at_600s_m": abs(float(fs.r[-1] - tr.r[-1])),
                "beta_error_at_600s": abs(float(fs.beta[-1] - tr.beta[-1]))}),
    ]
    if not quick:
        cli_s = _default_launch_seconds()
        rows.append(report(goal_row("`lightsail launch` default (numerical η table + closed form, files) [s]",
                                    cli_s, cli_s, 60.0, "s", ratio_to_adaptive=cli_s / adaptive_s)))
    return rows


def main(argv=None) -> int:
    """Run the rows; each prints as it is measured."""
    return run_main(run, argv)


if __name__ == "__main__":
    sys.exit(main())
