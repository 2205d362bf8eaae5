"""Benchmark: a 64-point sweep with the wave-optics η on a LocalCluster of 1 and 2
worker processes (issue 14 item 7).

Each point is a full launch (numerical η table, 8 initial nodes, tolerance 1e-4,
aperture 2-8 km, 600 s). Measured: wall time at 1 and 2 workers (the cluster started
before the clock), the speed-up, the mean point time inside the work unit, and the
per-task overhead = (workers × wall − Σ point times) / points, as a percentage of a
point's time. The estimate for W workers is points × (t_point + overhead) / W, valid
while the scheduler keeps up (a few thousand tasks/s, far above 100 workers / 1 s).

Run: ``python -m validation.benchmarks.bench_studies [--quick]`` (quick: 8 points).
"""

import sys
import time

__all__ = ["run", "main"]


def _timed_sweep(n_workers: int, n_points: int) -> dict:
    from lightsail import NumericalOptions
    from lightsail.studies import LaunchSpec, sweep
    from lightsail.studies.engine import open_client
    from lightsail.studies.sweep import _close

    spec = LaunchSpec(eta="numerical", numerical=NumericalOptions(eta_points=8, tolerance=1e-4))
    client = open_client(n_workers=n_workers)
    try:
        client.submit(sum, [1]).result()  # workers up
        start = time.perf_counter()
        ds = sweep(vary=[f"aperture_diameter=2km:8km:{n_points}"], spec=spec, client=client, progress=False)
        wall = time.perf_counter() - start
    finally:
        _close(client)
    inside = float(ds["runtime"].sum())
    return {"wall": wall, "inside": inside, "ok": int((ds["status"].values == "ok").sum())}


def run(quick: bool) -> list:
    n = 8 if quick else 64
    one, two = _timed_sweep(1, n), _timed_sweep(2, n)
    t_point = one["inside"] / n
    rows = []
    for w, r in ((1, one), (2, two)):
        overhead = (w * r["wall"] - r["inside"]) / n
        rows.append({"name": f"{n}-point sweep, numerical η, {w} worker(s)", "seconds": r["wall"], "ok": r["ok"],
                     "point_s": r["inside"] / n, "overhead_per_task_s": overhead,
                     "overhead_pct_of_point": 100 * overhead / (r["inside"] / n)})
    rows.append({"name": "speed-up 2 workers vs 1", "seconds": two["wall"], "speedup": one["wall"] / two["wall"],
                 "goal": 1.8})
    over = max(0.0, rows[1]["overhead_per_task_s"])
    for w, pts in ((100, n), (100, 10000)):
        rows.append({"name": f"estimate: {pts} points on {w} workers", "seconds": pts * (t_point + over) / w,
                     "from": "points x (measured point time + measured per-task overhead) / workers"})
    return rows


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    for row in run(quick="--quick" in argv):
        extra = ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}"
                          for k, v in row.items() if k not in ("name", "seconds"))
        print(f"{row['seconds']:10.3f} s  {row['name']}" + (f"  ({extra})" if extra else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
