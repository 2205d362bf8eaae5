"""Monte Carlo over the random parts of the model: per-segment piston, tip and tilt of a
hexagonal projector. Draw i uses the i-th child of ``numpy.random.SeedSequence(seed)``
(``.spawn(draws)``), so its numbers depend on (seed, i) only -- not on the number of
workers or the order they finish in. Each draw gives η_b at the chosen distances (2-D
engine) and, optionally, the launch with that draw's 2-D η table.

Statistics: mean, standard deviation, the Monte Carlo standard error of the mean
(std / sqrt(N)) and the 5/50/95 % percentiles of each quantity.
"""

from __future__ import annotations

import json
import math

import numpy as np

from lightsail.errors import InputError
from lightsail.studies.store import write_dataset
from lightsail.studies.sweep import _attrs, _provenance_text, _run, study_tasks
from lightsail.studies.work import VARIABLES, LaunchSpec

__all__ = ["montecarlo", "statistics"]


def statistics(values) -> dict:
    """mean, std, standard error, p5, p50, p95 and n of the finite ``values``."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"n": 0}
    std = float(v.std(ddof=1)) if v.size > 1 else math.nan
    p5, p50, p95 = (float(x) for x in np.percentile(v, [5, 50, 95]))
    return {"n": int(v.size), "mean": float(v.mean()), "std": std, "standard_error": std / math.sqrt(v.size),
            "p5": p5, "p50": p50, "p95": p95}


def _dataset(records: dict, n: int, distances, seed: int, attrs: dict):
    import xarray as xr

    rec = [records.get(i, {"status": "missing", "values": {}}) for i in range(n)]
    nz = len(distances)
    eta = np.array([(r.get("eta_z") or [math.nan] * nz) for r in rec], dtype=float).reshape(n, nz)
    data = {"eta_z": xr.Variable(("draw", "distance"), eta, {"units": "1", "long_name": "eta_b at the distance"})}
    for name, (unit, _, text) in VARIABLES.items():
        data[name] = xr.Variable(("draw",), np.array([r.get("values", {}).get(name, math.nan) for r in rec], float),
                                 {"units": unit or "1", "long_name": text})
    data["piston_rms_drawn"] = xr.Variable(("draw",), np.array([r.get("piston_rms_drawn", math.nan) for r in rec]),
                                           {"units": "m", "long_name": "rms of the draw's piston errors"})
    for name, fn in (("status", lambda r: r.get("status") or ""), ("error", lambda r: r.get("error") or ""),
                     ("provenance", _provenance_text)):
        data[name] = xr.Variable(("draw",), np.array([fn(r) for r in rec], dtype=object))
    coords = {"draw": np.arange(n), "distance": xr.Variable(("distance",), np.array(distances, float), {"units": "m"}),
              "spawn_key": xr.Variable(("draw",), np.arange(n), {"long_name": f"SeedSequence({seed}).spawn key"})}
    ds = xr.Dataset(data, coords=coords, attrs=attrs)
    stats = {f"eta_z[{z:.6g} m]": statistics(eta[:, i]) for i, z in enumerate(distances)}
    stats.update({name: statistics(ds[name].values) for name in VARIABLES if np.isfinite(ds[name].values).any()})
    ds.attrs["statistics"] = json.dumps(stats, sort_keys=True)
    return ds, stats


def montecarlo(scenario=None, *, draws: int, seed: int, spec: LaunchSpec, out=None, client=None, scheduler=None,
               scheduler_file=None, n_workers=None, progress: bool = True, log=None, **overrides):
    """Run ``draws`` draws of ``spec.errors`` (a :class:`~lightsail.studies.work.SegmentErrorModel`).

    Returns (Dataset, statistics dict); the Dataset is written to ``out`` if given
    (finished draws under ``<out>.parts/``; a rerun computes only the missing draws).
    """
    from lightsail.scenario import resolve_scenario

    if spec.errors is None:
        raise InputError("a Monte Carlo needs random parts: --aperture hexagonal --aperture-option "
                         "segment_size=\"400 m\" and --piston-rms / --tilt-rms")
    if int(draws) < 2:
        raise InputError(f"--draws must be >= 2, got {draws}")
    s = resolve_scenario(scenario, **overrides)
    children = np.random.SeedSequence(int(seed)).spawn(int(draws))
    tasks = study_tasks(s, [{}] * int(draws), spec, seeds=children)
    records = _run(tasks, out, client, scheduler, scheduler_file, n_workers, progress, log)
    ds, stats = _dataset(records, int(draws), spec.errors.distances, int(seed),
                         _attrs("montecarlo", s, spec, {"draws": int(draws), "seed": int(seed)}))
    if out is not None:
        write_dataset(ds, out)
    return ds, stats
