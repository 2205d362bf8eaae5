"""Capital cost of the beam director in Parkin's form.

C = c_laser P_l + c_optics (π D_b² / 4) + c_storage E,  E = P_l t_launch [kWh],

with the coefficients of Parkin's 0.2 c point design as defaults ($0.01/W lasers,
$500/m² optics, $50/kWh energy storage). Differences from Parkin's model (named in
the report beside his point design): the lasers' radiated power stands for their
installed power (no wall-plug efficiency), the storage holds exactly the radiated
energy of one launch, the optics cost counts the filled aperture area only, and the
sail mass is the scenario's (not grown with the sail's area).

References
----------
K. L. G. Parkin, "The Breakthrough Starshot system model", Acta Astronautica 152,
370-384 (2018), arXiv:1805.01306, §2 (cost model) and the 0.2 c point design
($8.0B capital cost, 4.1 m sail, ~9 min acceleration).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["CostModel", "PARKIN_POINT_DESIGN"]

J_PER_KWH = 3.6e6

PARKIN_POINT_DESIGN = {"capital_cost_usd": 8.0e9, "sail_diameter_m": 4.1, "acceleration_time_s": 9 * 60.0,
                       "energy_cost_per_launch_usd": 6e6, "beta": 0.2,
                       "source": "Parkin (2018), Acta Astronaut. 152, 370, arXiv:1805.01306 (abstract, v2)"}
"""Published numbers of Parkin's 0.2 c point design."""


@dataclass(frozen=True)
class CostModel:
    """Capital-cost coefficients (module notes).

    Attributes
    ----------
    laser_usd_per_w : float
        Lasers [$/W] (Parkin: 0.01).
    optics_usd_per_m2 : float
        Optics [$/m²] (Parkin: 500).
    storage_usd_per_kwh : float
        Energy storage [$/kWh] (Parkin: 50).
    """

    laser_usd_per_w: float = 0.01
    optics_usd_per_m2: float = 500.0
    storage_usd_per_kwh: float = 50.0

    def parts(self, laser_power: float, aperture_diameter: float, laser_energy: float) -> dict:
        """Cost items [$] of a design: lasers, optics, storage and their sum ``capital``."""
        lasers = self.laser_usd_per_w * laser_power
        optics = self.optics_usd_per_m2 * math.pi * aperture_diameter**2 / 4
        storage = self.storage_usd_per_kwh * laser_energy / J_PER_KWH
        return {"lasers": lasers, "optics": optics, "storage": storage, "capital": lasers + optics + storage}

    def capital(self, scenario, values: dict) -> float:
        """Capital cost [$] of a launched point (``values``: :data:`~lightsail.studies.work.VARIABLES`)."""
        return self.parts(scenario.laser_power, scenario.aperture_diameter, values["laser_energy"])["capital"]
