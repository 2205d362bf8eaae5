"""Design studies on Dask (issue 14): a point's numbers are bit-identical alone, in a
local sweep and on a cluster of separate scheduler/worker processes; studies resume
from their stored points; a failing point is recorded and the study goes on; a worker
killed mid-task is retried without a duplicate; Monte Carlo draws do not depend on the
workers; bad input is one line and exit code 2."""

import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from lightsail import NumericalOptions, launch
from lightsail.cli import main
from lightsail.scenario import default_scenario
from lightsail.studies import LaunchSpec, SegmentErrorModel, montecarlo, run_point, sweep
from lightsail.studies.engine import Task, run_tasks
from lightsail.studies.space import grid_points, parse_vary
from lightsail.studies.store import PointStore
from lightsail.studies.work import VARIABLES

distributed = pytest.importorskip("distributed")

FAST = NumericalOptions(eta_points=8, tolerance=1e-4)
SPEC = LaunchSpec(eta="numerical", numerical=FAST)
T_END = "120 s"
IDENTICAL = [k for k in VARIABLES]


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                       silence_logs=50)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def _values(summary_or_values, *, summary: bool) -> dict:
    if not summary:
        return summary_or_values
    return {k: (math.nan if summary_or_values.get(key) is None else float(summary_or_values[key]))
            for k, (_, key, _) in VARIABLES.items() if key is not None}


def _same(a: dict, b: dict) -> None:
    for k in b:
        assert (a[k] == b[k]) or (math.isnan(a[k]) and math.isnan(b[k])), (k, a[k], b[k])


def test_vary_reads_units_ranges_and_lists():
    a = parse_vary("aperture_diameter=1km:10km:4log")
    assert a.values == pytest.approx((1e3, 10 ** (3 + 1 / 3), 10 ** (3 + 2 / 3), 1e4)) and a.unit == "m"
    assert parse_vary("laser_power=35GW,100GW").values == (35e9, 100e9)
    shape, pts = grid_points([a, parse_vary("eta_a=0.5,1")])
    assert shape == (4, 2) and pts[1] == ((0, 1), {"aperture_diameter": 1e3, "eta_a": 1.0})
    assert grid_points([parse_vary("eta_a=0.5,1"), parse_vary("mass=1g,2g")], zip_axes=True)[0] == (2,)


@pytest.mark.parametrize("argv, needle", [
    (["sweep", "--vary", "aperture_diameter=1:2:3"], "needs a unit"),
    (["sweep", "--vary", "colour=1,2"], "unknown scenario key"),
    (["sweep", "--vary", "eta_a=0.5,1", "--vary", "mass=1g", "--zip"], "equally long"),
    (["optimize", "--minimize", "laser_power", "--subject-to", "beta>>0.2", "--over", "laser_power=1GW:2GW"],
     "NAME>=VALUE"),
    (["optimize", "--minimize", "laser_power", "--over", "laser_power=1GW"], "KEY=LO:HI"),
    (["montecarlo", "--draws", "4", "--seed", "1", "--piston-rms", "20nm", "--distance", "4e9m"], "hexagonal"),
])
def test_bad_study_input_is_one_line_and_exit_2(capsys, tmp_path, argv, needle):
    try:
        code = main([*argv, "--out", str(tmp_path / "s.nc")])
    except SystemExit as e:  # argparse's own usage errors
        code = e.code
    assert code == 2
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if "error:" in line]
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in err, err


def test_sweep_point_is_bit_identical_to_a_single_launch(client, tmp_path):
    """Sweep on a LocalCluster == lightsail.launch in this process == `lightsail launch --json`."""
    ds = sweep(vary=["aperture_diameter=3km,5km"], spec=SPEC, client=client, out=tmp_path / "s.nc",
               progress=False, t_end=T_END)
    alone = launch(eta="numerical", compare=(), numerical=FAST, t_end=T_END, aperture_diameter="5 km")
    point = {k: float(ds[k].values[1]) for k in IDENTICAL if k != "eta_alpha_switch"}
    _same(point, _values(alone.summary, summary=True))
    out = subprocess.run([sys.executable, "-m", "lightsail", "launch", "--eta", "numerical", "--eta-points", "8",
                          "--eta-tolerance", "1e-4", "--t-end", "120s", "--set", "aperture_diameter=5km", "--json",
                          "--quiet", "--out", str(tmp_path / "one")], capture_output=True, text=True, check=True)
    _same(point, _values(json.loads(out.stdout), summary=True))
    import xarray as xr

    with xr.open_dataset(tmp_path / "s.nc", engine="h5netcdf") as back:
        assert back["beta_end"].attrs["units"] == "1" and back["distance_end"].attrs["units"] == "m"
        assert float(back["beta_end"].values[1]) == point["beta_end"]
        assert json.loads(str(back["provenance"].values[1]))["launch"]["version"]


def test_sweep_on_a_separate_scheduler_and_worker_is_bit_identical(tmp_path):
    """`dask scheduler` + `dask worker` processes, reached by --scheduler-file."""
    sched_file = tmp_path / "scheduler.json"
    env = {**os.environ, "PYTHONPATH": os.getcwd()}
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--port", "0",
                               "--dashboard-address", ":0", "--scheduler-file", str(sched_file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)]
    try:
        for _ in range(100):
            if sched_file.exists() and sched_file.stat().st_size:
                break
            time.sleep(0.1)
        procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", "--scheduler-file",
                                       str(sched_file), "--nthreads", "1", "--nworkers", "1"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env))
        assert main(["sweep", "--eta", "numerical", "--eta-points", "8", "--eta-tolerance", "1e-4", "--t-end",
                     "120s", "--vary", "aperture_diameter=5km", "--scheduler-file", str(sched_file), "--quiet",
                     "--out", str(tmp_path / "c.nc")]) == 0
    finally:
        for p in procs[::-1]:
            p.send_signal(signal.SIGINT)
            p.wait(timeout=20)
    import xarray as xr

    alone = launch(eta="numerical", compare=(), numerical=FAST, t_end=T_END, aperture_diameter="5 km")
    with xr.open_dataset(tmp_path / "c.nc", engine="h5netcdf") as ds:
        _same({k: float(ds[k].values[0]) for k in IDENTICAL if k != "eta_alpha_switch"},
              _values(alone.summary, summary=True))


def test_restart_recomputes_only_missing_points_and_failures_are_recorded(client, tmp_path):
    spec = LaunchSpec(eta="closed-form")
    out = tmp_path / "r.nc"
    first = sweep(vary=["sail_diameter=-1m,2m,3m"], spec=spec, client=client, out=out, progress=False, t_end=T_END)
    assert list(first["status"].values) == ["error", "ok", "ok"]
    assert "sail_diameter" in str(first["error"].values[0]) and math.isnan(float(first["beta_end"].values[0]))
    parts = sorted((tmp_path / "r.nc.parts").glob("point-*.json"))
    assert len(parts) == 3
    parts[2].unlink()
    lines = []
    again = sweep(vary=["sail_diameter=-1m,2m,3m"], spec=spec, client=client, out=out, progress=False,
                  log=lines.append, t_end=T_END)
    assert any("2 already stored" in line and "1 to compute" in line for line in lines), lines
    np.testing.assert_array_equal(again["beta_end"].values, first["beta_end"].values)


def test_killed_worker_task_is_retried_without_duplicate(client, tmp_path):
    """SIGKILL the worker running a point; Dask reruns it elsewhere; one record per point."""
    s = default_scenario()
    spec = LaunchSpec(eta="numerical", numerical=NumericalOptions(eta_points=16))
    tasks = [Task(i, f"kill-test-{i}", (s, {"aperture_diameter": d, "t_end": 120.0}, None, spec))
             for i, d in enumerate((3e3, 4e3, 5e3))]
    store = PointStore(tmp_path / "parts")
    pids = client.run(os.getpid)
    import threading

    killed = []

    def killer():
        for _ in range(200):
            busy = [w for w, keys in client.processing().items() if keys]
            if busy:
                time.sleep(0.3)
                killed.append(pids[busy[0]])
                os.kill(pids[busy[0]], signal.SIGKILL)
                return
            time.sleep(0.05)

    t = threading.Thread(target=killer)
    t.start()
    records = run_tasks(client, run_point, tasks, store, progress=False)
    t.join()
    assert killed, "no task was seen running"
    assert sorted(records) == [0, 1, 2] and all(r["status"] == "ok" for r in records.values())
    assert all(r["pid"] != killed[0] for r in records.values())
    assert len(list((tmp_path / "parts").glob("point-*.json"))) == 3
    ref = run_point(*tasks[0].args)
    _same(records[0]["values"], ref["values"])


def test_montecarlo_draws_do_not_depend_on_workers(client, tmp_path):
    """Draw i from SeedSequence(S).spawn(N)[i]: cluster results == serial in-process results."""
    model = SegmentErrorModel(segment_size=400.0, piston_rms=1.06e-6 / (2 * np.pi), distances=(4e9,), n=128)
    spec = LaunchSpec(errors=model)
    ds, stats = montecarlo(draws=4, seed=7, spec=spec, client=client, out=tmp_path / "m.nc", progress=False)
    children = np.random.SeedSequence(7).spawn(4)
    serial = [run_point(default_scenario(), {}, c, spec)["eta_z"][0] for c in children[::-1]][::-1]
    assert list(ds["eta_z"].values[:, 0]) == serial
    assert stats["eta_z[4e+09 m]"]["n"] == 4 and 0 < stats["eta_z[4e+09 m]"]["mean"] < 0.81
