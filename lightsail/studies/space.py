"""Study spaces: ``--vary KEY=START:STOP:N[log]`` / ``--vary KEY=V1,V2,...`` -> axes of
SI values, and their Cartesian product (or zip) -> points.

A key is a scenario key (:data:`kinematics.FIELDS`); a dimensional value carries its
unit (``aperture_diameter=1km:10km:5``, ``laser_power=35GW,100GW``), read by the one
unit parser (:mod:`lightsail.units`); a bare number for a length is refused.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from lightsail.errors import InputError
from lightsail.units import to_si

__all__ = ["Axis", "parse_vary", "parse_range", "grid_points", "VARY_HELP"]

VARY_HELP = ("KEY=START:STOP:N (linear), KEY=START:STOP:Nlog (log-spaced) or KEY=V1,V2,... with units, "
             "e.g. aperture_diameter=1km:10km:5 or laser_power=35GW,100GW")


@dataclass(frozen=True)
class Axis:
    """One varied key.

    Attributes
    ----------
    key : str
        Scenario key (``aperture_diameter``).
    values : tuple of float
        Its values, SI.
    unit : str
        SI unit (astropy spelling, ``""`` when dimensionless).
    spec : str
        The text as given (for the record).
    """

    key: str
    values: tuple
    unit: str
    spec: str


def _unit(key: str, option: str) -> str:
    from kinematics import FIELDS

    if key not in FIELDS:
        raise InputError(f"{option}: unknown scenario key {key!r}; known keys: {', '.join(FIELDS)}")
    return FIELDS[key][0]


def parse_range(text: str, unit: str, name: str) -> tuple:
    """``START:STOP:N[log]`` -> N SI floats (N >= 2; log needs START, STOP > 0)."""
    parts = text.split(":")
    if len(parts) != 3:
        raise InputError(f"{name}: a range is START:STOP:N[log], got {text!r}")
    count, log = parts[2].strip(), parts[2].strip().endswith("log")
    count = count[:-3] if log else count
    try:
        n = int(count)
    except ValueError:
        raise InputError(f"{name}: N must be an integer >= 2 (optionally followed by log), got {parts[2]!r}") from None
    if n < 2:
        raise InputError(f"{name}: N must be >= 2, got {n}")
    start, stop = (to_si(p.strip(), unit, name) for p in parts[:2])
    if log and not (start > 0 and stop > 0):
        raise InputError(f"{name}: a log range needs START and STOP > 0, got {text!r}")
    values = np.geomspace(start, stop, n) if log else np.linspace(start, stop, n)
    return tuple(float(v) for v in values)


def parse_vary(text: str, option: str = "--vary") -> Axis:
    """One ``KEY=...`` specification (module notes) -> :class:`Axis`."""
    key, sep, spec = text.partition("=")
    key, spec = key.strip(), spec.strip().strip("'\"")
    if not sep or not key or not spec:
        raise InputError(f"{option} needs {VARY_HELP}; got {text!r}")
    unit, name = _unit(key, option), f"{option} {key}"
    if ":" in spec:
        values = parse_range(spec, unit, name)
    else:
        values = tuple(to_si(v.strip(), unit, name) for v in spec.split(",") if v.strip())
    if not values:
        raise InputError(f"{name}: no values in {spec!r}")
    return Axis(key, values, unit, spec)


def grid_points(axes, *, zip_axes: bool = False) -> tuple:
    """(shape, [(index tuple, {key: SI value})]) of the product of ``axes`` (row-major,
    the last axis fastest), or with ``zip_axes`` their element-wise zip (one dimension)."""
    axes = list(axes)
    keys = [a.key for a in axes]
    if len(set(keys)) != len(keys):
        raise InputError(f"--vary names a key twice: {keys}")
    if zip_axes:
        lengths = {len(a.values) for a in axes}
        if len(lengths) != 1:
            raise InputError(f"--zip needs equally long --vary lists, got {[len(a.values) for a in axes]}")
        n = lengths.pop()
        return (n,), [((i,), {a.key: a.values[i] for a in axes}) for i in range(n)]
    shape = tuple(len(a.values) for a in axes)
    points = [(idx, {a.key: a.values[i] for a, i in zip(axes, idx)})
              for idx in itertools.product(*(range(n) for n in shape))]
    return shape, points
