"""Parameter sweeps: every point of the product (or zip) of varied scenario keys is a
full launch (:func:`lightsail.studies.work.run_point`); the study is an xarray
Dataset with one dimension per varied key (or one ``point`` dimension with ``--zip``)
and one variable per summary quantity, with units and the provenance of every point.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from lightsail.studies.engine import Task, open_client, run_tasks
from lightsail.studies.space import grid_points, parse_vary
from lightsail.studies.store import PointStore, parts_folder, point_key, write_dataset
from lightsail.studies.work import VARIABLES, LaunchSpec, run_point

__all__ = ["sweep", "sweep_dataset", "study_tasks"]


def study_tasks(scenario, points, spec: LaunchSpec, seeds=None) -> list:
    """One :class:`Task` per point: its key hashes (scenario, point, seed, spec)."""
    seeds = seeds or [None] * len(points)
    return [Task(i, point_key(scenario.as_dict(), p, seed, spec), (scenario, p, seed, spec))
            for i, (p, seed) in enumerate(zip(points, seeds))]


def _provenance_text(record) -> str:
    return json.dumps({"status": record.get("status"), "host": record.get("host"), "pid": record.get("pid"),
                       "seconds": record.get("seconds"), "warnings": record.get("warnings"),
                       "launch": record.get("provenance")}, sort_keys=True)


def sweep_dataset(axes, shape, records: dict, *, zip_axes: bool, attrs: dict):
    """The study Dataset from index -> record (missing points are NaN with status "missing")."""
    import xarray as xr

    dims = ("point",) if zip_axes else tuple(a.key for a in axes)
    n = int(np.prod(shape))
    rec = [records.get(i, {"status": "missing", "values": {}}) for i in range(n)]
    data = {}
    for name, (unit, _, text) in VARIABLES.items():
        values = np.array([r.get("values", {}).get(name, math.nan) for r in rec], dtype=float).reshape(shape)
        data[name] = xr.Variable(dims, values, {"units": unit or "1", "long_name": text})
    seconds = np.array([r.get("seconds", math.nan) for r in rec], dtype=float).reshape(shape)
    data["runtime"] = xr.Variable(dims, seconds, {"units": "s", "long_name": "wall time of the point (not a result)"})
    for name, fn in (("status", lambda r: r.get("status") or ""), ("error", lambda r: r.get("error") or ""),
                     ("provenance", _provenance_text)):
        data[name] = xr.Variable(dims, np.array([fn(r) for r in rec], dtype=object).reshape(shape))
    coords = {}
    for a in axes:
        coords[a.key] = xr.Variable(dims if zip_axes else (a.key,), np.array(a.values, dtype=float),
                                    {"units": a.unit or "1", "spec": a.spec})
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _attrs(kind: str, scenario, spec: LaunchSpec, extra: dict) -> dict:
    from lightsail.meta import provenance
    from lightsail.scenario import scenario_toml

    prov = provenance()
    return {"study": kind, "scenario_toml": scenario_toml(scenario), "launch_spec": repr(spec),
            "provenance": json.dumps(prov, sort_keys=True, default=str), "version": str(prov.get("version")),
            **{k: (v if isinstance(v, (str, int, float)) else json.dumps(v, default=str)) for k, v in extra.items()}}


def sweep(scenario=None, vary=(), *, zip_axes: bool = False, spec: LaunchSpec | None = None, out=None,
          client=None, scheduler=None, scheduler_file=None, n_workers=None, progress: bool = True, log=None,
          **overrides):
    """Run a sweep and return its xarray Dataset (written to ``out`` if given).

    Parameters
    ----------
    scenario : None, str, Path, dict or kinematics.Scenario
        The base scenario (None: seed Table 3 with D_b = 4 km), as for :func:`lightsail.launch`.
    vary : sequence of str or Axis
        ``KEY=START:STOP:N[log]`` or ``KEY=V1,V2,...`` with units.
    zip_axes : bool
        Zip the axes (equal lengths) instead of their Cartesian product.
    spec : LaunchSpec
        How each point is launched.
    out : str or Path, optional
        Study file (``.nc`` or ``.zarr``); finished points go to ``<out>.parts/`` as they
        complete, and a rerun recomputes only the points missing there.
    client : distributed.Client, optional
        Else one is opened (``scheduler``, ``scheduler_file`` or a LocalCluster of ``n_workers``).
    """
    from lightsail.scenario import resolve_scenario

    s = resolve_scenario(scenario, **overrides)
    axes = [parse_vary(v) if isinstance(v, str) else v for v in vary]
    if not axes:
        from lightsail.errors import InputError

        raise InputError("a sweep needs at least one --vary KEY=...")
    spec = spec or LaunchSpec()
    shape, indexed = grid_points(axes, zip_axes=zip_axes)
    tasks = study_tasks(s, [p for _, p in indexed], spec)
    records = _run(tasks, out, client, scheduler, scheduler_file, n_workers, progress, log)
    ds = sweep_dataset(axes, shape, records, zip_axes=zip_axes,
                       attrs=_attrs("sweep", s, spec, {"vary": [a.spec and f"{a.key}={a.spec}" for a in axes],
                                                       "zip": int(zip_axes)}))
    if out is not None:
        write_dataset(ds, out)
    return ds


def _run(tasks, out, client, scheduler, scheduler_file, n_workers, progress, log) -> dict:
    """Run the tasks not already stored; index -> record for all of them."""
    import tempfile

    folder = parts_folder(out) if out is not None else Path(tempfile.mkdtemp(prefix="lightsail-study-"))
    store = PointStore(folder)
    done = store.load({t.index: t.key for t in tasks})
    todo = [t for t in tasks if t.index not in done]
    if log is not None:
        log(f"{len(tasks)} points: {len(done)} already stored in {folder}, {len(todo)} to compute")
    own = client is None and todo
    if own:
        client = open_client(scheduler=scheduler, scheduler_file=scheduler_file, n_workers=n_workers, log=log)
    try:
        done.update(run_tasks(client, run_point, todo, store, progress=progress) if todo else {})
    finally:
        if own:
            _close(client)
    return done


def _close(client) -> None:
    cluster = getattr(client, "cluster", None)
    client.close()
    if cluster is not None:
        cluster.close()
