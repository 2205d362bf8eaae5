"""Finished points of a study, stored as they complete, and the study file.

Each finished point is one JSON file ``point-<index>.json`` in the study's parts
folder (``study.nc.parts/`` beside ``study.nc``), written atomically (temporary file +
rename, :mod:`lightsail.output`), holding the point's key: a SHA-256 of what defines
it (scenario, point, seed, launch options). A restarted study loads the parts whose
key matches and recomputes only the rest; a point computed twice (a task retried
after a lost worker) overwrites the same file with the same numbers, so the output
never holds a duplicate. The study file (netCDF via h5netcdf, or zarr for a name
ending in ``.zarr``) is assembled from the parts and replaced atomically.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from lightsail.output import atomic_write_json, dumps_json

__all__ = ["PointStore", "point_key", "parts_folder", "write_dataset"]


def point_key(*parts) -> str:
    """SHA-256 (hex) of the canonical JSON of ``parts`` (repr for objects JSON lacks)."""
    text = json.dumps(parts, sort_keys=True, default=_canonical, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _canonical(obj):
    if isinstance(obj, np.random.SeedSequence):
        return {"entropy": str(obj.entropy), "spawn_key": list(obj.spawn_key)}
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if hasattr(obj, "as_dict"):
        return obj.as_dict()
    return repr(obj)


def parts_folder(out) -> Path:
    """The parts folder of study file ``out`` (``study.nc`` -> ``study.nc.parts``)."""
    out = Path(out)
    return out.with_name(out.name + ".parts")


class PointStore:
    """A folder of finished points (module notes)."""

    def __init__(self, folder):
        self.folder = Path(folder)

    def path(self, index: int) -> Path:
        return self.folder / f"point-{int(index):07d}.json"

    def save(self, index: int, key: str, record: dict) -> Path:
        """Store one finished point atomically."""
        return atomic_write_json(self.path(index), {"index": int(index), "key": key, **record})

    def load(self, keys: dict) -> dict:
        """index -> record for the stored points whose key equals ``keys[index]``
        (a part from another study definition, or unreadable, is ignored)."""
        out = {}
        for index, key in keys.items():
            try:
                record = json.loads(self.path(index).read_text(encoding="utf-8"))
            except (OSError, ValueError):
                continue
            if record.get("key") == key:
                out[index] = record
        return out


def _float(v) -> float:
    return math.nan if v is None else float(v)


def write_dataset(ds, out) -> Path:
    """Write ``ds`` to ``out`` atomically: netCDF (h5netcdf) or, for ``*.zarr``, a zarr store."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.suffix == ".zarr":
        tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}."))
        shutil.rmtree(tmp)
        ds.to_zarr(tmp, mode="w")
        old = out.with_name(f".{out.name}.old")
        if out.exists():
            os.replace(out, old)
        os.replace(tmp, out)
        shutil.rmtree(old, ignore_errors=True)
        return out
    from lightsail.output import atomic_path

    with atomic_path(out) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")
    return out


def records_json(records) -> list:
    """Records as JSON-safe text (one string each), for a string variable."""
    return [dumps_json(r) for r in records]


__all__ += ["records_json"]
