"""Launch scenarios: a frozen :class:`Scenario` of SI floats.

The kinematics takes SI floats: a :class:`Scenario` is built from numbers in SI (or
Quantities, converted through their own ``to_value`` with their dimension checked);
text with units and scenario files (TOML, ``wavelength = "1060 nm"``) are read by the
application, :mod:`lightsail.scenario`, which also holds the built-in seed Table 3
(``lightsail/scenarios/table3.toml``, with every departure from the printed table).

References
----------
Seed paper, Table 3 and §2.2; K. L. G. Parkin, "The Breakthrough Starshot system
model", Acta Astronautica 152 (2018), arXiv:1805.01306.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from types import MappingProxyType

from ._units import to_si
from .rhs import C as _C

__all__ = ["Scenario", "FIELDS"]

FIELDS = MappingProxyType({
    # key: (SI unit, description)
    "r0": ("m", "initial projector-to-sail distance r_o"),
    "v0": ("m / s", "initial velocity v_o"),
    "v_f": ("m / s", "final (target) velocity v_f"),
    "t_end": ("s", "launch duration"),
    "dt": ("s", "the seed's fixed time step"),
    "laser_power": ("W", "laser power P_l"),
    "eta_a": ("", "atmospheric transmission η_a"),
    "aperture_diameter": ("m", "projector diameter D_b"),
    "wavelength": ("m", "drive wavelength λ_o"),
    "sail_diameter": ("m", "sail diameter D_s"),
    "mass": ("kg", "sail rest mass m"),
    "reflectivity": ("", "sail reflectivity R"),
    "absorptivity": ("", "sail absorptivity A"),
    "sail_temperature": ("K", "sail temperature T_s"),
})
"""Scenario keys with their SI unit (astropy spelling, as written in records) and meaning."""


@dataclass(frozen=True)
class Scenario:
    """One launch: projector, sail and initial conditions (SI floats).

    Attributes
    ----------
    name : str
        Label used in outputs.
    r0 : float
        Initial projector-to-sail distance [m].
    v0 : float
        Initial velocity [m/s], 0 <= v0 < c.
    v_f : float
        Final (target) velocity [m/s], v0 < v_f < c.
    t_end : float
        Launch duration [s].
    dt : float
        The seed's fixed time step [s] (fixed-step scheme only).
    laser_power : float
        Laser power P_l leaving the projector [W].
    eta_a : float
        Atmospheric transmission η_a, in (0, 1].
    aperture_diameter : float
        Projector diameter D_b [m].
    wavelength : float
        Drive wavelength λ_o at the projector [m].
    sail_diameter : float
        Sail diameter D_s [m].
    mass : float
        Sail rest mass m [kg].
    reflectivity, absorptivity : float
        R and A, with 0 <= R, 0 <= A, R + A <= 1.
    sail_temperature : float
        Sail temperature T_s [K] (not used by the kinematics).
    source : str
        Where the scenario came from (file name or "built-in").

    Every field but ``name`` and ``source`` is an SI float; a Quantity is converted
    through its own ``to_value`` (dimension checked); text is refused (read it with
    :mod:`lightsail.scenario`).

    References
    ----------
    Seed paper Table 3 and eqs. 7–12.
    """

    name: str
    r0: float
    v0: float
    v_f: float
    t_end: float
    dt: float
    laser_power: float
    eta_a: float
    aperture_diameter: float
    wavelength: float
    sail_diameter: float
    mass: float
    reflectivity: float
    absorptivity: float
    sail_temperature: float
    source: str = "built-in"

    def __post_init__(self):
        for key in FIELDS:
            object.__setattr__(self, key, to_si(getattr(self, key), FIELDS[key][0], key))
        _validate(self)

    @property
    def accel_scale(self) -> float:
        """η_a P_l (A + 2R) / (m c): the acceleration at η_b = 1 and β = 0 [m/s²].

        References
        ----------
        Seed eqs. 7, 10, 12–13 at β = 0.
        """
        return self.eta_a * self.laser_power * (self.absorptivity + 2 * self.reflectivity) / (self.mass * _C)

    def replace(self, **changes) -> "Scenario":
        """A copy with some fields changed (SI floats or Quantities; text is read by
        :func:`lightsail.scenario.with_overrides`)."""
        unknown = set(changes) - set(FIELDS) - {"name", "source"}
        if unknown:
            raise ValueError(f"unknown scenario key(s) {sorted(unknown)}; known keys: {', '.join(FIELDS)}")
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict:
        """SI values with their units, for records (``{"r0": {"value": .., "unit": "m"}}``)."""
        out = {"name": self.name, "source": self.source}
        for key, (unit, _) in FIELDS.items():
            out[key] = {"value": getattr(self, key), "unit": unit}
        return out


def _require(ok: bool, message: str) -> None:
    if not ok:
        raise ValueError(message)


def _validate(s: Scenario) -> None:
    """Raise ValueError naming the parameter, the constraint and what satisfies it."""
    for key in ("r0", "t_end", "dt", "laser_power", "aperture_diameter", "wavelength",
                "sail_diameter", "mass"):
        _require(getattr(s, key) > 0, f"{key} ({FIELDS[key][1]}) must be > 0, got {getattr(s, key)!r}"
                 f" {FIELDS[key][0]}; give a positive value, e.g. {key} = \"{_EXAMPLE[key]}\"")
    _require(0 <= s.v0 < _C, f"v0 must satisfy 0 <= v0 < c = {_C} m/s, got {s.v0!r} m/s; "
             "give e.g. v0 = \"6 km/s\"")
    _require(s.v0 < s.v_f < _C, f"v_f must satisfy v0 < v_f < c (v0 = {s.v0!r} m/s, c = {_C} m/s), "
             f"got {s.v_f!r} m/s; give e.g. v_f = \"60e6 m/s\"")
    _require(0 < s.eta_a <= 1, f"eta_a (atmospheric transmission) must be in (0, 1], got {s.eta_a!r}; "
             "e.g. eta_a = 1")
    _require(s.reflectivity >= 0, f"reflectivity R must be >= 0, got {s.reflectivity!r}; e.g. reflectivity = 0.999")
    _require(s.absorptivity >= 0, f"absorptivity A must be >= 0, got {s.absorptivity!r}; e.g. absorptivity = 0.001")
    total = s.reflectivity + s.absorptivity
    _require(total <= 1 + 1e-12, f"reflectivity + absorptivity must be <= 1 (energy conservation), got "
             f"R + A = {s.reflectivity!r} + {s.absorptivity!r} = {total!r}; lower R or A")
    _require(s.sail_temperature >= 0, f"sail_temperature must be >= 0 K, got {s.sail_temperature!r} K; "
             "e.g. sail_temperature = \"100 K\"")
    _require(isinstance(s.name, str) and bool(s.name), f"name must be a non-empty string, got {s.name!r}")


_EXAMPLE = MappingProxyType({"r0": "190e6 m", "t_end": "600 s", "dt": "1e-6 s", "laser_power": "35 GW",
                             "aperture_diameter": "4 km", "wavelength": "1060 nm", "sail_diameter": "2 m",
                             "mass": "1 g"})
