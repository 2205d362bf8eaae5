"""The one unit parser of the application: CLI options, TOML-like strings and Python
arguments become SI floats here, at the edge (the physics packages take SI floats).

Accepted: a plain number (SI, as today), a string with units (``"4km"``,
``"1060 nm"``) or an astropy ``Quantity``. Bad values raise :class:`UnitError`
(a ``ValueError``: bad input, exit code 2); the argparse types raise
``argparse.ArgumentTypeError`` so argparse prints its one-line usage error.
"""

from __future__ import annotations

import argparse
import math

import astropy.units as u

from lightsail.errors import UnitError

__all__ = ["to_si", "positive_si", "quantity", "positive_quantity", "positive_int", "key_values", "si_or_text",
           "duration"]


def to_si(value, unit, name: str) -> float:
    """``value`` (number = SI, string with units, or Quantity) in ``unit`` as a finite float.

    Parameters
    ----------
    value : float, str or astropy.units.Quantity
        The value as given.
    unit : str or astropy.units.Unit
        The SI unit wanted (e.g. ``"m"``); ``""`` for dimensionless.
    name : str
        Parameter name for the error message (e.g. ``"--wavelength"``).

    Raises
    ------
    UnitError
        Unreadable, of the wrong dimension, or not finite.
    """
    unit = u.Unit(unit)
    try:
        value = float(value) if not isinstance(value, (str, u.Quantity)) else _from_text_or_quantity(value, unit)
    except (TypeError, ValueError, u.UnitsError) as e:
        raise UnitError(f"{name}: cannot read {value!r} as a {unit.physical_type} (e.g. '2 {unit}')") from e
    if not math.isfinite(value):
        raise UnitError(f"{name} must be finite, got {value!r}")
    return value


def _from_text_or_quantity(value, unit) -> float:
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            value = u.Quantity(value)
    return float(value.to_value(unit))


def positive_si(value, unit, name: str) -> float:
    """Like :func:`to_si`, and the value must be > 0."""
    out = to_si(value, unit, name)
    if not out > 0:
        raise UnitError(f"{name} must be > 0, got {value!r}")
    return out


def quantity(unit, name: str):
    """argparse type: a number (SI) or a string with units ("4km", "1060 nm") -> SI float."""
    def parse(text: str) -> float:
        try:
            return to_si(text, unit, name)
        except UnitError as e:
            raise argparse.ArgumentTypeError(str(e)) from e
    return parse


def positive_quantity(unit, name: str):
    """Like :func:`quantity` but the value must be > 0."""
    inner = quantity(unit, name)

    def parse(text: str) -> float:
        value = inner(text)
        if value <= 0:
            raise argparse.ArgumentTypeError(f"{name} must be > 0, got {text!r}")
        return value
    return parse


def positive_int(name: str):
    """argparse type: an integer >= 2 (grid sides, layer counts)."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError as e:
            raise argparse.ArgumentTypeError(f"{name} must be a positive integer, got {text!r}") from e
        if value < 2:
            raise argparse.ArgumentTypeError(f"{name} must be >= 2, got {text!r}")
        return value
    return parse


def key_values(items, option: str) -> dict:
    """``KEY=VALUE`` strings as a dict; numbers and lengths/angles ("100 m", "1 urad")
    become SI floats (:func:`si_or_text`), anything else stays a string."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise UnitError(f"{option} needs KEY=VALUE, got {item!r}; e.g. {option} segment_size=\"100 m\"")
        out[key.strip()] = si_or_text(value.strip().strip("'\""))
    return out


def si_or_text(value: str):
    """A number, a length [m] or an angle [rad] as an SI float; any other text unchanged."""
    try:
        return float(value)
    except ValueError:
        pass
    try:
        q = u.Quantity(value)
    except (TypeError, ValueError):
        return value
    for unit in (u.m, u.rad):
        if q.unit.is_equivalent(unit):
            return float(q.to_value(unit))
    return value


def duration(text, name: str = "--dt-out") -> float:
    """A time > 0 [s] from a string with units ("1 s") or a number [s]."""
    try:
        value = float(u.Quantity(text).to_value(u.s))
    except (TypeError, ValueError) as e:
        raise UnitError(f"{name}: cannot read {text!r} as a time ({e}); e.g. {name} \"1 s\"") from e
    if not (math.isfinite(value) and value > 0):
        raise UnitError(f"{name} must be a time > 0, got {text!r}")
    return value
