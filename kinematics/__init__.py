"""kinematics: relativistic light-sail launch dynamics driven by a beam-efficiency
callable η(z); this package does not import :mod:`waveoptics` or :mod:`atmosphere`.

SI floats throughout (no astropy): a Quantity passed in is converted through its own
``to_value``; scenario files with units and the seed's Table 3 are read by the
application (:mod:`lightsail.scenario`).

Public API: :class:`Scenario` (SI fields, :data:`FIELDS`), :func:`launch_rhs` (seed
eqs. 7–12 in distance and rapidity), :func:`integrate_launch` (adaptive DOP853 with events and dense output),
:func:`integrate_fixed_step` (the seed's eqs. 13–15), the frozen :class:`Trajectory`,
and the constant-η closed form in :mod:`kinematics.analytic`.
"""

from .analytic import constant_eta_distance, constant_eta_rapidity, constant_eta_time
from .integrate import (COLUMNS, IntegrationError, LaunchEvents, Trajectory, integrate_fixed_step,
                        integrate_launch)
from .rhs import C, launch_rhs
from .scenario import FIELDS, Scenario

__all__ = ["C", "COLUMNS", "FIELDS", "IntegrationError", "LaunchEvents", "Scenario", "Trajectory",
           "constant_eta_distance", "constant_eta_rapidity", "constant_eta_time",
           "integrate_fixed_step", "integrate_launch", "launch_rhs"]
