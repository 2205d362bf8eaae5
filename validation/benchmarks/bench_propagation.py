"""Benchmark: one vacuum propagation step against the FFT floor, and the first step of a
new process (issue 16 rows).

Every ratio is measured in one process, interleaved with its floor (one call of each in
turn, best of k: :func:`validation.benchmarks._timing.interleaved`), and printed as it is
measured with its goal, met/missed and the load average:

- unpadded ``angular_spectrum`` at N = 1024 and 2048 (quick: 256, 512), complex128 and
  complex64, against a bare pyfftw forward + inverse in-place FFT pair of the same size
  and dtype (FFTW_MEASURE, same threads, planned afresh in this run:
  :func:`validation.benchmarks._timing.fft_pair`): goal <= 1.10x; beside it what a
  step adds to the pair: ``multiply_pass_x_pair``, the transfer-function multiply alone
  (one read-write pass over the spectrum plus the half TF, on one core), and
  ``input_kept_x_pair``, the step's out-of-place forward FFT (the input field is kept)
  less the floor's in-place one (writing to other memory than it reads);
- 2x zero-padded step at N = 2048 (quick: 512) against the padded (2N) FFT pair, its real
  floor: goal <= 1.15x (the step runs on a column band: :mod:`waveoptics._band`);
- the first step in a second process with the wisdom persisted, N = 2048 (quick: 512),
  against a warm step in that same process: goal <= 2x (the median of
  :data:`FIRST_STEP_PROCESSES` fresh processes, the range beside it: a single first
  step is one sample of page faults and cache state);
- full mode only: the first step ever (empty wisdom cache) at N = 1024, which must say
  in one stderr line that planning takes seconds;
- information rows: the peak memory of one step in field arrays, and the peers
  (prysm, LightPipes, POPPY, hcipy) when installed (``pip install .[peers]``).

Run: ``python -m validation.benchmarks.bench_propagation [--quick]`` (quick ~7 s,
full ~90 s at load ~1, ~100 s with the peers, 50 s of it planning the floors afresh;
a first full run also plans the steps' transforms: ~25 s more).
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import tracemalloc
from pathlib import Path

import numpy as np

from validation.benchmarks._timing import (best_of, fft_pair, goal_row, interleaved, peer_failed, report,
                                           scipy_fft_workers)

__all__ = ["run", "main"]

ROOT = Path(__file__).resolve().parents[2]


def _field(n: int, dtype):
    from waveoptics import Field, Grid

    g = Grid(n, 1e-4)
    return Field(np.exp(-g.r2() / (n * 1e-4 / 8) ** 2).astype(dtype), g, 1.064e-6)


def _peak_memory_arrays(field, n: int, dtype) -> float:
    """Peak memory of one step in field arrays, counted the worst way: an empty buffer
    pool (so the output is a new allocation), the transfer function built during the
    step (cache cleared), plus the input field that must exist."""
    from waveoptics._fft import FFTWBackend
    from waveoptics.propagators import angular_spectrum, clear_cache

    backend = FFTWBackend()
    angular_spectrum(field, 1.0, backend=backend)  # wisdom for these transforms exists
    clear_cache()
    backend.release_buffers()
    tracemalloc.start()
    tracemalloc.reset_peak()
    out = angular_spectrum(field, 1.0, backend=backend)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    del out
    return 1.0 + peak / (n * n * np.dtype(dtype).itemsize)


def _peer_steps(n: int, field, z: float, failed: list) -> dict:
    """Each installed peer's accurate step on the same field (absent peers left out; one
    installed that fails adds its :func:`~validation.benchmarks._timing.peer_failed`
    row to ``failed``)."""
    steps = {}
    data, dx, wl = np.asarray(field.data), field.grid.dx, field.wavelength
    try:
        from prysm.propagation import angular_spectrum, angular_spectrum_transfer_function

        tf = angular_spectrum_transfer_function(n, wl * 1e6, dx * 1e3, z * 1e3)

        def prysm_step():  # prysm's FFTs are scipy.fft's: given the same threads as ours
            with scipy_fft_workers():
                return angular_spectrum(data, wl * 1e6, dx * 1e3, z * 1e3, tf=tf)
        steps["prysm (precomputed TF, scipy.fft on all cores)"] = prysm_step
    except ImportError:  # not installed
        pass
    except Exception as e:  # noqa: BLE001 - installed but changed: a row says so
        failed.append(peer_failed("prysm", e))
    try:
        import LightPipes as lp

        lpf = lp.Begin(n * dx, wl, n)
        lpf.field = data.astype(complex)
        steps["LightPipes Forvard"] = lambda: lp.Forvard(lpf, z)
    except ImportError:
        pass
    except Exception as e:  # noqa: BLE001
        failed.append(peer_failed("LightPipes", e))
    try:
        import logging

        import astropy.units as u
        import poppy

        logging.getLogger("poppy").setLevel(logging.ERROR)  # its oversampling advice, once per step
        pwf = poppy.FresnelWavefront(n * dx / 2 * u.m, wavelength=wl * u.m, npix=n, oversample=1)
        pwf.wavefront = data.astype(complex)  # same pitch dx; z << its beam's Rayleigh range: plane-to-plane steps
        steps["POPPY FresnelWavefront.propagate_fresnel"] = lambda: pwf.propagate_fresnel(z * u.m)
    except ImportError:
        pass
    except Exception as e:  # noqa: BLE001
        failed.append(peer_failed("POPPY", e))
    try:
        import hcipy

        grid = hcipy.make_uniform_grid([n, n], [n * dx, n * dx])
        hf = hcipy.Wavefront(hcipy.Field(data.ravel(), grid), wl)
        prop = hcipy.AngularSpectrumPropagator(grid, z)
        steps["hcipy AngularSpectrum"] = lambda: prop(hf)
    except ImportError:
        pass
    except Exception as e:  # noqa: BLE001
        failed.append(peer_failed("hcipy", e))
    return steps


def _multiply_pass(backend, n: int, dtype):
    """The step's transfer-function multiply alone (the cached half TF on an n×n
    spectrum): the memory traffic a step adds to the FFT pair (information)."""
    from waveoptics.propagators import _angular_spectrum_tf

    multiply = _angular_spectrum_tf(True)((n, n), 1e-4, 1.0, 1.064e-6, 1.0 / (n * n), dtype)
    buf = backend.empty((n, n), dtype)
    buf[...] = 1.0
    return lambda: multiply(buf)


def _step_rows(backend, sizes, repeat: int) -> list:
    from waveoptics.propagators import angular_spectrum

    rows = []
    for n in sizes:
        for dtype in (np.complex128, np.complex64):
            f = _field(n, dtype)
            pair, spectrum = fft_pair(n, dtype, backend.threads), backend.empty((n, n), dtype)
            best = interleaved({"pair": pair, "step": lambda: angular_spectrum(f, 1.0, backend=backend),
                                "multiply": _multiply_pass(backend, n, dtype),
                                "forward": lambda: backend.fft2_into(f.data, spectrum),
                                "floor_forward": pair.forward}, repeat)
            rows.append(report(goal_row(f"unpadded TF step N={n} {np.dtype(dtype).name} / {np.dtype(dtype).name} "
                                        "FFT pair", best["step"], best["step"] / best["pair"], 1.10, "x pair",
                                        fft_pair_seconds=best["pair"],
                                        multiply_pass_x_pair=best["multiply"] / best["pair"],
                                        input_kept_x_pair=(best["forward"] - best["floor_forward"]) / best["pair"])))
            if dtype is np.complex128:
                for peer, fn in _peer_steps(n, f, 1.0, rows).items():
                    try:
                        t = best_of(fn, 2)
                    except Exception as e:  # noqa: BLE001 - a peer that fails to run is a row, not a crash
                        rows.append(peer_failed(peer, e))
                        continue
                    rows.append(report({"name": f"{peer} N={n} complex128", "seconds": t,
                                        "ratio_to_fft_pair": t / best["pair"], "ours_speedup": t / best["step"]}))
    return rows


def _padded_rows(backend, n: int, repeat: int) -> list:
    from waveoptics.propagators import angular_spectrum

    rows = []
    for dtype in (np.complex128, np.complex64):
        f = _field(n, dtype)
        best = interleaved({"pair2": fft_pair(2 * n, dtype, backend.threads),
                            "padded": lambda: angular_spectrum(f, 1.0, pad=2, backend=backend)}, repeat)
        rows.append(report(goal_row(f"2x padded step N={n} {np.dtype(dtype).name} / 2N FFT pair", best["padded"],
                                    best["padded"] / best["pair2"], 1.15, "x 2N pair",
                                    padded_fft_pair_seconds=best["pair2"])))
    return rows


_SECOND_PROCESS = """
import json, sys, time, warnings
t0 = time.perf_counter()
import numpy as np
from waveoptics import Field, Grid
from waveoptics.propagators import angular_spectrum
n = int(sys.argv[1])
g = Grid(n, 1e-4)
f = Field(np.exp(-g.r2() / (n * 1e-4 / 8) ** 2).astype("complex128"), g, 1.064e-6)
t1 = time.perf_counter()
angular_spectrum(f, 1.0)
first = time.perf_counter() - t1
warm = []
for _ in range(int(sys.argv[2])):
    t = time.perf_counter()
    angular_spectrum(f, 1.0)
    warm.append(time.perf_counter() - t)
print(json.dumps({"import": t1 - t0, "first": first, "warm": min(warm)}))
"""


def _subprocess(n: int, repeat: int, cache=None) -> tuple:
    env = dict(os.environ)
    if cache is not None:
        env["LIGHTSAIL_CACHE_DIR"] = str(cache)
    out = subprocess.run([sys.executable, "-c", _SECOND_PROCESS, str(n), str(repeat)], capture_output=True,
                         text=True, cwd=ROOT, env=env, timeout=600)
    if out.returncode:
        raise RuntimeError(out.stderr[-500:])
    return json.loads(out.stdout.strip().splitlines()[-1]), out.stderr


FIRST_STEP_PROCESSES = 5
"""Fresh processes whose first step is timed (each has one; the median is the row)."""


def _first_step_rows(backend, n: int, quick: bool) -> list:
    """The first step of a fresh process once this one has planned (and saved) size n."""
    from waveoptics.propagators import angular_spectrum

    angular_spectrum(_field(n, np.complex128), 1.0, backend=backend)  # wisdom for n exists on disk
    runs = sorted((_subprocess(n, 3)[0] for _ in range(FIRST_STEP_PROCESSES)), key=lambda r: r["first"] / r["warm"])
    res = runs[len(runs) // 2]  # the median process: one first step each, spread 1.9-3.0x on an idle machine
    rows = [report(goal_row(f"first step N={n} in a second process (wisdom persisted) / warm step", res["first"],
                            res["first"] / res["warm"], 2.0, "x warm", warm_seconds=res["warm"],
                            import_seconds=res["import"], processes=len(runs),
                            range_x_warm=f"{runs[0]['first'] / runs[0]['warm']:.2f}-"
                                         f"{runs[-1]['first'] / runs[-1]['warm']:.2f}"))]
    if not quick:
        with tempfile.TemporaryDirectory() as tmp:
            res, err = _subprocess(1024, 1, cache=tmp)
        lines = sum("PlanningNotice" in line for line in err.splitlines())
        row = goal_row("first step ever N=1024 (empty wisdom cache): notice lines on stderr", res["first"],
                       float(lines), 1.0, "lines", first_ever_seconds=res["first"])
        row["met"] = "met" if lines == 1 else "missed"
        rows.append(report(row))
    return rows


def run(quick: bool = False) -> list:
    """Rows with goals (issue 16) and information rows (memory, peers)."""
    from waveoptics._fft import FFTWBackend

    backend = FFTWBackend()
    repeat = 5 if quick else 9
    rows = _step_rows(backend, (256, 512) if quick else (1024, 2048), repeat)
    rows += _padded_rows(backend, 512 if quick else 2048, 3 if quick else 5)
    rows += _first_step_rows(backend, 512 if quick else 2048, quick)
    for n in ((512,) if quick else (1024, 2048)):
        f = _field(n, np.complex128)
        rows.append(report({"name": f"peak memory of one step N={n} complex128 [field arrays]",
                            "peak_memory_arrays": _peak_memory_arrays(f, n, np.complex128)}))
    return rows


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes, fewer repeats")
    args = parser.parse_args(argv)
    from waveoptics._fft import describe

    print(f"backend: {describe()}", flush=True)
    run(args.quick)


if __name__ == "__main__":
    main()
