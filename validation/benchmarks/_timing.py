"""Timing helpers shared by the benchmarks: best-of-N wall time, interleaved ratios,
the FFT floor, goal rows printed as they are measured.

On a shared machine a ratio is only meaningful when numerator and floor are timed in
the same process, interleaved (one call of each in turn, best of k for each), so a
burst of load hits both: :func:`interleaved`. Every goal row records the 1-minute load
average at the time (:func:`load`).
"""

import math
import os
import sys
import time

__all__ = ["best_of", "timed", "fft_pair", "interleaved", "load", "goal_row", "report", "run_main", "peer_failed", "scipy_fft_workers"]


def timed(fn, repeat: int) -> tuple:
    """(best wall time [s] over ``repeat`` calls, the last result); no warm-up call."""
    best, out = math.inf, None
    for _ in range(max(1, repeat)):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return best, out


def best_of(fn, repeat: int) -> float:
    """Best wall time [s] of ``repeat`` calls after one warm-up call (plans, caches)."""
    fn()
    return timed(fn, repeat)[0]


_PAIRS: dict = {}
"""Floor plans made in this process, by (n, dtype, threads): planned once, kept."""


def fft_pair(n: int, dtype="complex128", threads: int | None = None):
    """A callable running one bare pyfftw forward + inverse in-place FFT pair on an
    n×n aligned array (FFTW_MEASURE): the floor every benchmark ratio refers to.

    The floor is planned afresh in this process, with FFTW's wisdom set aside while it
    is measured (and restored after): a plan taken from persisted wisdom is only as
    good as the load when it was measured (seen: a 2048² complex128 inverse at twice
    the time of its forward, which made a step look faster than its floor). Planning
    costs ~2 s at 1024², ~6 s at 2048², ~20 s at 4096² per dtype, once per process.
    """
    import numpy as np
    import pyfftw

    from waveoptics._fft import _cpu_count

    key = (int(n), np.dtype(dtype).str, threads or _cpu_count())
    if key not in _PAIRS:
        a = pyfftw.empty_aligned((n, n), dtype=dtype)
        kw = dict(axes=(0, 1), flags=("FFTW_MEASURE",), threads=key[2])
        saved = pyfftw.export_wisdom()
        pyfftw.forget_wisdom()
        try:
            plans = (pyfftw.FFTW(a, a, direction="FFTW_FORWARD", **kw), pyfftw.FFTW(a, a, direction="FFTW_BACKWARD", **kw))
        finally:
            pyfftw.forget_wisdom()
            pyfftw.import_wisdom(saved)
        a[...] = 1.0
        _PAIRS[key] = plans
    fwd, bwd = _PAIRS[key]

    def pair():
        fwd.execute()
        bwd.execute()
    pair.forward = fwd.execute  # the floor's in-place forward alone (information rows)
    return pair


def interleaved(fns: dict, repeat: int) -> dict:
    """Best wall time [s] of each callable in ``fns`` over ``repeat`` rounds, one call of
    each per round in turn, after one warm-up call each (plans, caches)."""
    for fn in fns.values():
        fn()
    best = {k: math.inf for k in fns}
    for _ in range(max(1, repeat)):
        for k, fn in fns.items():
            start = time.perf_counter()
            fn()
            best[k] = min(best[k], time.perf_counter() - start)
    return best


def load() -> float:
    """The 1-minute load average (cores busy) of the machine now."""
    try:
        return round(os.getloadavg()[0], 2)
    except OSError:  # pragma: no cover - not available
        return math.nan


def goal_row(name: str, seconds: float, value: float, goal: float, unit: str, **extra) -> dict:
    """A row of the issue-16 table: the measured ``value`` (a ratio or a time in
    ``unit``) beside its ``goal`` (value <= goal is met), the load, and ``extra``."""
    return {"name": name, "seconds": seconds, "value": value, "unit": unit, "goal": goal,
            "met": "met" if value <= goal else "missed", "load": load(), **extra}


def report(row: dict) -> dict:
    """Print one row as soon as it is measured (flushed) and return it."""
    skip = ("name", "seconds", "value", "unit", "goal", "goal_at_least", "met", "load")
    extra = ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                      for k, v in row.items() if k not in skip)
    if "goal" in row or "goal_at_least" in row:
        goal = f"goal <= {row['goal']:<6g}" if "goal" in row else f"goal >= {row['goal_at_least']:<6g}"
        text = (f"{row['name']:<64} {row['value']:9.3f} {row['unit']:<10} {goal} "
                f"{row['met']:<7} load {row['load']:.1f}" + (f"  ({extra})" if extra else ""))
    else:
        sec = f"{row['seconds']:9.3g} s" if "seconds" in row else " " * 11  # an information row has none
        text = f"{row['name']:<64} {sec}  {extra}"
    print(text, flush=True)
    sys.stdout.flush()
    return row


def scipy_fft_workers(threads: int | None = None):
    """``scipy.fft.set_workers`` context (default: the cores ours use): a peer whose FFTs
    are scipy.fft's (prysm) is timed with the same threads as our steps."""
    import scipy.fft

    from waveoptics._fft import _cpu_count

    return scipy.fft.set_workers(threads or _cpu_count())


def peer_failed(name: str, error: BaseException) -> dict:
    """The information row of a peer that is installed but failed to set up or run (a
    changed API, a clash in one process): printed and tabled, never silently skipped
    (one such skip hid a crash of hcipy next to our pyfftw import)."""
    return report({"name": f"peer {name}: installed but failed ({type(error).__name__}: {str(error)[:160]})"})


def run_main(run, argv=None) -> int:
    """Command-line entry of a benchmark module: ``run(quick=...)`` with ``--quick`` taken
    from ``argv`` (default: ``sys.argv[1:]``); its rows print as they are measured."""
    import sys

    argv = sys.argv[1:] if argv is None else argv
    run(quick="--quick" in argv)
    return 0
