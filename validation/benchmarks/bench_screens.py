"""Benchmark: phase-screen generation against the FFT floor, and extruded screens per row
(issue 16 rows).

Ratios are measured in one process, interleaved with the floor (best of k each), and
printed as they are measured with the goal, met/missed and the load average:

- the default screen (:func:`atmosphere.screens.phase_screens`, method "sampled",
  count=1, random draws included) at N = 2048 (quick: 512) against one bare pyfftw
  forward + inverse FFT pair of N² complex128 on all cores: goal <= 2x; the same per
  screen of a pair (count=2) and from a prepared :class:`ScreenModel`;
- an extruded screen, W = 512: ms per row through :class:`atmosphere.extrusion.ExtrudedScreen`
  one row at a time and at request sizes 16 and 256: goal <= 0.3 ms/row at any request
  size; beside it, in the same run, the bare matrix-vector product A·z each row needs
  (the memory-bound floor) and the per-call :func:`extrude` with rows=1 (which copies
  the strip every call);
- information rows: building the ScreenModel once, and the accuracy at N = 256 (quick:
  128), mean D(N/2) / von Kármán theory ± SE over 200 (quick: 50) screens per method;
  aotools and hcipy at the same N when installed.

Run: ``python -m validation.benchmarks.bench_screens [--quick]`` (quick ~10 s, full
~22 s at load ~1).
"""

import argparse
import math
import time

import numpy as np

from validation.benchmarks._timing import best_of, fft_pair, goal_row, interleaved, peer_failed, report

__all__ = ["run", "main"]

DX, R0, L0 = 0.01, 0.1, 100.0


def _peers(n: int, failed: list) -> dict:
    """Peer screen generators at the same N, pitch, r0 and L0 (absent ones left out; one
    installed that fails adds its :func:`~validation.benchmarks._timing.peer_failed` row
    to ``failed``)."""
    out = {}
    try:
        from aotools.turbulence import phasescreen

        out["aotools ft_sh_phase_screen"] = lambda: phasescreen.ft_sh_phase_screen(R0, n, DX, L0, 0.01)
    except ImportError:  # not installed
        pass
    except Exception as e:  # noqa: BLE001 - installed but changed: a row says so
        failed.append(peer_failed("aotools", e))
    try:
        import hcipy

        grid = hcipy.make_pupil_grid(n, n * DX)
        layer = hcipy.FiniteAtmosphericLayer(grid, hcipy.Cn_squared_from_fried_parameter(R0, 500e-9), L0)
        out["hcipy FiniteAtmosphericLayer (reset)"] = lambda: layer.reset(make_independent_realization=True)
    except ImportError:
        pass
    except Exception as e:  # noqa: BLE001
        failed.append(peer_failed("hcipy", e))
    return out


def _accuracy(n: int, count: int) -> list:
    """Mean D(N/2) / von Kármán theory over ``count`` screens (x and y), per method."""
    from atmosphere import screens, spectra

    rows = []
    for method in screens.METHODS:
        stack = screens.phase_screens(n, DX, R0, np.random.default_rng(3), count=count, L0=L0, method=method)
        d = 0.5 * (screens.structure_function_estimate(stack, [n // 2], -1)
                   + screens.structure_function_estimate(stack, [n // 2], -2))[:, 0]
        th = float(spectra.structure_function(n // 2 * DX, R0, L0))
        rows.append(report({"name": f"accuracy: {method}, N={n}, {count} screens: D(N/2)/theory",
                            "d_half_ratio": d.mean() / th,
                            "d_half_se": d.std(ddof=1) / math.sqrt(len(d)) / th}))
    return rows


def _screen_rows(n: int, repeat: int) -> list:
    from atmosphere import screens

    rng = np.random.default_rng(1)
    t = time.perf_counter()
    model = screens._build_model(n, DX, R0, L0, 0.0, 5e-7, "sampled")
    rows = [report({"name": f"building the sampled ScreenModel N={n} once (weights)",
                    "seconds": time.perf_counter() - t})]
    best = interleaved({"pair": fft_pair(n, "complex128"),
                        "default": lambda: screens.phase_screens(n, DX, R0, rng, L0=L0),
                        "model1": lambda: screens.screens_from_model(model, rng, 1),
                        "model2": lambda: screens.screens_from_model(model, rng, 2)}, repeat)
    pair = best["pair"]
    rows.append(report(goal_row(f"default phase screen N={n} (phase_screens, draws incl.) / FFT pair",
                                best["default"], best["default"] / pair, 2.0, "x pair", fft_pair_seconds=pair)))
    rows.append(report(goal_row(f"screen N={n} from a ScreenModel (count=1) / FFT pair", best["model1"],
                                best["model1"] / pair, 2.0, "x pair")))
    rows.append(report(goal_row(f"screen N={n} per screen of a pair (count=2) / FFT pair", best["model2"] / 2,
                                best["model2"] / 2 / pair, 2.0, "x pair")))
    for name, fn in _peers(n, rows).items():
        try:
            s = best_of(fn, 2)
        except Exception as e:  # noqa: BLE001 - a peer that fails to run is a row, not a crash
            rows.append(peer_failed(name, e))
            continue
        rows.append(report({"name": f"{name}, N={n}", "seconds": s, "ratio_to_fft_pair": s / pair}))
    return rows


def _extrusion_rows(width: int, rows_per_size: int) -> list:
    from atmosphere import extrusion

    ext = extrusion.extruder(width, DX, R0, L0=L0)
    strip = extrusion.start_strip(ext, np.random.default_rng(0))
    stream = extrusion.ExtrudedScreen(ext, strip, np.random.default_rng(5))
    stream.rows(8)
    z = strip[ext.history - ext.stencil[:, 0], ext.stencil[:, 1]]
    out = []
    for size in (1, 16, 256):
        calls = max(1, rows_per_size // size)
        with extrusion._one_blas_thread():  # the floor under the same BLAS setting as the rows
            matvec = interleaved({"floor": lambda: ext.A @ z}, 50)["floor"]
        start = time.perf_counter()
        for _ in range(calls):
            stream.rows(size)
        per_row = (time.perf_counter() - start) / (calls * size)
        out.append(report(goal_row(f"extruded screen W={width}, {size} row(s) per request [ms/row]", per_row,
                                   per_row * 1e3, 0.3, "ms/row", bare_matvec_ms=matvec * 1e3,
                                   ratio_to_bare_matvec=per_row / matvec)))
    s, start = strip, time.perf_counter()
    for _ in range(8):
        s = extrusion.extrude(ext, s, np.random.default_rng(6), rows=1)
    out.append(report({"name": f"extrude(rows=1) per call, W={width} (copies the strip each call) [ms/row]",
                       "seconds": (time.perf_counter() - start) / 8,
                       "ms_per_row": (time.perf_counter() - start) / 8 * 1e3}))
    return out


def run(quick: bool = False) -> list:
    """Rows with goals (issue 16) and information rows (model build, peers, accuracy)."""
    from waveoptics._fft import get_backend

    get_backend()  # the application's FFTW wisdom in this process (atmosphere._fft plans from it)
    n = 512 if quick else 2048
    rows = _screen_rows(n, 5 if quick else 7)
    rows += _extrusion_rows(512, 128 if quick else 512)
    return rows + _accuracy(128 if quick else 256, 50 if quick else 200)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="N = 512 instead of 2048, fewer rows")
    args = parser.parse_args(argv)
    run(quick=args.quick)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
