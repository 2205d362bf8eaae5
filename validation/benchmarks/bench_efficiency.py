"""Benchmark: eta(z) tables for circularly symmetric beams (issue 3).

Rows, all measured in one run on this machine (best of ``repeats``):

* a 64-node table over the Table 3 launch range (1.9e8 m to 1e11 m), uniform focused
  beam, without refinement (64 node + 63 midpoint evaluations; goal < 1 s), and its
  time per distance;
* the same for a Gaussian w/a = 0.89 and for the seed §3.2 focus schedule;
* the refined table (interpolation error < 5e-7 at every midpoint), node count;
* one ``EfficiencyTable.__call__`` (the launch ODE's right-hand side), microseconds;
* for scale: one forward+inverse FFT pair of 1024^2 complex128 (numpy.fft), and the
  ratio of the per-distance time to it;
* the 2-D path: a small table (15 distances; quick: 7) for a 1024^2
  hexagonal-segmented aperture (100 m segments, 0.5 m gaps, 30 nm rms piston), each
  distance four planned propagations (n, n/2 for the Richardson step and the error
  estimate, n_out/2 for the sail-disk sum), its time per distance and ratio to the FFT
  pair, and the 64-distance time extrapolated from it;
* full mode only (issue 16): the default launch with ``--aperture hexagonal`` at 100 m
  segments (``lightsail.launch`` with the 2-D η table: 32 initial distances refined
  until every midpoint passes), wall time against the goal <= 30 s, with the load.

Rows are printed as they are measured. Run:
``python -m validation.benchmarks.bench_efficiency [--quick]`` (quick ~7 s, full
~31 s at load ~1).
"""

import time

import numpy as np

from validation.benchmarks._timing import best_of, fft_pair, goal_row, report, run_main, timed

__all__ = ["run", "main"]

GEOM = dict(wavelength=1060e-9, sail_diameter=2.0, aperture_diameter=4000.0)
RANGE = [1.9e8, 1e11]


def _fft_pair_seconds(n: int = 1024, repeats: int = 3) -> float:
    """The floor: one bare pyfftw forward + inverse pair of the 2-D path's size."""
    return best_of(fft_pair(n), repeats)


def _hexagonal_row(fft: float, quick: bool) -> dict:
    from waveoptics import Grid
    from waveoptics.apertures import hexagonal_segmented
    from waveoptics.efficiency import efficiency_table

    k = hexagonal_segmented(Grid((64, 64), 4300 / 64), diameter=4000.0, segment_size=100.0, gap=0.5).n_segments
    piston = np.random.default_rng(7).standard_normal(k) * 30e-9
    kw = dict(aperture="hexagonal", segment_size=100.0, gap=0.5, piston=piston, n=1024, n_out=256)
    nodes = 4 if quick else 8
    sec, tab = timed(lambda: efficiency_table([1.9e8, 1e10], n_nodes=nodes, max_refinements=0, **kw, **GEOM), 1)
    per = sec / (2 * nodes - 1)
    return {"name": f"2-D hexagonal 1024^2 table, {2 * nodes - 1} distances (4 propagations each)",
            "seconds": sec, "per_distance_s": per, "ratio_to_fft_pair": per / fft,
            "table_64_extrapolated_s": 64 * per, "max_eta_error": float(np.max(tab.eta_error))}


def _hexagonal_launch_row() -> dict:
    """The default launch with the 2-D hexagonal η table (issue 16: <= 30 s)."""
    import lightsail
    from lightsail.eta import NumericalOptions

    evaluations = [0]
    opts = NumericalOptions(aperture="hexagonal", aperture_options={"segment_size": 100.0})
    start = time.perf_counter()
    result = lightsail.launch(numerical=opts, progress=lambda done, total: evaluations.__setitem__(0, total))
    sec = time.perf_counter() - start
    return goal_row("default launch, --aperture hexagonal 100 m segments (2-D eta table) [s]", sec, sec, 30.0,
                    "s", eta_evaluations=evaluations[0], beta_end=float(result.summary.get("beta_end", float("nan"))))


def run(quick: bool = False) -> list:
    import warnings

    from waveoptics.efficiency import efficiency_table

    warnings.filterwarnings("ignore", message="efficiency_table: interpolation error")  # unrefined rows

    repeats = 1 if quick else 3
    fft = _fft_pair_seconds(repeats=repeats)
    rows = [report({"name": "fft pair 1024^2 complex128 (pyfftw)", "seconds": fft})]
    if not quick:
        rows.append(report(_hexagonal_launch_row()))
    for label, kw in (("uniform, focused", {}), ("gaussian w/a=0.89, focused", {"beam": "gaussian", "truncation": 0.89}),
                      ("uniform, seed §3.2 schedule", {"focus": "schedule"})):
        sec, tab = timed(lambda: efficiency_table(RANGE, n_nodes=64, max_refinements=0, **kw, **GEOM), repeats)
        per = sec / 127
        rows.append(report(goal_row(f"64-node table, {label} (127 evaluations incl. midpoint check) [s]", sec,
                                    sec, 1.0, "s", per_distance_s=per, ratio_to_fft_pair=per / fft,
                                    interpolation_error=tab.interpolation_error)))
    rows.append(report(_hexagonal_row(fft, quick)))
    sec, tab = timed(lambda: efficiency_table(RANGE, **GEOM), 1)
    rows.append(report({"name": f"refined table to 5e-7, uniform focused ({tab.z.size} nodes)", "seconds": sec,
                        "interpolation_error": tab.interpolation_error}))
    n = 20000
    start = time.perf_counter()
    for z in np.geomspace(2e8, 9e10, n).tolist():
        tab(z)
    rows.append(report({"name": "EfficiencyTable.__call__ (scalar)", "seconds": (time.perf_counter() - start) / n}))
    return rows


def main(argv=None) -> int:
    """Run the rows; each prints as it is measured."""
    return run_main(run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
