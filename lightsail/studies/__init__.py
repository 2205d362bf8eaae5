"""Design studies at scale on Dask: sweeps, Monte Carlo and optimisation of the drive design.

Modules: :mod:`~lightsail.studies.space` (``--vary`` axes and points),
:mod:`~lightsail.studies.work` (the pure work unit :func:`run_point`),
:mod:`~lightsail.studies.store` (finished points stored atomically; resumable studies;
netCDF / zarr), :mod:`~lightsail.studies.engine` (Dask client, tasks, progress),
:mod:`~lightsail.studies.sweep`, :mod:`~lightsail.studies.montecarlo`,
:mod:`~lightsail.studies.optimize`, :mod:`~lightsail.studies.cost` (Parkin's capital
cost), :mod:`~lightsail.studies.figures`.
"""

from lightsail.studies.cost import CostModel
from lightsail.studies.montecarlo import montecarlo
from lightsail.studies.optimize import optimize
from lightsail.studies.sweep import sweep
from lightsail.studies.work import LaunchSpec, SegmentErrorModel, run_point

__all__ = ["sweep", "montecarlo", "optimize", "run_point", "LaunchSpec", "SegmentErrorModel", "CostModel"]
