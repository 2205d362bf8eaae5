"""Benchmark: the sail in the beam (issue 13 item 8).

Rows, measured in one run on this machine, each as a multiple of one bare pyfftw
forward + inverse FFT pair of the same size (complex128, 512², FFTW_MEASURE,
:func:`validation.benchmarks._timing.fft_pair`):

* force and torque of one pose of a spherical cap on a 512² Gaussian irradiance map
  (default mesh: ~2 nodes per pixel over the sail, 80 % of the map width);
* the full 4×4 stiffness matrix (16 poses, central differences);
* the 1-D radial-integral stiffness (the reference), for scale.

Rows print as they are measured. Run: ``python -m validation.benchmarks.bench_sail [--quick]``
(quick ~4 s, full ~6 s at load ~1).
"""

import math
import sys

from validation.benchmarks._timing import best_of, fft_pair, report, run_main

__all__ = ["run", "main"]


def run(quick: bool) -> list:
    """Rows: name, seconds, ratio to the FFT pair."""
    from kinematics.radiation import IrradianceMap, Pose, default_mesh, radiation_loads
    from kinematics.sail import Sail
    from kinematics.stability import axisymmetric_stiffness, map_stiffness

    n = 512
    repeat = 3 if quick else 10
    fft_s = best_of(fft_pair(n), 20)
    rows = [report({"name": f"bare pyfftw FFT pair {n}² complex128", "seconds": fft_s, "ratio_to_fft_pair": 1.0})]
    sail = Sail("spherical", 2.0, 0.999, 0.001, 1e-3, radius_of_curvature=10.0)
    irr = IrradianceMap.gaussian(35e9, 1.0, n, 2.5 / n)
    mesh = default_mesh(sail, irr)
    pose = Pose(x=0.01, theta_y=1e-3)
    one_s = best_of(lambda: radiation_loads(sail, irr, pose, mesh=mesh), repeat)
    rows.append(report({"name": f"force + torque, one pose, {n}² map, {mesh.area.size} surface nodes",
                        "seconds": one_s, "ratio_to_fft_pair": one_s / fft_s}))
    k_s = best_of(lambda: map_stiffness(sail, irr, mesh=mesh), 1 if quick else 3)
    rows.append(report({"name": f"4x4 stiffness matrix (16 poses), {n}² map", "seconds": k_s,
                        "ratio_to_fft_pair": k_s / fft_s}))
    i0 = 2 * 35e9 / math.pi
    prof = lambda r: i0 * math.exp(-2 * r * r)  # noqa: E731
    ref_s = best_of(lambda: axisymmetric_stiffness(sail, prof, lambda r: -4 * r * prof(r)), 1)
    rows.append(report({"name": "4x4 stiffness from the 1-D radial integrals (reference)", "seconds": ref_s,
                        "ratio_to_fft_pair": ref_s / fft_s}))
    return rows


def main(argv=None) -> int:
    """Run the rows; each prints as it is measured."""
    return run_main(run, argv)


if __name__ == "__main__":
    sys.exit(main())
