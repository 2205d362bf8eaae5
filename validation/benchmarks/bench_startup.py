"""Benchmark: what a user waits for before any physics runs (issue 16 rows).

Each row is a fresh ``python -m lightsail ...`` process, best of k wall times (and the
CPU time of that best run, which load inflates less), printed as it is measured with
the goal, met/missed and the load average:

- ``lightsail --version``: goal <= 0.3 s;
- ``lightsail launch --eta closed-form`` (the 600 s Table 3 launch with Parkin's η,
  the folder written, its figure included): goal <= 1.5 s;
- information rows: the import time of the package alone (``import lightsail``) and of
  the launch's heavy dependencies (``python -X importtime``: kinematics, astropy.table,
  matplotlib.figure), so a missed goal names what bounds it.

Run: ``python -m validation.benchmarks.bench_startup [--quick]`` (quick: best of 2,
~10 s; full: best of 5, ~31 s at load ~1).
"""

import argparse
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from validation.benchmarks._timing import goal_row, report

__all__ = ["run", "main"]

ROOT = Path(__file__).resolve().parents[2]


def _timed_process(args: list, repeat: int) -> tuple:
    """(best wall [s], CPU [s] of that run, stderr) of ``python args`` run ``repeat`` times."""
    best, cpu, err = float("inf"), float("nan"), ""
    for _ in range(max(1, repeat)):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        out = subprocess.run([sys.executable, *args], capture_output=True, text=True, cwd=ROOT, timeout=300)
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if out.returncode:
            raise RuntimeError(f"{args}: exit {out.returncode}: {out.stderr[-300:]}")
        if wall < best:
            best, err = wall, out.stderr
            cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return best, cpu, err


def _import_breakdown(stderr: str, names) -> dict:
    """Cumulative import time [s] of each module in ``names`` from -X importtime output."""
    found = {}
    for line in stderr.splitlines():
        m = re.match(r"import time:\s+\d+ \|\s+(\d+) \|\s+(\S.*)$", line)
        if m and m.group(2).strip() in names:
            found[m.group(2).strip()] = int(m.group(1)) / 1e6
    return found


def run(quick: bool = False) -> list:
    """Rows with goals (issue 16) and the import breakdown."""
    repeat = 2 if quick else 5
    rows = []
    wall, cpu, _ = _timed_process(["-m", "lightsail", "--version"], repeat)
    rows.append(report(goal_row("`lightsail --version` wall [s]", wall, wall, 0.3, "s", cpu_seconds=cpu)))
    with tempfile.TemporaryDirectory() as tmp:
        folder = os.path.join(tmp, "launch")
        args = ["-m", "lightsail", "launch", "--eta", "closed-form", "--out", folder, "--overwrite"]
        wall, cpu, _ = _timed_process(args, repeat)
        rows.append(report(goal_row("`lightsail launch --eta closed-form` wall [s] (folder + figure)", wall, wall,
                                    1.5, "s", cpu_seconds=cpu)))
        _, _, err = _timed_process(["-X", "importtime", *args], 1)
    heavy = ("lightsail.commands.launch", "kinematics", "astropy.units", "astropy.table", "matplotlib.figure",
             "lightsail.launch", "waveoptics")
    for name, sec in _import_breakdown(err, heavy).items():
        rows.append(report({"name": f"launch --eta closed-form: import {name} (cumulative)", "seconds": sec}))
    wall, cpu, _ = _timed_process(["-c", "import lightsail"], repeat)
    rows.append(report({"name": "`import lightsail` (API resolved on first use)", "seconds": wall,
                        "cpu_seconds": cpu}))
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="best of 2 instead of 5")
    args = parser.parse_args(argv)
    run(args.quick)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
