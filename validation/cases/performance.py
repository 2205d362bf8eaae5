"""Performance: the benchmark tables, measured on this machine at this time.

Runs every ``validation/benchmarks/bench_*.py`` present (``run(quick)`` returning rows
with ``name``, ``seconds`` and ratios) and tables the rows. Speed has no pass/fail
tolerance here: timings depend on the machine and its load. The only checks are
sanity checks that each benchmark ran and timed something, and that every time is
finite and positive (rows with ``seconds`` None/NaN are information rows, e.g. the
accuracy a benchmark reports beside its timings).
Speed goals of the project are shown beside the measured numbers as information.
"""

import importlib
import math
import time
from pathlib import Path

from validation.benchmarks import benchmark_names
from validation.framework import CaseResult, Figure, check_bound
from validation.runner import cpu_model, environment, failed_check

__all__ = ["AREA", "TITLE", "run", "GOALS"]

AREA = "Performance"
TITLE = "Benchmark timings and ratios (measured on this machine at this time)"

#: Speed goals, matched by a word in the benchmark's module name.
GOALS = {
    "prop": "one vacuum step ≤ 1.3× a pyfftw FFT pair unpadded, ≤ 4.6× 2×-padded; "
            "≥ 2× faster than the fastest accurate peer",
    "eff": "64-distance η table < 1 s (circular symmetry), < 20 s for a 1024² "
           "hexagonal-segmented aperture on 2 cores",
    "launch": "600 s Table 3 launch with closed-form η < 0.2 s; default "
              "`lightsail launch` < 60 s on 2 cores",
    "kinem": "600 s Table 3 launch with closed-form η < 0.2 s",
    "screen": "2048² screen with subharmonics ≤ 2× one 2048² pyfftw FFT pair + draws",
    "atmos": "2048² screen with subharmonics ≤ 2× one 2048² pyfftw FFT pair + draws",
}


def _goal(bench: str) -> str:
    return "; ".join(dict.fromkeys(g for key, g in GOALS.items() if key in bench)) or "—"


def _columns(rows: list) -> list:
    cols = ["name", "seconds"]
    for row in rows:
        cols += [k for k in row if k not in cols]
    return cols


def _import_benchmark(name: str):
    return importlib.import_module(f"validation.benchmarks.{name}")


def _run_benchmark(name: str, quick: bool):
    """(rows, elapsed [s], error text or None) for one benchmark module."""
    start = time.perf_counter()
    try:
        module = _import_benchmark(name)
        rows = [dict(r) for r in module.run(quick)]
        return rows, time.perf_counter() - start, None
    except Exception as exc:  # noqa: BLE001 - one broken benchmark must not hide the rest
        return [], time.perf_counter() - start, f"{type(exc).__name__}: {exc}"


def _seconds(row: dict) -> float:
    value = row.get("seconds", math.nan)
    if value is None or isinstance(value, bool) or not isinstance(value, (int, float)):
        return math.nan
    return float(value)


def _time_check(bench: str, rows: list):
    """One sanity check per benchmark over its timed rows (smallest time shown).

    A row whose ``seconds`` is absent, None or NaN is an information row (an accuracy
    figure, say), not a timing; an infinite, zero or negative time fails, and so does
    a benchmark with no timed row at all.
    """
    times = [_seconds(r) for r in rows]
    timed = [t for t in times if not math.isnan(t)]
    untimed = [str(r.get("name", "?")) for r, t in zip(rows, times) if math.isnan(t)]
    smallest = min(timed) if timed and all(math.isfinite(t) for t in timed) else math.nan
    resolution = time.get_clock_info("perf_counter").resolution
    why = ("benchmarks have no speed tolerance (times depend on machine and load); this only "
           "catches a broken timer, an infinite/negative time or a benchmark that timed nothing")
    if untimed:
        why += f"; {len(untimed)} information rows without a time: {', '.join(untimed)}"
    return check_bound(f"{bench}: all {len(timed)} times finite and positive (smallest shown)",
                       smallest, resolution, upper=False, unit="s",
                       source="sanity bound: perf_counter resolution", why=why)


def _figure(out_dir: Path, bars: list) -> Figure:
    """Horizontal log-scale bars of (benchmark, row name, seconds), coloured by benchmark."""
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(10, 0.28 * len(bars) + 1.8), layout="constrained")
    ax = fig.add_subplot()
    benches = list(dict.fromkeys(b for b, _, _ in bars))
    for k, bench in enumerate(benches):
        idx = [i for i, b in enumerate(bars) if b[0] == bench]
        ax.barh(idx, [bars[i][2] for i in idx], color=f"C{k}", label=bench)
    ax.set_yticks(range(len(bars)), [name[:60] for _, name, _ in bars], fontsize=7)
    ax.invert_yaxis()
    ax.set_xscale("log")
    ax.set_xlabel("wall-clock time [s]")
    ax.set_title(f"Measured on this machine at this time\n{cpu_model()}", fontsize=10)
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(axis="x", which="both", alpha=0.3)
    path = out_dir / "benchmark_times.png"
    fig.savefig(path, dpi=150)
    return Figure(str(path), "Wall-clock time of each benchmark row (log scale, one colour per benchmark). "
                             "Compare bars within one benchmark, as the ratio columns of the tables do; "
                             "absolute times depend on this machine and its load at the time of the run.")


def run(out_dir: Path, quick: bool) -> CaseResult:
    """Run every benchmark present; table their rows with the speed goals."""
    out_dir = Path(out_dir)
    env = environment(quick)
    result = CaseResult(AREA, TITLE, meta={"cpu_model": env["cpu_model"], "cores_available":
                                          env["cores_available"], "fft": env["fft"], "quick": quick})
    result.notes.append(f"Measured on this machine at this time: {env['cpu_model']}, "
                        f"{env['cores_available']} cores available to this process, "
                        f"{env['created_utc']}. Other processes on the machine affect these numbers. "
                        "Benchmarks have no pass/fail tolerance; the checks only assert that each "
                        "benchmark ran and every time is finite and positive.")
    bars = []
    names = benchmark_names()
    if not names:
        result.notes.append("No benchmarks present in validation/benchmarks/ (bench_*.py).")
    for bench in names:
        rows, elapsed, error = _run_benchmark(bench, quick)
        if error:
            result.checks.append(failed_check(f"{bench} ran without an exception", "benchmark raised", error))
            continue
        result.checks.append(_time_check(bench, rows))
        cols = _columns(rows)
        result.tables.append((f"{bench} ({'quick' if quick else 'full'}; {elapsed:.1f} s in all) — "
                              f"goal: {_goal(bench)}", cols, [[r.get(c, "") for c in cols] for r in rows]))
        bars += [(bench, str(r.get("name", "?")), _seconds(r)) for r in rows
                 if math.isfinite(_seconds(r)) and _seconds(r) > 0]
    if bars:
        result.figures.append(_figure(out_dir, bars))
    return result
