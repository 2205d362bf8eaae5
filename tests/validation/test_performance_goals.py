"""The performance case's goal table (issue 16): the goals are the rows' own (goal_row),
each measured value beside its goal, met/missed marked, no NaN cell anywhere, rows
without a goal left out of the goal table."""

import math
import types

from validation.benchmarks._timing import goal_row
from validation.cases import performance


def _bench(rows):
    mod = types.ModuleType("fake_bench")
    mod.run = lambda quick: rows
    return mod


def test_goal_table_lists_every_goal_row_with_its_verdict_and_no_nan(tmp_path, monkeypatch):
    benches = {
        "bench_propagation": _bench([goal_row("unpadded TF step N=1024 complex128 / FFT pair", 0.012, 1.21, 1.10,
                                              "x pair", fft_pair_seconds=0.01),
                                     goal_row("unpadded TF step N=2048 complex128 / FFT pair", 0.04, 0.95, 1.10,
                                              "x pair"),
                                     {"name": "peak memory", "peak_memory_arrays": 3.0}]),
        "bench_startup": _bench([goal_row("`lightsail --version` wall [s]", 0.2, 0.2, 0.3, "s", cpu_seconds=math.nan),
                                 {"name": "import lightsail", "seconds": 0.1}]),
        "bench_studies": _bench([{"name": "speed-up 2 workers vs 1", "seconds": 9.0, "value": 1.7, "unit": "x",
                                  "goal_at_least": 1.8, "met": "missed", "load": 1.0}]),
    }
    monkeypatch.setattr(performance, "benchmark_names", lambda: list(benches))
    monkeypatch.setattr(performance, "_import_benchmark", benches.__getitem__)
    result = performance.run(tmp_path, quick=False)
    caption, header, rows = result.tables[0]
    assert header == performance.GOAL_COLUMNS and "2 of 4 met" in caption
    assert [r[0] for r in rows] == ["unpadded TF step N=1024 complex128 / FFT pair",
                                    "unpadded TF step N=2048 complex128 / FFT pair", "`lightsail --version` wall [s]",
                                    "speed-up 2 workers vs 1"]
    assert rows[3][2:5] == ["1.7 x", "≥ 1.8 x", "missed"]
    assert rows[0][1:5] == ["bench_propagation", "1.21 x pair", "≤ 1.1 x pair", "missed"]
    assert rows[1][4] == "met" and rows[2][2:5] == ["0.2 s", "≤ 0.3 s", "met"]
    for _, _, table in result.tables:   # the goal table and each benchmark's own: no NaN text, no NaN float
        for row in table:
            assert not any(isinstance(c, float) and math.isnan(c) for c in row), row
            assert not any(str(c).strip().lower() == "nan" for c in row), row
    startup = next(t for t in result.tables if t[0].startswith("bench_startup"))
    assert startup[2][0][startup[1].index("cpu_seconds")] == ""   # the NaN cell left blank
    assert any("2 of 4 met" in n for n in result.notes)


def test_no_goal_rows_no_goal_table(tmp_path, monkeypatch):
    benches = {"bench_info": _bench([{"name": "timed", "seconds": 0.5}])}
    monkeypatch.setattr(performance, "benchmark_names", lambda: list(benches))
    monkeypatch.setattr(performance, "_import_benchmark", benches.__getitem__)
    result = performance.run(tmp_path, quick=True)
    assert len(result.tables) == 1 and result.tables[0][0].startswith("bench_info")


def test_an_installed_peer_that_fails_is_a_row_not_a_silent_skip(monkeypatch):
    """A peer that imports but fails to set up (a changed API, a clash in the process)
    is tabled with its error; one that is not installed is left out."""
    import sys

    import numpy as np

    from validation.benchmarks import bench_propagation

    class Broken(types.ModuleType):
        def __getattr__(self, name):
            if name.startswith("__"):  # the import machinery and inspect probe these
                raise AttributeError(name)
            raise RuntimeError("changed API")

    monkeypatch.setitem(sys.modules, "hcipy", Broken("hcipy"))
    for absent in ("prysm", "prysm.propagation", "LightPipes", "poppy"):
        monkeypatch.setitem(sys.modules, absent, None)  # import raises ImportError: not installed
    failed = []
    steps = bench_propagation._peer_steps(8, bench_propagation._field(8, np.complex128), 1.0, failed)
    assert steps == {}
    assert [r["name"] for r in failed] == ["peer hcipy: installed but failed (RuntimeError: changed API)"]
